#pragma once
// Private to src/sto: what the arm's two gradient methods (arm_sensitivity.cpp, switch times;
// arm_shooting.cpp, grid levels) share about the bounds of its motion — deflection limits, joint
// ranges, PD motor velocity limits: which there are, the simulator options that watch their
// rates, and each one's peak with its gradient from the sensitivity columns carried beside the
// state.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "vsaopt/chain/arm_model.hpp"
#include "vsaopt/sim/simulate.hpp"
#include "vsaopt/sto/arm_sensitivity.hpp"

namespace vsaopt::sto::detail {

/// A point is ranked as keeping the limits when its peaks exceed them by at most this (in units
/// of ArmPeak::scale: rad, or a motor velocity relative to max(1, its limit)): the searches aim
/// 2e-8 inside, and the answer is simulated again and must keep the limits to 10 constraint
/// tolerances (1e-8), as a single joint's.
inline constexpr double kFeasible = 1e-8;

/// Empty, or why the arm's sensitivities cannot be computed (Coulomb friction's state jumps in
/// f would need saltation matrices).
inline std::string sensitivity_refusal(const chain::ArmModel& arm) {
  for (int i = 0; i < arm.dof(); ++i)
    if (arm.joint(i).params().spring.friction.coulomb != 0.0)
      return "arm gradients do not cover Coulomb friction (its jumps need saltation)";
  return {};
}

/// One bound of the motion, |x[plus] − x[minus] − centre| ≤ limit (minus −1: no second term): a
/// joint's deflection |θ − q| ≤ φ_max (eq. 14), its range [a, b] as |q − (a+b)/2| ≤ (b−a)/2, or
/// its PD motor's velocity limit |θ̇| ≤ v. Each is linear in the state, so its value's gradient
/// is the same combination of the sensitivity columns, and its rate the same combination of f.
struct ArmBound {
  int joint = 0;
  BoundKind kind = BoundKind::deflection;
  int plus = 0;
  int minus = -1;
  double centre = 0.0;
  double limit = 0.0;  ///< [rad] or [rad/s]
};

/// Every bound of the arm at the input `u` (the deflection limits at its stiffness), joint by
/// joint in chain order: deflection, range, motor velocity.
inline std::vector<ArmBound> arm_bounds(const chain::ArmModel& arm, const model::Vector& u) {
  std::vector<ArmBound> out;
  for (int i = 0; i < arm.dof(); ++i) {
    const model::JointModel& j = arm.joint(i);
    const int theta = arm.state_offset(i) + j.theta_index(), q = arm.q_index(i);
    const double phi_max = j.deflection_limit(u.segment(arm.input_offset(i), j.input_dim()));
    if (std::isfinite(phi_max)) out.push_back({i, BoundKind::deflection, theta, q, 0.0, phi_max});
    if (const auto& r = j.params().link.range)
      out.push_back({i, BoundKind::range, q, -1, 0.5 * (r->min + r->max), 0.5 * (r->max - r->min)});
    if (j.bounds_motor_velocity())
      out.push_back({i, BoundKind::motor_velocity, arm.state_offset(i) + j.theta_dot_index(), -1,
                     0.0, *j.params().motor.velocity_limit});
  }
  return out;
}

/// The bounded quantity x[plus] − x[minus] − centre of `b` in the (augmented) state z.
inline double bound_value(const ArmBound& b, const model::Vector& z) {
  return z[b.plus] - (b.minus >= 0 ? z[b.minus] : 0.0) - b.centre;
}

/// Its rate from ẋ = f: the same combination of f's rows.
inline double bound_rate(const ArmBound& b, const model::Vector& f) {
  return f[b.plus] - (b.minus >= 0 ? f[b.minus] : 0.0);
}

/// Its rate at (z, u) for a watch, from the joint's own rows (no chain dynamics): φ̇ = θ̇ − q̇
/// (θ̇ = u for a velocity source), q̇, or θ̈ of the motor, which sees the chain only through
/// the joint's torque.
inline double bound_watch_rate(const chain::ArmModel& arm, const ArmBound& b,
                               const model::Vector& z, const model::Vector& u) {
  const model::JointModel& j = arm.joint(b.joint);
  const auto xj = z.segment(arm.state_offset(b.joint), j.state_dim());
  const auto uj = u.segment(arm.input_offset(b.joint), j.input_dim());
  switch (b.kind) {
    case BoundKind::deflection:
      return j.deflection_rate(xj, uj);
    case BoundKind::range:
      return z[arm.q_dot_index(b.joint)];
    case BoundKind::motor_velocity: {
      model::Vector fj(j.state_dim());
      j.f(xj, uj, j.mode_at(xj, uj), fj);
      return fj[j.theta_dot_index()];
    }
  }
  return 0.0;
}

/// `options` for simulating the arm with sensitivities: two samples, the state alone steering
/// the steps, no quadrature, and one watch of its rate per bound (watch index = its place in
/// `bounds`), so that interior peaks are located.
inline sim::SimOptions sensitivity_options(const chain::ArmModel& arm,
                                           const std::vector<ArmBound>& bounds,
                                           const sim::SimOptions& options) {
  sim::SimOptions o = options;
  o.samples = 2;
  o.error_controlled_states = arm.state_dim();
  o.quadrature = {};
  o.watch = nullptr;
  o.more_watches.clear();
  for (const ArmBound& b : bounds) {
    sim::WatchFunction rate = [&arm, b](const model::Vector& z, const model::Vector& u) {
      return bound_watch_rate(arm, b, z, u);
    };
    if (!o.watch)
      o.watch = rate;
    else
      o.more_watches.push_back(rate);
  }
  return o;
}

/// ∂(bound value)/∂p_c from the `carried` sensitivity columns in z; 0 for the others of
/// `total`.
inline model::Vector bound_gradient(const chain::ArmModel& arm, const ArmBound& b,
                                    const model::Vector& z, int carried, int total) {
  const int n = arm.state_dim();
  model::Vector g = model::Vector::Zero(total);
  for (int c = 0; c < carried; ++c)
    g[c] = z[n * (c + 1) + b.plus] - (b.minus >= 0 ? z[n * (c + 1) + b.minus] : 0.0);
  return g;
}

/// ArmPeak::scale of a bound of this kind and limit: 1 for angles, max(1, v) for a motor
/// velocity.
inline double excess_scale(BoundKind kind, double limit) {
  return kind == BoundKind::motor_velocity ? std::max(1.0, limit) : 1.0;
}

/// A fresh peak of bound `b`, to be set by the first value considered.
inline ArmPeak peak_of(const ArmBound& b, int total) {
  ArmPeak p;
  p.joint = b.joint;
  p.kind = b.kind;
  p.limit = b.limit;
  p.scale = excess_scale(b.kind, b.limit);
  p.abs_value = -1.0;
  p.gradient = model::Vector::Zero(total);
  return p;
}

/// Point a (its value and its excess over the limits) ranks before point b: within the limits
/// before not, then the higher value (both outside: the smaller excess).
inline bool ranks_before(double value_a, double excess_a, double value_b, double excess_b) {
  const bool a_in = excess_a <= kFeasible, b_in = excess_b <= kFeasible;
  if (a_in != b_in) return a_in;
  return a_in ? value_a > value_b : excess_a < excess_b;
}

/// Keeps the larger |value| in `peak` (or sets it, at a segment's `start`). Of extrema equal to
/// rounding (a free oscillation repeats its amplitude) the earliest stays.
inline void consider_peak(ArmPeak& peak, double t, double value, const model::Vector& gradient,
                          bool start) {
  if (start || std::abs(value) > peak.abs_value * (1.0 + 1e-12)) {
    peak.t = t;
    peak.abs_value = std::abs(value);
    peak.gradient = (value >= 0.0 ? 1.0 : -1.0) * gradient;
  }
}

/// Appends one segment's peaks, two per bound: the largest interior extremum (the watch
/// `crossings`, times from the segment's `start`; 0 without one), then, after every bound's, the
/// value at the `end` (state z_end with its `carried` sensitivity columns). Kept apart, so that
/// where both touch a limit neither hides the other (one peak of both was the max of two smooth
/// functions, on which SLSQP stalled: a one-link arm's range, the polish at its evaluation cap
/// 6.7e-6 below the single joint's optimum). The start is the previous segment's end (the first
/// one's, at rest, does not move). Where a switch at `end` is a variable (`shifted` its column,
/// −1: none), moving it extends the segment: the end's value moves with its rate from `f_end`.
inline void append_segment_peaks(const chain::ArmModel& arm, const std::vector<ArmBound>& bounds,
                                 const std::vector<sim::Crossing>& crossings, double start,
                                 double end, const model::Vector& z_end, int carried, int total,
                                 int shifted, const model::Vector& f_end,
                                 std::vector<ArmPeak>& out) {
  const std::size_t first = out.size();
  for (const ArmBound& b : bounds) {
    out.push_back(peak_of(b, total));
    out.back().abs_value = 0.0;
  }
  for (const sim::Crossing& c : crossings) {
    const ArmBound& b = bounds[static_cast<std::size_t>(c.index)];
    consider_peak(out[first + static_cast<std::size_t>(c.index)], start + c.t, bound_value(b, c.x),
                  bound_gradient(arm, b, c.x, carried, total), false);
  }
  for (const ArmBound& b : bounds) {
    model::Vector g = bound_gradient(arm, b, z_end, carried, total);
    if (shifted >= 0) g[shifted] = bound_rate(b, f_end);
    out.push_back(peak_of(b, total));
    consider_peak(out.back(), end, bound_value(b, z_end), g, true);
  }
}

}  // namespace vsaopt::sto::detail
