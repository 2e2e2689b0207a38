#include "local_search.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlopt.hpp>
#include <optional>

#include "vsaopt/sto/sensitivity.hpp"

namespace vsaopt::sto {
namespace {

using model::Vector;

/// How many state-bound constraints per arc: a hit's approach (1), a joint range (2), a PD
/// motor's velocity limit (2).
int state_bounds_per_arc(const model::JointModel& m, bool hitting) {
  return (hitting ? 1 : 0) + (m.params().link.range ? 2 : 0) + (m.bounds_motor_velocity() ? 2 : 0);
}

/// The state-bound constraints at an evaluation, each c ≤ 0, one row of `jac` each (∂c/∂τ_j in
/// the first columns, ∂c/∂t_f in the last, which a free release uses): for
/// a hit, every arc's approach a hair short of the position (a + clearance) [rad]; for a joint
/// range, every arc's q_high − max and min − q_low [rad]; for a PD motor's velocity limit v,
/// every arc's θ̇_high/v − 1 and −1 − θ̇_low/v (relative).
void state_bound_constraints(const SwitchingEvaluation& e, const model::JointModel& m, bool hitting,
                             double hit_clearance, Vector& c, model::Matrix& jac) {
  const auto& range = m.params().link.range;
  const auto arcs = static_cast<Eigen::Index>(e.peaks.size());
  const Eigen::Index rows = arcs * state_bounds_per_arc(m, hitting);
  const auto cols = static_cast<Eigen::Index>(e.gradient.size());
  c.resize(rows);
  jac.setZero(rows, cols + 1);
  Eigen::Index r = 0;
  auto add = [&](double value, const ArcExtreme& extreme, double sign) {
    c[r] = value;
    if (extreme.gradient.size() == cols)
      jac.row(r).head(cols) = sign * extreme.gradient.transpose();
    jac(r, cols) = sign * extreme.d_final_time;
    ++r;
  };
  if (hitting)
    for (const ArcExtreme& a : e.approach) add(a.value + hit_clearance, a, 1.0);
  if (range)
    for (std::size_t k = 0; k < e.q_high.size(); ++k) {
      add(e.q_high[k].value - range->max, e.q_high[k], 1.0);
      add(range->min - e.q_low[k].value, e.q_low[k], -1.0);
    }
  if (m.bounds_motor_velocity()) {
    // Relative to the limit, so that one tolerance (and the KKT's "active") serves every row.
    const double v = *m.params().motor.velocity_limit;
    for (std::size_t k = 0; k < e.theta_dot_high.size(); ++k) {
      add(e.theta_dot_high[k].value / v - 1.0, e.theta_dot_high[k], 1.0 / v);
      add(-1.0 - e.theta_dot_low[k].value / v, e.theta_dot_low[k], -1.0 / v);
    }
  }
}

/// What the NLopt callbacks share: one evaluation cached per point, since objective and
/// constraints ask for the same x.
struct Context {
  const ocp::Problem* problem = nullptr;
  const model::JointModel* model = nullptr;
  sim::Level first = sim::Level::upper;
  bool gradients = true;
  int switches = 0;
  bool free_final_time = false;  // x = [τ_1 … τ_N, t_f]
  double phi_max = std::numeric_limits<double>::infinity();
  // Hitting (ocp::ends_at_hit): the motion ends at the hit, which must come by `hit_horizon` (the
  // hit-time constraint); evaluations simulate on to `hit_cap` so that the constraint is smooth
  // where a hit moves past the horizon. `hit_scale` (ω |position − q(0)|, rad/s) turns a late
  // hit into the excess by which candidates are ranked (rad, as the deflection limit's).
  bool hitting = false;
  double hit_horizon = 0.0, hit_cap = 0.0, hit_scale = 1.0, hit_clearance = 0.0;
  int state_bounds = 0;    ///< of state_bound_constraints: a hit's approaches, range, velocity
  sim::SimOptions search;  ///< the problem's simulation options at the search tolerance
  std::optional<FirstArc> first_arc;  ///< stored as far as asked for, continued by evaluations
  int evaluations = 0;
  std::vector<double> last_x;
  SwitchingEvaluation last;
  std::string failure;
  bool timed_out = false;  ///< an evaluation stopped at the deadline: the search ends
  // The best point evaluated so far by the global phase's ranking (within the constraint
  // tolerance first, then the higher q̇; else the smaller excess): what a search stopped by its
  // deadline returns, without another simulation.
  std::vector<double> seen_x;
  double seen_q_dot = -std::numeric_limits<double>::infinity();
  double seen_excess = std::numeric_limits<double>::infinity();
  double seen_end = 0.0;
  // NLopt's SLSQP applies its x and f tolerances only between major iterations; at a vertex of
  // the deflection constraints it can keep proposing points 1e-14 s apart (measured: 7 of 12
  // evaluations of the QA throw). Two feasible evaluations within both tolerances end the search.
  const StoOptions* options = nullptr;  ///< its x, f and constraint tolerances
  bool stalled = false;
  std::vector<double> best_x;  ///< the best feasible evaluated point
  double best_q_dot = -std::numeric_limits<double>::infinity();

