#include "vsaopt/sto/arm_switching_time.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <random>

#include "arm_peaks.hpp"
#include "vsaopt/ocp/solution.hpp"
#include "vsaopt/sto/arm_sensitivity.hpp"

namespace vsaopt::sto {
namespace {

using model::Vector;
constexpr double kInf = std::numeric_limits<double>::infinity();

using detail::kFeasible;

/// How far outside a limit a point of the search may be for restore_limits to step back [rad].
constexpr double kNearLimits = 1e-5;

/// A coarse search stops once a step gains less than this share of the objective.
constexpr double kCoarseTolerance = 1e-6;

/// One command and how it did: the scan's and the searches' currency.
struct ArmCandidate {
  ocp::ArmCommand command;
  double value = -kInf;
  double excess = kInf;  ///< max over the peaks of |value| − limit (−∞ without bounds)
  bool feasible() const { return excess <= kFeasible; }
};

/// a ranks before b: feasible before not, then the higher value (both infeasible: smaller excess).
bool ranks_before(const ArmCandidate& a, const ArmCandidate& b) {
  return detail::ranks_before(a.value, a.excess, b.value, b.excess);
}

/// What the solve shares across its searches: the problem, the options its simulations use,
/// the evaluation count and why it stopped early.
struct Solve {
  const ocp::ArmProblem* problem = nullptr;
  const chain::ArmModel* arm = nullptr;
  const ArmStoOptions* options = nullptr;
  sim::SimOptions search, scan;
  int evaluations = 0;
  int searches = 0;  ///< SLSQP searches finished
  bool timed_out = false;
  bool polish_capped = false;  ///< the final search stopped at its evaluation cap
  std::string failure;
  ArmCandidate best;       ///< of every evaluation: ranks the global phase's phases
  ArmCandidate best_fine;  ///< of the evaluations at the search tolerance: the answer
  /// The highest value at the search tolerance within kNearLimits of every limit: where SLSQP
  /// stopped a hair outside an active limit, restore_limits steps onto it from here.
  ArmCandidate best_near;
  std::string stage;

  ArmSwitchingEvaluation evaluate(const ocp::ArmCommand& c, bool gradients, bool scanning) {
    ArmSwitchingEvaluation e =
        evaluate_arm_switching(*problem, *arm, c, scanning ? scan : search, gradients);
    ++evaluations;
    if (e.timed_out) timed_out = true;
    if (!e.ok && !e.timed_out && failure.empty()) failure = e.message;
    if (e.ok) consider({c, e.objective, e.limit_excess}, !scanning);
    return e;
  }
  void consider(const ArmCandidate& c, bool fine) {
    if (ranks_before(c, best)) best = c;
    if (fine && ranks_before(c, best_fine)) best_fine = c;
    if (fine && c.excess <= kNearLimits && c.value > best_near.value) best_near = c;
  }
  void report() const {
    if (!options->run.progress) return;
    ocp::Progress p;
    p.stage = stage;
    p.evaluations = evaluations;
    p.best = best.value;
    p.unit = ocp::arm_objective_unit(problem->objective);
    p.starts_done = searches;
    p.best_feasible = best.feasible();
    p.remaining_s = search.deadline.never() ? kInf : search.deadline.remaining_s();
    options->run.progress(p);
  }
};

/// One SLSQP search: its evaluations cached at the last point asked for.
struct Search {
  Solve* solve = nullptr;
  bool coarse = false;  ///< at the scan's tolerance
  ocp::ArmCommand shape;
  std::vector<double> last_x;
  ArmSwitchingEvaluation last;

