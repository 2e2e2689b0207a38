#include "vsaopt/sto/arm_shooting.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>

#include "arm_peaks.hpp"
#include "sensitivity_dynamics.hpp"

namespace vsaopt::sto {
namespace {

using model::Vector;

/// The arm's input on interval k of the grid command (adjustable springs at their presets).
Vector input_on(const chain::ArmModel& arm, const ArmGridCommand& c, int k) {
  Vector u(arm.input_dim());
  for (int i = 0; i < arm.dof(); ++i) {
    u[arm.input_offset(i)] = c.levels[static_cast<std::size_t>(k * arm.dof() + i)];
    if (arm.joint(i).input_dim() > 1)
      u[arm.input_offset(i) + 1] = arm.joint(i).params().spring.preset();
  }
  return u;
}

}  // namespace

sim::ControlSchedule arm_grid_schedule(const ocp::ArmProblem& problem, const chain::ArmModel& arm,
                                       const ArmGridCommand& command) {
  std::vector<double> breakpoints;
  std::vector<Vector> levels;
  for (int k = 0; k <= command.intervals; ++k)
    breakpoints.push_back(problem.final_time * k / command.intervals);
  for (int k = 0; k < command.intervals; ++k) levels.push_back(input_on(arm, command, k));
  return sim::ControlSchedule::piecewise_constant(breakpoints, levels);
}

ArmShootingEvaluation evaluate_arm_grid(const ocp::ArmProblem& problem, const chain::ArmModel& arm,
                                        const ArmGridCommand& command,
                                        const sim::SimOptions& options, bool with_gradients) {
  ArmShootingEvaluation out;
  out.message = detail::sensitivity_refusal(arm);
  if (!out.message.empty()) return out;
  const int dof = arm.dof(), n = arm.state_dim(), intervals = command.intervals;
  const int total = with_gradients ? dof * intervals : 0;
  const std::vector<detail::ArmBound> bounds = detail::arm_bounds(arm, input_on(arm, command, 0));
  const sim::SimOptions o = detail::sensitivity_options(arm, bounds, options);

  // Interval k carries the columns of its own levels and the earlier ones: (k + 1) dof.
  Vector z = Vector::Zero(n * (total + 1));
  z.head(n) = arm.initial_state();
  const double h = problem.final_time / intervals;
  for (int k = 0; k < intervals; ++k) {
    const int carried = with_gradients ? (k + 1) * dof : 0;
    std::vector<std::pair<int, int>> sources;
    if (with_gradients)
      for (int i = 0; i < dof; ++i) sources.emplace_back(k * dof + i, arm.input_offset(i));
    const SensitivityDynamics<chain::ArmModel> augmented(arm, carried, sources);
    const auto control =
        sim::ControlSchedule::piecewise_constant({0.0, h}, {input_on(arm, command, k)});
    const sim::SimResult r = sim::simulate(augmented, z.head(n * (carried + 1)), control, o);
    if (!r.ok) {
      out.timed_out = r.timed_out;
      out.message = r.message;
      return out;
    }
    z.head(n * (carried + 1)) = r.x_final;
    detail::append_segment_peaks(arm, bounds, r.watch_crossings, k * h, (k + 1) * h, z, carried,
                                 total, -1, Vector(), out.peaks);
  }
  const Vector x_final = z.head(n);
  out.objective = ocp::arm_objective(problem, arm, x_final);
  out.gradient = Vector::Zero(total);
  if (with_gradients) {
    const Vector dj = ocp::arm_objective_gradient(problem, arm, x_final);
    for (int c = 0; c < total; ++c) out.gradient[c] = dj.dot(z.segment(n * (c + 1), n));
  }
  out.limit_excess = -std::numeric_limits<double>::infinity();
  for (const ArmPeak& p : out.peaks) out.limit_excess = std::max(out.limit_excess, p.excess());
  out.ok = true;
  return out;
}

namespace {

using detail::kFeasible;

struct Shooting {
  const ocp::ArmProblem* problem = nullptr;
  const chain::ArmModel* arm = nullptr;
  const ArmShootingOptions* options = nullptr;
  sim::SimOptions search;
  int intervals = 0;
  std::vector<double> last_x;
  ArmShootingEvaluation last;
  int evaluations = 0;
  bool timed_out = false;
  std::string failure;
  ArmShootingResult best;