  double excess_of(const SwitchingEvaluation& e) const {
    double worst = -std::numeric_limits<double>::infinity();
    for (const ArcPeak& p : e.peaks) worst = std::max(worst, p.abs_phi - phi_max);
    if (hitting) worst = std::max(worst, hit_scale * (e.hit_time - hit_horizon));
    if (state_bounds > 0) {
      Vector values;
      model::Matrix unused;
      state_bound_constraints(e, *model, hitting, hit_clearance, values, unused);
      worst = std::max(worst, values.maxCoeff());
    }
    return worst;
  }
  /// Where the command at x ends: t_f, or its hit (the latest evaluation at x).
  double end_of(const SwitchingEvaluation& e, const std::vector<double>& x) const {
    return hitting ? std::min(e.hit_time, hit_cap) : final_time(x);
  }
  void remember(const std::vector<double>& x, const SwitchingEvaluation& e) {
    const double excess = excess_of(e);
    const double tol = options->constraint_tolerance;
    const bool inside = excess <= tol, was_inside = seen_excess <= tol;
    const bool wins = seen_x.empty() || (inside && !was_inside) ||
                      (inside && was_inside && e.q_dot > seen_q_dot) ||
                      (!inside && !was_inside && excess < seen_excess);
    if (!wins) return;
    seen_x = x;
    seen_q_dot = e.q_dot;
    seen_excess = excess;
    seen_end = end_of(e, x);
  }
  /// The command at x, ending at t_f: switches pushed onto 0 or t_f vanish (one dropped at 0
  /// flips the first level), coinciding ones cancel pairwise. Value and excess are left for the
  /// caller.
  Candidate candidate_at(const std::vector<double>& x, double t_f, ocp::Status status,
                         const std::string& message) const {
    std::vector<double> tau(x.begin(), x.begin() + switches);
    std::sort(tau.begin(), tau.end());
    Candidate out;
    out.first = first;
    // Arcs shorter than rounding (1e-12 s) are none: a switch within it of 0 flips the first
    // level (one 5.5e-14 s in was left on the QA throw, and its gradient against the bound at 0
    // made the KKT residual 0.5), of the end vanishes, a pair cancels. (Not the search's
    // x_tolerance, 1e-10: dropping the 7e-11 s last arcs a torque-limited joint's search left
    // lost its best command in the cross-check, case 56: 15.6 instead of 22.2 rad/s; why is not
    // understood.)
    constexpr double resolution = 1e-12;
    for (double t : tau) {
      if (t <= resolution) {
        out.first = other(out.first);
      } else if (t < t_f - resolution) {
        if (!out.switch_times.empty() && t - out.switch_times.back() <= resolution) {
          out.switch_times.pop_back();
        } else {
          out.switch_times.push_back(t);
        }
      }
    }
    out.end = t_f;
    out.status = status;
    out.message = message;
    out.evaluations = evaluations;
    return out;
  }
  /// A search stopped by its deadline: the best point seen, with its own evaluation's numbers
  /// (value −∞ if nothing was evaluated in time).
  Candidate seen_candidate(const std::string& message) const {
    if (seen_x.empty()) {
      Candidate none;
      none.first = first;
      none.status = ocp::Status::time_limit;
      none.message = message;
      none.evaluations = evaluations;
      none.excess = std::numeric_limits<double>::infinity();  // nothing to rank
      return none;
    }
    Candidate out = candidate_at(seen_x, seen_end, ocp::Status::time_limit, message);
    out.value = seen_q_dot;
    out.excess = seen_excess;
    return out;
  }

  /// Tells the caller how the search is going (the receiver throttles).
  void report() const {
    if (!options->run.progress) return;
    ocp::Progress p;
    p.evaluations = evaluations;
    if (!seen_x.empty()) {
      p.best = seen_q_dot;
      p.best_feasible = seen_excess <= options->constraint_tolerance;
    }
    p.remaining_s = search.deadline.remaining_s();
    options->run.progress(p);
  }

  bool feasible(const SwitchingEvaluation& e) const {
    if (hitting && !(e.hit && e.hit_time <= hit_horizon + options->x_tolerance)) return false;
    if (state_bounds > 0) {
      Vector values;
      model::Matrix unused;
      state_bound_constraints(e, *model, hitting, hit_clearance, values, unused);
      if (values.maxCoeff() > options->constraint_tolerance) return false;
    }
    return std::all_of(e.peaks.begin(), e.peaks.end(), [&](const ArcPeak& p) {
      return p.abs_phi - phi_max <= options->constraint_tolerance;
    });
  }
  /// Bookkeeping after the evaluation `last` at x; `before` is the evaluation before it.
  void note(const std::vector<double>& x, const SwitchingEvaluation& before) {
    const bool ok = feasible(last);
    const bool was_feasible = before.ok && feasible(before);
    if (ok && last.q_dot > best_q_dot) {
      best_q_dot = last.q_dot;
      best_x = x;
    }
    if (ok && was_feasible && last_x.size() == x.size() &&
        std::abs(last.q_dot - before.q_dot) <= options->f_tolerance * std::abs(last.q_dot)) {
      bool close = true;
      for (std::size_t i = 0; i < x.size(); ++i)
        close = close && std::abs(x[i] - last_x[i]) <= options->x_tolerance;
      stalled = close;
    }
    check_active_limits(x);
  }

