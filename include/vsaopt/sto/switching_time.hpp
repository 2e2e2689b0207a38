#pragma once
/// @file
/// Switching-time optimization (Sec. 6.1): the bang-bang motor command's switch times as the
/// decision variables, for any joint model, with the deflection limit.

#include <optional>
#include <vector>

#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/ocp/solution.hpp"
#include "vsaopt/sto/starts.hpp"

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
  /// Number of switches; nullopt tries 0, 1, 2, … and keeps adding switches while the best
  /// value grows (at least up to the linearized optimum's count and 2), up to max_switches.
  std::optional<int> switches;
  int max_switches = 12;
  /// Only commands that start on this level (the paper's figures: one back-swing, lower first);
  /// nullopt tries both.
  std::optional<sim::Level> first_level;
  /// The global phase: starts from the brute-force scan, the linearized joint's exact optimum,
  /// half periods, an even spread and the last count's answer with one more switch, both first
  /// levels each; every start polished, the best kept (docs/theory.md §7). Off: one start, the
  /// half periods (or initial_switch_times), the first level lower for odd counts.
  bool global_phase = true;
  /// The scan's grid and tolerance; `scan.rest = false` keeps every command moving from t = 0
  /// (the paper's throws), true lets a fixed-t_f answer rest at u = 0 first.
  ScanOptions scan;
  /// A start of its own (ascending switch times) for the count of its size.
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
  /// A deadline shared with other work (the problem's `solver.max_time` applies as well) and
  /// progress reports (after every evaluation; the receiver throttles).
  ocp::RunControl run;
};

/// Maximizes q̇(t_f) over the switch times and the first level of a bang-bang command between the
/// motor velocity bounds (and over a rest at u = 0 first, where 0 is admissible and t_f fixed;
/// over t_f where it is free). Status `converged` (the best local optimum of the starts),
/// `suboptimal` (its certificate found the maximum principle violated: Solution::optimality),
/// `infeasible` (no start kept the deflection limit within the tolerance), `max_iterations`,
/// `time_limit` (the budget ran out: the best point so far, uncertified) or `failed`.
/// `iterations` counts model evaluations over all starts.
ocp::Solution solve_switching_time(const ocp::Problem& problem, const StoOptions& options = {});

}  // namespace vsaopt::sto
