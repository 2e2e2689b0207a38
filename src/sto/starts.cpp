#include "vsaopt/sto/starts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "vsaopt/pmp/linear_costates.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/sto/sensitivity.hpp"

namespace vsaopt::sto {
namespace {

using model::Matrix;
using model::Vector;

/// The inputs at rest: motor velocity 0, the stiffness variable (if any) at its preset.
Vector rest_input(const ocp::Problem& p, const model::JointModel& m) {
  Vector u = Vector::Zero(m.input_dim());
  if (m.input_dim() > 1) u[1] = p.joint.spring.preset();
  return u;
}

/// The scan's grid and the simulations on it: every arc is one constant level for a whole number
/// of cells, its samples on the grid (k h from the arc's start), so a later arc continues from
/// any sample of an earlier one.
class GridScan {
 public:
  GridScan(const ocp::Problem& p, const model::JointModel& m, const ScanOptions& o)
      : p_(p), m_(m), cells_(std::max(o.cells, 4)), h_(horizon_of(p) / cells_) {
    options_ = p.simulation;
    options_.rel_tol = std::max(p.simulation.rel_tol, o.rel_tol);
    options_.abs_tol = std::max(p.simulation.abs_tol, 1e-3 * o.rel_tol);
    options_.watch = nullptr;
    options_.quadrature = {};
    if (options_.method == sim::Method::automatic && !m.is_linear())
      options_.method = sim::fastest_adaptive_method(m, horizon_of(p));
    u0_ = rest_input(p, m);
    phi_max_ = m.deflection_limit(u0_);
    if (const auto& r = m.params().link.range) range_width_ = r->max - r->min;
    if (m.bounds_motor_velocity()) velocity_limit_ = *m.params().motor.velocity_limit;
    first_end_ = static_cast<int>(std::ceil(earliest_end(p, h_, o.rest) / h_ - 1e-9));
    first_end_ = std::clamp(first_end_, 1, cells_);
    coarse_step_ = std::max(1, cells_ / std::max(o.coarse_cells, 2));
    // A hit ends its command, so the scan's loops stop there (no switch after a hit) and the
    // two-switch scan is cheaper: it takes every cell (a short back-swing of 1.7 cells was the best
    // command of a random hammer whose search the 3-cell grid never started near: 2.85 instead
    // of 3.00 rad/s).
    if (ocp::ends_at_hit(p.objective)) coarse_step_ = 1;
  }

  int cells() const { return cells_; }
  double h() const { return h_; }
  int first_end() const { return first_end_; }
  int coarse_step() const { return coarse_step_; }

  double level_value(sim::Level level) const {
    return level == sim::Level::upper ? p_.motor_velocity.max : p_.motor_velocity.min;
  }

  /// States at the `cells` + 1 samples of the arc at `level` from x0; empty if it failed.
  Matrix arc(const Vector& x0, sim::Level level, int cells) const {
    Vector u = u0_;
    u[0] = level_value(level);
    sim::SimOptions o = options_;
    o.samples = cells + 1;
    const auto control = sim::ControlSchedule::piecewise_constant({0.0, cells * h_}, {u});
    const sim::SimResult run = sim::simulate(m_, x0, control, o);
    if (!run.ok || !run.trajectory.x.allFinite()) return {};
    return run.trajectory.x;
  }

