#include "vsaopt/sto/switching_time.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "local_search.hpp"
#include "vsaopt/pmp/certificate.hpp"
#include "vsaopt/sto/sensitivity.hpp"

namespace vsaopt::sto {
namespace {

/// The level a count of switches starts on when nothing says otherwise: the last arc pushes, so
/// odd counts start lower (the "striking out" back-swing).
sim::Level default_first(int switches) {
  return switches % 2 == 1 ? sim::Level::lower : sim::Level::upper;
}

/// A candidate as a start for another count, in its own time frame.
Start start_of(const Candidate& c) {
  return Start{c.first, c.switch_times, c.end, "previous_count", 0.0};
}

bool same_start(const Start& a, const Start& b) {
  if (a.first != b.first || a.switch_times.size() != b.switch_times.size()) return false;
  if (std::abs(a.end - b.end) > 1e-9) return false;
  for (std::size_t k = 0; k < a.switch_times.size(); ++k)
    if (std::abs(a.switch_times[k] - b.switch_times[k]) > 1e-9) return false;
  return true;
}

/// The global phase's bookkeeping: every start's answer, the best so far, the runner-up.
class GlobalPhase {
 public:
  /// `deadline` bounds everything: the scan, every start, the re-searches of finish().
  GlobalPhase(const ocp::Problem& p, const model::JointModel& m, const StoOptions& o,
              const sim::Deadline& deadline)
      : p_(bounded_by(p, deadline)), m_(m), o_(o), deadline_(deadline) {
    o_.run.deadline = deadline;
    o_.run.progress =
        o.run.progress ? ocp::ProgressFn([this, user = o.run.progress](
                                             const ocp::Progress& search) { report(user, search); })
                       : ocp::ProgressFn();
    per_start_ = o_;
    // A start that has not converged in this many evaluations is crawling (SLSQP along a
    // limit with t_f free took 2704 on a linear joint of the cross-check); the winner gets the
    // whole budget again in finish().
    per_start_.max_evaluations = std::min(o.max_evaluations, kPerStartEvaluations);
    if (o.first_level) {
      levels_ = {*o.first_level};
    } else {
      levels_ = {sim::Level::lower, sim::Level::upper};
    }
    end_ = ocp::ends_at_hit(p.objective) ? earliest_constant_hit() : horizon_of(p_);
    if (o.global_phase) {
      stage_ = "switching-time global phase: scanning the grid";
      scanned_ = scan_starts(p_, m, levels_, o.scan, o_.run.progress);
      linearized_ = linearized_pmp_start(p_, m, end_);
    }
  }
  GlobalPhase(const GlobalPhase&) = delete;  // its progress callback points at it
  GlobalPhase& operator=(const GlobalPhase&) = delete;

  bool out_of_time() const { return deadline_.passed(); }

  /// The count below which `switches: auto` does not stop: the linearized optimum's, and 2.
  int least_count() const {
    return std::max(2, linearized_ ? static_cast<int>(linearized_->switch_times.size()) : 0);
  }

  bool allowed(sim::Level level) const {
    return std::find(levels_.begin(), levels_.end(), level) != levels_.end();
  }

