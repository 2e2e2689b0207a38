#include "vsaopt/sto/switching_time.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <numbers>
#include <optional>

#include "vsaopt/sto/sensitivity.hpp"

namespace vsaopt::sto {
namespace {

using model::Vector;

sim::Level first_level_for(int switches) {
  return switches % 2 == 1 ? sim::Level::lower : sim::Level::upper;  // the last arc pushes
}

/// Switch times spread evenly over [0, t_f].
std::vector<double> even_spread(double t_f, int switches) {
  std::vector<double> tau(static_cast<std::size_t>(switches));
  for (int k = 0; k < switches; ++k)
    tau[static_cast<std::size_t>(k)] = t_f * (k + 1) / (switches + 1);
  return tau;
}

/// Half periods of the linearized joint back from t_f (the resonant law of case A), or an even
/// spread where they would not fit.
std::vector<double> initial_guess(const ocp::Problem& p, const model::JointModel& m, int switches) {
  const double half = std::numbers::pi / m.natural_frequency(p.joint.spring.preset());
  if (p.final_time - switches * half <= 0.0) return even_spread(p.final_time, switches);
  std::vector<double> tau(static_cast<std::size_t>(switches));
  for (int k = 0; k < switches; ++k)
    tau[static_cast<std::size_t>(k)] = p.final_time - (switches - k) * half;
  return tau;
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
  sim::SimOptions search;             ///< the problem's simulation options at the search tolerance
  std::optional<FirstArc> first_arc;  ///< stored as far as asked for, continued by evaluations
  int evaluations = 0;
  std::vector<double> last_x;
  SwitchingEvaluation last;
  std::string failure;
  // NLopt's SLSQP applies its x and f tolerances only between major iterations; at a vertex of
  // the deflection constraints it can keep proposing points 1e-14 s apart (measured: 7 of 12
  // evaluations of the QA throw). Two feasible evaluations within both tolerances end the search.
  const StoOptions* options = nullptr;  ///< its x, f and constraint tolerances
  bool stalled = false;
  std::vector<double> best_x;  ///< the best feasible evaluated point
  double best_q_dot = -std::numeric_limits<double>::infinity();

  bool feasible(const SwitchingEvaluation& e) const {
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
    if (!polish_enabled) return;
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
      const double t_f = final_time(x);
      for (double& t : tau) t = std::min(t, t_f);
      const SwitchingEvaluation before = std::move(last);
      last = evaluate_switching(*model, tau, first, problem->motor_velocity.min,
                                problem->motor_velocity.max, t_f, search, gradients,
                                first_arc ? &*first_arc : nullptr);  // extended as needed
      ++evaluations;
      if (!last.ok) failure = last.message;
      if (last.ok && gradients) note(x, before);
      last_x = x;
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
  if (!e.ok) return std::numeric_limits<double>::max();
  double peak = 0.0;
  for (const ArcPeak& p : e.peaks) peak = std::max(peak, p.abs_phi);
  const double penalty = peak > c.phi_max ? std::exp(peak - c.phi_max) : 0.0;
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
    case nlopt::MAXTIME_REACHED:
      return ocp::Status::max_iterations;
    default:
      return ocp::Status::failed;
  }
}

/// One optimization with a fixed number of switches.
ocp::Solution solve_fixed(const ocp::Problem& p, const model::JointModel& m, int switches,
                          const StoOptions& o, double start_final_time = 0.0) {
  Context c;
  c.problem = &p;
  c.model = &m;
  c.first = first_level_for(switches);
  c.gradients = o.algorithm == Algorithm::slsqp;
  c.switches = switches;
  c.free_final_time = p.final_time_range.has_value();
  c.search = p.simulation;
  c.search.rel_tol = std::max(p.simulation.rel_tol, o.search_rel_tol);
  const double horizon = c.free_final_time ? p.final_time_range->max : p.final_time;
  // Chosen once per solve, not by `auto` inside every evaluation's simulations (an eigen-
  // decomposition of the augmented Jacobian per arc); the augmented system has the joint's
  // spectrum.
  if (c.search.method == sim::Method::automatic && !m.is_linear())
    c.search.method = sim::fastest_adaptive_method(m, horizon);
  c.options = &o;
  c.first_arc =
      start_first_arc(m, c.first, p.motor_velocity.min, p.motor_velocity.max, horizon, c.search);
  Vector u0 = Vector::Zero(m.input_dim());  // the deflection limit at the preset stiffness
  if (m.input_dim() > 1) u0[1] = p.joint.spring.preset();
  c.phi_max = m.deflection_limit(u0);

  // Start: t_f mid-range if free; switch times from case A's law back from it.
  ocp::Problem start = p;
  if (c.free_final_time)
    start.final_time = start_final_time > 0.0
                           ? start_final_time
                           : 0.5 * (p.final_time_range->min + p.final_time_range->max);
  std::vector<double> x = o.initial_switch_times.size() == static_cast<std::size_t>(switches)
                              ? o.initial_switch_times
                              : initial_guess(start, m, switches);
  if (c.free_final_time) x.push_back(start.final_time);
  const auto dim = static_cast<unsigned>(x.size());
  ocp::Status status = ocp::Status::converged;
  std::string message;
  if (dim > 0) {
    nlopt::opt opt(c.gradients ? nlopt::LD_SLSQP : nlopt::LN_NELDERMEAD, dim);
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
    opt.set_maxtime(o.max_time_s);
    if (c.gradients) {
      opt.set_max_objective(objective_slsqp, &c);
      if (std::isfinite(c.phi_max))
        opt.add_inequality_mconstraint(
            peak_constraints, &c,
            std::vector<double>(static_cast<std::size_t>(switches) + 1, o.constraint_tolerance));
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
        if (c.on_active_limits) {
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
  const double t_f = c.final_time(x);
  std::vector<double> tau(x.begin(), x.begin() + switches);
  std::sort(tau.begin(), tau.end());
  // The answer is re-simulated on its own (dense grid, exact peaks) so every method's numbers
  // come from the same evaluation. Switches pushed onto 0 or t_f vanish (one dropped at 0 flips
  // the first level), and coinciding ones cancel pairwise.
  sim::Level first = c.first;
  std::vector<double> distinct;
  for (double t : tau) {
    if (t <= 0.0) {
      first = first == sim::Level::upper ? sim::Level::lower : sim::Level::upper;
    } else if (t < t_f) {
      if (!distinct.empty() && t - distinct.back() <= 1e-12) {
        distinct.pop_back();
      } else {
        distinct.push_back(t);
      }
    }
  }
  const std::optional<double> s =
      m.input_dim() > 1 ? std::optional<double>(p.joint.spring.preset()) : std::nullopt;
  ocp::Solution sol = ocp::evaluate(
      p, m, sim::bang_bang(distinct, first, p.motor_velocity.min, p.motor_velocity.max, t_f, s));
  sol.method = o.algorithm == Algorithm::slsqp ? "switching_time" : "nelder_mead";
  sol.switch_times = distinct;
  sol.first_level = first;
  sol.iterations = c.evaluations;
  if (sol.status == ocp::Status::failed) return sol;
  sol.status = status;
  if (!message.empty()) sol.message = message;
  const double v = std::max(std::abs(p.motor_velocity.min), std::abs(p.motor_velocity.max));
  if (sol.status == ocp::Status::converged && sol.objective < v)
    sol.message = "the best command with " + std::to_string(switches) +
                  " switches does not even reach the motor velocity within the deflection "
                  "limit (outside the joint's velocity window?)";
  if (sol.deflection_excess > 10 * o.constraint_tolerance) {
    sol.status = ocp::Status::infeasible;
    sol.message = "the best command found exceeds the deflection limit by " +
                  std::to_string(sol.deflection_excess) + " rad";
  }
  return sol;
}

bool better(const ocp::Solution& a, const ocp::Solution& b) {
  const auto usable = [](const ocp::Solution& s) {
    return s.status == ocp::Status::converged || s.status == ocp::Status::max_iterations;
  };
  if (usable(a) != usable(b)) return usable(a);
  return a.objective > b.objective;
}

/// Fewer distinct switches than `switches`, or two closer than the search resolves (a pulse of
/// 1e-7 s does nothing).
bool collapsed(const ocp::Solution& s, int switches, const StoOptions& o) {
  if (s.switch_times.size() < static_cast<std::size_t>(switches)) return true;
  for (std::size_t k = 0; k + 1 < s.switch_times.size(); ++k)
    if (s.switch_times[k + 1] - s.switch_times[k] < 1e3 * o.x_tolerance) return true;
  return false;
}

/// With t_f free, a local method started anywhere can settle on a poor arrangement (no back-swing
/// and an early release is a KKT point). So first solve at fixed t_f on a coarse grid over the
/// range, then free t_f from the best of those.
ocp::Solution solve_with_free_final_time(const ocp::Problem& p, const model::JointModel& m,
                                         int switches, const StoOptions& o, int& evaluations) {
  constexpr int kGrid = 5;
  ocp::Problem fixed = p;
  fixed.final_time_range.reset();
  // These solves only rank starts for the free one: loose tolerances and answers checked at the
  // search tolerance on two samples. At rtol 1e-6 a throw is within 2e-7 of its optimum and its
  // deflection ~2e-8 rad off (theory.md §7), far below what separates two starts; the 5 × 25
  // grid of Fig. 7 is the same to 4e-9 as with 1e-8, at 60 % of the time (performance.md).
  constexpr double kRankingRelTol = 1e-6;
  fixed.simulation.samples = 2;
  fixed.simulation.rel_tol = std::max(p.simulation.rel_tol, kRankingRelTol);
  StoOptions coarse = o;
  coarse.x_tolerance = std::max(o.x_tolerance, 1e-6);
  coarse.f_tolerance = std::max(o.f_tolerance, 1e-9);
  coarse.search_rel_tol = std::max(o.search_rel_tol, kRankingRelTol);
  ocp::Solution best;
  for (int i = 0; i < kGrid; ++i) {
    fixed.final_time = p.final_time_range->min +
                       (p.final_time_range->max - p.final_time_range->min) * (i + 0.5) / kGrid;
    ocp::Solution s = solve_fixed(fixed, m, switches, coarse);
    evaluations += s.iterations;
    if (i == 0 || better(s, best)) best = std::move(s);
  }
  if (best.switch_times.size() != static_cast<std::size_t>(switches)) return best;
  StoOptions from_best = o;
  from_best.initial_switch_times = best.switch_times;
  ocp::Problem start = p;
  start.final_time_range = model::Range{p.final_time_range->min, p.final_time_range->max};
  ocp::Solution s = solve_fixed(start, m, switches, from_best, best.final_time);
  evaluations += s.iterations;
  return better(s, best) ? s : best;
}

}  // namespace

ocp::Solution solve_switching_time(const ocp::Problem& problem, const StoOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const model::JointModel m = problem.model();
  ocp::Solution best;
  int total = 0;
  const int lo = options.switches.value_or(1), hi = options.switches.value_or(options.max_switches);
  for (int n = lo; n <= hi; ++n) {
    ocp::Solution s;
    if (problem.final_time_range) {
      s = solve_with_free_final_time(problem, m, n, options, total);
    } else {
      s = solve_fixed(problem, m, n, options);
      total += s.iterations;
      // A search that ended with fewer switches than it was given (a pair merged, or one pushed
      // onto 0 or t_f) sits on a corner of the ordering constraints, a poor KKT point the
      // resonant start can lead into (case G, 3 switches: 3.42 instead of 4.00 rad/s). The
      // evenly spread start covers the horizon instead; the better answer stands.
      if (collapsed(s, n, options) && options.initial_switch_times.empty()) {
        StoOptions spread = options;
        spread.initial_switch_times = even_spread(problem.final_time, n);
        ocp::Solution again = solve_fixed(problem, m, n, spread);
        total += again.iterations;
        if (better(again, s)) s = std::move(again);
      }
    }
    if (n == lo || better(s, best)) best = std::move(s);
  }
  best.iterations = total;
  best.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return best;
}

}  // namespace vsaopt::sto