  const ArmSwitchingEvaluation& at(const double* x, unsigned n) {
    std::vector<double> v(x, x + n);
    if (v != last_x || !last.ok) {
      last = solve->evaluate(with_flat_switch_times(shape, v), true, coarse);
      last_x = std::move(v);
      solve->report();
    }
    if (!last.ok) throw nlopt::forced_stop();
    return last;
  }
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  const ArmSwitchingEvaluation& e = static_cast<Search*>(data)->at(x, n);
  if (grad)
    for (unsigned j = 0; j < n; ++j) grad[j] = e.gradient[j];
  return e.objective;
}

/// The searches keep each peak this far inside its limit (in ArmPeak::scale), so that the answer
/// simulated again at the problem's tolerance keeps it too: the search's simulations (1e-9
/// relative) put φ off by up to ~1e-8 (seen: 5.9e-9 over with a margin of 5e-9 on the example).
constexpr double kLimitMargin = 2e-8;

/// One constraint per peak: its excess() + kLimitMargin ≤ 0.
void peak_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                      void* data) {
  const ArmSwitchingEvaluation& e = static_cast<Search*>(data)->at(x, n);
  for (unsigned i = 0; i < m; ++i) {
    const ArmPeak& p = e.peaks[i];
    result[i] = p.excess() + kLimitMargin;
    if (grad)
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = p.excess_gradient()[j];
  }
}

/// Within each joint, τ_k − τ_{k+1} ≤ 0. `data` holds the pairs of flat indices.
void ordering_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                          void* data) {
  const auto& pairs = *static_cast<std::vector<std::pair<unsigned, unsigned>>*>(data);
  for (unsigned i = 0; i < m; ++i) {
    const auto [a, b] = pairs[i];
    result[i] = x[a] - x[b];
    if (grad) {
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = 0.0;
      grad[i * n + a] = 1.0;
      grad[i * n + b] = -1.0;
    }
  }
}

std::vector<std::pair<unsigned, unsigned>> ordering_pairs(const ocp::ArmCommand& c) {
  std::vector<std::pair<unsigned, unsigned>> out;
  unsigned at = 0;
  for (const std::vector<double>& tau : c.switch_times) {
    for (std::size_t k = 0; k + 1 < tau.size(); ++k)
      out.emplace_back(at + static_cast<unsigned>(k), at + static_cast<unsigned>(k) + 1);
    at += static_cast<unsigned>(tau.size());
  }
  return out;
}

/// Newton steps onto the limits where SLSQP stopped a hair outside one (roundoff-limited, seen
/// 1.5e-7 rad over on a random arm, at a KKT point of that limit): from the highest point
/// within kNearLimits, if it is higher than the best feasible one, the least-norm change of the
/// switch times that puts every peak within 1e-6 (rad, or relative, ArmPeak::scale) of its limit 2
/// kLimitMargin inside it, to first order; at most three steps.
void restore_limits(Solve& s, const ocp::ArmCommand& shape) {
  constexpr double kActive = 1e-6;
  ocp::ArmCommand from = s.best_near.command;
  for (int step = 0; step < 3; ++step) {
    if (!std::isfinite(s.best_near.value) || s.best_near.feasible() ||
        (s.best_fine.feasible() && s.best_fine.value >= s.best_near.value))
      return;
    std::vector<double> x = flat_switch_times(from);
    const ArmSwitchingEvaluation e = s.evaluate(from, true, false);
    if (!e.ok || x.empty()) return;
    std::vector<const ArmPeak*> active;
    for (const ArmPeak& p : e.peaks)
      if (p.excess() >= -kActive) active.push_back(&p);
    const auto n = static_cast<Eigen::Index>(x.size());
    const auto m = static_cast<Eigen::Index>(active.size());
    model::Matrix jac(m, n);
    Vector target(m);
    for (Eigen::Index r = 0; r < m; ++r) {
      const ArmPeak& p = *active[static_cast<std::size_t>(r)];
      jac.row(r) = p.excess_gradient().transpose();
      target[r] = -2.0 * kLimitMargin - p.excess();
    }
    const Vector dx = jac.completeOrthogonalDecomposition().solve(target);  // least norm
    for (Eigen::Index j = 0; j < n; ++j)
      x[static_cast<std::size_t>(j)] =
          std::clamp(x[static_cast<std::size_t>(j)] + dx[j], 0.0, s.problem->final_time);
    from = with_flat_switch_times(shape, x);
    const ArmSwitchingEvaluation landed = s.evaluate(from, false, false);
    if (!landed.ok || landed.limit_excess <= kFeasible) return;
  }
}

