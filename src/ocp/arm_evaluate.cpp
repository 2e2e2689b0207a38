#include "vsaopt/ocp/arm_evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "vsaopt/chain/rigid_body_dynamics.hpp"
#include "vsaopt/ocp/solution.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt::ocp {

sim::ControlSchedule arm_bang_bang(const ArmProblem& problem, const chain::ArmModel& arm,
                                   const ArmCommand& command, double t_f) {
  const int n = arm.dof();
  if (static_cast<int>(command.switch_times.size()) != n ||
      static_cast<int>(command.first.size()) != n)
    throw std::invalid_argument("a command per joint expected (" + std::to_string(n) + ")");
  std::vector<double> breakpoints = {0.0, t_f};
  for (int i = 0; i < n; ++i) {
    const std::vector<double>& tau = command.switch_times[static_cast<std::size_t>(i)];
    for (std::size_t k = 0; k < tau.size(); ++k) {
      if (!(tau[k] > 0.0 && tau[k] < t_f) || (k > 0 && !(tau[k] > tau[k - 1])))
        throw std::invalid_argument(
            "joint '" + problem.arm.chain.bodies[static_cast<std::size_t>(i)].joint +
            "': switch times must increase strictly and lie inside (0, t_f)");
      breakpoints.push_back(tau[k]);
    }
  }
  std::sort(breakpoints.begin(), breakpoints.end());
  breakpoints.erase(std::unique(breakpoints.begin(), breakpoints.end()), breakpoints.end());
  // On each segment, every joint's level: its first, flipped at each of its switches so far.
  std::vector<model::Vector> levels;
  for (std::size_t s = 0; s + 1 < breakpoints.size(); ++s) {
    const double mid = 0.5 * (breakpoints[s] + breakpoints[s + 1]);
    model::Vector u(arm.input_dim());
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const std::vector<double>& tau = command.switch_times[k];
      const auto flips = std::count_if(tau.begin(), tau.end(), [&](double t) { return t < mid; });
      const bool upper = (command.first[k] == sim::Level::upper) == (flips % 2 == 0);
      const int at = arm.input_offset(i);
      u[at] = upper ? problem.motor_velocity[k].max : problem.motor_velocity[k].min;
      if (arm.joint(i).input_dim() > 1) u[at + 1] = arm.joint(i).params().spring.preset();
    }
    levels.push_back(u);
  }
  return sim::ControlSchedule::piecewise_constant(breakpoints, levels);
}

const char* arm_objective_unit(const ArmObjective& objective) {
  return objective.kind == ArmObjectiveKind::tip_speed ? "m/s" : "rad/s";
}

double arm_objective(const ArmProblem& problem, const chain::ArmModel& arm,
                     const model::Vector& x) {
  const ArmObjective& o = problem.objective;
  if (o.kind == ArmObjectiveKind::joint_velocity) return x[arm.q_dot_index(o.joint)];
  const chain::PointMotion pm = chain::tip_point_motion(problem.arm.chain, arm.link_angles(x),
                                                        arm.link_velocities(x), o.point);
  return o.direction ? o.direction->dot(pm.velocity) : pm.velocity.norm();
}

model::Vector arm_objective_gradient(const ArmProblem& problem, const chain::ArmModel& arm,
                                     const model::Vector& x) {
  model::Vector g = model::Vector::Zero(x.size());
  const ArmObjective& o = problem.objective;
  if (o.kind == ArmObjectiveKind::joint_velocity) {
    g[arm.q_dot_index(o.joint)] = 1.0;
    return g;
  }
  const chain::PointMotion pm = chain::tip_point_motion(problem.arm.chain, arm.link_angles(x),
                                                        arm.link_velocities(x), o.point);
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  if (o.direction)
    d = *o.direction;
  else if (pm.velocity.norm() > 0.0)
    d = pm.velocity.normalized();  // |v| has no gradient at v = 0; 0 there
  for (int i = 0; i < arm.dof(); ++i) {
    g[arm.q_index(i)] = d.dot(pm.velocity_d_q.col(i));
    g[arm.q_dot_index(i)] = d.dot(pm.jacobian.col(i));
  }
  return g;
}

