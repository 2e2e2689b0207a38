#include "vsaopt/sto/switching_time.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <numbers>

#include "vsaopt/sto/sensitivity.hpp"

namespace vsaopt::sto {
namespace {

using model::Vector;

sim::Level first_level_for(int switches) {
  return switches % 2 == 1 ? sim::Level::lower : sim::Level::upper;  // the last arc pushes
}

/// Half periods of the linearized joint back from t_f (the resonant law of case A), or an even
/// spread where they would not fit.
std::vector<double> initial_guess(const ocp::Problem& p, const model::JointModel& m, int switches) {
  const double half = std::numbers::pi / m.natural_frequency(p.joint.spring.preset());
  std::vector<double> tau(static_cast<std::size_t>(switches));
  const bool fits = p.final_time - switches * half > 0.0;
  for (int k = 0; k < switches; ++k)
    tau[static_cast<std::size_t>(k)] =
        fits ? p.final_time - (switches - k) * half : p.final_time * (k + 1) / (switches + 1);
  return tau;
}

/// What the NLopt callbacks share: one evaluation cached per point, since objective and
/// constraints ask for the same x.
struct Context {
  const ocp::Problem* problem = nullptr;
  const model::JointModel* model = nullptr;
  sim::Level first = sim::Level::upper;
  bool gradients = true;
  double phi_max = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  std::vector<double> last_x;
  SwitchingEvaluation last;
  std::string failure;

  const SwitchingEvaluation& at(const std::vector<double>& x) {
    if (x != last_x || !last.ok) {
      std::vector<double> tau = x;
      if (!gradients) std::sort(tau.begin(), tau.end());  // Nelder–Mead may leave the order
      last = evaluate_switching(*model, tau, first, problem->motor_velocity.min,
                                problem->motor_velocity.max, problem->final_time,
                                problem->simulation, gradients);
      last_x = x;
      ++evaluations;
      if (!last.ok) failure = last.message;
    }
    return last;
  }
};

double objective_slsqp(unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Context*>(data);
  const SwitchingEvaluation& e = c.at(std::vector<double>(x, x + n));
  if (!e.ok) throw nlopt::forced_stop();
  if (grad)
    for (unsigned j = 0; j < n; ++j) grad[j] = e.gradient[j];
  return e.q_dot;
}

/// One constraint per arc: peak |φ| − φ_max ≤ 0.
void peak_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad,
                      void* data) {
  auto& c = *static_cast<Context*>(data);
  const SwitchingEvaluation& e = c.at(std::vector<double>(x, x + n));
  if (!e.ok) throw nlopt::forced_stop();
  for (unsigned i = 0; i < m; ++i) {
    result[i] = e.peaks[i].abs_phi - c.phi_max;
    if (grad)
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = e.peaks[i].gradient[j];
  }
}

/// τ_j − τ_{j+1} ≤ 0.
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
                          const StoOptions& o) {
  Context c;
  c.problem = &p;
  c.model = &m;
  c.first = first_level_for(switches);
  c.gradients = o.algorithm == Algorithm::slsqp;
  Vector u0 = Vector::Zero(m.input_dim());  // the deflection limit at the preset stiffness
  if (m.input_dim() > 1) u0[1] = p.joint.spring.preset();
  c.phi_max = m.deflection_limit(u0);
  std::vector<double> x = o.initial_switch_times.size() == static_cast<std::size_t>(switches)
                              ? o.initial_switch_times
                              : initial_guess(p, m, switches);
  ocp::Status status = ocp::Status::converged;
  std::string message;
  if (switches > 0) {
    nlopt::opt opt(c.gradients ? nlopt::LD_SLSQP : nlopt::LN_NELDERMEAD,
                   static_cast<unsigned>(switches));
    opt.set_lower_bounds(std::vector<double>(static_cast<std::size_t>(switches), 0.0));
    opt.set_upper_bounds(std::vector<double>(static_cast<std::size_t>(switches), p.final_time));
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
      if (switches > 1)
        opt.add_inequality_mconstraint(
            ordering_constraints, nullptr,
            std::vector<double>(static_cast<std::size_t>(switches) - 1, 0.0));
    } else {
      opt.set_min_objective(objective_nelder_mead, &c);
      opt.set_initial_step(0.05 * p.final_time);
    }
    double value = 0.0;
    try {
      status = status_of(opt.optimize(x, value));
    } catch (const nlopt::roundoff_limited&) {
      status = ocp::Status::converged;
      message = "NLopt stopped at its roundoff limit";
    } catch (const nlopt::forced_stop&) {
      status = ocp::Status::failed;
      message = "a simulation failed: " + c.failure;
    } catch (const std::exception& e) {
      status = ocp::Status::failed;
      message = std::string("NLopt: ") + e.what();
    }
    std::sort(x.begin(), x.end());
  }
  // The answer is re-simulated on its own (dense grid, exact peaks) so every method's numbers
  // come from the same evaluation.
  std::vector<double> inside;
  for (double t : x)
    if (t > 0.0 && t < p.final_time) inside.push_back(t);
  // Switches pushed onto 0 or t_f vanish; the first level flips for each one dropped at 0.
  const int dropped_at_start =
      static_cast<int>(std::count_if(x.begin(), x.end(), [](double t) { return t <= 0.0; }));
  sim::Level first = c.first;
  if (dropped_at_start % 2 == 1)
    first = first == sim::Level::upper ? sim::Level::lower : sim::Level::upper;
  const std::optional<double> s =
      m.input_dim() > 1 ? std::optional<double>(p.joint.spring.preset()) : std::nullopt;
  // Coinciding switch times cancel pairwise.
  std::vector<double> distinct;
  for (double t : inside) {
    if (!distinct.empty() && t - distinct.back() <= 1e-12) {
      distinct.pop_back();
    } else {
      distinct.push_back(t);
    }
  }
  ocp::Solution sol = ocp::evaluate(
      p, m,
      sim::bang_bang(distinct, first, p.motor_velocity.min, p.motor_velocity.max, p.final_time, s));
  sol.method = o.algorithm == Algorithm::slsqp ? "switching_time" : "nelder_mead";
  sol.switch_times = distinct;
  sol.first_level = first;
  sol.iterations = c.evaluations;
  if (sol.status == ocp::Status::failed) return sol;
  sol.status = status;
  if (!message.empty()) sol.message = message;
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

}  // namespace

ocp::Solution solve_switching_time(const ocp::Problem& problem, const StoOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const model::JointModel m = problem.model();
  ocp::Solution best;
  int total = 0;
  const int lo = options.switches.value_or(1), hi = options.switches.value_or(options.max_switches);
  for (int n = lo; n <= hi; ++n) {
    ocp::Solution s = solve_fixed(problem, m, n, options);
    total += s.iterations;
    if (n == lo || better(s, best)) best = std::move(s);
  }
  best.iterations = total;
  best.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return best;
}

}  // namespace vsaopt::sto
