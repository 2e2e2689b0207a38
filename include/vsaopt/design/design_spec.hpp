#pragma once
/// @file
/// What a design study asks (issue 18): which keys of the problem file to vary within which
/// bounds, over which band of operating points (a sweep axis) a design is judged, by which
/// metric, under which constraints — and the outputs of one solved point that they read.

#include <optional>
#include <string>
#include <vector>

#include "vsaopt/io/units.hpp"
#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/solution.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::design {

/// `--vary KEY=LOW:HIGH`: a numeric key of the problem file and its bounds, in SI (the bounds
/// may carry any unit vsaopt knows, one for both: `joint.spring.sigma=3deg:15deg`).
struct Variable {
  std::string key;
  double low = 0.0, high = 0.0;  ///< SI, low < high
  io::Dimension dimension = io::Dimension::plain;
};

/// Parses "KEY=LOW:HIGH"; throws io::InputError naming `--vary` otherwise.
Variable parse_variable(const std::string& spec);

enum class Aggregate { mean, min, max };

/// `--metric AGG:OUTPUT`: the band's mean, min or max of `objective` or `speed_gain`, made as
/// large as possible.
struct Metric {
  Aggregate aggregate = Aggregate::mean;
  std::string output = "speed_gain";
  std::string label() const;  ///< "mean:speed_gain"
};

/// Parses "AGG:OUTPUT"; throws io::InputError naming `--metric` otherwise.
Metric parse_metric(const std::string& spec);

/// `--constraint AGG:OUTPUT<=BOUND` (or `>=`): the band's aggregate of any output (see
/// row_output) within a bound (SI; a unit is allowed: `max:max_abs_deflection<=9deg`).
struct Constraint {
  Aggregate aggregate = Aggregate::max;
  std::string output;
  bool at_most = true;  ///< <= (else >=)
  double bound = 0.0;
  std::string label() const;  ///< "max:tau_j<=60"
  /// How far `value` is past the bound (> 0 violated), in the output's units.
  double excess(double value) const { return at_most ? value - bound : bound - value; }
};

/// Parses "AGG:OUTPUT<=BOUND" or "AGG:OUTPUT>=BOUND"; throws io::InputError naming
/// `--constraint` otherwise. Whether OUTPUT exists is check_output's business.
Constraint parse_constraint(const std::string& spec);

/// The outputs a metric or constraint may read of a point: `objective`, `speed_gain`,
/// `max_abs_deflection`, `final_time`, or any column of the point's trajectory.csv (`tau_j`,
/// `phi`, `q_dot`, `theta_dot`, …), read as its peak |value| over the throw.
std::vector<std::string> output_names(const ocp::Problem& problem);

/// Whether `output` is read from the trajectory (its peak |value|), not a summary scalar.
bool is_trajectory_output(const std::string& output);

/// Throws io::InputError naming `flag` unless `output` is one of output_names(problem).
void check_output(const ocp::Problem& problem, const std::string& output, const std::string& flag);

/// The value of `output` for a sweep row: a summary scalar from its solution, a trajectory
/// column from Row::peaks (NaN unless the sweep was asked for it).
double row_output(const sweep::Row& row, const std::string& output);

/// mean, min or max of `values` (NaN for none).
double aggregate(Aggregate a, const std::vector<double>& values);

}  // namespace vsaopt::design