  std::vector<Start> starts_for(int switches) const {
    const double end = end_;
    std::vector<Start> starts;
    auto add = [&](Start s) {
      if (!allowed(s.first) || static_cast<int>(s.switch_times.size()) != switches) return;
      for (const Start& t : starts)
        if (same_start(s, t)) return;
      starts.push_back(std::move(s));
    };
    if (o_.initial_switch_times.size() == static_cast<std::size_t>(switches))
      add(Start{o_.first_level.value_or(default_first(switches)), o_.initial_switch_times, end,
                "given", 0.0});
    if (!o_.global_phase) {
      if (starts.empty()) {
        // t_f free: from mid-range, as one start can do no better.
        const double e =
            p_.final_time_range ? 0.5 * (p_.final_time_range->min + p_.final_time_range->max) : end;
        add(half_period_start(p_, m_, switches, o_.first_level.value_or(default_first(switches)),
                              e));
      }
      return starts;
    }
    for (std::size_t k = 0; k < scanned_.size(); ++k) {
      const Start& s = scanned_[k];
      add(s);
      // The best grid command with one switch fewer (the first of its count and level), given
      // one more: the scan's two-switch grid is coarser than its one-switch grid.
      const bool first_of_kind = k == 0 || scanned_[k - 1].first != s.first ||
                                 scanned_[k - 1].switch_times.size() != s.switch_times.size();
      if (first_of_kind && static_cast<int>(s.switch_times.size()) + 1 == switches) {
        add(with_switch_count(s, switches));
        add(with_switch_appended(s));
      }
    }
    if (linearized_ && switches <= static_cast<int>(linearized_->switch_times.size()))
      add(with_switch_count(*linearized_, switches));
    for (sim::Level level : levels_) add(half_period_start(p_, m_, switches, level, end));
    add(even_spread_start(
        switches, allowed(default_first(switches)) ? default_first(switches) : levels_[0], end));
    if (have_best_ && best_.switch_times.size() < static_cast<std::size_t>(switches)) {
      add(with_switch_count(start_of(best_), switches));
      if (best_.switch_times.size() + 1 == static_cast<std::size_t>(switches))
        add(with_switch_appended(start_of(best_)));
    }
    return starts;
  }

  /// Polishes every start for `switches`; true if the best value grew.
  bool run(int switches) {
    const double before = have_best_ ? best_.value : -1e300;
    const bool had = have_best_ && usable(best_);
    stage_ = "switching-time global phase, " + std::to_string(switches) + " switch" +
             (switches == 1 ? "" : "es");
    std::vector<Start> starts = starts_for(switches);
    for (std::size_t i = 0; i < starts.size(); ++i) {
      if (out_of_time()) return false;
      const Start s = starts[i];
      Candidate c = search_from(p_, m_, s, per_start_);
      evaluations_ += c.evaluations;
      ++starts_;
      // With symmetric bounds the mirrored command of a symmetric joint reaches −q̇ with the
      // same |φ|: an answer below zero, mirrored, is a start of its own (issue 13: −31.16 rad/s).
      const bool symmetric = p_.motor_velocity.min == -p_.motor_velocity.max;
      // (Not for a hit: the mirror heads away from the position.)
      if (symmetric && !ocp::ends_at_hit(p_.objective) && c.status != ocp::Status::failed &&
          c.value < 0.0 && allowed(other(c.first)))
        starts.push_back(Start{other(c.first), c.switch_times, c.end, s.source + "+mirror", 0.0});
      if (usable(c)) answers_.push_back(c.value);
      if (!have_best_ || better(c, best_, tolerance())) {
        best_ = std::move(c);
        winner_ = s.source;
        have_best_ = true;
      }
      if (o_.run.progress) o_.run.progress(ocp::Progress{});  // the global counts only
    }
    if (!usable(best_)) return true;  // nothing feasible yet: keep looking
    if (!had) return true;
    return best_.value > before + 1e-9 * std::max(1.0, std::abs(before));
  }

