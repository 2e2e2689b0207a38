#include "vsaopt/collocation/collocation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "vsaopt/collocation/hermite_simpson.hpp"
#include "vsaopt/collocation/refinement_loop.hpp"

namespace vsaopt::collocation {
namespace {

constexpr int kSamplesPerInterval = 8;  // even: the midpoints are samples too

}  // namespace

sim::ControlSchedule command_of(const sim::Trajectory& tr, const ocp::Problem& problem) {
  return command_of(tr, problem.input_bounds());
}

sim::ControlSchedule command_of(const sim::Trajectory& tr,
                                const std::vector<model::Range>& bounds) {
  const auto m = static_cast<Eigen::Index>(bounds.size());
  model::Vector lo(m), hi(m);
  for (Eigen::Index j = 0; j < m; ++j) {
    lo[j] = bounds[static_cast<std::size_t>(j)].min;
    hi[j] = bounds[static_cast<std::size_t>(j)].max;
  }
  std::vector<double> times;
  std::vector<model::Vector> values;
  for (int a = 0; a + 2 < tr.size(); a += 2) {
    const double t0 = tr.t[static_cast<std::size_t>(a)], t1 = tr.t[static_cast<std::size_t>(a + 2)];
    const model::Vector ua = tr.u.row(a).transpose(), um = tr.u.row(a + 1).transpose(),
                        ub = tr.u.row(a + 2).transpose();
    for (int i = 0; i < kSamplesPerInterval; ++i) {
      const double s = static_cast<double>(i) / kSamplesPerInterval;  // Lagrange basis on 0, ½, 1
      const model::Vector u =
          (2 * (s - 0.5) * (s - 1)) * ua + (-4 * s * (s - 1)) * um + (2 * s * (s - 0.5)) * ub;
      times.push_back(t0 + s * (t1 - t0));
      values.push_back(u.cwiseMax(lo).cwiseMin(hi));
    }
  }
  times.push_back(tr.t.back());
  values.push_back(tr.u.row(tr.size() - 1).transpose().cwiseMax(lo).cwiseMin(hi));
  return sim::ControlSchedule::sampled(times, values, sim::Hold::linear);
}

namespace {

std::string fmt(const char* format, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

std::vector<double> command_switches(const sim::Trajectory& tr, int column, const model::Range& r) {
  const double mid = 0.5 * (r.min + r.max);
  std::vector<double> s;
  // The command at t_f has no influence on q̇(t_f) (its switching function vanishes there), so
  // the last point is left out: its value is arbitrary.
  for (int j = 0; j + 2 < tr.size(); ++j) {
    const double a = tr.u(j, column) - mid, b = tr.u(j + 1, column) - mid;
    if ((a < 0) != (b < 0) && a != b) {
      const double t0 = tr.t[static_cast<std::size_t>(j)],
                   t1 = tr.t[static_cast<std::size_t>(j + 1)];
      const double t = t0 + (t1 - t0) * a / (a - b);
      if (t > 0 && t < tr.t.back()) s.push_back(t);
    }
  }
  return s;
}

std::string collocation_unsupported_reason(const ocp::Problem& problem) {
  if (problem.final_time_range && problem.final_time_range->min <= 0.0)
    return "collocation needs a positive lower end of horizon.final_time";
  return "";
}

namespace {

ocp::Solution solve_with_margin(const ocp::Problem& problem, const CollocationOptions& options,
                                const StateBoundMargin& margin) {
  const auto start_clock = std::chrono::steady_clock::now();
  ocp::Solution sol;
  sol.method = "collocation";
  sol.final_time = problem.final_time;
  if (const std::string why = collocation_unsupported_reason(problem); !why.empty()) {
    sol.message = why;
    return sol;
  }
  try {
    const model::JointModel model = problem.model();
    const auto transcription = std::make_shared<JointTranscription>(problem, model, margin);
    const sim::Deadline deadline = ocp::solve_deadline(problem, options.run.deadline);
    RefinedSolve run = solve_refining(transcription, options, deadline);
    const std::unique_ptr<HermiteSimpson>& nlp = run.nlp;
    const NlpResult& result = run.result;
    const bool timed_out = run.timed_out;
    const int total_iterations = run.iterations;
    sol.iterations = total_iterations;
    sol.status = result.status;
    if (result.point.z.size() != nlp->variable_count()) {
      sol.message = result.message;
      if (timed_out) ocp::mark_time_limit(sol, deadline, "waiting for IPOPT");
      return sol;
    }
    const Vector& z = result.point.z;
    sol.final_time = nlp->final_time(z);
    sol.objective = nlp->final_objective(z);
    sol.trajectory = nlp->trajectory(z);
    sol.costates = nlp->costates(result.point.multipliers);
    sol.switching_function = nlp->switching_functions(z, sol.costates).col(0);
    sol.switch_times = command_switches(sol.trajectory, 0, problem.motor_velocity);
    sol.first_level =
        sol.trajectory.u(1, 0) >= 0.5 * (problem.motor_velocity.min + problem.motor_velocity.max)
            ? sim::Level::upper
            : sim::Level::lower;
    double max_phi = 0.0, excess = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < sol.trajectory.size(); ++j) {
      const model::Vector x = sol.trajectory.x.row(j).transpose();
      const model::Vector u = sol.trajectory.u.row(j).transpose();
      max_phi = std::max(max_phi, std::abs(model.deflection(x)));
      excess = std::max(excess, std::abs(model.deflection(x)) - model.deflection_limit(u));
    }
    sol.max_abs_deflection = max_phi;
    sol.deflection_excess = excess;
    std::string message = run.describe();
    if (options.resimulate) {
      const auto command = command_of(sol.trajectory, problem);
      ocp::Problem bounded = problem;
      bounded.simulation.deadline = timed_out ? ocp::report_deadline(deadline) : deadline;
      const ocp::Solution check = ocp::evaluate(bounded, model, command);
      if (check.status == ocp::Status::converged) {
        sol.objective_simulated = check.objective;
        sol.max_abs_deflection = check.max_abs_deflection;
        sol.deflection_excess = check.deflection_excess;
        sol.range_excess = check.range_excess;
        sol.motor_velocity_excess = check.motor_velocity_excess;
        sol.hit_time = check.hit_time;
        message += problem.objective.kind == ocp::ObjectiveKind::link_velocity
                       ? fmt("; the command simulated: q_dot(t_f) = %.8g rad/s", check.objective)
                       : fmt("; the command simulated: objective %.8g ", check.objective) +
                             std::string(ocp::objective_unit(problem.objective.kind));
        if (problem.objective.kind == ocp::ObjectiveKind::link_velocity_at &&
            !(std::abs(check.hit_time - sol.final_time) <= ocp::kHitTimeTolerance * sol.final_time))
          message += fmt(", reaching the position at %.6g s", check.hit_time);
        if (sol.range_excess > ocp::kRangeTolerance)
          message += fmt(", q leaves the joint range by %.3g rad between collocation points",
                         sol.range_excess);
        if (const auto& v = problem.joint.motor.velocity_limit;
            v && sol.motor_velocity_excess > ocp::kMotorVelocityTolerance * *v)
          message += fmt(", |theta_dot| exceeds its limit by %.3g rad/s between points",
                         sol.motor_velocity_excess);
        if (check.deflection_excess > ocp::kDeflectionTolerance)
          message += fmt(", |phi| exceeds the limit by %.3g rad between collocation points",
                         check.deflection_excess);
      } else {
        message += "; simulating the command failed: " + check.message;
      }
    }
    sol.message = message;
    if (timed_out) {
      // The iterate need not satisfy its defects: the simulated command is what it is worth.
      if (std::isfinite(sol.objective_simulated)) sol.objective = sol.objective_simulated;
      ocp::mark_time_limit(sol, deadline, std::to_string(total_iterations) + " IPOPT iterations");
    }
  } catch (const std::exception& e) {
    sol.status = ocp::Status::failed;
    sol.message = std::string("collocation: ") + e.what();
  }
  sol.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_clock).count();
  return sol;
}

/// Rounds of back-off: where the simulated command leaves the joint range or the motor velocity
/// limit between collocation points, the points' bounds move inward by 1.5 times that excess
/// and the NLP is solved again. The excess is the discretization error, which shrinks little
/// from one round to the next, so one or two rounds suffice (docs/theory.md §12).
constexpr int kBackOffs = 4;

}  // namespace

ocp::Solution solve_collocation(const ocp::Problem& problem, const CollocationOptions& options) {
  CollocationOptions shared = options;  // one budget for every round
  shared.run.deadline = ocp::solve_deadline(problem, options.run.deadline);
  StateBoundMargin margin;
  ocp::Solution sol = solve_with_margin(problem, shared, margin);
  const std::optional<double>& velocity_limit = problem.joint.motor.velocity_limit;
  const bool hitting = problem.objective.kind == ocp::ObjectiveKind::link_velocity_at;
  auto range_kept = [&] { return !(sol.range_excess > ocp::kRangeTolerance); };
  auto velocity_kept = [&] {
    return !(velocity_limit &&
             sol.motor_velocity_excess > ocp::kMotorVelocityTolerance * *velocity_limit);
  };
  // Early: the simulated command touches the position before t_f (a miss, NaN, is not early).
  auto hits_early = [&] {
    return hitting && sol.hit_time < sol.final_time * (1.0 - ocp::kHitTimeTolerance);
  };
  double time = sol.solve_time_s;
  int iterations = sol.iterations;
  for (int round = 0; round < kBackOffs && options.resimulate && ocp::answered(sol.status) &&
                      !shared.run.deadline.passed();
       ++round) {
    if (range_kept() && velocity_kept() && !hits_early()) break;
    if (hits_early()) {
      // Keep the points before t_f further short of the position.
      const double reach = std::abs(problem.objective.position - problem.joint.initial_position);
      margin.hit = margin.hit > 0.0 ? 4.0 * margin.hit : 1e-4 * reach;
    }
    if (!range_kept()) margin.range += 1.5 * sol.range_excess;
    if (!velocity_kept()) margin.motor_velocity += 1.5 * sol.motor_velocity_excess;
    ocp::Solution next = solve_with_margin(problem, shared, margin);
    time += next.solve_time_s;
    iterations += next.iterations;
    if (!ocp::answered(next.status)) break;  // the previous answer stands, with its excess
    sol = std::move(next);
    std::string narrowed;
    if (margin.range > 0.0) narrowed += fmt(", q by %.3g rad", margin.range);
    if (margin.motor_velocity > 0.0)
      narrowed += fmt(", theta_dot by %.3g rad/s", margin.motor_velocity);
    if (margin.hit > 0.0) narrowed += fmt(", %.3g rad short of the hit before t_f", margin.hit);
    sol.message += "; the points' bounds narrowed" + narrowed + " to keep them between points";
  }
  // Still outside after the rounds: not an answer that keeps the problem's constraints.
  if (ocp::answered(sol.status) && options.resimulate &&
      (!range_kept() || !velocity_kept() || hits_early() ||
       (hitting && std::isnan(sol.hit_time)))) {
    sol.status = ocp::Status::infeasible;
    sol.message +=
        "; the simulated command still leaves the joint range, the motor velocity "
        "limit or the hit's instant after the back-off";
  }
  sol.solve_time_s = time;
  sol.iterations = iterations;
  return sol;
}

}  // namespace vsaopt::collocation
