#pragma once
/// @file
/// Solving a multi-joint arm's problem (issue 16) by the method its `solver:` names: what
/// `vsaopt solve ARM.yaml` runs. `auto` (the default) is collocation, then switching-time
/// optimization with collocation's bang-bang reading among its starts, and the better of the
/// two answers.

#include <string>

#include "vsaopt/ocp/arm_evaluate.hpp"
#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/run_control.hpp"

namespace vsaopt::solve {

/// Why `method` cannot take this arm's problem (empty if it can): methods other than auto,
/// switching_time and collocation; what those refuse (sto::arm_solver_unsupported_reason,
/// collocation::arm_collocation_unsupported_reason).
std::string arm_unsupported_reason(const ocp::ArmProblem& problem, ocp::SolverMethod method);

/// `text` as a solver method for an arm, as `--method` (and Python's `method=`) give it: any
/// method name, so that the ones arms cannot take are refused as unsupported, not as bad input
/// (require_arm_method); throws io::InputError naming `name` for a word that is no method.
ocp::SolverMethod arm_method_named(const std::string& text, const std::string& name);

/// Throws io::UnsupportedProblem ("SOURCE: why") where problem.solver.method cannot take the
/// arm (arm_unsupported_reason).
void require_arm_method(const ocp::ArmProblem& problem);

/// Solves by problem.solver.method within problem.solver's options (its max_time too) and `run`
/// (its deadline, if earlier, and progress; the problem's own simulation deadline applies as
/// well). `auto` gives collocation
/// 40 % of the budget and switching-time optimization the rest; a collocation answer counts
/// only where its simulated command keeps every deflection limit to
/// ocp::kDirectDeflectionTolerance, and then by its simulated value. The message says what each
/// part found. Never throws.
ocp::ArmSolution solve_arm(const ocp::ArmProblem& problem, const ocp::RunControl& run = {});

}  // namespace vsaopt::solve
