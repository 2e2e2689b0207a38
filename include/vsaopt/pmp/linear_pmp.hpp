#pragma once
/// @file
/// The exact optimum of a linear joint (cases A–D) by Pontryagin's maximum principle.

#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/solution.hpp"
#include "vsaopt/pmp/linear_costates.hpp"

namespace vsaopt::pmp {

struct PmpOptions {
  /// Switch times are refined until their bracket is below this [s].
  double time_tolerance = 1e-12;
  /// Bracketing grid: cells of at most `phase_per_cell` radians of the fastest mode
  /// (t_f ρ(A) / phase_per_cell cells), and at least `min_cells`.
  double phase_per_cell = 0.25;
  int min_cells = 64;
  int max_cells = 1'000'000;
  /// |J_state − J_adjoint| allowed, relative to max(1, |J|), before the solve is declared failed.
  double cross_check_tolerance = 1e-9;
  /// Simulate the optimum on the problem's output grid (trajectory, costates, exact deflection
  /// peaks). Off, the solve returns the value, switch times and the cross-check only — what a
  /// design sweep or a replanning loop needs.
  bool dense_output = true;
};

/// The switching structure of a linear model: what the maximum principle says, before any
/// simulation. Works on any linear `Dynamics` with one input.
struct SwitchingStructure {
  bool singular = false;             ///< s ≡ 0 on [0, t_f]
  std::vector<double> switch_times;  ///< sign changes of s, ascending [s]
  sim::Level first_level = sim::Level::upper;
  int grid_cells = 0;  ///< bracketing grid used
};

/// The sign changes of s = bᵀλ on [0, t_f] for given costates.
SwitchingStructure analyze_switching(const LinearCostates& costates,
                                     const PmpOptions& options = {});

/// The same for a linear model, with λ(t) = e^{Aᵀ(t_f − t)} c and c = ∂h/∂x(t_f).
SwitchingStructure analyze_switching(const model::Dynamics& model, const Vector& c, double t_f,
                                     const PmpOptions& options = {});

/// Why a problem is outside what `solve_pmp` can prove optimal; empty if it is inside.
std::string pmp_unsupported_reason(const ocp::Problem& problem);

/// For ẋ = A x + b u, u ∈ [u_min, u_max], x(0) = 0, J = q̇(t_f): the costates
/// λ(t) = e^{Aᵀ(t_f − t)} e_q̇ and the switching function s(t) = bᵀλ(t) (eq. 5–8), the control
/// u* = u_max where s > 0 and u_min where s < 0 (Table 2, row 7), switch times at every sign
/// change of s (bracketed on a grid that resolves the fastest mode, refined with TOMS 748).
/// Because J = ∫₀^{t_f} s(t) u(t) dt is linear in u over a convex set, the maximum principle is
/// sufficient: status `optimal`. The value is computed twice — forward by exact propagation of
/// u*, and backward as ∫ max(u_max s, u_min s) dt — and must agree. If s ≡ 0 (then on every
/// interval, s being analytic) the status is `singular`.
ocp::Solution solve_pmp(const ocp::Problem& problem, const PmpOptions& options = {});

}  // namespace vsaopt::pmp