  // SLSQP reaches the optimum of the QA throw by line searches along the limit it rides (8
  // evaluations at the benchmark throw, 3 of them past the limit and back). Where the limits
  // within kNearlyActive of φ_max absorb the whole gradient — ∇q̇ = Σ μ_i ∇peak_i, μ ≥ 0, the
  // first-order optimality of those limits being active — and no bound or ordering constraint is
  // near, the optimum is where they are exactly active: one Newton step onto them (polish()).
  // From 7e-6 rad (the benchmark throw's third evaluation, a 9e-6 s step) it lands 2e-11 rad
  // inside: within the constraint tolerance, 4 evaluations instead of 5 with a 1e-6 radius.
  static constexpr double kNearlyActive = 1e-5;   // rad
  static constexpr double kLongestPolish = 1e-5;  // s, or the linearization is not trusted
  std::vector<double> lower, upper;               // the variables' bounds
  bool on_active_limits = false;
  std::vector<double> active_x, active_step;

  bool polish_enabled = true;

  void check_active_limits(const std::vector<double>& x) {
    // The Newton step keeps only the deflection limits: not for a hit's constraints.
    if (!polish_enabled || hitting) return;
    const int dim = static_cast<int>(x.size());
    const double clear = 1e3 * options->x_tolerance;
    for (int i = 0; i < dim; ++i)
      if (x[i] - lower[i] < clear || upper[i] - x[i] < clear) return;
    for (int i = 0; i + 1 < dim; ++i)
      if (x[i + 1] - x[i] < clear) return;
    // Either side of the limits: SLSQP can also crawl towards them from outside (QA throw with
    // 3 switches: 22 line-search evaluations 4e-8 rad outside before this).
    std::vector<int> active;
    for (std::size_t i = 0; i < last.peaks.size(); ++i) {
      const double c = last.peaks[i].abs_phi - phi_max;
      if (c > kNearlyActive) return;
      if (c >= -kNearlyActive) active.push_back(static_cast<int>(i));
    }
    if (active.empty() || static_cast<int>(active.size()) > dim) return;
    const auto rows = static_cast<Eigen::Index>(active.size());
    model::Matrix jac(rows, dim);
    Vector violation(rows), gradient(dim);
    for (Eigen::Index r = 0; r < rows; ++r) {
      const ArcPeak& peak = last.peaks[static_cast<std::size_t>(active[r])];
      jac.row(r).head(switches) = peak.gradient.transpose();
      if (free_final_time) jac(r, switches) = peak.d_final_time;
      violation[r] = peak.abs_phi - phi_max;
    }
    gradient.head(switches) = last.gradient;
    if (free_final_time) gradient[switches] = last.d_final_time;
    const auto qr = jac.transpose().colPivHouseholderQr();
    if (qr.rank() < rows) return;
    const Vector mu = qr.solve(gradient);
    if ((mu.array() < 0.0).any()) return;
    if ((gradient - jac.transpose() * mu).norm() > 1e-9 * gradient.norm()) return;
    const Vector step = jac.transpose() * (jac * jac.transpose()).ldlt().solve(-violation);
    if (step.cwiseAbs().maxCoeff() > kLongestPolish) return;
    on_active_limits = true;
    active_x = x;
    active_step.assign(step.data(), step.data() + dim);
  }

  /// Newton steps onto the active limits (one is enough from 1e-6 rad; up to three): the point on
  /// them, or the best evaluated point if that is higher (feasible within the tolerance) — or
  /// nothing when the steps do not land, and SLSQP finishes the search.
  std::optional<std::vector<double>> polish() {
    for (int k = 0; k < 3 && on_active_limits; ++k) {
      std::vector<double> x = active_x;
      for (std::size_t i = 0; i < x.size(); ++i)
        x[i] = std::clamp(x[i] + active_step[i], lower[i], upper[i]);
      on_active_limits = false;
      const SwitchingEvaluation& e = at(x);  // sets on_active_limits again if still off the limits
      if (!e.ok) break;
      const bool on_limits = std::all_of(e.peaks.begin(), e.peaks.end(), [&](const ArcPeak& p) {
        const double c = p.abs_phi - phi_max;
        const double tol = options->constraint_tolerance;
        return c <= tol && (c >= -tol || c < -kNearlyActive);
      });
      // On the limits; an earlier point inside the constraint tolerance may still be higher.
      if (on_limits) return e.q_dot >= best_q_dot ? x : best_x;
    }
    return std::nullopt;
  }

  double final_time(const std::vector<double>& x) const {
    return free_final_time ? x[static_cast<std::size_t>(switches)] : problem->final_time;
  }

