#include "vsaopt/collocation/collocation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "vsaopt/collocation/hermite_simpson.hpp"
#include "vsaopt/collocation/ipopt_adapter.hpp"
#include "vsaopt/nlp/interior_point.hpp"

namespace vsaopt::collocation {
namespace {

/// A command this close to a bound (relative to the input range) counts as on it.
constexpr double kOnBound = 1e-3;
/// A switching function below this fraction of its largest magnitude counts as zero.
constexpr double kNegligibleSwitching = 1e-4;

/// The starting point on `to` taken from a solution on `from`: x and u interpolated linearly in
/// time between the old points; the branch from the model at each interpolated point.
struct Resampled {
  Vector z;
  std::vector<model::Mode> modes;
};

Resampled resample(const HermiteSimpson& from, const Vector& z_from, const Mesh& to_mesh,
                   const model::JointModel& model) {
  const int n = model.state_dim(), m = model.input_dim();
  const std::vector<double> old_tau = from.mesh().point_fractions();
  const std::vector<double> new_tau = to_mesh.point_fractions();
  const int points = static_cast<int>(new_tau.size());
  const bool free_final_time = from.final_time_index() >= 0;  // then t_f is the last variable
  Resampled out;
  out.z = Vector::Zero(points * (n + m) + (free_final_time ? 1 : 0));
  std::size_t j = 0;
  for (std::size_t p = 0; p < new_tau.size(); ++p) {
    const double t = new_tau[p];
    while (j + 2 < old_tau.size() && old_tau[j + 1] <= t) ++j;
    const double w = std::clamp((t - old_tau[j]) / (old_tau[j + 1] - old_tau[j]), 0.0, 1.0);
    const int pi = static_cast<int>(p);
    const int a = static_cast<int>(j), b = a + 1;
    for (int i = 0; i < n + m; ++i)
      out.z[pi * (n + m) + i] = (1 - w) * z_from[a * (n + m) + i] + w * z_from[b * (n + m) + i];
    // The branch the interpolated point is on; where that is inconsistent with the dynamics the
    // re-solve fails and the driver keeps the coarser solution.
    out.modes.push_back(
        model.mode_at(out.z.segment(pi * (n + m), n), out.z.segment(pi * (n + m) + n, m)));
  }
  if (free_final_time) out.z[points * (n + m)] = z_from[from.final_time_index()];
  return out;
}

/// Intervals whose resolution limits the answer: the motor or stiffness command is off its
/// bounds or changes bound, a switching function changes sign, or the branch changes.
std::vector<bool> intervals_to_refine(const HermiteSimpson& nlp, const ocp::Problem& problem,
                                      const sim::Trajectory& tr, const model::Matrix& switching) {
  const int N = nlp.mesh().intervals();
  std::vector<bool> flag(static_cast<std::size_t>(N), false);
  const std::vector<model::Range> ranges = problem.input_bounds();
  auto bound_of = [&](double u, const model::Range& r) {
    const double tol = kOnBound * (r.max - r.min);
    return u >= r.max - tol ? 1 : (u <= r.min + tol ? -1 : 0);
  };
  // Where a switching function is negligible the command does not matter to first order (the
  // optimum is not unique there, case E before the limit is reached, or the arc is singular):
  // refining would only chase noise.
  model::Vector negligible(switching.cols());
  for (Eigen::Index i = 0; i < switching.cols(); ++i)
    negligible[i] = kNegligibleSwitching * switching.col(i).cwiseAbs().maxCoeff();
  for (int k = 0; k < N; ++k) {
    const int a = 2 * k, b = a + 2;
    bool f = nlp.modes()[static_cast<std::size_t>(a)] != nlp.modes()[static_cast<std::size_t>(b)];
    for (int i = 0; i < tr.u.cols() && !f; ++i) {
      const double sa = switching(a, i), sb = switching(b, i), sm = switching(a + 1, i);
      if (std::max({std::abs(sa), std::abs(sm), std::abs(sb)}) <= negligible[i]) continue;
      const auto& r = ranges[static_cast<std::size_t>(i)];
      const int ba = bound_of(tr.u(a, i), r);
      f = ba == 0 || bound_of(tr.u(a + 1, i), r) != ba || bound_of(tr.u(b, i), r) != ba;
      f = f || sa * sm < 0 || sm * sb < 0;
    }
    flag[static_cast<std::size_t>(k)] = f;
  }
  return flag;
}

/// Times where the motor command crosses the middle of its range (linear interpolation).
std::vector<double> command_switches(const sim::Trajectory& tr, const model::Range& r) {
  const double mid = 0.5 * (r.min + r.max);
  std::vector<double> s;
  // The command at t_f has no influence on q̇(t_f) (its switching function vanishes there), so
  // the last point is left out: its value is arbitrary.
  for (int j = 0; j + 2 < tr.size(); ++j) {
    const double a = tr.u(j, 0) - mid, b = tr.u(j + 1, 0) - mid;
    if ((a < 0) != (b < 0) && a != b) {
      const double t0 = tr.t[static_cast<std::size_t>(j)],
                   t1 = tr.t[static_cast<std::size_t>(j + 1)];
      const double t = t0 + (t1 - t0) * a / (a - b);
      if (t > 0 && t < tr.t.back()) s.push_back(t);
    }
  }
  return s;
}

constexpr int kSamplesPerInterval = 8;  // even: the midpoints are samples too

/// The NLP by the chosen solver; the internal one's failures are retried by IPOPT. Automatic:
/// the internal solver on QPs, where it is exact and 5–7× faster; IPOPT on the rest, where the
/// internal LDLᵀ without pivoting is not accurate enough on nearly singular Newton matrices
/// (docs/performance.md, "The internal NLP solver").
NlpResult solve_nlp(const Nlp& nlp, const NlpPoint& start, const NlpSettings& settings,
                    ocp::NlpSolver solver, bool fallback_to_ipopt) {
  if (solver == ocp::NlpSolver::automatic)
    solver = nlp.is_quadratic() ? ocp::NlpSolver::internal : ocp::NlpSolver::ipopt;
  if (solver == ocp::NlpSolver::ipopt) return solve_with_ipopt(nlp, start, settings);
  const auto started = std::chrono::steady_clock::now();
  NlpResult internal = nlp::solve_interior_point(nlp, start, settings);
  if (internal.status == ocp::Status::converged || internal.status == ocp::Status::time_limit ||
      !fallback_to_ipopt)
    return internal;
  NlpSettings rest = settings;  // IPOPT gets what is left of the CPU budget, not a fresh one
  rest.max_cpu_time_s -=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (settings.run.deadline.passed() || rest.max_cpu_time_s <= 0.0) {
    // No time left for IPOPT: the internal iterate is what there is.
    internal.status = ocp::Status::time_limit;
    return internal;
  }
  NlpResult fallback = solve_with_ipopt(nlp, start, rest);
  fallback.iterations += internal.iterations;
  fallback.message = "the internal NLP solver stopped (" +
                     std::string(ocp::to_string(internal.status)) + ": " + internal.message +
                     "), IPOPT took over" +
                     (fallback.message.empty() ? "" : "; " + fallback.message);
  return fallback;
}

}  // namespace

sim::ControlSchedule command_of(const sim::Trajectory& tr, const ocp::Problem& problem) {
  const std::vector<model::Range> bounds = problem.input_bounds();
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
    Mesh mesh = uniform_mesh(options.intervals);
    const std::vector<model::Mode> modes = rest_modes(problem, model, mesh.intervals());
    auto nlp =
        std::make_unique<HermiteSimpson>(problem, model, mesh, modes, options.smoothing, margin);
    NlpPoint start{nlp->rest_guess(), {}, {}, {}};
    // The last converged NLP and its result, kept while a re-solve on new branches or a finer
    // mesh runs, so a failed re-solve can fall back on them.
    NlpResult result, accepted_result;
    std::unique_ptr<HermiteSimpson> accepted;
    int refinements = 0, mode_updates = 0, total_iterations = 0;
    std::string notes;
    bool warm = false;
    const sim::Deadline deadline = ocp::solve_deadline(problem, options.run.deadline);
    bool timed_out = false;
    for (;;) {
      NlpSettings settings = options.nlp;
      settings.warm_start = warm;
      settings.run.deadline = deadline;
      if (options.run.progress) {
        const std::string stage = "collocation, " + std::to_string(mesh.intervals()) +
                                  " intervals (" + std::to_string(refinements) + " refinements)";
        settings.run.progress = [&options, stage,
                                 total_iterations](const ocp::Progress& iteration) {
          ocp::Progress p = iteration;
          p.stage = stage;
          p.evaluations += total_iterations;
          options.run.progress(p);
        };
      }
      warm = false;
      result = solve_nlp(*nlp, start, settings, options.nlp_solver, options.ipopt_fallback);
      total_iterations += result.iterations;
      if (result.status == ocp::Status::time_limit) {
        timed_out = true;
        if (!accepted) break;  // IPOPT's iterate, as far as it got
        notes += "; a re-solve after " + std::to_string(mode_updates) + " branch update(s) and " +
                 std::to_string(refinements) + " refinement(s) was cut short, the previous " +
                 "solution is returned";
        nlp = std::move(accepted);
        result = std::move(accepted_result);
        mesh = nlp->mesh();
        break;
      }
      if (result.status != ocp::Status::converged) {
        if (!accepted) break;
        // A re-solve on new branches or a finer mesh failed: the last converged one stands.
        notes += "; a re-solve after " + std::to_string(mode_updates) + " branch update(s) and " +
                 std::to_string(refinements) + " refinement(s) did not converge (" +
                 result.message + "), the previous solution is returned";
        nlp = std::move(accepted);
        result = std::move(accepted_result);
        mesh = nlp->mesh();
        break;
      }
      accepted_result = result;
      if (deadline.passed()) {
        timed_out = true;
        break;
      }
      const std::vector<model::Mode> new_modes =
          nlp->updated_modes(result.point.z, result.point.multipliers);
      if (new_modes != nlp->modes()) {
        if (mode_updates++ < options.max_mode_updates) {
          accepted = std::move(nlp);
          nlp = std::make_unique<HermiteSimpson>(problem, model, mesh, new_modes, options.smoothing,
                                                 margin);
          // Same mesh: the multipliers still fit, so IPOPT starts next to the last optimum.
          start = result.point;
          warm = start.multipliers.size() == nlp->constraint_count();
          continue;
        }
        if (notes.find("branches") == std::string::npos)
          notes += "; branches still changing after " + std::to_string(options.max_mode_updates) +
                   " re-solves";
      }
      if (refinements >= options.refinements) break;
      const sim::Trajectory tr = nlp->trajectory(result.point.z);
      const model::Matrix lambda = nlp->costates(result.point.multipliers);
      const std::vector<bool> split =
          intervals_to_refine(*nlp, problem, tr, nlp->switching_functions(result.point.z, lambda));
      const int flagged = static_cast<int>(std::count(split.begin(), split.end(), true));
      if (flagged == 0) break;
      if (mesh.intervals() + flagged * (options.refine_pieces - 1) > options.max_intervals) {
        notes += "; refinement stopped at " + std::to_string(mesh.intervals()) +
                 " intervals (max_intervals)";
        break;
      }
      Mesh finer = refine(mesh, split, options.refine_pieces);
      Resampled resampled = resample(*nlp, result.point.z, finer, model);
      mesh = std::move(finer);
      accepted = std::move(nlp);
      nlp = std::make_unique<HermiteSimpson>(problem, model, mesh, std::move(resampled.modes),
                                             options.smoothing, margin);
      start = NlpPoint{std::move(resampled.z), {}, {}, {}};
      ++refinements;
    }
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
    sol.switch_times = command_switches(sol.trajectory, problem.motor_velocity);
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
    std::string message = "Hermite-Simpson (" + std::string(result.solver) + " NLP solver), " +
                          std::to_string(mesh.intervals()) + " intervals after " +
                          std::to_string(refinements) + " refinement(s), " +
                          std::to_string(mode_updates) + " branch update(s)" + notes;
    if (!result.message.empty()) message += "; " + result.message;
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