  /// The best answer, re-simulated, with its certificate and the global phase's counts.
  ocp::Solution finish() {
    const bool timed_out = out_of_time() || (have_best_ && best_.status == ocp::Status::time_limit);
    if (!have_best_ || (timed_out && best_.value == -std::numeric_limits<double>::infinity())) {
      ocp::Solution none;
      none.method = o_.algorithm == Algorithm::slsqp ? "switching_time" : "nelder_mead";
      none.final_time = p_.final_time;
      none.iterations = evaluations_;
      if (timed_out) {
        ocp::mark_time_limit(none, deadline_, done());
      } else {
        none.message = "no start to search from";
      }
      return none;
    }
    if (timed_out) return finish_out_of_time();
    if (best_.status == ocp::Status::max_iterations || !best_.message.empty()) {
      // The winner stopped short of its tolerances (budget, NLopt's roundoff limit): once more
      // from where it stopped, with a fresh quasi-Newton matrix and three starts' budget (a
      // crawl along a limit took 24 s with the whole 3000 on a cross-check joint).
      StoOptions more = o_;
      more.max_evaluations = std::min(o_.max_evaluations, 3 * kPerStartEvaluations);
      Candidate again = search_from(p_, m_, start_of(best_), more);
      evaluations_ += again.evaluations;
      ++starts_;
      if (!better(best_, again, tolerance())) best_ = std::move(again);
    }
    if (p_.final_time_range && !ocp::ends_at_hit(p_.objective) && usable(best_) &&
        (best_.end <= p_.final_time_range->min + o_.x_tolerance ||
         best_.end >= p_.final_time_range->max - o_.x_tolerance)) {
      // Released at an end of its range: the same search with t_f fixed there, where the
      // Newton step onto the active limits applies (SLSQP with t_f on its bound and the limit
      // active stopped 0.9 % short on a QA throw of the cross-check).
      ocp::Problem fixed = p_;
      fixed.final_time_range.reset();
      fixed.final_time = best_.end;
      Candidate again = search_from(fixed, m_, start_of(best_), o_);
      evaluations_ += again.evaluations;
      ++starts_;
      if (better(again, best_, tolerance())) best_ = std::move(again);
    }
    if (out_of_time()) return finish_out_of_time();  // the re-searches used it up
    LocalResult r = sto::finish(p_, m_, best_, o_);
    if (r.solution.status == ocp::Status::time_limit) return finish_out_of_time();
    ocp::Solution sol = std::move(r.solution);
    sol.iterations = evaluations_;
    ocp::Optimality& opt = sol.optimality;
    opt.kkt_residual = r.kkt_residual;
    opt.starts = starts_;
    opt.winning_start = winner_;
    // (d): the best value another start reached that is not the answer itself (within 1e-9).
    double runner = -1e300;
    int same = 0;
    for (double v : answers_) {
      if (std::abs(v - best_.value) <= 1e-9 * std::max(1.0, std::abs(best_.value))) {
        ++same;
      } else if (v < best_.value) {
        runner = std::max(runner, v);
      }
    }
    if (same > 1) runner = best_.value;  // two starts agree on the answer
    if (runner > -1e300) {
      opt.runner_up = runner;
      opt.runner_up_gap = best_.value - runner;
    }
    if (sol.status == ocp::Status::converged || sol.status == ocp::Status::max_iterations) {
      const std::optional<double> stiffness =
          m_.input_dim() > 1 ? std::optional<double>(p_.joint.spring.preset()) : std::nullopt;
      const auto command =
          sim::bang_bang(sol.switch_times, sol.first_level, p_.motor_velocity.min,
                         p_.motor_velocity.max, sol.final_time, stiffness, sol.rest_until);
      pmp::certify(p_, m_, command, r.active, sol);
      if (sol.status == ocp::Status::converged && opt.verdict == ocp::Verdict::inconsistent) {
        sol.status = ocp::Status::suboptimal;
        sol.message = (sol.message.empty() ? "" : sol.message + "; ") + opt.note;
      }
    }
    return sol;
  }

 private:
  /// Hitting: the earliest hit of a constant command (either level), where the starts that count
  /// back from their end (half periods, the linearized optimum) end; the horizon if none hits.
  double earliest_constant_hit() const {
    double best = horizon_of(p_);
    for (sim::Level level : levels_) {
      const SwitchingEvaluation e =
          evaluate_switching(m_, {}, level, p_.motor_velocity.min, p_.motor_velocity.max,
                             horizon_of(p_), p_.simulation, false, nullptr, p_.objective);
      if (e.ok && e.hit) best = std::min(best, e.hit_time);
    }
    return best;
  }
  static ocp::Problem bounded_by(ocp::Problem p, const sim::Deadline& deadline) {
    p.simulation.deadline = p.simulation.deadline.earlier(deadline);
    return p;
  }
  std::string done() const {
    return std::to_string(starts_) + " start(s) and " + std::to_string(evaluations_) +
           " evaluations (" + stage_ + ")";
  }

