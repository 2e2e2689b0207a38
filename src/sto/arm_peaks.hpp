#pragma once
// Private to src/sto: what the arm's two gradient methods (arm_sensitivity.cpp, switch times;
// arm_shooting.cpp, grid levels) share about its deflection limits: which joints have one, the
// simulator options that watch their φ̇, and each joint's peak |φ| with its gradient from the
// sensitivity columns carried beside the state.

#include <cmath>
#include <string>
#include <vector>

#include "vsaopt/chain/arm_model.hpp"
#include "vsaopt/sim/simulate.hpp"
#include "vsaopt/sto/arm_sensitivity.hpp"

namespace vsaopt::sto::detail {

/// A point is ranked as keeping the limits when its peaks exceed them by at most this [rad]: the
/// searches aim 2e-8 rad inside, and the answer is simulated again and must keep the limits to
/// 10 constraint tolerances (1e-8), as a single joint's.
inline constexpr double kFeasible = 1e-8;

/// Empty, or why the arm's sensitivities cannot be computed (Coulomb friction's state jumps in
/// f would need saltation matrices).
inline std::string sensitivity_refusal(const chain::ArmModel& arm) {
  for (int i = 0; i < arm.dof(); ++i)
    if (arm.joint(i).params().spring.friction.coulomb != 0.0)
      return "arm gradients do not cover Coulomb friction (its jumps need saltation)";
  return {};
}

/// Empty, or why the arm's switching-time solvers cannot take its joints' state bounds yet: a joint
/// range (link.range, or use_urdf_limits) or a PD motor's velocity limit would be ignored by them,
/// an answer silently outside it.
inline std::string state_bound_refusal(const chain::ArmModel& arm,
                                       const std::vector<chain::Body>& bodies) {
  for (int i = 0; i < arm.dof(); ++i)
    if (arm.joint(i).has_state_bounds())
      return "joint '" + bodies[static_cast<std::size_t>(i)].joint +
             "': joint ranges and motor velocity limits are not yet constraints of the arm's "
             "switching-time optimization (collocation and auto keep them)";
  return {};
}

/// The joints with a deflection limit (chain order) and their limits at the input `u`.
struct ArmLimits {
  std::vector<int> joints;
  std::vector<double> phi_max;
  std::size_t size() const { return joints.size(); }
};

inline ArmLimits arm_limits(const chain::ArmModel& arm, const model::Vector& u) {
  ArmLimits out;
  for (int i = 0; i < arm.dof(); ++i) {
    const model::JointModel& j = arm.joint(i);
    const double limit = j.deflection_limit(u.segment(arm.input_offset(i), j.input_dim()));
    if (!std::isfinite(limit)) continue;
    out.joints.push_back(i);
    out.phi_max.push_back(limit);
  }
  return out;
}

/// `options` for simulating the arm with sensitivities: two samples, the state alone steering
/// the steps, no quadrature, and one φ̇ watch per limited joint (watch index = its place in
/// `limits`), so that interior peaks are located.
inline sim::SimOptions sensitivity_options(const chain::ArmModel& arm, const ArmLimits& limits,
                                           const sim::SimOptions& options) {
  sim::SimOptions o = options;
  o.samples = 2;
  o.error_controlled_states = arm.state_dim();
  o.quadrature = {};
  o.watch = nullptr;
  o.more_watches.clear();
  for (int i : limits.joints) {
    sim::WatchFunction rate = [&arm, i](const model::Vector& z, const model::Vector& u) {
      const model::JointModel& j = arm.joint(i);
      return j.deflection_rate(z.segment(arm.state_offset(i), j.state_dim()),
                               u.segment(arm.input_offset(i), j.input_dim()));
    };
    if (!o.watch)
      o.watch = rate;
    else
      o.more_watches.push_back(rate);
  }
  return o;
}

/// φ of joint i in the (augmented) state z.
inline double deflection_of(const chain::ArmModel& arm, const model::Vector& z, int i) {
  return z[arm.state_offset(i) + arm.joint(i).theta_index()] - z[arm.q_index(i)];
}

/// ∂φ_i/∂p_c = (e_θ − e_q)ᵀ S_c for the `carried` sensitivity columns in z; 0 for the others
/// of `total`.
inline model::Vector deflection_gradient(const chain::ArmModel& arm, const model::Vector& z, int i,
                                         int carried, int total) {
  const int n = arm.state_dim();
  const int it = arm.state_offset(i) + arm.joint(i).theta_index(), iq = arm.q_index(i);
  model::Vector g = model::Vector::Zero(total);
  for (int c = 0; c < carried; ++c) g[c] = z[n * (c + 1) + it] - z[n * (c + 1) + iq];
  return g;
}

/// Point a (its value and its excess over the limits) ranks before point b: within the limits
/// before not, then the higher value (both outside: the smaller excess).
inline bool ranks_before(double value_a, double excess_a, double value_b, double excess_b) {
  const bool a_in = excess_a <= kFeasible, b_in = excess_b <= kFeasible;
  if (a_in != b_in) return a_in;
  return a_in ? value_a > value_b : excess_a < excess_b;
}

/// Peaks that the first value considered replaces (|φ| = −1), one per limited joint.
inline std::vector<ArmPeak> unset_peaks(std::size_t count, int total) {
  ArmPeak unset;
  unset.abs_phi = -1.0;
  unset.gradient = model::Vector::Zero(total);
  return std::vector<ArmPeak>(count, unset);
}

/// Keeps the larger |φ| in `peak` (or sets it, at a segment's `start`). Of extrema equal to
/// rounding (a free oscillation repeats its amplitude) the earliest stays.
inline void consider_peak(ArmPeak& peak, double t, double phi, const model::Vector& gradient,
                          bool start) {
  if (start || std::abs(phi) > peak.abs_phi * (1.0 + 1e-12)) {
    peak.t = t;
    peak.abs_phi = std::abs(phi);
    peak.gradient = (phi >= 0.0 ? 1.0 : -1.0) * gradient;
  }
}

}  // namespace vsaopt::sto::detail