  const ArmShootingEvaluation& at(const double* x, unsigned n) {
    std::vector<double> v(x, x + n);
    if (v != last_x || !last.ok) {
      last = evaluate_arm_grid(*problem, *arm, {intervals, v}, search, true);
      ++evaluations;
      last_x = v;
      if (last.timed_out) timed_out = true;
      if (!last.ok && failure.empty()) failure = last.message;
      if (last.ok &&
          detail::ranks_before(last.objective, last.limit_excess, best.objective, best.excess)) {
        best.command = {intervals, v};
        best.objective = last.objective;
        best.excess = last.limit_excess;
      }
      if (options->run.progress) {
        ocp::Progress p;
        p.stage = "arm shooting, " + std::to_string(intervals) + " intervals";
        p.evaluations = evaluations;
        p.best = best.objective;
        p.best_feasible = best.excess <= kFeasible;
        p.unit = ocp::arm_objective_unit(problem->objective);
        options->run.progress(p);
      }
    }
    if (!last.ok) throw nlopt::forced_stop();
    return last;
  }
};

double shooting_objective(unsigned n, const double* x, double* grad, void* data) {
  const ArmShootingEvaluation& e = static_cast<Shooting*>(data)->at(x, n);
  if (grad)
    for (unsigned j = 0; j < n; ++j) grad[j] = e.gradient[j];
  return e.objective;
}

void shooting_peaks(unsigned m, double* result, unsigned n, const double* x, double* grad,
                    void* data) {
  const ArmShootingEvaluation& e = static_cast<Shooting*>(data)->at(x, n);
  for (unsigned i = 0; i < m; ++i) {
    result[i] = e.peaks[i].excess();
    if (grad)
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = e.peaks[i].excess_gradient()[j];
  }
}

}  // namespace

ArmShootingResult solve_arm_shooting(const ocp::ArmProblem& problem,
                                     const ArmShootingOptions& options,
                                     const ArmGridCommand* start) {
  const chain::ArmModel arm = problem.model();
  const int dof = arm.dof(), intervals = std::max(1, options.intervals);
  Shooting s;
  s.problem = &problem;
  s.arm = &arm;
  s.options = &options;
  s.intervals = intervals;
  s.best.excess = std::numeric_limits<double>::infinity();
  s.best.objective = -std::numeric_limits<double>::infinity();
  s.search = problem.simulation;
  s.search.deadline = problem.simulation.deadline.earlier(options.run.deadline);
  s.search.rel_tol = std::max(problem.simulation.rel_tol, options.search_rel_tol);
  if (s.search.method == sim::Method::automatic)
    s.search.method = sim::fastest_adaptive_method(arm, problem.final_time);
  const auto n = static_cast<unsigned>(dof * intervals);
  std::vector<double> lo(n), hi(n), x(n);
  for (int k = 0; k < intervals; ++k)
    for (int i = 0; i < dof; ++i) {
      const model::Range& r = problem.motor_velocity[static_cast<std::size_t>(i)];
      const auto c = static_cast<std::size_t>(k * dof + i);
      lo[c] = r.min;
      hi[c] = r.max;
      x[c] = start && start->intervals == intervals ? std::clamp(start->levels[c], r.min, r.max)
                                                    : 0.5 * (r.min + r.max);
    }
  ArmShootingResult out;
  const ArmShootingEvaluation first =
      evaluate_arm_grid(problem, arm, {intervals, x}, s.search, false);
  if (!first.ok) {
    out.status = first.timed_out ? ocp::Status::time_limit : ocp::Status::failed;
    out.message = first.message;
    return out;
  }
  nlopt::opt opt(nlopt::LD_SLSQP, n);
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_ftol_rel(options.f_tolerance);
  opt.set_maxeval(options.max_evaluations);
  if (!s.search.deadline.never()) opt.set_maxtime(std::max(s.search.deadline.remaining_s(), 1e-6));
  opt.set_max_objective(shooting_objective, &s);
  if (!first.peaks.empty())
    opt.add_inequality_mconstraint(
        shooting_peaks, &s, std::vector<double>(first.peaks.size(), options.constraint_tolerance));
  ocp::Status status = ocp::Status::converged;
  double value = 0.0;
  try {
    const nlopt::result r = opt.optimize(x, value);
    if (r == nlopt::MAXEVAL_REACHED) status = ocp::Status::max_iterations;
    if (r == nlopt::MAXTIME_REACHED) status = ocp::Status::time_limit;
  } catch (const nlopt::roundoff_limited&) {
    // Converged as far as rounding lets it: the best point stands.
  } catch (const std::exception& e) {
    status = s.timed_out ? ocp::Status::time_limit : ocp::Status::failed;
    out.message = s.failure.empty() ? std::string("NLopt: ") + e.what() : s.failure;
  }
  out.command = s.best.command;
  out.objective = s.best.objective;
  out.excess = s.best.excess;
  out.evaluations = s.evaluations + 1;
  out.status = status;
  if ((status == ocp::Status::converged || status == ocp::Status::max_iterations) &&
      out.excess > kFeasible)
    out.status = ocp::Status::infeasible;
  if (out.command.levels.empty()) out.status = ocp::Status::failed;
  return out;
}

ocp::ArmCommand bang_bang_of(const ocp::ArmProblem& problem, const ArmGridCommand& command) {
  const int dof = static_cast<int>(problem.motor_velocity.size());
  const int n = command.intervals;
  const double h = problem.final_time / n;
  ocp::ArmCommand out;
  for (int i = 0; i < dof; ++i) {
    const model::Range& r = problem.motor_velocity[static_cast<std::size_t>(i)];
    const double mid = 0.5 * (r.min + r.max);
    auto level = [&](int k) { return command.levels[static_cast<std::size_t>(k * dof + i)]; };
    // The share of interval k spent on the upper level, read from its mean level.
    auto upper_share = [&](int k) {
      return std::clamp((level(k) - r.min) / (r.max - r.min), 0.0, 1.0);
    };
    auto side = [&](int k) { return level(k) >= mid; };
    // An intermediate first interval followed by the same side is a short start on the other
    // level: the command starts there and switches inside interval 0.
    bool upper = side(0);
    const bool partial_start =
        n > 1 && side(1) == side(0) && upper_share(0) > 0.0 && upper_share(0) < 1.0;
    if (partial_start) upper = !upper;
    out.first.push_back(upper ? sim::Level::upper : sim::Level::lower);
    std::vector<double> tau;
    for (int k = 0; k < n; ++k) {
      if (side(k) == upper && !(k == 0 && partial_start)) continue;
      // The level changes side on interval k (or, for a short start, inside interval 0). The
      // switch sits in the interval whose mean is intermediate: interval k, or k − 1 when k is
      // all on the new level and k − 1 is not all on the old one.
      const double new_share = [&](int m) {
        return upper ? 1.0 - upper_share(m) : upper_share(m);
      }(k);
      double t = h * (k + 1.0 - new_share);
      if (k > 0 && new_share >= 1.0) {
        const double earlier = upper ? 1.0 - upper_share(k - 1) : upper_share(k - 1);
        if (earlier > 0.0) t = h * (k - earlier);
      }
      tau.push_back(t);
      upper = !upper;
    }
    out.switch_times.push_back(tau);
  }
  return out;
}

ArmGridCommand grid_of(const ocp::ArmProblem& problem, const ocp::ArmCommand& command,
                       int intervals) {
  const int dof = static_cast<int>(problem.motor_velocity.size());
  const double h = problem.final_time / intervals;
  ArmGridCommand out{intervals, std::vector<double>(static_cast<std::size_t>(dof * intervals))};
  for (int i = 0; i < dof; ++i) {
    const model::Range& r = problem.motor_velocity[static_cast<std::size_t>(i)];
    const std::vector<double>& tau = command.switch_times[static_cast<std::size_t>(i)];
    for (int k = 0; k < intervals; ++k) {
      // The time on the upper level within [k h, (k + 1) h].
      const double a = k * h, b = (k + 1) * h;
      double upper_time = 0.0, t = 0.0;
      bool upper = command.first[static_cast<std::size_t>(i)] == sim::Level::upper;
      for (std::size_t s = 0; s <= tau.size(); ++s) {
        const double next = s < tau.size() ? tau[s] : problem.final_time;
        if (upper) upper_time += std::max(0.0, std::min(next, b) - std::max(t, a));
        t = next;
        upper = !upper;
      }
      const double share = upper_time / h;
      out.levels[static_cast<std::size_t>(k * dof + i)] = r.min + share * (r.max - r.min);
    }
  }
  return out;
}

}  // namespace vsaopt::sto
