#pragma once
/// @file
/// What a run writes: the JSON summary, the CSV trajectory and the human-readable report.
/// Formats are documented in docs/file-format.md.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/ocp/arm_problem.hpp"
#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::io {

/// One JSON object (pretty-printed) with at least: problem, status, method, objective,
/// final_time, switch_times, first_level, max_abs_deflection, solve_time_s, iterations.
std::string summary_json(const ocp::Problem& problem, const ocp::Solution& solution);

/// A trajectory's columns: one name per column, one row per time of the trajectory's grid.
struct TrajectoryTable {
  std::vector<std::string> names;
  Eigen::MatrixXd values;  ///< rows × names.size(), column-major: each column is contiguous
};

/// The columns of trajectory.csv: t, u, every state by name, phi, tau_j, stiffness, k_j, energy,
/// and, if the solution has them, lambda_<state> and switching_function.
TrajectoryTable trajectory_table(const model::JointModel& model, const ocp::Solution& solution);

/// Column `c` of the table; throws std::logic_error past its last column (a row filled with
/// more values than the table has names: a bug, never a wrong file).
Eigen::Index checked_column(const TrajectoryTable& table, Eigen::Index c);

/// A table as CSV with a header, every number to 17 significant digits (so that it reads back
/// to the same doubles).
std::string table_csv(const TrajectoryTable& table);

/// trajectory_table as CSV (table_csv).
std::string trajectory_csv(const model::JointModel& model, const ocp::Solution& solution);

/// A short table with units for the terminal.
std::string solution_report(const ocp::Problem& problem, const ocp::Solution& solution);

/// The parsed problem with units, as `vsaopt check` prints it.
std::string problem_report(const ocp::Problem& problem);
/// What `vsaopt check` prints for an arm: the chain, every joint's actuation and bounds, the
/// arm's linearized natural frequencies at rest, the horizon and the objective, with units.
std::string arm_problem_report(const ocp::ArmProblem& problem);

}  // namespace vsaopt::io
