#pragma once
/// @file
/// Switching-time optimization for a multi-joint arm (issue 16): one bang-bang switch sequence
/// per joint's motor command, SLSQP on the switch times with the exact gradients of
/// arm_sensitivity.hpp and each joint's deflection limit, range and PD motor velocity limit as
/// true inequality constraints (on their peaks between switches), from the starts of a seeded
/// scan over every combination of first levels.

#include <optional>
#include <string>
#include <vector>

#include "vsaopt/ocp/arm_evaluate.hpp"
#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/sto/arm_shooting.hpp"

namespace vsaopt::sto {

struct ArmStoOptions {
  /// Switches per joint; empty: the global phase's counts, one per joint first, then one more
  /// for a joint at a time while that raises the best value (by 1e-9 relative), up to
  /// max_switches_per_joint. A search may push a switch onto 0 or t_f, so a count includes
  /// every smaller one.
  std::vector<int> switches;
  int max_switches_per_joint = 3;
  /// Commands searched (coarse, then with the others) before the scan's: e.g. one read off
  /// the shooting answer (arm_shooting.hpp). Their shapes need not match `switches`.
  std::vector<ocp::ArmCommand> starts;
  /// Before the global phase: direct shooting on this many intervals (0: none) from the middle
  /// of the bounds, an independent answer (ArmSolution::shooting_objective) whose bang-bang
  /// reading is searched as the first start (docs/theory.md §13: on the example it led to
  /// 18–22.7 m/s where the scan's phases alone ended at 17.4–18.7).
  int shooting_intervals = 40;
  /// Per switch count: this many commands (a shifted Halton set) per combination of first
  /// levels, evaluated
  /// (values only, at scan_rel_tol) and ranked; the `polished` best are searched by SLSQP at
  /// that tolerance, and the best of all phases once more at search_rel_tol.
  int scan_per_levels = 96;
  int polished = 6;
  unsigned seed = 20261221;
  double scan_rel_tol = 1e-6;
  /// Relative tolerance of the simulations inside SLSQP (the problem's own, if looser); the
  /// answer is simulated again at the problem's tolerance.
  double search_rel_tol = 1e-9;
  double x_tolerance = 1e-10;          ///< absolute, on switch times [s] (coarse: 1e3 x)
  double f_tolerance = 1e-10;          ///< relative, on the objective
  double constraint_tolerance = 1e-9;  ///< on a peak's |value| − limit [rad or rad/s]
  int max_evaluations = 200;           ///< per coarse SLSQP search; the final polish gets 3x
  ocp::RunControl run;
};

/// Maximizes the arm's objective at the fixed t_f over one bang-bang command per joint (its
/// switch times and first level; adjustable springs held at their presets). Status `converged`
/// (the best local optimum of the starts), `infeasible` (no start kept the bounds — deflection
/// limits, ranges, motor velocity limits — within 10 constraint tolerances when simulated again),
/// `time_limit` (the deadline passed: the best point so far) or `failed` (a simulation failed, or
/// the arm has Coulomb friction: refused with the reason).
/// ArmSolution::kkt_residual is ‖∇J − Σ μ_i ∇c_i‖∞ over the active peaks, bounds and orderings (μ ≥
/// 0) at the answer.
ocp::ArmSolution solve_arm_switching_time(const ocp::ArmProblem& problem,
                                          const ArmStoOptions& options = {});

/// Why the arm's switching-time solver cannot take this problem (empty if it can): Coulomb friction
/// (its state jumps would need saltation matrices).
std::string arm_solver_unsupported_reason(const ocp::ArmProblem& problem);

}  // namespace vsaopt::sto