  const SwitchingEvaluation& at(const std::vector<double>& x) {
    if (x != last_x || !last.ok) {
      std::vector<double> tau(x.begin(), x.begin() + switches);
      if (!gradients) std::sort(tau.begin(), tau.end());  // Nelder–Mead may leave the order
      const double t_f = hitting ? hit_cap : final_time(x);
      for (double& t : tau) t = std::min(t, t_f);
      const SwitchingEvaluation before = std::move(last);
      last = evaluate_switching(*model, tau, first, problem->motor_velocity.min,
                                problem->motor_velocity.max, t_f, search, gradients,
                                first_arc ? &*first_arc : nullptr,  // extended as needed
                                problem->objective);
      ++evaluations;
      if (!last.ok) failure = last.message;
      timed_out = timed_out || last.timed_out;
      if (last.ok) remember(x, last);
      if (last.ok && gradients) note(x, before);
      last_x = x;
      report();
    }
    return last;
  }
};

double objective_slsqp(unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  const SwitchingEvaluation& e = c.at(std::vector<double>(x, x + n));
  if (!e.ok || c.stalled || c.on_active_limits) throw nlopt::forced_stop();
  if (grad) {
    for (int j = 0; j < c.switches; ++j) grad[j] = e.gradient[j];
    if (c.free_final_time) grad[c.switches] = e.d_final_time;
  }
  return e.q_dot;
}

/// One constraint per arc: peak |φ| − φ_max ≤ 0.
void peak_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                      void* data) {
  auto& c = *static_cast<Context*>(data);
  const SwitchingEvaluation& e = c.at(std::vector<double>(x, x + n));
  if (!e.ok || c.stalled || c.on_active_limits) throw nlopt::forced_stop();
  for (unsigned i = 0; i < m; ++i) {
    result[i] = e.peaks[i].abs_phi - c.phi_max;
    if (grad) {
      for (int j = 0; j < c.switches; ++j)
        grad[i * n + static_cast<unsigned>(j)] = e.peaks[i].gradient[j];
      if (c.free_final_time)
        grad[i * n + static_cast<unsigned>(c.switches)] = e.peaks[i].d_final_time;
    }
  }
}

/// The state-bound constraints (state_bound_constraints): a hit's approaches, a joint range, a
/// PD motor's velocity limit.
void state_bound_constraint(unsigned m, double* result, unsigned n, const double* x, double* grad,
                            void* data) {
  auto& c = *static_cast<Context*>(data);
  const SwitchingEvaluation& e = c.at(std::vector<double>(x, x + n));
  if (!e.ok || c.stalled || c.on_active_limits) throw nlopt::forced_stop();
  Vector values;
  model::Matrix jac;
  state_bound_constraints(e, *c.model, c.hitting, c.hit_clearance, values, jac);
  for (unsigned i = 0; i < m; ++i) {
    result[i] = values[i];
    if (grad) {
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = 0.0;
      for (int j = 0; j < c.switches; ++j) grad[i * n + static_cast<unsigned>(j)] = jac(i, j);
      if (c.free_final_time) grad[i * n + static_cast<unsigned>(c.switches)] = jac(i, c.switches);
    }
  }
}

/// Hitting: t_h − horizon ≤ 0, the hit by the horizon.
void hit_time_constraint(unsigned m, double* result, unsigned n, const double* x, double* grad,
                         void* data) {
  auto& c = *static_cast<Context*>(data);
  const SwitchingEvaluation& e = c.at(std::vector<double>(x, x + n));
  if (!e.ok || c.stalled || c.on_active_limits) throw nlopt::forced_stop();
  (void)m;
  result[0] = e.hit_time - c.hit_horizon;
  if (grad)
    for (int j = 0; j < c.switches; ++j) grad[j] = e.hit_time_gradient[j];
}

/// τ_j − τ_{j+1} ≤ 0 (and τ_N − t_f ≤ 0 when t_f is a variable: the same form).
void ordering_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                          void*) {
  for (unsigned i = 0; i < m; ++i) {
    result[i] = x[i] - x[i + 1];
    if (grad) {
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = 0.0;
      grad[i * n + i] = 1.0;
      grad[i * n + i + 1] = -1.0;
    }
  }
}

/// Eq. (42)–(43): J = −q̇ + J_p, J_p = exp(|φ| − φ_max) where |φ| > φ_max, minimized.
double objective_nelder_mead(unsigned n, const double* x, double*, void* data) {
  auto& c = *static_cast<Context*>(data);
  const SwitchingEvaluation& e = c.at(std::vector<double>(x, x + n));
  if (c.timed_out) throw nlopt::forced_stop();
  if (!e.ok) return std::numeric_limits<double>::max();
  const double excess = c.excess_of(e);  // the deflection limit's (and a late hit's) [rad]
  const double penalty = excess > 0.0 ? std::exp(excess) : 0.0;
  return -e.q_dot + penalty;
}

ocp::Status status_of(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
    case nlopt::STOPVAL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED:
    case nlopt::ROUNDOFF_LIMITED:
      return ocp::Status::converged;
    case nlopt::MAXEVAL_REACHED:
      return ocp::Status::max_iterations;
    case nlopt::MAXTIME_REACHED:
      return ocp::Status::time_limit;
    default:
      return ocp::Status::failed;
  }
}

/// One optimization with a fixed number of switches.

