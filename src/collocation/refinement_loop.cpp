#include "vsaopt/collocation/refinement_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "vsaopt/collocation/ipopt_adapter.hpp"
#include "vsaopt/nlp/interior_point.hpp"

namespace vsaopt::collocation {
namespace {

/// A command this close to a bound (relative to the input range) counts as on it.
constexpr double kOnBound = 1e-3;
/// A switching function below this fraction of its largest magnitude counts as zero.
constexpr double kNegligibleSwitching = 1e-4;

/// A starting point on a mesh: the NLP variables and the branch of each point.
struct Resampled {
  Vector z;
  std::vector<model::Mode> modes;
};

/// Intervals whose resolution limits the answer: the motor or stiffness command is off its
/// bounds or changes bound, a switching function changes sign, or the branch changes; or its
/// local error estimate exceeds `error_tolerance` (> 0).
std::vector<bool> intervals_to_refine(const HermiteSimpson& nlp, const Vector& z,
                                      const sim::Trajectory& tr, const model::Matrix& switching,
                                      double error_tolerance) {
  const int N = nlp.mesh().intervals();
  std::vector<bool> flag(static_cast<std::size_t>(N), false);
  if (error_tolerance > 0.0) {
    const std::vector<double> errors = nlp.interval_errors(z);
    for (int k = 0; k < N; ++k)
      flag[static_cast<std::size_t>(k)] = errors[static_cast<std::size_t>(k)] > error_tolerance;
  }
  const std::vector<model::Range>& ranges = nlp.problem().input_bounds();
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
    if (f) flag[static_cast<std::size_t>(k)] = true;
  }
  return flag;
}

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

/// x and u of `guess` (over [0, t_f], rows in time order, a switch as two rows at one time) at
/// the points of `mesh`, linearly interpolated; the branch at each from the model. `guess` is a
/// simulation (the first start) or a coarser mesh's solution (a refinement's start); where the
/// branch is inconsistent with the dynamics the re-solve fails and the driver keeps the coarser
/// solution.
Resampled sample_guess(const Transcription& problem, const Mesh& mesh,
                       const sim::Trajectory& guess) {
  const model::Dynamics& model = problem.dynamics();
  const int n = model.state_dim(), m = model.input_dim();
  const std::vector<double> tau = mesh.point_fractions();
  const double tf = guess.t.back();
  const bool free_final_time = problem.final_time_range().has_value();
  Resampled out;
  out.z = Vector::Zero(static_cast<Eigen::Index>(tau.size()) * (n + m) + (free_final_time ? 1 : 0));
  std::size_t j = 0;
  for (std::size_t p = 0; p < tau.size(); ++p) {
    const double t = tau[p] * tf;
    while (j + 2 < guess.t.size() && guess.t[j + 1] <= t) ++j;
    const double span = guess.t[j + 1] - guess.t[j];
    const double w = span > 0.0 ? std::clamp((t - guess.t[j]) / span, 0.0, 1.0) : 1.0;
    const auto at = static_cast<Eigen::Index>(p) * (n + m);
    const auto a = static_cast<Eigen::Index>(j);
    out.z.segment(at, n) = ((1 - w) * guess.x.row(a) + w * guess.x.row(a + 1)).transpose();
    out.z.segment(at + n, m) = ((1 - w) * guess.u.row(a) + w * guess.u.row(a + 1)).transpose();
    out.modes.push_back(model.mode_at(out.z.segment(at, n), out.z.segment(at + n, m)));
  }
  out.z.segment(0, n) = problem.initial_state();  // exactly, as the bounds fix it
  if (free_final_time) out.z[out.z.size() - 1] = tf;
  return out;
}

}  // namespace

std::string RefinedSolve::describe() const {
  std::string d = "Hermite-Simpson (" + std::string(result.solver) + " NLP solver), " +
                  std::to_string(nlp->mesh().intervals()) + " intervals after " +
                  std::to_string(refinements) + " refinement(s), " + std::to_string(mode_updates) +
                  " branch update(s)" + notes;
  if (!result.message.empty()) d += "; " + result.message;
  return d;
}

RefinedSolve solve_refining(const std::shared_ptr<const Transcription>& problem,
                            const CollocationOptions& options, const sim::Deadline& deadline,
                            const RefiningStart& from) {
  Mesh mesh = from.mesh ? *from.mesh : uniform_mesh(options.intervals);
  const sim::Trajectory* guess = from.guess;
  std::unique_ptr<HermiteSimpson> nlp;
  NlpPoint start;
  const int n = problem->dynamics().state_dim(), m = problem->dynamics().input_dim();
  if (guess && (guess->size() < 2 || guess->x.cols() != n || guess->u.cols() != m ||
                guess->x.rows() != guess->size() || guess->u.rows() != guess->size()))
    guess = nullptr;  // not a simulation of this problem: start at rest
  if (guess) {
    Resampled first = sample_guess(*problem, mesh, *guess);
    nlp =
        std::make_unique<HermiteSimpson>(problem, mesh, std::move(first.modes), options.smoothing);
    start.z = std::move(first.z);
  } else {
    nlp = std::make_unique<HermiteSimpson>(problem, mesh, rest_modes(*problem, mesh.intervals()),
                                           options.smoothing);
    start.z = nlp->rest_guess();
  }
  // The last converged NLP and its result, kept while a re-solve on new branches or a finer
  // mesh runs, so a failed re-solve can fall back on them.
  NlpResult result, accepted_result;
  std::unique_ptr<HermiteSimpson> accepted;
  int refinements = 0, mode_updates = 0, total_iterations = 0;
  std::string notes;
  bool warm = false;
  bool timed_out = false;
  for (;;) {
    NlpSettings settings = options.nlp;
    settings.warm_start = warm;
    settings.run.deadline = deadline;
    if (options.run.progress) {
      const std::string stage = "collocation, " + std::to_string(mesh.intervals()) +
                                " intervals (" + std::to_string(refinements) + " refinements)";
      settings.run.progress = [&options, stage, total_iterations](const ocp::Progress& iteration) {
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
               std::to_string(refinements) + " refinement(s) did not converge (" + result.message +
               "), the previous solution is returned";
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
        nlp = std::make_unique<HermiteSimpson>(problem, mesh, new_modes, options.smoothing);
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
    const std::vector<bool> split = intervals_to_refine(
        *nlp, result.point.z, tr, nlp->switching_functions(result.point.z, lambda),
        options.error_tolerance);
    const int flagged = static_cast<int>(std::count(split.begin(), split.end(), true));
    if (flagged == 0) break;
    if (mesh.intervals() + flagged * (options.refine_pieces - 1) > options.max_intervals) {
      notes += "; refinement stopped at " + std::to_string(mesh.intervals()) +
               " intervals (max_intervals)";
      break;
    }
    if (from.before_refining) from.before_refining(*nlp, result.point.z);
    Mesh finer = refine(mesh, split, options.refine_pieces);
    Resampled resampled = sample_guess(*problem, finer, nlp->trajectory(result.point.z));
    mesh = std::move(finer);
    accepted = std::move(nlp);
    nlp = std::make_unique<HermiteSimpson>(problem, mesh, std::move(resampled.modes),
                                           options.smoothing);
    start = NlpPoint{std::move(resampled.z), {}, {}, {}};
    ++refinements;
  }
  RefinedSolve out;
  out.nlp = std::move(nlp);
  out.result = std::move(result);
  out.refinements = refinements;
  out.mode_updates = mode_updates;
  out.iterations = total_iterations;
  out.notes = std::move(notes);
  out.timed_out = timed_out;
  return out;
}

}  // namespace vsaopt::collocation