double ArmSolution::largest_deflection_excess() const {
  double worst = 0.0;
  for (double e : deflection_excess) worst = std::max(worst, e);
  return worst;
}

ArmSolution evaluate_arm(const ArmProblem& problem, const chain::ArmModel& arm,
                         const sim::ControlSchedule& control) {
  const int n = arm.dof();
  sim::SimOptions options = problem.simulation;
  // One watch per joint on its φ̇: its deflection peaks are located, not sampled.
  options.watch = nullptr;
  options.more_watches.clear();
  for (int i = 0; i < n; ++i) {
    sim::WatchFunction rate = [&arm, i](const model::Vector& x, const model::Vector& u) {
      const model::JointModel& j = arm.joint(i);
      return j.deflection_rate(x.segment(arm.state_offset(i), j.state_dim()),
                               u.segment(arm.input_offset(i), j.input_dim()));
    };
    if (i == 0)
      options.watch = rate;
    else
      options.more_watches.push_back(rate);
  }
  ArmSolution sol;
  sol.final_time = control.final_time();
  const sim::SimResult run = sim::simulate(arm, arm.initial_state(), control, options);
  if (!run.ok) {
    sol.status = run.timed_out ? Status::time_limit : Status::failed;
    sol.message = run.message;
    return sol;
  }
  sol.status = Status::converged;
  sol.trajectory = run.trajectory;
  sol.objective = arm_objective(problem, arm, run.x_final);
  if (problem.objective.kind == ArmObjectiveKind::tip_speed) {
    const chain::PointMotion pm =
        chain::tip_point_motion(problem.arm.chain, arm.link_angles(run.x_final),
                                arm.link_velocities(run.x_final), problem.objective.point);
    sol.tip_position = pm.position;
    sol.tip_velocity = pm.velocity;
  }
  sol.max_abs_deflection.assign(static_cast<std::size_t>(n), 0.0);
  sol.deflection_excess.assign(static_cast<std::size_t>(n),
                               -std::numeric_limits<double>::infinity());
  auto visit = [&](double t, const model::Vector& x) {
    const model::Vector u = control.at(t);
    for (int i = 0; i < n; ++i) {
      const model::JointModel& j = arm.joint(i);
      const double phi = std::abs(j.deflection(x.segment(arm.state_offset(i), j.state_dim())));
      const double limit = j.deflection_limit(u.segment(arm.input_offset(i), j.input_dim()));
      const auto k = static_cast<std::size_t>(i);
      sol.max_abs_deflection[k] = std::max(sol.max_abs_deflection[k], phi);
      sol.deflection_excess[k] = std::max(sol.deflection_excess[k], phi - limit);
    }
  };
  for (const sim::Crossing& c : run.watch_crossings) visit(c.t, c.x);
  for (std::size_t k = 0; k < run.breakpoint_states.size(); ++k)
    visit(control.breakpoints()[k], run.breakpoint_states[k]);
  for (int r = 0; r < run.trajectory.size(); ++r)
    visit(run.trajectory.t[static_cast<std::size_t>(r)], run.trajectory.x.row(r).transpose());
  for (int i = 0; i < n; ++i) {
    const double excess = sol.deflection_excess[static_cast<std::size_t>(i)];
    if (excess > kDeflectionTolerance)
      sol.message += (sol.message.empty() ? "" : "; ") + std::string("joint '") +
                     problem.arm.chain.bodies[static_cast<std::size_t>(i)].joint +
                     "' exceeds its deflection limit by " + short_number(excess) + " rad";
  }
  return sol;
}

}  // namespace vsaopt::ocp