/// The multipliers of the limits active at the evaluation `e` (within kActive of φ_max) and the
/// KKT residual ‖∇q̇ − Σ μ_i ∇peak_i‖∞ with μ ≥ 0 (an active set: the most negative multiplier
/// leaves until none is). With t_f a variable at one of its bounds, only a gradient pointing out
/// of the range counts towards the residual. The state-bound constraints (a hit's approaches, a
/// joint range, a motor velocity limit: values and ∂/∂τ rows) within kActive join the active
/// set, and the hit at the
/// horizon if `hit_time_active`; only the deflection limits' touches are returned (the
/// certificate's costate jumps; it does not check hits, and counts a range's contacts as
/// unchecked).
void kkt_at(const SwitchingEvaluation& e, double phi_max, bool free_final_time, int t_f_bound,
            const Vector& bound_values, const model::Matrix& bound_jac, bool hit_time_active,
            LocalResult& out) {
  constexpr double kActive = 1e-6;  // rad: the polish lands within 1e-9, SLSQP within ~1e-7
  const int n = static_cast<int>(e.gradient.size()) + (free_final_time ? 1 : 0);
  Vector g(n);
  g.head(e.gradient.size()) = e.gradient;
  if (free_final_time) g[n - 1] = e.d_final_time;
  // Columns of the active set: peaks by index i ≥ 0, state-bound constraints as −2 − i, the hit
  // time as −1.
  std::vector<int> active;
  for (std::size_t i = 0; i < e.peaks.size(); ++i)
    if (std::isfinite(phi_max) && e.peaks[i].abs_phi - phi_max >= -kActive)
      active.push_back(static_cast<int>(i));
  for (Eigen::Index i = 0; i < bound_values.size(); ++i)
    if (bound_values[i] >= -kActive) active.push_back(-2 - static_cast<int>(i));
  if (hit_time_active) active.push_back(-1);
  Vector mu;
  model::Matrix jac;
  for (;;) {
    jac.resize(n, static_cast<Eigen::Index>(active.size()));
    jac.setZero();
    for (std::size_t r = 0; r < active.size(); ++r) {
      const auto col = static_cast<Eigen::Index>(r);
      if (active[r] == -1) {
        jac.col(col).head(e.hit_time_gradient.size()) = e.hit_time_gradient;
      } else if (active[r] < -1) {
        const auto row = bound_jac.row(-2 - active[r]);
        const Eigen::Index switches = bound_jac.cols() - 1;  // the last column is ∂/∂t_f
        jac.col(col).head(switches) = row.head(switches).transpose();
        if (free_final_time) jac(n - 1, col) = row[switches];
      } else {
        const ArcPeak& pk = e.peaks[static_cast<std::size_t>(active[r])];
        jac.col(col).head(pk.gradient.size()) = pk.gradient;
        if (free_final_time) jac(n - 1, col) = pk.d_final_time;
      }
    }
    mu = active.empty() ? Vector() : Vector(jac.colPivHouseholderQr().solve(g));
    Eigen::Index worst = -1;
    if (mu.size() > 0 && mu.minCoeff(&worst) < 0.0) {
      active.erase(active.begin() + worst);
      continue;
    }
    break;
  }
  Vector r = active.empty() ? g : Vector(g - jac * mu);
  if (free_final_time && t_f_bound > 0) r[n - 1] = std::min(r[n - 1], 0.0);  // at its upper end
  if (free_final_time && t_f_bound < 0) r[n - 1] = std::max(r[n - 1], 0.0);  // at its lower end
  out.kkt_residual = n > 0 ? r.cwiseAbs().maxCoeff() : 0.0;
  out.active.clear();
  for (std::size_t r2 = 0; r2 < active.size(); ++r2)
    if (active[r2] >= 0)
      out.active.push_back(
          {e.peaks[static_cast<std::size_t>(active[r2])].t, mu[static_cast<Eigen::Index>(r2)]});
}

/// SLSQP's quadratic subproblem is a dense least-squares solve, O(n³) per iteration, that the
/// deadline cannot interrupt: 7 s per iteration at 1000 switches. Beyond this many variables the
/// gradient search is NLopt's CCSAQ (conservative convex separable approximations, inequality
/// constraints, O(n·m) per inner iteration), which returns to the evaluations often.
constexpr unsigned kLargestSlsqpDimension = 100;

nlopt::algorithm algorithm_for(bool gradients, unsigned dim) {
  if (!gradients) return nlopt::LN_NELDERMEAD;
  return dim <= kLargestSlsqpDimension ? nlopt::LD_SLSQP : nlopt::LD_CCSAQ;
}