  /// The best point so far as a `time_limit` answer: simulated once more at the problem's
  /// tolerance within ocp::report_deadline, not certified.
  ocp::Solution finish_out_of_time() {
    if (!have_best_ || !std::isfinite(best_.value)) {
      ocp::Solution none;
      none.method = o_.algorithm == Algorithm::slsqp ? "switching_time" : "nelder_mead";
      none.final_time = p_.final_time;
      none.iterations = evaluations_;
      ocp::mark_time_limit(none, deadline_, done());
      return none;
    }
    ocp::Problem report = p_;
    report.simulation.deadline = ocp::report_deadline(deadline_);
    Candidate c = best_;
    c.status = ocp::Status::time_limit;
    LocalResult r = sto::finish(report, m_, c, o_);
    ocp::Solution sol = std::move(r.solution);
    sol.iterations = evaluations_;
    sol.optimality.starts = starts_;
    sol.optimality.winning_start = winner_;
    ocp::mark_time_limit(sol, deadline_, done());
    return sol;
  }

  /// Forwards one search's progress with the global phase's counts and best so far.
  void report(const ocp::ProgressFn& user, const ocp::Progress& search) const {
    ocp::Progress p = search;
    p.stage = stage_;
    p.starts_done = starts_;
    p.evaluations = evaluations_ + search.evaluations;
    if (have_best_ && usable(best_) && (!search.best_feasible || !(search.best > best_.value))) {
      p.best = best_.value;
      p.best_feasible = true;
    }
    p.remaining_s = deadline_.remaining_s();
    user(p);
  }

  /// A candidate keeps the limit within the search's constraint tolerance (its answer is called
  /// infeasible only beyond 10 times that, finish()).
  double tolerance() const { return o_.constraint_tolerance; }
  bool usable(const Candidate& c) const { return usable_within(c, tolerance()); }

  const ocp::Problem p_;  ///< the problem, its simulations bounded by the deadline
  const model::JointModel& m_;
  static constexpr int kPerStartEvaluations = 300;
  StoOptions o_;
  sim::Deadline deadline_;
  std::string stage_;
  StoOptions per_start_;
  std::vector<sim::Level> levels_;
  std::vector<Start> scanned_;
  std::optional<Start> linearized_;
  Candidate best_;
  bool have_best_ = false;
  std::string winner_;
  std::vector<double> answers_;
  int evaluations_ = 0, starts_ = 0;
  double end_ = 0.0;  ///< where the counted-back starts end: the horizon, or a hit
};

}  // namespace

ocp::Solution solve_switching_time(const ocp::Problem& problem, const StoOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const model::JointModel m = problem.model();
  GlobalPhase phase(problem, m, options, ocp::solve_deadline(problem, options.run.deadline));
  if (options.switches) {
    phase.run(*options.switches);
  } else {
    const int least = std::min(phase.least_count(), options.max_switches);
    for (int n = 0; n <= options.max_switches && !phase.out_of_time(); ++n)
      if (!phase.run(n) && n >= least) break;
  }
  ocp::Solution best = phase.finish();
  const double v =
      std::max(std::abs(problem.motor_velocity.min), std::abs(problem.motor_velocity.max));
  if (problem.objective.kind == ocp::ObjectiveKind::link_velocity && ocp::answered(best.status) &&
      best.objective < v && best.message.empty())
    best.message =
        "the best command does not even reach the motor velocity within the "
        "deflection limit (outside the joint's velocity window?)";
  best.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return best;
}

}  // namespace vsaopt::sto
