#pragma once
/// @file
/// A bang-bang command per joint of an arm (issue 16) simulated together with the sensitivities
/// of its state to every switch time: the objective, the peak |φ| of each limited joint between
/// consecutive switches, and their exact gradients — what the arm's switching-time optimizer
/// (arm_switching_time.hpp) needs.

#include <string>
#include <vector>

#include "vsaopt/ocp/arm_evaluate.hpp"

namespace vsaopt::sto {

/// The switch times of a command, flat: joint 0's, then joint 1's, … (the optimizer's variables).
std::vector<double> flat_switch_times(const ocp::ArmCommand& command);
/// The inverse of flat_switch_times for a command of the same shape as `shape`.
ocp::ArmCommand with_flat_switch_times(const ocp::ArmCommand& shape,
                                       const std::vector<double>& flat);

/// The largest |φ| of one joint on one segment of the command (its start, its interior extrema
/// where φ̇ = 0, its end), a segment running between consecutive switches of any joint.
struct ArmPeak {
  int joint = 0;
  double t = 0.0;
  double abs_phi = 0.0;
  double phi_max = 0.0;    ///< the joint's deflection limit [rad]
  model::Vector gradient;  ///< ∂|φ(t)|/∂τ_j over the flat switch times
};

struct ArmSwitchingEvaluation {
  bool ok = false;
  bool timed_out = false;  ///< a simulation stopped at SimOptions::deadline
  std::string message;
  double objective = 0.0;  ///< J(x(t_f)) [m/s or rad/s]
  model::Vector gradient;  ///< ∂J/∂τ_j over the flat switch times
  /// Segment by segment (as many as switches + 1, in time order), the joints with a deflection
  /// limit in chain order: always the same count for a command of the same shape.
  std::vector<ArmPeak> peaks;
  double phi_max_excess = 0.0;  ///< max over peaks of |φ| − φ_max [rad] (−∞ without limits)
};

/// Simulates the command over the fixed t_f with the forward sensitivities S_j = ∂x/∂τ_j:
/// Ṡ_j = (∂f/∂x) S_j after τ_j, S_j(τ_j⁺) = f(x, u⁻) − f(x, u⁺) where joint i's input flips
/// (eq. (45)'s jump, per input), so ∂J/∂τ_j = ∇Jᵀ S_j(t_f). A peak inside a segment has φ̇ = 0,
/// so ∂φ/∂τ_j = (e_θ − e_q)ᵀ S_j there; at a segment's end the end's own motion adds φ̇⁻ for the
/// switch there. `options` are used as given (the caller resolves `auto`); its watches are
/// replaced by one φ̇ watch per limited joint. Arms with Coulomb friction are refused (their
/// state jumps in f would need saltation matrices). Without `with_gradients` only the values.
ArmSwitchingEvaluation evaluate_arm_switching(const ocp::ArmProblem& problem,
                                              const chain::ArmModel& arm,
                                              const ocp::ArmCommand& command,
                                              const sim::SimOptions& options,
                                              bool with_gradients = true);

}  // namespace vsaopt::sto