/// One local search; `p` may have t_f free (then `start.end` is its first value).
Candidate search_once(const ocp::Problem& p, const model::JointModel& m, const Start& start,
                      const StoOptions& o) {
  const int switches = static_cast<int>(start.switch_times.size());
  Context c;
  c.problem = &p;
  c.model = &m;
  c.first = start.first;
  c.gradients = o.algorithm == Algorithm::slsqp;
  c.switches = switches;
  c.hitting = ocp::ends_at_hit(p.objective);
  // A hit ends the motion: t_f is no variable, the switches lie in [0, horizon].
  c.free_final_time = p.final_time_range.has_value() && !c.hitting;
  c.search = p.simulation;
  c.search.deadline = p.simulation.deadline.earlier(o.run.deadline);
  c.search.rel_tol = std::max(p.simulation.rel_tol, o.search_rel_tol);
  const double horizon = horizon_of(p);
  // Chosen once per solve, not by `auto` inside every evaluation's simulations (an eigen-
  // decomposition of the augmented Jacobian per arc); the augmented system has the joint's
  // spectrum.
  if (c.search.method == sim::Method::automatic && !m.is_linear())
    c.search.method = sim::fastest_adaptive_method(m, horizon);
  c.options = &o;
  if (c.hitting) {
    c.hit_horizon = horizon;
    c.hit_cap = kHitCap * horizon;
    c.hit_scale = hit_scale(p, m);
    c.hit_clearance = hit_clearance(p, m);
  }
  c.state_bounds = (switches + 1) * state_bounds_per_arc(m, c.hitting);
  c.first_arc = start_first_arc(m, c.first, p.motor_velocity.min, p.motor_velocity.max,
                                c.hitting ? c.hit_cap : horizon, c.search, p.objective);
  Vector u0 = Vector::Zero(m.input_dim());  // the deflection limit at the preset stiffness
  if (m.input_dim() > 1) u0[1] = p.joint.spring.preset();
  c.phi_max = m.deflection_limit(u0);

  std::vector<double> x = start.switch_times;
  if (c.free_final_time)
    x.push_back(std::clamp(start.end, p.final_time_range->min, p.final_time_range->max));
  for (std::size_t k = 0; k < start.switch_times.size(); ++k)
    x[k] = std::clamp(x[k], 0.0, c.final_time(x));
  const auto dim = static_cast<unsigned>(x.size());
  ocp::Status status = ocp::Status::converged;
  std::string message;
  if (dim > 0) {
    nlopt::opt opt(algorithm_for(c.gradients, dim), dim);
    std::vector<double> lower(dim, 0.0), upper(dim, p.final_time);
    if (c.free_final_time) {
      lower.back() = p.final_time_range->min;
      upper.back() = p.final_time_range->max;
    }
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    c.lower = lower;
    c.upper = upper;
    opt.set_xtol_abs(o.x_tolerance);
    opt.set_ftol_rel(o.f_tolerance);
    opt.set_maxeval(o.max_evaluations);
    // NLopt reads 0 as "no limit"; evaluations stop at the deadline themselves as well.
    if (!c.search.deadline.never())
      opt.set_maxtime(std::max(c.search.deadline.remaining_s(), 1e-6));
    if (c.gradients) {
      opt.set_max_objective(objective_slsqp, &c);
      if (std::isfinite(c.phi_max))
        opt.add_inequality_mconstraint(
            peak_constraints, &c,
            std::vector<double>(static_cast<std::size_t>(switches) + 1, o.constraint_tolerance));
      if (c.hitting) opt.add_inequality_mconstraint(hit_time_constraint, &c, {o.x_tolerance});
      if (c.state_bounds > 0)
        opt.add_inequality_mconstraint(
            state_bound_constraint, &c,
            std::vector<double>(static_cast<std::size_t>(c.state_bounds), o.constraint_tolerance));
      if (dim > 1)
        opt.add_inequality_mconstraint(ordering_constraints, nullptr,
                                       std::vector<double>(dim - 1, 0.0));
    } else {
      opt.set_min_objective(objective_nelder_mead, &c);
      opt.set_initial_step(0.05 * p.final_time);
    }
    double value = 0.0;
    int fresh_starts = 0;
    for (bool again = true; again;) {
      again = false;
      try {
        status = status_of(opt.optimize(x, value));
      } catch (const nlopt::roundoff_limited&) {
        status = ocp::Status::converged;
        message = "NLopt stopped at its roundoff limit";
      } catch (const nlopt::forced_stop&) {
        if (c.timed_out) {
          status = ocp::Status::time_limit;
        } else if (c.on_active_limits) {
          if (std::optional<std::vector<double>> polished = c.polish()) {
            x = std::move(*polished);
          } else {
            // The Newton step did not land on the limits: SLSQP finishes from the best point.
            c.polish_enabled = false;
            c.on_active_limits = false;
            x = c.best_x.empty() ? c.active_x : c.best_x;  // the step may start outside
            again = true;
          }
        } else if (c.stalled && !c.best_x.empty()) {
          x = c.best_x;
        } else {
          status = ocp::Status::failed;
          message = "a simulation failed: " + c.failure;
        }
      } catch (const std::runtime_error& e) {
        // NLOPT_FAILURE: SLSQP's QP subproblem failed (its constraints linearized inconsistent,
        // or its least-squares iterations ran out; NLopt words both "more than iter SQP
        // iterations"). Seen late in case E's 4-switch search, 2e-9 below its end: SLSQP
        // starts afresh (a new quasi-Newton matrix) from the best feasible point, twice at most.
        if (c.gradients && !c.best_x.empty() && fresh_starts < 2) {
          ++fresh_starts;
          x = c.best_x;
          again = true;
        } else {
          status = ocp::Status::failed;
          message = std::string("NLopt: ") + e.what();
        }
      } catch (const std::exception& e) {
        status = ocp::Status::failed;
        message = std::string("NLopt: ") + e.what();
      }
    }
  }
  // Out of time: the best point seen stands, as the search evaluated it.
  if (status == ocp::Status::time_limit || c.search.deadline.passed())
    return c.seen_candidate(message);
  Candidate out = c.candidate_at(x, c.hitting ? c.hit_cap : c.final_time(x), status, message);
  // Ranked by the search's own evaluation of the final point (at the search tolerance).
  const SwitchingEvaluation& e = evaluate_switching(
      m, out.switch_times, out.first, p.motor_velocity.min, p.motor_velocity.max, out.end, c.search,
      false, c.first_arc ? &*c.first_arc : nullptr, p.objective);
  ++c.evaluations;
  out.evaluations = c.evaluations;
  if (!e.ok && e.timed_out) return c.seen_candidate(message);
  if (!e.ok) {
    out.status = ocp::Status::failed;
    out.message = "a simulation failed: " + e.message;
    return out;
  }
  if (c.hitting) {
    // The command ends at its hit: the switches after it are no part of it.
    const Candidate all = out;
    out = c.candidate_at(x, c.end_of(e, x), status, message);
    out.evaluations = all.evaluations;
  }
  out.value = e.q_dot;
  out.excess = c.excess_of(e);
  return out;
}

