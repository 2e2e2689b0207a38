#pragma once
/// @file
/// How much of an answer's optimality was checked, and what the check found (docs/theory.md
/// §10, "The optimality certificate"). Necessary conditions only: a `pmp_consistent` answer
/// satisfies the maximum principle where it was checked, which no better command has to violate.

#include <limits>
#include <string>
#include <string_view>

namespace vsaopt::ocp {

enum class Verdict {
  not_checked,  ///< the method gives nothing to check (a simulation of a given command)
  /// On every checked arc u sits on the bound that maximizes the Hamiltonian, ∂H/∂u vanishes at
  /// the switches (with the deflection limit's multipliers) and no other start did better.
  pmp_consistent,
  /// The local optimality conditions of the method hold (KKT of the final search or of the
  /// NLP), but the costate check covers too little of the horizon to say more (boundary arcs,
  /// interior commands).
  local_only,
  /// The costates say that flipping u on an arc where the limit is inactive gains more than the
  /// tolerance at first order: the answer is not optimal (status `suboptimal`).
  inconsistent,
};

std::string_view to_string(Verdict verdict);

struct Optimality {
  Verdict verdict = Verdict::not_checked;
  /// (a) Share of [0, t_f] on which the sign of ∂H/∂u was checked: the input on a bound and the
  /// deflection limit inactive [-].
  double checked_share = 0.0;
  /// (a) First-order gain of flipping u to the bound ∂H/∂u points at, over the checked arcs
  /// where it points away: ∫ max(0, −∂H/∂u (u − ū)) · 2 dt [rad/s]; zero for a PMP-consistent
  /// bang-bang answer.
  double sign_gain = 0.0;
  /// (a) The worst |∂H/∂u| where u disagrees with its sign, relative to max |∂H/∂u| [-].
  double worst_disagreement = 0.0;
  /// (b) max |∂H/∂u| · (u_max − u_min) at the switches: ∂q̇(t_f)/∂τ_j through the costates,
  /// multipliers of the limit included [rad/s²].
  double switch_residual = std::numeric_limits<double>::quiet_NaN();
  /// (c) The KKT residual of the final search, ‖∇q̇ − Σ μ_i ∇peak_i‖∞ over the switch times (and
  /// t_f) with μ ≥ 0 on the active limits [rad/s²]; NaN where the method has none.
  double kkt_residual = std::numeric_limits<double>::quiet_NaN();
  /// (d) How many starts were polished, which one won, and the best value any other start
  /// reached with its gap below the answer [rad/s].
  int starts = 0;
  std::string winning_start;
  double runner_up = std::numeric_limits<double>::quiet_NaN();
  double runner_up_gap = std::numeric_limits<double>::quiet_NaN();
  /// `auto` only: the simulated value of the collocation command it also ran, and by how much
  /// that command exceeds the deflection limit (NaN if it ran none) [rad/s], [rad].
  double collocation_value = std::numeric_limits<double>::quiet_NaN();
  double collocation_excess = std::numeric_limits<double>::quiet_NaN();
  std::string note;  ///< what was and was not checked, in words
};

}  // namespace vsaopt::ocp