  /// The objective J at sample k: q̇ for the paper's objective, the throw's distance (issue 15);
  /// for a hit at sample k (hit_index), s q̇ interpolated to where the margin crosses zero.
  double objective(const Matrix& x, int k) const {
    if (p_.objective.kind == ocp::ObjectiveKind::link_velocity) return x(k, m_.q_dot_index());
    if (hitting() && k > 0) {
      const double before = margin(x, k - 1), after = margin(x, k);
      const double w = before < 0.0 && after > before ? -before / (after - before) : 1.0;
      const Vector at = ((1.0 - w) * x.row(k - 1) + w * x.row(k)).transpose();
      return ocp::terminal_value(p_.objective, m_, at);
    }
    return ocp::terminal_value(p_.objective, m_, x.row(k).transpose());
  }
  bool hitting() const { return ocp::ends_at_hit(p_.objective); }
  /// Hitting: the first sample from `from` on at or past the position (the hit, to a cell), or
  /// past the last row if none is: an arc's command ends there.
  int hit_index(const Matrix& x, int from) const {
    if (!hitting()) return static_cast<int>(x.rows());
    for (int k = from; k < x.rows(); ++k)
      if (margin(x, k) >= 0.0) return k;
    return static_cast<int>(x.rows());
  }
  /// Whether a command is judged at sample k of its last arc, which starts `offset` cells into
  /// the horizon and reaches the position at sample `hit`: at every end instant the problem
  /// allows, or only at its hit (an early one rests first).
  bool judged_at(int offset, int k, int hit) const {
    return hitting() ? k == hit : offset + k >= first_end_;
  }
  /// |φ| − φ_max at sample k (−∞ without a limit); at a local maximum of |φ| on the samples,
  /// the vertex of the parabola through it and its neighbours: a peak between samples (12 ms
  /// apart on a 0.6 s horizon) can exceed both by more than the limit's width of interest.
  /// How far sample k lies past the bounds, as a share of each bound's scale (φ_max, the
  /// range's width, the velocity limit), so that one "just past" band serves them all (Best).
  double excess(const Matrix& x, int k) const {
    const Vector xk = x.row(k).transpose();
    return std::max({m_.range_excess(xk) / range_width_,
                     m_.motor_velocity_excess(xk) / velocity_limit_,
                     std::isfinite(phi_max_) ? deflection_excess(x, k) / phi_max_
                                             : -std::numeric_limits<double>::infinity()});
  }
  /// Whether any bound is set: else nothing is ever past one.
  bool bounded() const { return std::isfinite(phi_max_) || m_.has_state_bounds(); }
  double deflection_excess(const Matrix& x, int k) const {
    if (!std::isfinite(phi_max_)) return -std::numeric_limits<double>::infinity();
    auto abs_phi = [&](int j) { return std::abs(m_.deflection(x.row(j).transpose())); };
    const double here = abs_phi(k);
    if (k == 0 || k + 1 >= x.rows()) return here - phi_max_;
    const double before = abs_phi(k - 1), after = abs_phi(k + 1);
    const double curvature = 0.5 * (before - 2.0 * here + after), slope = 0.5 * (after - before);
    if (here >= before && here >= after && curvature < 0.0)
      return here - slope * slope / (4.0 * curvature) - phi_max_;
    return here - phi_max_;
  }
  double phi_max() const { return phi_max_; }
  double margin(const Matrix& x, int k) const {
    return ocp::hit_margin(p_.objective, m_, x.row(k).transpose());
  }
  const sim::SimOptions& options() const { return options_; }
  int state_dim() const { return m_.state_dim(); }
  Vector initial_state() const { return m_.initial_state(); }