/// The problem a start is searched in: t_f free in (0, t_f] for a start that rests first. (A hit
/// is searched by [0, horizon] as it is: an early one rests first in finish().)
ocp::Problem search_problem(const ocp::Problem& problem, const Start& start) {
  if (!rests(problem, start)) return problem;
  // A joint at rest stays at rest under u = 0, and the model does not depend on time: the best
  // command that ends at t ≤ t_f, delayed by t_f − t, is a command for t_f.
  ocp::Problem shorter = problem;
  shorter.final_time_range =
      model::Range{std::min(start.end, 1e-3 * problem.final_time), problem.final_time};
  return shorter;
}

}  // namespace

bool rests(const ocp::Problem& problem, const Start& start) {
  return !ocp::ends_at_hit(problem.objective) && !problem.final_time_range &&
         start.end < problem.final_time * (1.0 - 1e-12);
}

double hit_clearance(const ocp::Problem& problem, const model::JointModel& model) {
  return kHitClearance * ocp::hit_reach(problem.objective, model);
}

double hit_scale(const ocp::Problem& problem, const model::JointModel& model) {
  return hit_frequency(model, horizon_of(problem)) * ocp::hit_reach(problem.objective, model);
}

Candidate search_from(const ocp::Problem& problem, const model::JointModel& model,
                      const Start& start, const StoOptions& options) {
  Candidate c = search_once(search_problem(problem, start), model, start, options);
  c.rested = rests(problem, start);
  return c;
}

