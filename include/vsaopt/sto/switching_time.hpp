#pragma once
/// @file
/// Switching-time optimization (Sec. 6.1): the bang-bang motor command's switch times as the
/// decision variables, for any joint model, with the deflection limit.

#include <optional>
#include <vector>

#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::sto {

enum class Algorithm {
  /// The paper's method: NLopt's Nelder–Mead on J = −q̇(t_f) + J_p with the exponential
  /// penalty (42)–(43).
  nelder_mead,
  /// NLopt's SLSQP with exact gradients from the switch-time sensitivities, and the deflection
  /// limit as true inequality constraints (the peak |φ| of every arc), not a penalty.
  slsqp,
};

struct StoOptions {
  Algorithm algorithm = Algorithm::slsqp;
  /// Number of switches; nullopt tries 1 … max_switches and keeps the best feasible.
  std::optional<int> switches;
  int max_switches = 4;
  /// Starting switch times (ascending); default: half periods of the linearized joint back from
  /// t_f (case A's law), evenly spread where t_f is too short for them.
  std::vector<double> initial_switch_times;
  double x_tolerance = 1e-10;          ///< absolute, on switch times [s]
  double f_tolerance = 1e-12;          ///< relative, on the objective
  double constraint_tolerance = 1e-9;  ///< on |φ| − φ_max [rad]
  /// Relative tolerance of the simulations inside the optimizer (the problem's own, if looser).
  /// The answer is re-simulated at the problem's tolerance. 1e-9 keeps the optimum to ~1e-10
  /// relative on the QA throw; a problem asking for 1e-6 gets it within 2e-7 in as many
  /// evaluations (docs/theory.md §7, "Search tolerance and optimality").
  double search_rel_tol = 1e-9;
  int max_evaluations = 3000;
  double max_time_s = 30.0;
};

/// Maximizes q̇(t_f) over the switch times of a bang-bang command between the motor velocity
/// bounds. The last arc is at the upper bound, so the first level follows from the number of
/// switches (odd: start at the lower bound — the "striking out" back-swing). Status `converged`
/// (a local optimum), `infeasible` (the best point violates the deflection limit by more than
/// the tolerance), `max_iterations`, or `failed`. `iterations` counts model evaluations.
ocp::Solution solve_switching_time(const ocp::Problem& problem, const StoOptions& options = {});

}  // namespace vsaopt::sto
