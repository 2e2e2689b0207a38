#pragma once
/// \file
/// What `vsaopt simulate` writes for a multi-joint arm (issue 16): summary.json, trajectory.csv
/// and the terminal report (docs/file-format.md, "Multi-joint arms").

#include <string>

#include "vsaopt/io/outputs.hpp"
#include "vsaopt/ocp/arm_evaluate.hpp"

namespace vsaopt::io {

std::string arm_summary_json(const ocp::ArmProblem& problem, const ocp::ArmSolution& solution);
/// Columns t, every input, every state (named joint.state), then per joint phi and tau_j, for a
/// tip-speed objective the point's position and velocity (tip_x … tip_vz), and every joint's
/// origin (origin_x_<joint> …).
TrajectoryTable arm_trajectory_table(const ocp::ArmProblem& problem, const chain::ArmModel& arm,
                                     const ocp::ArmSolution& solution);
/// arm_trajectory_table as CSV (table_csv).
std::string arm_trajectory_csv(const ocp::ArmProblem& problem, const chain::ArmModel& arm,
                               const ocp::ArmSolution& solution);
std::string arm_solution_report(const ocp::ArmProblem& problem, const ocp::ArmSolution& solution);

}  // namespace vsaopt::io