LocalResult finish(const ocp::Problem& problem, const model::JointModel& m, const Candidate& c,
                   const StoOptions& o) {
  LocalResult out;
  const ocp::Problem p =
      c.rested ? search_problem(problem, Start{c.first, {}, c.end, "", 0.0}) : problem;
  const bool hitting = ocp::ends_at_hit(problem.objective);
  const double horizon = horizon_of(problem);
  // A hit earlier than t_f (fixed) or than its range's lower end rests first: at rest under
  // u = 0 the joint stays at rest, so the delayed command hits as fast, and when it must.
  const double earliest_hit =
      problem.final_time_range ? problem.final_time_range->min : problem.final_time;
  double t_f = problem.final_time_range ? c.end : problem.final_time;
  double rest = problem.final_time_range ? 0.0 : std::max(0.0, t_f - c.end);
  if (hitting) {
    rest = std::max(0.0, earliest_hit - c.end);
    // A hit at the horizon within the hit-time constraint's tolerance ends at the horizon.
    t_f = c.end + rest <= horizon + 10.0 * o.x_tolerance ? std::min(c.end + rest, horizon)
                                                         : c.end + rest;
  }
  // An answer that ends at t_f (within the search's resolution) needs no rest.
  const bool delayed = rest > o.x_tolerance;
  // The frame the search ran in: a hit's evaluations simulate on to kHitCap × the horizon.
  const double end = hitting ? kHitCap * horizon : delayed ? c.end : t_f;
  // The multipliers and the KKT residual, from one evaluation with gradients (in the frame the
  // search ran in).
  if (o.algorithm == Algorithm::slsqp && c.status != ocp::Status::time_limit) {
    sim::SimOptions search = p.simulation;
    search.rel_tol = std::max(p.simulation.rel_tol, o.search_rel_tol);
    if (search.method == sim::Method::automatic && !m.is_linear())
      search.method = sim::fastest_adaptive_method(m, horizon_of(p));
    const SwitchingEvaluation e =
        evaluate_switching(m, c.switch_times, c.first, p.motor_velocity.min, p.motor_velocity.max,
                           end, search, true, nullptr, p.objective);
    if (e.ok) {
      const double phi_max = m.deflection_limit([&] {
        Vector u0 = Vector::Zero(m.input_dim());
        if (m.input_dim() > 1) u0[1] = p.joint.spring.preset();
        return u0;
      }());
      const bool free = p.final_time_range.has_value() && !hitting;
      int bound = 0;
      if (free && end >= p.final_time_range->max - o.x_tolerance) bound = 1;
      if (free && end <= p.final_time_range->min + o.x_tolerance) bound = -1;
      const bool hit_time_active = hitting && e.hit_time >= horizon - 10.0 * o.x_tolerance;
      Vector bound_values;
      model::Matrix bound_jac;
      state_bound_constraints(e, m, hitting, hitting ? hit_clearance(problem, m) : 0.0,
                              bound_values, bound_jac);
      kkt_at(e, phi_max, free, bound, bound_values, bound_jac, hit_time_active, out);
    }
  }
  std::vector<double> shifted = c.switch_times;
  if (delayed) {
    for (double& t : shifted) t += rest;
    for (pmp::LimitTouch& a : out.active) a.t += rest;
  }
  const std::optional<double> stiffness =
      m.input_dim() > 1 ? std::optional<double>(problem.joint.spring.preset()) : std::nullopt;
  // The answer is re-simulated on its own (dense grid, exact peaks) so every method's numbers
  // come from the same evaluation.
  ocp::Solution& sol = out.solution;
  sol = ocp::evaluate(
      problem, m,
      sim::bang_bang(shifted, c.first, problem.motor_velocity.min, problem.motor_velocity.max, t_f,
                     stiffness, delayed ? rest : 0.0));
  sol.method = o.algorithm == Algorithm::slsqp ? "switching_time" : "nelder_mead";
  sol.switch_times = std::move(shifted);
  sol.first_level = c.first;
  sol.rest_until = delayed ? rest : 0.0;
  sol.iterations = c.evaluations;
  if (sol.status == ocp::Status::failed) return out;
  const bool report_timed_out = sol.status == ocp::Status::time_limit;
  if (report_timed_out) {
    // Not even the report's simulation finished in time: the search's own numbers stand.
    sol.objective = c.value;
    sol.deflection_excess = c.excess;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "not re-simulated in time at the problem's tolerance: q_dot(t_f) and the "
                  "deflection excess are the search's own (rel_tol %.1e)",
                  std::max(p.simulation.rel_tol, o.search_rel_tol));
    sol.message = buf;
  }
  // A hit the re-simulation does not find (never, or much earlier than the search's) is what
  // that simulation says, not what the search thought.
  const bool hit_lost = hitting && !report_timed_out && sol.status == ocp::Status::infeasible;
  const std::string resimulated = sol.message;
  // Out of time for the report too: time_limit whatever the search said (and not certified).
  sol.status = report_timed_out                  ? ocp::Status::time_limit
               : hit_lost                        ? ocp::Status::infeasible
               : c.status == ocp::Status::failed ? ocp::Status::failed
                                                 : c.status;
  if (hit_lost) sol.message = "re-simulated at the problem's tolerance: " + resimulated;
  if (hitting && ocp::answered(sol.status) && sol.hit_time < t_f * (1.0 - ocp::kHitTimeTolerance)) {
    sol.status = ocp::Status::suboptimal;
    sol.message =
        "re-simulated at the problem's tolerance, the command reaches the position "
        "already at " +
        std::to_string(sol.hit_time) + " s, not at t_f";
  }
  if (!c.message.empty())
    sol.message = report_timed_out || hit_lost ? sol.message + "; " + c.message : c.message;
  if (sol.status != ocp::Status::time_limit &&
      sol.deflection_excess > 10 * o.constraint_tolerance) {
    sol.status = ocp::Status::infeasible;
    sol.message = "the best command found exceeds the deflection limit by " +
                  std::to_string(sol.deflection_excess) + " rad";
  }
  if (hitting && sol.status != ocp::Status::time_limit && ocp::answered(sol.status) &&
      c.end > horizon + 10.0 * o.x_tolerance) {
    sol.status = ocp::Status::infeasible;
    sol.message = "the best command found reaches the position only " +
                  std::to_string(c.end - horizon) + " s after the horizon";
  }
  return out;
}

bool usable_within(const Candidate& c, double tolerance) {
  return (c.status == ocp::Status::converged || c.status == ocp::Status::max_iterations ||
          c.status == ocp::Status::time_limit) &&
         std::isfinite(c.value) && c.excess <= tolerance;
}

bool better(const Candidate& a, const Candidate& b, double tolerance) {
  const auto usable = [&](const Candidate& c) { return usable_within(c, tolerance); };
  if (usable(a) != usable(b)) return usable(a);
  if (!usable(a))
    return a.status != ocp::Status::failed &&
           (b.status == ocp::Status::failed || a.excess < b.excess);
  // A tie in value (two starts on one optimum) goes to the one nearer inside the limit: a point
  // 6e-9 rad outside is worth 1e-9 more and would otherwise win.
  if (std::abs(a.value - b.value) <= 1e-9 * std::max(1.0, std::abs(b.value)))
    return std::max(a.excess, 0.0) < std::max(b.excess, 0.0);
  return a.value > b.value;
}

}  // namespace vsaopt::sto