 private:
  const ocp::Problem& p_;
  const model::JointModel& m_;
  int cells_;
  double h_;
  sim::SimOptions options_;
  Vector u0_;
  double phi_max_ = std::numeric_limits<double>::infinity();
  double range_width_ = 1.0, velocity_limit_ = 1.0;  ///< scales of excess(); 1 where unset
  int first_end_ = 0;
  int coarse_step_ = 1;
};

/// The best grid commands seen for one switch count and first level: up to kKept that keep the
/// limit on the grid, ranked by value and at least two cells apart in some instant (neighbours
/// of one grid point share its fate when the exact check follows), the least violating one, and
/// the best one just past the limit.
struct Best {
  static constexpr int kKept = 6;
  /// "Just past": within this share of the bound's scale (GridScan::excess; 1.6 mrad for a
  /// QA spring's φ_max at σ = 9°). The grid places a short arc
  /// only to a cell, so the best command a little past the limit on the grid is often the best
  /// one just inside it after the search: the QA throw at 106°/s (one back-swing of 0.94 cells,
  /// rest first) reaches 3.76159 rad/s from there and 3.73717 from the best grid command inside
  /// the limit (Sto.ShortBackSwingsAreFoundFromGridCommandsJustPastTheLimit). With 5 % the best
  /// such command had a back-swing of two cells, whose search lost the switch (3.7059).
  static constexpr double kNearShare = 0.01;
  std::vector<Start> feasible;  ///< best first
  bool have_fallback = false;
  double fallback_excess = 0.0;
  Start fallback;
  bool have_near = false;
  Start near_limit;  ///< the highest value within kNearShare past the bounds
  double cell = 0.0;
  double near_excess = 0.0;  ///< kNearShare (0 without a bound)

  static bool near(const Start& a, const Start& b, double cell) {
    if (std::abs(a.end - b.end) >= 1.5 * cell) return false;
    for (std::size_t k = 0; k < a.switch_times.size(); ++k)
      if (std::abs(a.switch_times[k] - b.switch_times[k]) >= 1.5 * cell) return false;
    return true;
  }

