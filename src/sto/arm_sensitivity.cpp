#include "vsaopt/sto/arm_sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "arm_peaks.hpp"
#include "sensitivity_dynamics.hpp"
#include "vsaopt/chain/rigid_body_dynamics.hpp"

namespace vsaopt::sto {
namespace {

using model::Vector;

/// One switch of the command: when, whose, and its place among the flat switch times.
struct Switch {
  double t = 0.0;
  int joint = 0;
  int flat = 0;
};

/// The command's switches in time order (ties: chain order), clamped into [0, t_f].
std::vector<Switch> switches_in_time_order(const ocp::ArmCommand& command, double t_f) {
  std::vector<Switch> out;
  int flat = 0;
  for (std::size_t i = 0; i < command.switch_times.size(); ++i)
    for (double t : command.switch_times[i])
      out.push_back({std::clamp(t, 0.0, t_f), static_cast<int>(i), flat++});
  std::stable_sort(out.begin(), out.end(),
                   [](const Switch& a, const Switch& b) { return a.t < b.t; });
  return out;
}

/// Joint i's input on its level (upper or lower), its adjustable spring at its preset.
void set_level(const ocp::ArmProblem& problem, const chain::ArmModel& arm, int i, bool upper,
               Vector& u) {
  const auto k = static_cast<std::size_t>(i);
  const int at = arm.input_offset(i);
  u[at] = upper ? problem.motor_velocity[k].max : problem.motor_velocity[k].min;
  if (arm.joint(i).input_dim() > 1) u[at + 1] = arm.joint(i).params().spring.preset();
}

}  // namespace

std::vector<double> flat_switch_times(const ocp::ArmCommand& command) {
  std::vector<double> out;
  for (const std::vector<double>& tau : command.switch_times)
    out.insert(out.end(), tau.begin(), tau.end());
  return out;
}

ocp::ArmCommand with_flat_switch_times(const ocp::ArmCommand& shape,
                                       const std::vector<double>& flat) {
  ocp::ArmCommand out = shape;
  std::size_t at = 0;
  for (std::vector<double>& tau : out.switch_times)
    for (double& t : tau) t = flat.at(at++);
  return out;
}

ArmSwitchingEvaluation evaluate_arm_switching(const ocp::ArmProblem& problem,
                                              const chain::ArmModel& arm,
                                              const ocp::ArmCommand& command,
                                              const sim::SimOptions& options, bool with_gradients) {
  ArmSwitchingEvaluation out;
  out.message = detail::sensitivity_refusal(arm);
  if (!out.message.empty()) return out;
  const int dof = arm.dof();
  const double t_f = problem.final_time;
  const std::vector<Switch> order = switches_in_time_order(command, t_f);
  const int total = static_cast<int>(order.size());
  const int count = with_gradients ? total : 0;
  const int n = arm.state_dim();

  // The starting input: every joint on its first level.
  Vector u(arm.input_dim());
  std::vector<bool> upper(static_cast<std::size_t>(dof));
  for (int i = 0; i < dof; ++i) {
    upper[static_cast<std::size_t>(i)] =
        command.first.at(static_cast<std::size_t>(i)) == sim::Level::upper;
    set_level(problem, arm, i, upper[static_cast<std::size_t>(i)], u);
  }
  const std::vector<detail::ArmBound> bounds = detail::arm_bounds(arm, u);
  const sim::SimOptions o = detail::sensitivity_options(arm, bounds, options);

  Vector z = Vector::Zero(n * (count + 1));
  z.head(n) = arm.initial_state();
  const SensitivityDynamics<chain::ArmModel> augmented(arm, count);
  Vector f_before(n), f_after(n);
  double t = 0.0;
  for (int s = 0; s <= total; ++s) {
    const double end = s < total ? order[static_cast<std::size_t>(s)].t : t_f;
    std::vector<sim::Crossing> crossings;
    const double start = t;
    if (end > t) {
      const auto control = sim::ControlSchedule::piecewise_constant({0.0, end - t}, {u});
      const sim::SimResult r = sim::simulate(augmented, z, control, o);
      if (!r.ok) {
        out.timed_out = r.timed_out;
        out.message = r.message;
        return out;
      }
      crossings = r.watch_crossings;
      z = r.x_final;
      t = end;
    }
    const Vector x = z.head(n);
    arm.f(x, u, arm.mode_at(x, u), f_before);
    const int shifted = s < total && with_gradients ? order[static_cast<std::size_t>(s)].flat : -1;
    detail::append_segment_peaks(arm, bounds, crossings, start, t, z, count, total, shifted,
                                 f_before, out.peaks);
    if (s == total) break;
    // The switch: joint i's input flips, and every later state shifts by S = f(u⁻) − f(u⁺).
    const Switch& sw = order[static_cast<std::size_t>(s)];
    const auto ji = static_cast<std::size_t>(sw.joint);
    upper[ji] = !upper[ji];
    set_level(problem, arm, sw.joint, upper[ji], u);
    if (with_gradients) {
      arm.f(x, u, arm.mode_at(x, u), f_after);
      z.segment(n * (sw.flat + 1), n) = f_before - f_after;
    }
  }
  const Vector x_final = z.head(n);
  out.objective = ocp::arm_objective(problem, arm, x_final);
  out.gradient = Vector::Zero(total);
  if (with_gradients) {
    const Vector dj = ocp::arm_objective_gradient(problem, arm, x_final);
    for (int j = 0; j < count; ++j) out.gradient[j] = dj.dot(z.segment(n * (j + 1), n));
  }
  out.limit_excess = -std::numeric_limits<double>::infinity();
  for (const ArmPeak& p : out.peaks) out.limit_excess = std::max(out.limit_excess, p.excess());
  out.ok = true;
  return out;
}

}  // namespace vsaopt::sto
