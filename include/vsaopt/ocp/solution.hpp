#pragma once
/// @file
/// What a solve (or the evaluation of a given command) returns.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "vsaopt/ocp/optimality.hpp"
#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/status.hpp"
#include "vsaopt/sim/control_schedule.hpp"
#include "vsaopt/sim/trajectory.hpp"

namespace vsaopt::ocp {

struct Solution {
  Status status = Status::failed;
  std::string method;   ///< "simulate", "pmp", …
  std::string message;  ///< why it is not optimal/converged, or remarks
  /// The objective's value (Problem::objective): q̇(t_f) [rad/s], the link velocity at the hit
  /// [rad/s], or the throw's distance [m].
  double objective = std::numeric_limits<double>::quiet_NaN();
  /// A throw's release (throw_distance only).
  std::optional<Release> release;
  /// When the link reaches the hitting position (link_velocity_at; NaN if it never does) [s].
  double hit_time = std::numeric_limits<double>::quiet_NaN();
  double final_time = 0.0;           ///< t_f [s]
  std::vector<double> switch_times;  ///< motor command switches [s]
  sim::Level first_level = sim::Level::upper;
  /// The command rests at u = 0 on [0, rest_until) before its first bang-bang arc [s]: a
  /// fixed-t_f throw that is best thrown later (switch times alone cannot say so).
  double rest_until = 0.0;
  double max_abs_deflection = std::numeric_limits<double>::quiet_NaN();  ///< max |φ| [rad]
  /// The largest |φ| − φ_max(s) over the motion [rad]; ≤ 0 means the limit holds.
  double deflection_excess = -std::numeric_limits<double>::infinity();
  /// The largest distance of q outside the joint range at the simulated rows [rad]; −∞ without
  /// a range.
  double range_excess = -std::numeric_limits<double>::infinity();
  /// The largest |θ̇| − velocity_limit at the simulated rows [rad/s]; −∞ without a limit.
  double motor_velocity_excess = -std::numeric_limits<double>::infinity();
  double solve_time_s = 0.0;
  int iterations = 0;
  sim::Trajectory trajectory;
  /// Costates on the trajectory's grid (row j = λ(t_j)ᵀ), if the method has them.
  model::Matrix costates;
  /// Switching function ∂H/∂u₁ on the trajectory's grid, if the method has it.
  model::Vector switching_function;
  /// The objective computed backwards from the costates (∫ s u dt), if the method has it [rad/s].
  double objective_adjoint = std::numeric_limits<double>::quiet_NaN();

  /// Methods whose objective comes from a discretization (collocation): the returned command
  /// simulated by the accurate integrator, the value a real joint would reach [rad/s].
  double objective_simulated = std::numeric_limits<double>::quiet_NaN();

  /// What was checked of the answer's optimality (pmp::certify), and the verdict.
  Optimality optimality;

  /// q̇(t_f) / max |u|: the paper's speed gain (footnote 8).
  double speed_gain(const Problem& problem) const;
};

/// Deflection tolerance [rad] below which |φ| − φ_max counts as within the limit: far below any
/// physical meaning, far above the simulation's error.
inline constexpr double kDeflectionTolerance = 1e-9;

/// How far a collocation command, simulated, may exceed the deflection limit between its
/// collocation points and still count as keeping it when `auto` compares it with a bang-bang
/// command [rad]. Collocation keeps the limit at its points only; between them the default
/// meshes overshoot by 2e-6 (QA throw) to 4e-4 rad (torque-limited PD motor). 1e-4 rad (0.006°)
/// is below any physical meaning of a spring's range; the excess is reported with the answer
/// (`deflection_excess`), and larger ones are not compared.
inline constexpr double kDirectDeflectionTolerance = 1e-4;

/// Six significant digits, for messages: an excess of 1.3e-9 rad reads as that, not 0.000000.
std::string short_number(double v);
/// How far a returned motion may leave the joint range [rad]: 1e-6 rad (issue 15's bound),
/// three orders below an encoder count of a typical joint.
inline constexpr double kRangeTolerance = 1e-6;
/// How far a returned motion may exceed the motor velocity limit, relative to the limit:
/// 1e-4 (issue 15's bound), below a motor driver's velocity resolution.
inline constexpr double kMotorVelocityTolerance = 1e-4;
/// How close to t_f a command must reach a hitting position, relative to t_f: a direct method's
/// discretization moves the instant by ~1e-5 of t_f; a touch earlier or a reach later than this
/// is a different hit, or a miss.
inline constexpr double kHitTimeTolerance = 1e-3;

/// Simulates `control` on the problem and summarises it: q̇(t_f), max |φ| (located exactly at
/// the zeros of φ̇ and at every breakpoint, not only on the output grid) and the deflection
/// limit check. Status `converged` if the simulation completed, `failed` with the reason if not.
Solution evaluate(const Problem& problem, const model::JointModel& model,
                  const sim::ControlSchedule& control);

}  // namespace vsaopt::ocp
