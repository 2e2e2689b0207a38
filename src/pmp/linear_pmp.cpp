#include "vsaopt/pmp/linear_pmp.hpp"

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <chrono>
#include <cmath>

#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/pmp/linear_costates.hpp"
#include "vsaopt/sim/exact_propagator.hpp"

namespace vsaopt::pmp {
namespace {

/// Terminal gradient c = ∂h/∂x of the objective (eq. 6).
Vector objective_gradient(const model::JointModel& m) {
  Vector c = Vector::Zero(m.state_dim());
  c[m.layout().index("q_dot")] = 1.0;
  return c;
}

/// The zero of s in [a, b] (s(a), s(b) of opposite signs) to o.time_tolerance: safeguarded
/// Newton on the modal form (value and slope share their exponentials, so each step costs one
/// evaluation and convergence is quadratic), TOMS 748 on the matrix exponential otherwise.
double refine_root(const LinearCostates& costates, const PmpOptions& o, double a, double b,
                   double sa, double sb) {
  const double t_f = costates.final_time();
  if (costates.modal()) {
    const ModalSwitching& modal = *costates.modal();
    auto fun = [&](double t) {
      const auto [v, slope] = modal.value_and_slope(t_f - t);
      return std::make_pair(v, -slope);  // d/dt = −d/dτ
    };
    const double guess = a + (b - a) * sa / (sa - sb);  // secant through the bracket
    // 45 bits: relative 3e-14, below 1e-12 s for any t_f up to 30 s.
    boost::uintmax_t iterations = 50;
    const double root =
        boost::math::tools::newton_raphson_iterate(fun, guess, a, b, 45, iterations);
    if (iterations < 50) return root;
  }
  boost::uintmax_t iterations = 200;
  auto fun = [&](double x) { return costates.switching(x); };
  auto tol = [&](double lo, double hi) { return hi - lo <= o.time_tolerance; };
  const auto [lo, hi] = boost::math::tools::toms748_solve(fun, a, b, sa, sb, tol, iterations);
  return 0.5 * (lo + hi);
}

/// Every sign change of s between the grid points (t_k, s_k), ascending in t, refined with
/// TOMS 748. Grid values within `zero_band` of 0 count as zeros: at a tangential zero the
/// computed s can carry rounding of either sign, and a sign change made of rounding is not a
/// switch.
std::vector<double> find_switch_times(const LinearCostates& costates, const PmpOptions& o,
                                      const std::vector<double>& t, const std::vector<double>& s,
                                      double zero_band) {
  const double t_f = costates.final_time();
  std::vector<double> times;
  std::size_t last = s.size();  // index of the last grid point with s clearly ≠ 0
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (std::abs(s[k]) <= zero_band) continue;
    if (last < s.size() && (s[k] > 0.0) != (s[last] > 0.0)) {
      const double root = refine_root(costates, o, t[last], t[k], s[last], s[k]);
      if (root > 0.0 && root < t_f) times.push_back(root);
    }
    last = k;
  }
  return times;
}

/// (t_k, s_k) ascending in t: the modal grid (fine only where fast modes still matter), or a
/// uniform grid resolving the fastest mode everywhere.
void bracketing_grid(const LinearCostates& costates, const PmpOptions& o, std::vector<double>& t,
                     std::vector<double>& s) {
  const double t_f = costates.final_time();
  if (costates.modal()) {
    std::vector<double> values;
    const std::vector<double> tau =
        costates.modal()->bracketing_grid(t_f, o.phase_per_cell, o.min_cells, values);
    t.resize(tau.size());
    s.resize(tau.size());
    for (std::size_t k = 0; k < tau.size(); ++k) {  // τ = t_f − t ascending is t descending
      t[k] = t_f - tau[tau.size() - 1 - k];
      s[k] = values[tau.size() - 1 - k];
    }
    t.front() = 0.0;
    return;
  }
  const double wanted = std::ceil(t_f * costates.spectral_radius() / o.phase_per_cell);
  const int cells = static_cast<int>(
      std::clamp(wanted, static_cast<double>(o.min_cells), static_cast<double>(o.max_cells)));
  s = costates.sample_switching(cells);
  t.resize(s.size());
  for (int k = 0; k <= cells; ++k) t[static_cast<std::size_t>(k)] = t_f * k / cells;
}

}  // namespace

SwitchingStructure analyze_switching(const model::Dynamics& model, const Vector& c, double t_f,
                                     const PmpOptions& options) {
  const sim::ExactPropagator prop(model);
  return analyze_switching(LinearCostates(prop.A(), prop.B(), c, t_f), options);
}

SwitchingStructure analyze_switching(const LinearCostates& costates, const PmpOptions& options) {
  SwitchingStructure out;
  std::vector<double> t, s;
  bracketing_grid(costates, options, t, s);
  out.grid_cells = static_cast<int>(t.size()) - 1;
  double s_max = 0.0;
  for (double v : s) s_max = std::max(s_max, std::abs(v));
  const double scale =
      costates.modal() ? costates.modal()->weight_sum()
                       : costates.B().col(0).norm() * std::max(1.0, costates.lambda(0.0).norm());
  // s is analytic in t, so vanishing on any interval means vanishing everywhere: a singular arc
  // of a linear problem is all of [0, t_f] or nothing.
  if (!(s_max > 1e-14 * scale)) {
    out.singular = true;
    return out;
  }
  const double zero_band = 1e-13 * s_max;
  out.switch_times = find_switch_times(costates, options, t, s, zero_band);
  // The first arc's level: the sign of s at the first grid point where it is clearly not zero
  // (it lies before the first switch). Not at t = 0, where s may vanish, nor mid-arc: on a long
  // horizon of a damped joint s decays like e^(−ζω(t_f − t)) and underflows to 0 thousands of
  // periods before t_f, and a level read there flipped every arc (case D at 3000 periods:
  // q̇(t_f) = −876.3 rad/s with forward and adjoint agreeing; tests/test_pmp.cpp).
  out.first_level = sim::Level::lower;
  for (double v : s) {
    if (std::abs(v) <= zero_band) continue;
    out.first_level = v > 0.0 ? sim::Level::upper : sim::Level::lower;
    break;
  }
  return out;
}