/// SLSQP from `start`; the best point it evaluated joins Solve::best. A `coarse` search runs at
/// the scan's tolerance and stops at a looser f tolerance (kCoarseTolerance): the global phase's
/// way to sort its starts' basins cheaply (a gradient evaluation costs ~6x less there).
void search_from(Solve& s, const ocp::ArmCommand& start, bool coarse) {
  std::vector<double> x = flat_switch_times(start);
  const auto n = static_cast<unsigned>(x.size());
  if (n == 0) {
    (void)s.evaluate(start, false, coarse);
    return;
  }
  Search search{&s, coarse, start, {}, {}};
  nlopt::opt opt(nlopt::LD_SLSQP, n);
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, s.problem->final_time));
  opt.set_xtol_abs(coarse ? 1e3 * s.options->x_tolerance : s.options->x_tolerance);
  opt.set_ftol_rel(coarse ? kCoarseTolerance : s.options->f_tolerance);
  opt.set_maxeval(coarse ? s.options->max_evaluations : 3 * s.options->max_evaluations);
  opt.set_max_objective(objective, &search);
  // The peaks' count is fixed by the command's shape: evaluate once to learn it.
  const ArmSwitchingEvaluation first = s.evaluate(start, false, coarse);
  if (!first.ok) return;
  if (!first.peaks.empty())
    opt.add_inequality_mconstraint(
        peak_constraints, &search,
        std::vector<double>(first.peaks.size(), s.options->constraint_tolerance));
  auto pairs = ordering_pairs(start);
  if (!pairs.empty())
    opt.add_inequality_mconstraint(ordering_constraints, &pairs,
                                   std::vector<double>(pairs.size(), 0.0));
  for (double& t : x) t = std::clamp(t, 0.0, s.problem->final_time);
  // NLopt's clock starts here; the first evaluation above took its share of the budget.
  if (!s.search.deadline.never()) opt.set_maxtime(std::max(s.search.deadline.remaining_s(), 1e-6));
  double value = 0.0;
  nlopt::result result = nlopt::SUCCESS;
  try {
    result = opt.optimize(x, value);
  } catch (const nlopt::forced_stop&) {
    // A failed or timed-out simulation: the best point evaluated so far stands (Solve::best).
  } catch (const nlopt::roundoff_limited&) {
    // Converged as far as rounding lets it.
  } catch (const std::runtime_error&) {
    // NLOPT_FAILURE: SLSQP's QP subproblem failed; the best point so far stands.
  }
  if (result == nlopt::MAXTIME_REACHED) s.timed_out = true;
  if (!coarse) s.polish_capped = result == nlopt::MAXEVAL_REACHED;
  ++s.searches;
  if (!coarse) restore_limits(s, start);
}

int dims_of(const std::vector<int>& counts) {
  int dims = 0;
  for (int c : counts) dims += c;
  return dims;
}

/// The radical inverse of k in `base` (the Halton sequence's coordinate): a scan that covers
/// the box evenly where uniform random points leave gaps (a feasible region of 1 % of the box,
/// as on a random arm with tight deflection limits, is missed by 64 random points one time in
/// two).
double radical_inverse(int k, int base) {
  double inv = 1.0 / base, f = inv, x = 0.0;
  for (; k > 0; k /= base, f *= inv) x += f * (k % base);
  return x;
}