  void consider(sim::Level first, const std::vector<double>& tau, double end, double q_dot,
                double prefix_excess) {
    if (prefix_excess > 0.0) {
      if (prefix_excess <= near_excess && (!have_near || q_dot > near_limit.value)) {
        have_near = true;
        near_limit = Start{first, tau, end, "scan_near_limit", q_dot};
      }
      if (feasible.empty() && (!have_fallback || prefix_excess < fallback_excess)) {
        have_fallback = true;
        fallback_excess = prefix_excess;
        fallback = Start{first, tau, end, "scan", q_dot};
      }
      return;
    }
    if (static_cast<int>(feasible.size()) == kKept && q_dot <= feasible.back().value) return;
    const Start s{first, tau, end, "scan", q_dot};
    for (std::size_t i = 0; i < feasible.size(); ++i) {
      if (!near(feasible[i], s, cell)) continue;
      if (q_dot <= feasible[i].value) return;  // a better neighbour is kept already
      feasible.erase(feasible.begin() + static_cast<std::ptrdiff_t>(i));
      break;
    }
    const auto at = std::find_if(feasible.begin(), feasible.end(),
                                 [&](const Start& f) { return f.value < q_dot; });
    feasible.insert(at, s);
    if (static_cast<int>(feasible.size()) > kKept) feasible.pop_back();
  }
};

}  // namespace

sim::Level other(sim::Level level) {
  return level == sim::Level::upper ? sim::Level::lower : sim::Level::upper;
}

double horizon_of(const ocp::Problem& problem) {
  return problem.final_time_range ? problem.final_time_range->max : problem.final_time;
}

double earliest_end(const ocp::Problem& problem, double cell, bool rest) {
  if (problem.final_time_range) return problem.final_time_range->min;
  const bool may_rest =
      rest && problem.motor_velocity.min <= 0.0 && 0.0 <= problem.motor_velocity.max;
  return may_rest ? std::min(cell, problem.final_time) : problem.final_time;
}

std::vector<Start> scan_starts(const ocp::Problem& problem, const model::JointModel& model,
                               const std::vector<sim::Level>& levels, const ScanOptions& options,
                               const ocp::ProgressFn& progress) {
  const GridScan g(problem, model, options);
  const int n = g.cells(), step = g.coarse_step();
  // Past the deadline (problem.simulation.deadline) every simulation fails at once; the scan
  // stops and returns what it has checked.
  const sim::Deadline& deadline = problem.simulation.deadline;
  std::vector<Start> found;
  int arcs = 0;
  for (sim::Level first : levels) {
    Best best[3];
    for (Best& b : best) {
      b.cell = g.h();
      if (g.bounded()) b.near_excess = Best::kNearShare;
    }
    const Matrix a1 = g.arc(g.initial_state(), first, n);
    if (a1.size() == 0) continue;
    std::vector<double> run1(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k)
      run1[static_cast<std::size_t>(k)] = std::max(k ? run1[k - 1] : -1e300, g.excess(a1, k));
    // Hitting: a command ends at its hit, so switches after it are none.
    const int hit1 = g.hit_index(a1, 1);
    for (int k = 1; k <= n; ++k)
      if (g.judged_at(0, k, hit1))
        best[0].consider(first, {}, k * g.h(), g.objective(a1, k),
                         run1[static_cast<std::size_t>(k)]);
    for (int i = 1; i < std::min(n, hit1) && !deadline.passed(); ++i) {
      if (progress) {
        ocp::Progress p;
        p.stage = "switching-time global phase: scanning the grid";
        p.evaluations = arcs;
        p.remaining_s = deadline.remaining_s();
        progress(p);
      }
      const Matrix a2 = g.arc(a1.row(i).transpose(), other(first), n - i);
      ++arcs;
      if (a2.size() == 0) continue;
      double run = run1[static_cast<std::size_t>(i)];
      std::vector<double> run2(static_cast<std::size_t>(n - i) + 1, run);
      const int hit2 = g.hit_index(a2, 1);
      for (int k = 1; k <= n - i; ++k) {
        run = std::max(run, g.excess(a2, k));
        run2[static_cast<std::size_t>(k)] = run;
        if (g.judged_at(i, k, hit2))
          best[1].consider(first, {i * g.h()}, (i + k) * g.h(), g.objective(a2, k), run);
      }
      if (i % step != 0) continue;
      for (int j = i + step; j < std::min(n, i + hit2) && !deadline.passed(); j += step) {
        const Matrix a3 = g.arc(a2.row(j - i).transpose(), first, n - j);
        ++arcs;
        if (a3.size() == 0) continue;
        double run3 = run2[static_cast<std::size_t>(j - i)];
        const int hit3 = g.hit_index(a3, 1);
        for (int k = 1; k <= n - j; ++k) {
          run3 = std::max(run3, g.excess(a3, k));
          if (g.judged_at(j, k, hit3))
            best[2].consider(first, {i * g.h(), j * g.h()}, (j + k) * g.h(), g.objective(a3, k),
                             run3);
        }
      }
    }
    // The grid's judgement checked exactly (peaks located, evaluate_switching): the best three
    // that keep the limit per count, each a start (the torque clip makes the landscape rough:
    // on two torque-limited joints of the cross-check the best grid point's basin was 2-4 %
    // below another's), else the grid's least violating command.
    constexpr int kVerifiedKept = 3;
    for (const Best& b : best) {
      int kept = 0;
      for (const Start& s : b.feasible) {
        if (kept == kVerifiedKept || deadline.passed()) break;
        // A hit is checked over the whole horizon: the grid places it only to a cell.
        const SwitchingEvaluation e = evaluate_switching(
            model, s.switch_times, s.first, problem.motor_velocity.min, problem.motor_velocity.max,
            g.hitting() ? horizon_of(problem) : s.end, g.options(), false, nullptr,
            problem.objective);
        if (!e.ok || (g.hitting() && !e.hit)) continue;
        double worst = -std::numeric_limits<double>::infinity();
        for (const ArcPeak& pk : e.peaks) worst = std::max(worst, pk.abs_phi - g.phi_max());
        if (const auto& range = model.params().link.range)
          for (std::size_t k = 0; k < e.q_high.size(); ++k)
            worst =
                std::max({worst, e.q_high[k].value - range->max, range->min - e.q_low[k].value});
        if (const auto& v = model.params().motor.velocity_limit)
          for (std::size_t k = 0; k < e.theta_dot_high.size(); ++k)
            worst =
                std::max({worst, e.theta_dot_high[k].value - *v, -*v - e.theta_dot_low[k].value});
        if (worst <= 0.0) {
          found.push_back(s);
          ++kept;
        }
      }
      if (kept == 0 && !b.feasible.empty()) found.push_back(b.feasible.front());
      if (kept == 0 && b.feasible.empty() && b.have_fallback) found.push_back(b.fallback);
      // The best command just past the limit, if it is worth more than every one inside: the
      // search moves it onto the limit.
      if (b.have_near && (b.feasible.empty() || b.near_limit.value > b.feasible.front().value))
        found.push_back(b.near_limit);
    }
  }
  return found;
}

std::optional<Start> linearized_pmp_start(const ocp::Problem& problem,
                                          const model::JointModel& model, double end) {
  const Vector u0 = rest_input(problem, model);
  const Vector x0 = model.initial_state();
  Matrix a(model.state_dim(), model.state_dim()), b(model.state_dim(), model.input_dim());
  model.jacobians(x0, u0, model.mode_at(x0, u0), a, b);
  // λ(t_f) = e_q̇ also for a throw: a start, not an answer (∇J of a throw is unknown before
  // its release, and is mostly along q̇).
  Vector c = Vector::Zero(model.state_dim());
  c[model.q_dot_index()] = 1.0;
  if (!a.allFinite() || !b.allFinite() || !(end > 0.0)) return std::nullopt;
  const pmp::SwitchingStructure s =
      pmp::analyze_switching(pmp::LinearCostates(a, b.leftCols(1), c, end));
  if (s.singular) return std::nullopt;
  return Start{s.first_level, s.switch_times, end, "linearized_pmp", 0.0};
}

Start half_period_start(const ocp::Problem& problem, const model::JointModel& model, int switches,
                        sim::Level first, double end) {
  const double half = std::numbers::pi / model.natural_frequency(problem.joint.spring.preset());
  if (!(end - switches * half > 0.0)) {
    Start s = even_spread_start(switches, first, end);
    s.source = "half_periods";
    return s;
  }
  Start s{first, {}, end, "half_periods", 0.0};
  for (int k = 0; k < switches; ++k) s.switch_times.push_back(end - (switches - k) * half);
  return s;
}

Start even_spread_start(int switches, sim::Level first, double end) {
  Start s{first, {}, end, "even_spread", 0.0};
  for (int k = 0; k < switches; ++k) s.switch_times.push_back(end * (k + 1) / (switches + 1));
  return s;
}

Start with_switch_count(const Start& start, int switches) {
  Start s = start;
  s.source = start.source +
             (switches > static_cast<int>(start.switch_times.size()) ? "+pulse" : "-switch");
  while (static_cast<int>(s.switch_times.size()) > switches) {
    s.switch_times.erase(s.switch_times.begin());
    s.first = other(s.first);
  }
  const int add = switches - static_cast<int>(s.switch_times.size());
  if (add <= 0) return s;
  // Pulses of a twentieth of the horizon (or within the first arc, if that is shorter): long
  // enough that the search feels them, short enough to leave the rest of the command as it was.
  const double room = s.switch_times.empty() ? s.end : s.switch_times.front();
  const double pulse = std::min(0.05 * s.end, 0.5 * room) / add;
  std::vector<double> tau;
  for (int k = 1; k <= add; ++k) tau.push_back(k * pulse);
  tau.insert(tau.end(), s.switch_times.begin(), s.switch_times.end());
  s.switch_times = std::move(tau);
  if (add % 2 == 1) s.first = other(s.first);
  return s;
}

Start with_switch_appended(const Start& start) {
  Start s = start;
  s.source = start.source + "+final_switch";
  const double room = s.end - (s.switch_times.empty() ? 0.0 : s.switch_times.back());
  s.switch_times.push_back(s.end - std::min(0.05 * s.end, 0.5 * room));
  return s;
}

}  // namespace vsaopt::sto