std::string pmp_unsupported_reason(const ocp::Problem& problem) {
  const model::JointModel m = problem.model();
  if (!m.is_linear())
    return "the joint is nonlinear (QA, table or MACCEPA spring, torque limit, Coulomb "
           "friction, adjustable stiffness or gravity on the link); PMP here covers the linear "
           "cases A-D";
  if (m.input_dim() != 1) return "PMP here handles one bounded input";
  if (problem.final_time_range &&
      !(problem.motor_velocity.min <= 0.0 && problem.motor_velocity.max >= 0.0))
    return "a free final time is only covered when the command bounds contain 0 (then J* grows "
           "with t_f and the upper end is optimal)";
  if (problem.objective.kind != ocp::ObjectiveKind::link_velocity)
    return "PMP here maximizes q_dot(t_f) (eq. 4); hitting and throwing objectives end at an "
           "event or weigh the final angle";
  if (m.has_state_bounds())
    return "a joint range or motor velocity limit is a state constraint, which this PMP solver "
           "does not handle";
  if (problem.joint.deflection_limit.kind != model::DeflectionLimit::Kind::none)
    return "the deflection limit is a state constraint (Sec. 4), which this PMP solver does not "
           "handle";
  return {};
}

ocp::Solution solve_pmp(const ocp::Problem& problem, const PmpOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ocp::Solution sol;
  sol.method = "pmp";
  sol.final_time = problem.final_time;
  if (const std::string why = pmp_unsupported_reason(problem); !why.empty()) {
    sol.status = ocp::Status::failed;
    sol.message = why;
    return sol;
  }
  const model::JointModel m = problem.model();
  const double t_f = problem.final_time;
  const double u_min = problem.motor_velocity.min, u_max = problem.motor_velocity.max;
  const sim::ExactPropagator prop(m);
  const LinearCostates costates(prop.A(), prop.B(), objective_gradient(m), t_f);
  const SwitchingStructure structure = analyze_switching(costates, options);
  if (structure.singular) {
    sol.status = ocp::Status::singular;
    sol.message =
        "the switching function vanishes on all of [0, t_f]: q_dot(t_f) = 0 for "
        "every command (singular arc on [0, " +
        std::to_string(t_f) + "] s)";
    sol.objective = 0.0;
    return sol;
  }
  sol.switch_times = structure.switch_times;
  sol.first_level = structure.first_level;

  const auto control = sim::bang_bang(sol.switch_times, sol.first_level, u_min, u_max, t_f);
  if (options.dense_output) {
    ocp::Solution forward = ocp::evaluate(problem, m, control);
    forward.method = sol.method;
    forward.switch_times = sol.switch_times;
    forward.first_level = sol.first_level;
    sol = std::move(forward);
    if (sol.status == ocp::Status::time_limit)
      ocp::mark_time_limit(sol, ocp::solve_deadline(problem, problem.simulation.deadline),
                           "finding the switch times (they are exact; simulating them was cut)");
    if (sol.status != ocp::Status::converged) return sol;  // failed, or out of time
    const int samples = sol.trajectory.size();
    sol.costates = costates.sample_costates(samples - 1);
    sol.switching_function = sol.costates * prop.B().col(0);
  } else if (costates.modal()) {
    sol.objective = costates.modal()->terminal_response(control);
  } else {
    sim::SimOptions o = problem.simulation;
    o.samples = 2;
    const sim::SimResult r = sim::simulate(m, m.initial_state(), control, o);
    sol.objective = r.ok ? r.x_final[m.q_dot_index()] : std::nan("");
  }

  // Backward value: J* = Σ_arcs u_k ∫ s dt = ∫ max(u_max s, u_min s) dt.
  double j_adjoint = 0.0;
  for (int k = 0; k < control.segment_count(); ++k)
    j_adjoint +=
        control.value(k)[0] * costates.switching_integral(control.start(k), control.end(k));
  sol.objective_adjoint = j_adjoint;

  if (!std::isfinite(sol.objective) || !std::isfinite(j_adjoint)) {
    sol.status = ocp::Status::failed;
    sol.message = "the value is not finite (forward " + std::to_string(sol.objective) +
                  ", adjoint " + std::to_string(j_adjoint) + ")";
    return sol;
  }
  const double gap = std::abs(sol.objective - j_adjoint);
  if (gap > options.cross_check_tolerance * std::max(1.0, std::abs(sol.objective))) {
    sol.status = ocp::Status::failed;
    sol.message = "forward value " + std::to_string(sol.objective) + " and adjoint value " +
                  std::to_string(j_adjoint) + " disagree";
  } else {
    sol.status = ocp::Status::optimal;
  }
  sol.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return sol;
}

}  // namespace vsaopt::pmp