/// Commands of the given counts on a Halton set (a random shift per solve, from the seed),
/// every combination of first levels, scanned by value; the best `polished` of them (and
/// `extra` starts) are searched.
void global_phase(Solve& s, const std::vector<int>& counts,
                  const std::vector<ocp::ArmCommand>& extra, std::mt19937& rng) {
  // A base per dimension (the first primes): a base used twice would repeat a coordinate.
  std::vector<int> primes;
  for (int c = 2; static_cast<int>(primes.size()) < std::max(1, dims_of(counts)); ++c)
    if (std::none_of(primes.begin(), primes.end(), [c](int p) { return c % p == 0; }))
      primes.push_back(c);
  const int dof = static_cast<int>(counts.size());
  const double t_f = s.problem->final_time;
  const int dims = dims_of(counts);
  std::vector<double> shift(static_cast<std::size_t>(dims));
  for (double& v : shift) v = std::uniform_real_distribution<>(0.0, 1.0)(rng);
  std::vector<ArmCandidate> scanned;
  // Without switches every point of a level combination is the same command: one each.
  const int per_levels = dims == 0 ? 1 : s.options->scan_per_levels;
  for (unsigned levels = 0; levels < (1u << dof); ++levels) {
    for (int r = 1; r <= per_levels && !s.timed_out; ++r) {
      ocp::ArmCommand c;
      int d = 0;
      for (int i = 0; i < dof; ++i) {
        std::vector<double> tau;
        for (int k = 0; k < counts[static_cast<std::size_t>(i)]; ++k, ++d) {
          const double h = radical_inverse(r, primes[static_cast<std::size_t>(d)]) +
                           shift[static_cast<std::size_t>(d)];
          tau.push_back(t_f * (h - std::floor(h)));
        }
        std::sort(tau.begin(), tau.end());
        c.switch_times.push_back(tau);
        c.first.push_back((levels >> i) & 1u ? sim::Level::upper : sim::Level::lower);
      }
      const ArmSwitchingEvaluation e = s.evaluate(c, false, true);
      if (e.ok) scanned.push_back({c, e.objective, e.limit_excess});
    }
  }
  s.report();
  std::sort(scanned.begin(), scanned.end(), ranks_before);
  std::vector<ocp::ArmCommand> starts = extra;
  for (std::size_t k = 0; k < scanned.size() && static_cast<int>(k) < s.options->polished; ++k)
    starts.push_back(scanned[k].command);
  for (const ocp::ArmCommand& c : starts) {
    if (s.timed_out || s.search.deadline.passed()) return;
    search_from(s, c, true);
  }
}

/// `c` with one more switch for joint i, late: halfway between its last switch (or 0) and t_f
/// (the command ends on the other level), or early: the joint starts on its other level and
/// switches back halfway to its first switch (or to t_f), the same command after a short pulse.
ocp::ArmCommand with_one_more_switch(const ocp::ArmCommand& c, int i, double t_f, bool early) {
  ocp::ArmCommand out = c;
  const auto k = static_cast<std::size_t>(i);
  std::vector<double>& tau = out.switch_times[k];
  if (early) {
    tau.insert(tau.begin(), 0.5 * (tau.empty() ? t_f : tau.front()));
    out.first[k] = out.first[k] == sim::Level::upper ? sim::Level::lower : sim::Level::upper;
  } else {
    tau.push_back(0.5 * ((tau.empty() ? 0.0 : tau.back()) + t_f));
  }
  return out;
}

/// `c` without pairs of consecutive switches of a joint closer than `gap` (a pulse that short
/// moves the arm little), each pair removed together so that the levels after it stay.
ocp::ArmCommand without_close_pairs(ocp::ArmCommand c, double gap) {
  for (std::vector<double>& tau : c.switch_times) {
    std::vector<double> kept;
    for (double t : tau) {
      if (!kept.empty() && t - kept.back() < gap) {
        kept.pop_back();
        continue;
      }
      kept.push_back(t);
    }
    tau = kept;
  }
  return c;
}

/// The same command with every switch strictly inside (0, t_f): one on 0 starts the joint on
/// its other level, one on t_f does nothing, and two that coincide (to 1e-9 s) cancel.
ocp::ArmCommand normalized(ocp::ArmCommand c, double t_f) {
  constexpr double kSame = 1e-9;  // [s]: a nanosecond pulse moves nothing
  for (std::size_t i = 0; i < c.switch_times.size(); ++i) {
    std::vector<double> tau = c.switch_times[i];
    std::sort(tau.begin(), tau.end());
    std::vector<double> kept;
    for (double t : tau) {
      if (t >= t_f - kSame) continue;
      if (t <= kSame) {
        c.first[i] = c.first[i] == sim::Level::upper ? sim::Level::lower : sim::Level::upper;
        continue;
      }
      if (!kept.empty() && t - kept.back() <= kSame) {
        kept.pop_back();
        continue;
      }
      kept.push_back(t);
    }
    c.switch_times[i] = kept;
  }
  return c;
}

