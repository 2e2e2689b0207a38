#pragma once
/// @file
/// A bang-bang command per joint of an arm (issue 16) simulated together with the sensitivities
/// of its state to every switch time: the objective, the peak of each bound of its motion
/// (deflection, range, motor velocity) between consecutive switches, and their exact gradients —
/// what the arm's switching-time optimizer (arm_switching_time.hpp) needs.

#include <string>
#include <vector>

#include "vsaopt/ocp/arm_evaluate.hpp"

namespace vsaopt::sto {

/// The switch times of a command, flat: joint 0's, then joint 1's, … (the optimizer's variables).
std::vector<double> flat_switch_times(const ocp::ArmCommand& command);
/// The inverse of flat_switch_times for a command of the same shape as `shape`.
ocp::ArmCommand with_flat_switch_times(const ocp::ArmCommand& shape,
                                       const std::vector<double>& flat);

/// Which bound of a joint's motion a peak measures: its deflection |φ| ≤ φ_max (eq. 14), its
/// range (|q − the range's middle| ≤ half its width) or its PD motor's velocity |θ̇| ≤ v.
enum class BoundKind { deflection, range, motor_velocity };

/// One bound's |value| on one segment of the command (a segment runs between consecutive
/// switches of any joint): at its largest interior extremum, where the value's rate is 0 (0
/// without one), or at the segment's end.
struct ArmPeak {
  int joint = 0;
  BoundKind kind = BoundKind::deflection;
  double t = 0.0;
  double abs_value = 0.0;  ///< [rad] (deflection, range) or [rad/s] (motor velocity)
  double limit = 0.0;      ///< the bound: φ_max, half the range's width, or v
  model::Vector gradient;  ///< ∂|value(t)|/∂τ_j over the flat switch times
  /// What the excess is measured in: 1 [rad] for angles, max(1, v) for a motor velocity (whose
  /// simulation error grows with it), so that one margin and one tolerance serve every bound.
  double scale = 1.0;
  /// (|value| − limit) / scale, and its gradient: the constraint row the searches see.
  double excess() const { return (abs_value - limit) / scale; }
  model::Vector excess_gradient() const { return gradient / scale; }
};

struct ArmSwitchingEvaluation {
  bool ok = false;
  bool timed_out = false;  ///< a simulation stopped at SimOptions::deadline
  std::string message;
  double objective = 0.0;  ///< J(x(t_f)) [m/s or rad/s]
  model::Vector gradient;  ///< ∂J/∂τ_j over the flat switch times
  /// Segment by segment (as many as switches + 1, in time order): every bound's interior peak,
  /// then every bound's end, the bounds joint by joint (deflection, range, motor velocity) —
  /// always the same count for a command of the same shape.
  std::vector<ArmPeak> peaks;
  double limit_excess = 0.0;  ///< max over peaks of excess() (−∞ without bounds)
};

/// Simulates the command over the fixed t_f with the forward sensitivities S_j = ∂x/∂τ_j:
/// Ṡ_j = (∂f/∂x) S_j after τ_j, S_j(τ_j⁺) = f(x, u⁻) − f(x, u⁺) where joint i's input flips
/// (eq. (45)'s jump, per input), so ∂J/∂τ_j = ∇Jᵀ S_j(t_f). A bound's value is linear in the
/// state, cᵀx; a peak inside a segment has cᵀẋ = 0, so ∂(cᵀx)/∂τ_j = cᵀS_j there; at a
/// segment's end the end's own motion adds cᵀẋ⁻ for the switch there. `options` are used as
/// given (the caller resolves `auto`); its watches are replaced by one rate watch per bound. Arms
/// with Coulomb friction are refused (their state jumps in f would need saltation matrices).
/// Without `with_gradients` only the values.
ArmSwitchingEvaluation evaluate_arm_switching(const ocp::ArmProblem& problem,
                                              const chain::ArmModel& arm,
                                              const ocp::ArmCommand& command,
                                              const sim::SimOptions& options,
                                              bool with_gradients = true);

}  // namespace vsaopt::sto
