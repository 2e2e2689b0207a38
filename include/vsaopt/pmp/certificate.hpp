#pragma once
/// @file
/// The optimality certificate of an answer from its costates (docs/theory.md §10): does the
/// command maximize the Hamiltonian where the deflection limit leaves it free to?

#include <vector>

#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::pmp {

/// A deflection limit the answer touches at t, with its multiplier μ ≥ 0 (the first-order gain
/// of q̇(t_f) per radian of φ_max): the costate of the Lagrangian q̇(t_f) − Σ μ_i (|φ(t_i)| − φ_max)
/// jumps there by −μ_i sign(φ) ∂φ/∂x.
struct LimitTouch {
  double t = 0.0;   ///< [s]
  double mu = 0.0;  ///< [1/s]
};

/// Relative first-order gain (of max(|q̇(t_f)|, max |u|)) above which the verdict is
/// `inconsistent`; below it, costate and sampling errors dominate (theory.md §10).
inline constexpr double kCertificateGainTolerance = 1e-4;

/// Fills `solution.optimality` (a) and (b) and its verdict: the costates λ̇ = −(∂f/∂x)ᵀλ (eq. 8)
/// from λ(t_f) = e_q̇, with the jumps of `touches`, integrated backwards along `control`
/// simulated on a grid of at least 1001 samples; the switching functions s_j = λᵀ ∂f/∂u_j; and
/// on the samples where the limit is inactive the first-order gain density
/// max(s_j (u_max − u_j), s_j (u_min − u_j)) ≥ 0, zero where u_j sits on the bound s_j points at.
/// Where the command rides the limit over an interval (a boundary arc, whose multiplier is a
/// measure this check does not have), nothing before it can be checked: `local_only`.
/// Keeps the (c) and (d) fields the caller set; `inconsistent` if the gain exceeds
/// kCertificateGainTolerance, else `pmp_consistent` (KKT residual, if set, within
/// `kkt_tolerance`), else `local_only`.
void certify(const ocp::Problem& problem, const model::JointModel& model,
             const sim::ControlSchedule& control, const std::vector<LimitTouch>& touches,
             ocp::Solution& solution, double kkt_tolerance = 1e-4);

}  // namespace vsaopt::pmp