/// ‖∇J − Σ μ_i ∇c_i‖∞ with μ ≥ 0 over the constraints active at `e` (peaks within 1e-6 in
/// ArmPeak::scale of their limits, switches on 0 or t_f, coinciding switches of a joint): an active
/// set, the most negative multiplier leaving until none is.
double kkt_residual(const ocp::ArmProblem& p, const ocp::ArmCommand& c,
                    const ArmSwitchingEvaluation& e) {
  constexpr double kActive = 1e-6;
  const std::vector<double> x = flat_switch_times(c);
  const auto n = static_cast<Eigen::Index>(x.size());
  if (n == 0) return 0.0;
  std::vector<Vector> columns;
  for (const ArmPeak& pk : e.peaks)
    if (pk.excess() >= -kActive) columns.push_back(pk.excess_gradient());
  for (Eigen::Index j = 0; j < n; ++j) {
    if (x[static_cast<std::size_t>(j)] <= kActive) columns.push_back(-Vector::Unit(n, j));
    if (x[static_cast<std::size_t>(j)] >= p.final_time - kActive)
      columns.push_back(Vector::Unit(n, j));
  }
  for (const auto& [a, b] : ordering_pairs(c))
    if (x[b] - x[a] <= kActive) {
      Vector g = Vector::Zero(n);
      g[a] = 1.0;
      g[b] = -1.0;
      columns.push_back(g);
    }
  for (;;) {
    if (columns.empty()) return e.gradient.cwiseAbs().maxCoeff();
    model::Matrix jac(n, static_cast<Eigen::Index>(columns.size()));
    for (std::size_t k = 0; k < columns.size(); ++k)
      jac.col(static_cast<Eigen::Index>(k)) = columns[k];
    const Vector mu = jac.colPivHouseholderQr().solve(e.gradient);
    Eigen::Index worst = 0;
    if (mu.minCoeff(&worst) < 0.0) {
      columns.erase(columns.begin() + worst);
      continue;
    }
    return (e.gradient - jac * mu).cwiseAbs().maxCoeff();
  }
}

}  // namespace

std::string arm_solver_unsupported_reason(const ocp::ArmProblem& problem) {
  return detail::sensitivity_refusal(problem.model());
}

