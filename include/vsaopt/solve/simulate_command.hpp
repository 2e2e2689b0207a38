#pragma once
/// @file
/// Simulating a given bang-bang command on a single joint or an arm: what `vsaopt simulate` and the
/// Python bindings' `vsaopt.simulate` share — the checks of the command against the problem and the
/// evaluation of the motion.

#include <string>

#include "vsaopt/ocp/arm_evaluate.hpp"
#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::solve {

/// A command as a user writes it: each part as text, checked against the problem like a file
/// value, units allowed ("120ms", "6deg").
struct CommandText {
  /// "T1,T2,…" (times, units allowed), "" for none, or "resonant" for the switch times and first
  /// level of eq. (10) with ω of the spring linearized at φ = 0.
  std::string switch_times;
  std::string first_level;  ///< "upper", "lower", or "" (upper; resonant: its own)
  /// A constant stiffness command for an adjustable spring: K_J [N m/rad] for a linear spring,
  /// σ (an angle) otherwise; "" holds the spring at its preset.
  std::string stiffness;
  std::string rest_until;  ///< u = 0 on [0, T) before the first arc; "" for none
};

/// What messages call each part of the command: the CLI's flags, or the Python arguments.
struct CommandNames {
  std::string switch_times = "--switch-times";
  std::string first_level = "--first-level";
  std::string stiffness = "--stiffness";
  std::string rest_until = "--rest-until";
};

/// Checks the command against the problem (switch times strictly increasing inside
/// (rest_until, t_f), the stiffness within the adjustable range, a rest only where 0 is an
/// admissible velocity) and simulates it (ocp::evaluate): method `simulate`, the command and
/// the wall time of the simulation recorded. Throws io::InputError naming the part.
ocp::Solution simulate_command(const ocp::Problem& problem, const CommandText& command,
                               const CommandNames& names = {});

/// Simulates an arm's bang-bang command (io::arm_command_from_text or _from_file): method
/// `simulate`, the command and the wall time of the simulation recorded. Never throws for a
/// failing simulation (its status says so).
ocp::ArmSolution simulate_arm_command(const ocp::ArmProblem& problem,
                                      const ocp::ArmCommand& command);

}  // namespace vsaopt::solve
