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

namespace {

/// The largest entry of `excess`, or 0 where all are ≤ 0 (or there are none).
double largest_positive(const std::vector<double>& excess) {
  double worst = 0.0;
  for (double e : excess) worst = std::max(worst, e);
  return worst;
}

}  // namespace

double ArmSolution::largest_deflection_excess() const {
  return largest_positive(deflection_excess);
}

double ArmSolution::largest_range_excess() const { return largest_positive(range_excess); }

double ArmSolution::limit_violation(const chain::ArmModel& arm, double deflection_tolerance) const {
  double worst = 0.0;
  for (double e : deflection_excess) worst = std::max(worst, e / deflection_tolerance);
  for (double e : range_excess) worst = std::max(worst, e / kRangeTolerance);
  for (std::size_t i = 0; i < motor_velocity_excess.size(); ++i)
    if (const auto& v = arm.joint(static_cast<int>(i)).params().motor.velocity_limit)
      worst = std::max(worst, motor_velocity_excess[i] / (kMotorVelocityTolerance * *v));
  return worst;
}

namespace {

/// `options` with the watches that locate every joint's extremes between output rows: φ̇ of
/// each joint (its deflection peaks), q̇ of a joint with a range, θ̈ of a PD motor with a
/// velocity limit.
sim::SimOptions watching_extremes(const chain::ArmModel& arm, sim::SimOptions options) {
  options.watch = nullptr;
  options.more_watches.clear();
  auto add = [&options](sim::WatchFunction w) {
    if (!options.watch)
      options.watch = std::move(w);
    else
      options.more_watches.push_back(std::move(w));
  };
  for (int i = 0; i < arm.dof(); ++i) {
    const model::JointModel& j = arm.joint(i);
    auto joint_x = [&arm, i](const model::Vector& x) {
      return x.segment(arm.state_offset(i), arm.joint(i).state_dim());
    };
    auto joint_u = [&arm, i](const model::Vector& u) {
      return u.segment(arm.input_offset(i), arm.joint(i).input_dim());
    };
    add([&arm, i, joint_x, joint_u](const model::Vector& x, const model::Vector& u) {
      return arm.joint(i).deflection_rate(joint_x(x), joint_u(u));
    });
    if (j.params().link.range) {
      const int iv = arm.q_dot_index(i);
      add([iv](const model::Vector& x, const model::Vector&) { return x[iv]; });
    }
    if (j.bounds_motor_velocity())
      add([&arm, i, joint_x, joint_u](const model::Vector& x, const model::Vector& u) {
        return arm.joint(i).motor_acceleration(joint_x(x), joint_u(u));
      });
  }
  return options;
}

}  // namespace

ArmSolution evaluate_arm(const ArmProblem& problem, const chain::ArmModel& arm,
                         const sim::ControlSchedule& control) {
  const int n = arm.dof();
  const sim::SimOptions options = watching_extremes(arm, problem.simulation);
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
  const auto joints = static_cast<std::size_t>(n);
  const double none = -std::numeric_limits<double>::infinity();
  sol.max_abs_deflection.assign(joints, 0.0);
  sol.deflection_excess.assign(joints, none);
  sol.range_excess.assign(joints, none);
  sol.motor_velocity_excess.assign(joints, none);
  auto visit = [&](double t, const model::Vector& x) {
    const model::Vector u = control.at(t);
    for (int i = 0; i < n; ++i) {
      const model::JointModel& j = arm.joint(i);
      const auto xi = x.segment(arm.state_offset(i), j.state_dim());
      const double phi = std::abs(j.deflection(xi));
      const double limit = j.deflection_limit(u.segment(arm.input_offset(i), j.input_dim()));
      const auto k = static_cast<std::size_t>(i);
      sol.max_abs_deflection[k] = std::max(sol.max_abs_deflection[k], phi);
      sol.deflection_excess[k] = std::max(sol.deflection_excess[k], phi - limit);
      sol.range_excess[k] = std::max(sol.range_excess[k], j.range_excess(xi));
      sol.motor_velocity_excess[k] =
          std::max(sol.motor_velocity_excess[k], j.motor_velocity_excess(xi));
    }
  };
  for (const sim::Crossing& c : run.watch_crossings) visit(c.t, c.x);
  for (std::size_t k = 0; k < run.breakpoint_states.size(); ++k)
    visit(control.breakpoints()[k], run.breakpoint_states[k]);
  for (int r = 0; r < run.trajectory.size(); ++r)
    visit(run.trajectory.t[static_cast<std::size_t>(r)], run.trajectory.x.row(r).transpose());
  auto note = [&](int i, const std::string& what) {
    sol.message += (sol.message.empty() ? "" : "; ") + std::string("joint '") +
                   problem.arm.chain.bodies[static_cast<std::size_t>(i)].joint + "' " + what;
  };
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (sol.deflection_excess[k] > kDeflectionTolerance)
      note(i, "exceeds its deflection limit by " + short_number(sol.deflection_excess[k]) + " rad");
    if (sol.range_excess[k] > kRangeTolerance)
      note(i, "leaves its range by " + short_number(sol.range_excess[k]) + " rad");
    if (const auto& v = arm.joint(i).params().motor.velocity_limit;
        v && sol.motor_velocity_excess[k] > kMotorVelocityTolerance * *v)
      note(i, "exceeds its motor velocity limit by " + short_number(sol.motor_velocity_excess[k]) +
                  " rad/s");
  }
  return sol;
}

}  // namespace vsaopt::ocp