ocp::ArmSolution solve_arm_switching_time(const ocp::ArmProblem& problem,
                                          const ArmStoOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const chain::ArmModel arm = problem.model();
  const int dof = arm.dof();
  if (const std::string why = arm_solver_unsupported_reason(problem); !why.empty()) {
    ocp::ArmSolution refused;
    refused.method = "switching_time";
    refused.message = why;
    return refused;  // status failed
  }
  Solve s;
  s.problem = &problem;
  s.arm = &arm;
  s.options = &options;
  s.search = problem.simulation;
  s.search.deadline = problem.simulation.deadline.earlier(options.run.deadline);
  s.search.rel_tol = std::max(problem.simulation.rel_tol, options.search_rel_tol);
  // Chosen once (the augmented system has the arm's spectrum), not per segment.
  if (s.search.method == sim::Method::automatic)
    s.search.method = sim::fastest_adaptive_method(arm, problem.final_time);
  s.scan = s.search;
  s.scan.rel_tol = std::max(s.search.rel_tol, options.scan_rel_tol);
  s.scan.abs_tol = std::max(s.search.abs_tol, 1e-3 * options.scan_rel_tol);
  std::mt19937 rng(options.seed);

  // Direct shooting first (it found the best starts on the example, so it goes first where the
  // budget is short), independent of any switching structure; its bang-bang reading is a start.
  double shooting = std::numeric_limits<double>::quiet_NaN();
  if (options.shooting_intervals > 0 && !s.timed_out && !s.search.deadline.passed()) {
    ArmShootingOptions so;
    so.intervals = options.shooting_intervals;
    so.run.deadline = s.search.deadline;
    so.run.progress = options.run.progress;
    const ArmShootingResult r = solve_arm_shooting(problem, so);
    s.evaluations += r.evaluations;
    if (r.status == ocp::Status::time_limit) s.timed_out = true;
    if (!r.command.levels.empty() && r.excess <= kFeasible) shooting = r.objective;
    if (!r.command.levels.empty()) {
      const ocp::ArmCommand reading = bang_bang_of(problem, r.command);
      if (s.timed_out || s.search.deadline.passed()) {
        // Out of time: the reading, simulated once beyond the deadline, is the answer so far.
        sim::SimOptions now = s.scan;
        now.deadline = sim::Deadline();
        const ArmSwitchingEvaluation e = evaluate_arm_switching(problem, arm, reading, now, false);
        ++s.evaluations;
        if (e.ok) s.consider({reading, e.objective, e.limit_excess}, false);
      } else {
        s.stage = "arm switching-time search from the shooting answer";
        search_from(s, reading, true);
        // Where shooting's levels hover between the bounds its reading chatters: the same
        // reading without pairs of switches closer than an interval is a second start.
        const ocp::ArmCommand calmer =
            without_close_pairs(reading, problem.final_time / options.shooting_intervals);
        if (flat_switch_times(calmer).size() < flat_switch_times(reading).size() && !s.timed_out)
          search_from(s, calmer, true);
      }
    }
  }

  for (const ocp::ArmCommand& c : options.starts) {
    s.stage = "arm switching-time search from a given start";
    search_from(s, c, true);
  }
  if (!options.switches.empty()) {
    s.stage = "arm switching-time global phase";
    if (options.scan_per_levels > 0) global_phase(s, options.switches, {}, rng);
  } else {
    // One switch per joint, then one more for a joint at a time while the best grows.
    std::vector<int> counts(static_cast<std::size_t>(dof), 1);
    s.stage = "arm switching-time global phase, 1 switch per joint";
    global_phase(s, counts, {}, rng);
    for (bool grew = std::isfinite(s.best.value); grew && !s.timed_out;) {
      grew = false;
      for (int i = 0; i < dof && !s.timed_out; ++i) {
        if (counts[static_cast<std::size_t>(i)] >= options.max_switches_per_joint) continue;
        const ArmCandidate before = s.best;
        std::vector<int> more = counts;
        ++more[static_cast<std::size_t>(i)];
        s.stage = "arm switching-time global phase, " +
                  std::to_string(more[static_cast<std::size_t>(i)]) + " switches of joint '" +
                  problem.arm.chain.bodies[static_cast<std::size_t>(i)].joint + "'";
        // The best so far padded to this shape, the new switch late and early.
        std::vector<ocp::ArmCommand> padded;
        for (bool early : {false, true}) {
          ocp::ArmCommand c = before.command;
          for (int k = 0; k < dof; ++k)
            while (static_cast<int>(c.switch_times[static_cast<std::size_t>(k)].size()) <
                   more[static_cast<std::size_t>(k)])
              c = with_one_more_switch(c, k, problem.final_time, early && k == i);
          padded.push_back(c);
        }
        global_phase(s, more, padded, rng);
        // A gain counts when it ranks before the old best (feasible beats infeasible), by
        // 1e-9 relative where both are feasible.
        const bool gained = s.best.feasible() && before.feasible()
                                ? s.best.value > before.value + 1e-9 * std::abs(before.value)
                                : ranks_before(s.best, before);
        if (gained) {
          counts = more;
          grew = true;
        }
      }
    }
  }

  // The global phase's best, searched again at the search tolerance.
  if (std::isfinite(s.best.value) && !s.timed_out) {
    s.stage = "arm switching-time polish";
    search_from(s, s.best.command, false);
  }
  // A coarse evaluation's value and excess are good to its tolerance only: the answer is the
  // best at the search tolerance where there is one.
  if (std::isfinite(s.best_fine.value)) s.best = s.best_fine;
  s.best.command = normalized(s.best.command, problem.final_time);

  // Out of time before any command was evaluated (a budget shorter than one simulation, or a
  // sanitizer build): the plainest command, every joint on its upper level, stands as the answer
  // so far, as for a single joint whose budget ends early.
  if (!std::isfinite(s.best.value) && (s.timed_out || s.search.deadline.passed())) {
    s.timed_out = true;
    s.stage = "the first evaluations";
    ocp::ArmCommand plain;
    plain.switch_times.assign(static_cast<std::size_t>(dof), {});
    plain.first.assign(static_cast<std::size_t>(dof), sim::Level::upper);
    s.best.command = plain;
    s.best.value = 0.0;  // finite: the command is simulated below
    s.best.excess = std::numeric_limits<double>::infinity();
  }

  ocp::ArmSolution sol;
  if (!std::isfinite(s.best.value)) {
    sol.status = s.timed_out ? ocp::Status::time_limit : ocp::Status::failed;
    sol.message = s.timed_out ? "the deadline passed before a command was evaluated"
                              : "every simulation failed: " + s.failure;
  } else {
    // Once more at the problem's tolerance, on its grid (a deadline that passed still lets the
    // answer be reported).
    ocp::ArmProblem at_tolerance = problem;
    at_tolerance.simulation.deadline = sim::Deadline();
    sol = ocp::evaluate_arm(at_tolerance, arm,
                            ocp::arm_bang_bang(problem, arm, s.best.command, problem.final_time));
    sol.command = s.best.command;
    if (sol.status == ocp::Status::converged) {
      sim::SimOptions check = s.search;
      check.deadline = sim::Deadline();
      const ArmSwitchingEvaluation e =
          evaluate_arm_switching(problem, arm, s.best.command, check, true);
      if (e.ok) sol.kkt_residual = kkt_residual(problem, s.best.command, e);
      // Every bound's excess as the searches measure it (ArmPeak::scale): deflection and range
      // [rad], a motor velocity relative to max(1, its limit).
      double excess = -std::numeric_limits<double>::infinity();
      for (const auto* per_joint : {&sol.deflection_excess, &sol.range_excess})
        for (double joint_excess : *per_joint) excess = std::max(excess, joint_excess);
      for (std::size_t i = 0; i < sol.motor_velocity_excess.size(); ++i)
        if (const auto& v = arm.joint(static_cast<int>(i)).params().motor.velocity_limit)
          excess = std::max(excess, sol.motor_velocity_excess[i] /
                                        detail::excess_scale(BoundKind::motor_velocity, *v));
      auto say = [&](const std::string& m) {
        sol.message = sol.message.empty() ? m : m + "; " + sol.message;
      };
      if (s.timed_out) {
        sol.status = ocp::Status::time_limit;
        say("the deadline passed during " + s.stage + ": the best command so far");
      } else if (excess > 10.0 * options.constraint_tolerance) {
        // Re-simulated at the problem's tolerance, the answer must keep the limits as the
        // single joint's must (10 constraint tolerances); an excess is in the message.
        sol.status = ocp::Status::infeasible;
      } else if (s.polish_capped) {
        sol.status = ocp::Status::max_iterations;
        say("the final search stopped at its evaluation cap (" +
            std::to_string(3 * options.max_evaluations) + ")");
      } else if (sol.message.empty()) {
        sol.message =
            "the best local optimum of the global phase's starts; no certificate for arms yet "
            "(docs/theory.md §13)";
      }
    }
  }
  sol.shooting_objective = shooting;
  if (sol.status == ocp::Status::converged && std::isfinite(shooting) &&
      sol.objective < shooting - 1e-6 * std::abs(shooting))
    sol.message = "below the shooting answer (" + ocp::short_number(shooting) +
                  "): the best command is not bang-bang with these switches, or the search "
                  "missed it";
  sol.method = "switching_time";
  sol.evaluations = s.evaluations;
  sol.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return sol;
}

}  // namespace vsaopt::sto
