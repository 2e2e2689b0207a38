#include "vsaopt/sto/stiffness_adjustment.hpp"

#include <algorithm>
#include <cmath>

#include "vsaopt/model/stiffness_law.hpp"
#include "vsaopt/pmp/costates_along.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt::sto {

using model::Matrix;
using model::Vector;

AdjustmentResult stiffness_adjustment(const ocp::Problem& problem,
                                      const std::vector<double>& switch_times, sim::Level first,
                                      double time_constant, int samples) {
  AdjustmentResult out;
  const model::JointModel m = problem.model();
  if (m.input_dim() != 2 || problem.joint.spring.kind != model::SpringKind::qa_exponential) {
    out.message = "stiffness adjustment needs the QA spring with joint.spring.adjustable";
    return out;
  }
  // λ* of eq. (45) is λ_q̇/M − λ_θ̇/B: it exists for the PT2 motor with torque feedback (37).
  if (problem.joint.motor.kind != model::MotorKind::pt2_jtf) {
    out.message = "the adjoint check of Appendix A needs motor model pt2_jtf (eq. 37)";
    return out;
  }
  const int n = m.state_dim();
  const double t_f = problem.final_time;
  const double preset = problem.joint.spring.preset();
  const auto control = sim::bang_bang(switch_times, first, problem.motor_velocity.min,
                                      problem.motor_velocity.max, t_f, preset);
  sim::SimOptions o = problem.simulation;
  o.samples = samples;
  o.watch = [&m](const Vector& x, const Vector& u) { return m.deflection_rate(x, u); };
  const sim::SimResult constant = sim::simulate(m, m.initial_state(), control, o);
  if (!constant.ok) {
    out.message = constant.message;
    return out;
  }
  out.constant = constant.trajectory;
  out.q_dot_constant = constant.x_final[m.q_dot_index()];

  // t_b: the largest forward deflection on the last arc — the spring fully loaded for release.
  const double last_switch = switch_times.empty() ? 0.0 : switch_times.back();
  double best_phi = 0.0;
  for (const sim::Crossing& c : constant.watch_crossings) {
    const double phi = m.deflection(c.x);
    if (c.t > last_switch && phi > best_phi) {
      best_phi = phi;
      out.t_b = c.t;
    }
  }
  if (!(best_phi > 0.0)) {
    out.message = "no forward deflection peak on the last arc: nothing to release";
    return out;
  }

  // The adjusted run: identical up to t_b, then the law (47) in the loop, released where φ
  // returns to 0 (searched up to one more t_f − t_b beyond t_f).
  std::vector<double> early;
  for (double t : switch_times)
    if (t < out.t_b) early.push_back(t);
  const auto head = sim::bang_bang(early, first, problem.motor_velocity.min,
                                   problem.motor_velocity.max, out.t_b, preset);
  sim::SimOptions before = problem.simulation;
  const int head_samples = std::max(2, static_cast<int>(samples * out.t_b / t_f));
  before.samples = head_samples;
  const sim::SimResult to_tb = sim::simulate(m, m.initial_state(), head, before);
  if (!to_tb.ok) {
    out.message = to_tb.message;
    return out;
  }
  const model::StiffnessLawJoint law(m, time_constant);
  Vector z0(n + 1);  // [x; σ]
  z0.head(n) = to_tb.x_final;
  z0[n] = preset;
  const double u_release = control.value(control.segment_count() - 1)[0];
  const Vector u_tail = Vector::Constant(1, u_release);
  sim::SimOptions search = problem.simulation;
  search.samples = 2;
  search.watch = [&m, n](const Vector& z, const Vector&) { return m.deflection(z.head(n)); };
  const double horizon = 2.0 * (t_f - out.t_b);
  const sim::SimResult probe = sim::simulate(
      law, z0, sim::ControlSchedule::piecewise_constant({0.0, horizon}, {u_tail}), search);
  if (!probe.ok) {
    out.message = probe.message;
    return out;
  }
  double release = -1.0;
  for (const sim::Crossing& c : probe.watch_crossings)
    if (c.direction < 0) {
      release = c.t;
      break;
    }
  if (!(release > 0.0)) {
    out.message = "with the law the deflection never returns to 0: no release instant";
    return out;
  }
  out.t_release = out.t_b + release;
  sim::SimOptions after = problem.simulation;
  after.samples = std::max(2, samples - head_samples + 1);
  const sim::SimResult released = sim::simulate(
      law, z0, sim::ControlSchedule::piecewise_constant({0.0, release}, {u_tail}), after);
  if (!released.ok) {
    out.message = released.message;
    return out;
  }
  out.q_dot_adjusted = released.x_final[m.q_dot_index()];

  // [0, t_b] from the head run, then the released run; σ recorded as the input in force.
  const auto& ht = to_tb.trajectory;
  const auto& rt = released.trajectory;
  const int rows = ht.size() + rt.size() - 1;
  out.adjusted.t.resize(static_cast<std::size_t>(rows));
  out.adjusted.x.resize(rows, n);
  out.adjusted.u.resize(rows, 2);
  for (int j = 0; j < ht.size(); ++j) {
    out.adjusted.t[static_cast<std::size_t>(j)] = ht.t[static_cast<std::size_t>(j)];
    out.adjusted.x.row(j) = ht.x.row(j);
    out.adjusted.u.row(j) = ht.u.row(j);
  }
  const int first_check = ht.size() - 1;
  for (int k = 1; k < rt.size(); ++k) {
    const int j = first_check + k;
    const Vector z = rt.x.row(k).transpose();
    out.adjusted.t[static_cast<std::size_t>(j)] = out.t_b + rt.t[static_cast<std::size_t>(k)];
    out.adjusted.x.row(j) = z.head(n).transpose();
    out.adjusted.u(j, 0) = u_release;
    out.adjusted.u(j, 1) = law.stiffness(z, law.mode_at(z, u_tail));
  }
  {  // at t_b itself the law takes over
    const Vector z = rt.x.row(0).transpose();
    out.adjusted.u(first_check, 1) = law.stiffness(z, law.mode_at(z, u_tail));
  }

  // Appendix A: λ* along the adjusted motion on [t_b, t_release].
  Vector c = Vector::Zero(n);
  c[m.q_dot_index()] = 1.0;
  const int last = out.adjusted.size() - 1;
  out.check_costates = pmp::costates_along(m, out.adjusted, first_check, last, c);
  const double M = problem.joint.link_inertia, B = problem.joint.motor.inertia;
  Matrix fx(n, n), fu(n, 2);
  out.lambda_star_min = std::numeric_limits<double>::infinity();
  for (int j = first_check; j <= last; ++j) {
    const Vector l = out.check_costates.row(j - first_check).transpose();
    const Vector x = out.adjusted.x.row(j).transpose(), u = out.adjusted.u.row(j).transpose();
    m.jacobians(x, u, m.mode_at(x, u), fx, fu);
    out.check_t.push_back(out.adjusted.t[static_cast<std::size_t>(j)]);
    const double star = l[m.q_dot_index()] / M - l[m.theta_dot_index()] / B;  // eq. (45)
    out.lambda_star.push_back(star);
    out.dh_dsigma.push_back(l.dot(fu.col(1)));
    out.lambda_star_min = std::min(out.lambda_star_min, star);
  }
  out.lambda_star_nonnegative = out.lambda_star_min >= 0.0;
  out.ok = true;
  return out;
}

}  // namespace vsaopt::sto
