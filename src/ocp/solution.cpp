#include "vsaopt/ocp/solution.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

namespace vsaopt::ocp {

double Solution::speed_gain(const Problem& problem) const {
  const double v =
      std::max(std::abs(problem.motor_velocity.min), std::abs(problem.motor_velocity.max));
  return objective / v;
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

namespace {

/// The located zeros of `watch` along the command (a simulation of its own, two samples), or
/// nullopt with the failed run's status in `sol` if it fails.
std::optional<std::vector<sim::Crossing>> zeros_of(const model::JointModel& model,
                                                   const sim::ControlSchedule& control,
                                                   sim::SimOptions options,
                                                   sim::WatchFunction watch, Solution& sol,
                                                   model::Vector* x_final = nullptr) {
  options.watch = std::move(watch);
  options.samples = 2;
  const sim::SimResult probe = sim::simulate(model, model.initial_state(), control, options);
  if (!probe.ok) {
    sol.status = probe.timed_out ? Status::time_limit : Status::failed;
    sol.message = probe.message;
    return std::nullopt;
  }
  if (x_final) *x_final = probe.x_final;
  return probe.watch_crossings;
}

}  // namespace

Solution evaluate(const Problem& problem, const model::JointModel& model,
                  const sim::ControlSchedule& control) {
  sim::SimOptions options = problem.simulation;
  options.deadline = options.deadline.earlier(sim::Deadline::after(problem.solver.max_time));
  options.watch = [&model](const model::Vector& x, const model::Vector& u) {
    return model.deflection_rate(x, u);
  };
  Solution sol;
  sol.method = "simulate";
  sol.final_time = control.final_time();
  const bool hitting = problem.objective.kind == ObjectiveKind::link_velocity_at;
  std::optional<sim::Crossing> hit;
  if (hitting) {
    // The first instant q reaches the position: the hit, where the motion's value is taken.
    const double target = problem.objective.position;
    const int iq = model.q_index();
    auto reach = [target, iq](const model::Vector& x, const model::Vector&) {
      return x[iq] - target;
    };
    model::Vector x_end;
    const auto zeros = zeros_of(model, control, options, reach, sol, &x_end);
    if (!zeros) return sol;
    if (!zeros->empty()) hit = zeros->front();
    if (!hit) {
      // Reached a hair after t_f (a direct method's discretization): the last input held on
      // for kHitTimeTolerance of t_f finds it. Later than that is a miss.
      const model::Vector u_end = control.at(control.final_time());
      sim::SimOptions find = options;
      find.watch = reach;
      find.samples = 2;
      const sim::SimResult on =
          sim::simulate(model, x_end,
                        sim::ControlSchedule::piecewise_constant(
                            {0.0, kHitTimeTolerance * control.final_time()}, {u_end}),
                        find);
      if (on.ok && !on.watch_crossings.empty()) {
        hit = on.watch_crossings.front();
        hit->t += control.final_time();
      }
    }
  }
  const sim::SimResult run = sim::simulate(model, model.initial_state(), control, options);
  if (!run.ok) {  // its trajectory is recorded only up to where it stopped: none is returned
    sol.status = run.timed_out ? Status::time_limit : Status::failed;
    sol.message = run.message;
    return sol;
  }
  sol.trajectory = run.trajectory;
  sol.status = Status::converged;
  if (hitting) {
    // A touch of the position between the watch's grid points (q up to it and back) is a hit
    // too: the first sampled row at or past the position, if earlier.
    const double s = approach_sign(problem.objective, model);
    for (int j = 0; j < run.trajectory.size(); ++j) {
      const double t = run.trajectory.t[static_cast<std::size_t>(j)];
      if (hit && t >= hit->t) break;
      if (s * (run.trajectory.x(j, model.q_index()) - problem.objective.position) >= 0.0) {
        hit = sim::Crossing{};
        hit->t = t;
        hit->x = run.trajectory.x.row(j).transpose();
        break;
      }
    }
    if (hit) {
      sol.objective = terminal_value(problem.objective, model, hit->x);
      sol.hit_time = hit->t;
      // Within 1e-6 of t_f the hit is at t_f: a switching-time answer ends at the hit its
      // search located at a looser tolerance, which this simulation places ~1e-9 t_f apart.
      if (hit->t > control.final_time() * (1.0 + 1e-6))
        sol.message = "the link reaches the position " +
                      std::to_string(hit->t - control.final_time()) +
                      " s after t_f (the last input held; within the tolerance of a "
                      "discretized answer)";
    } else {
      sol.status = Status::infeasible;
      sol.message = "the link never reaches the position " +
                    std::to_string(problem.objective.position) + " rad by t_f";
    }
  } else {
    sol.objective = terminal_value(problem.objective, model, run.x_final);
  }
  if (problem.objective.kind == ObjectiveKind::throw_distance)
    sol.release = release_of(problem.objective.ball, model, run.x_final);

  double max_phi = 0.0;
  double excess = -std::numeric_limits<double>::infinity();
  // A measured spring with `extrapolation: error` is not known outside its table [first, last].
  const auto& table = model.params().spring.table;
  const bool table_bounds =
      model.params().spring.kind == model::SpringKind::table && table && !table->extrapolate();
  double table_excess = -std::numeric_limits<double>::infinity(), table_time = 0.0;
  auto visit = [&](double t, const model::Vector& x) {
    const model::Vector u = control.at(t);
    if (table_bounds) {
      const double signed_phi = model.deflection(x);
      const double out = std::max(signed_phi - table->last(), table->first() - signed_phi);
      if (out > table_excess) {
        table_excess = out;
        table_time = t;
      }
    }
    const double phi = std::abs(model.deflection(x));
    max_phi = std::max(max_phi, phi);
    excess = std::max(excess, phi - model.deflection_limit(u));
    sol.range_excess = std::max(sol.range_excess, model.range_excess(x));
    sol.motor_velocity_excess = std::max(sol.motor_velocity_excess, model.motor_velocity_excess(x));
  };
  for (const sim::Crossing& c : run.watch_crossings) visit(c.t, c.x);
  for (std::size_t k = 0; k < run.breakpoint_states.size(); ++k)
    visit(control.breakpoints()[k], run.breakpoint_states[k]);
  for (int j = 0; j < run.trajectory.size(); ++j)
    visit(run.trajectory.t[static_cast<std::size_t>(j)], run.trajectory.x.row(j).transpose());
  // The extremes of q (q̇ = 0) and θ̇ (θ̈ = 0) where a range or a velocity limit bounds them:
  // between rows they can exceed every sampled value.
  if (model.params().link.range) {
    const int iv = model.q_dot_index();
    const auto zeros = zeros_of(
        model, control, options,
        [iv](const model::Vector& x, const model::Vector&) { return x[iv]; }, sol);
    if (!zeros) return sol;
    for (const sim::Crossing& c : *zeros) visit(c.t, c.x);
  }
  if (model.bounds_motor_velocity()) {
    auto accel = [&model](const model::Vector& x, const model::Vector& u) {
      return model.motor_acceleration(x, u);
    };
    const auto zeros = zeros_of(model, control, options, accel, sol);
    if (!zeros) return sol;
    for (const sim::Crossing& c : *zeros) visit(c.t, c.x);
  }
  sol.max_abs_deflection = max_phi;
  sol.deflection_excess = excess;
  auto note = [&](const std::string& what) {
    sol.message += (sol.message.empty() ? "" : "; ") + what;
  };
  // Beyond 0.1 % of the table's width: the methods keep the table's range as a deflection limit
  // to their own tolerances (collocation's simulated commands to ~1e-4 rad between points).
  if (table_bounds && table_excess > 1e-3 * (table->last() - table->first())) {
    // The run is not a motion of the joint past that point: a status, not only a note.
    sol.status = Status::infeasible;
    note("the deflection leaves the measured spring's table [" + short_number(table->first()) +
         ", " + short_number(table->last()) + "] rad by " + short_number(table_excess) +
         " rad (furthest at t = " + short_number(table_time) +
         " s; extrapolation: error, so the spring is not known there)");
  } else if (excess > kDeflectionTolerance) {
    note("the deflection limit is exceeded by " + short_number(excess) + " rad");
  }
  if (sol.range_excess > kRangeTolerance)
    note("q leaves the joint range by " + short_number(sol.range_excess) + " rad");
  if (const auto& lim = model.params().motor.velocity_limit;
      lim && sol.motor_velocity_excess > kMotorVelocityTolerance * *lim)
    note("|theta_dot| exceeds the motor velocity limit by " +
         short_number(sol.motor_velocity_excess) + " rad/s");
  return sol;
}

}  // namespace vsaopt::ocp
