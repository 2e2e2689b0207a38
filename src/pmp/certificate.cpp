#include "vsaopt/pmp/certificate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vsaopt/pmp/costates_along.hpp"

namespace vsaopt::pmp {
namespace {

using model::Matrix;
using model::Vector;

/// Samples the costates are integrated on. Magnus steps are exact between kinks of a linear
/// model; across a kink (a torque limit engaging, Coulomb friction sticking) the step takes the
/// branch at its midpoint, first order in the step: on the torque-limited PD joint of issue 13
/// λ at 1001 samples was wrong in sign, at 20001 within 0.5 % of finite differences.
constexpr int kMinSamples = 1001;
constexpr int kMinSamplesWithKinks = 20001;
constexpr double kCostateRelTol = 1e-8;
/// |φ| within this share of φ_max counts as on the limit; the costates are not checked there.
constexpr double kNearLimit = 1e-3;
/// Near a joint range or motor velocity limit: within 2 % of the range's width or the limit.
/// Wider than kNearLimit because collocation keeps its points inside these bounds by the
/// back-off that makes the simulated motion keep them (a percent of the limit at most).
constexpr double kNearStateBound = 2e-2;
/// On the limit over more than this share of t_f is a boundary arc, not a touch.
constexpr double kBoundaryArcShare = 0.02;

/// Costates on the samples of `tr`, backwards from e_q̇, with a jump at every touch (placed on
/// the sample nearest to it: an error of one sample in where the jump happens).
Matrix costates_with_jumps(const model::JointModel& m, const ocp::Objective& objective,
                           const sim::Trajectory& tr, const std::vector<LimitTouch>& touches) {
  const int n = m.state_dim(), last = tr.size() - 1;
  std::vector<std::pair<int, double>> jumps;  // (sample, μ)
  for (const LimitTouch& touch : touches) {
    const auto it = std::lower_bound(tr.t.begin(), tr.t.end(), touch.t);
    int k = static_cast<int>(it - tr.t.begin());
    if (k > last) k = last;
    if (k > 0 && touch.t - tr.t[static_cast<std::size_t>(k) - 1] < tr.t[k] - touch.t) --k;
    jumps.emplace_back(k, touch.mu);
  }
  std::sort(jumps.begin(), jumps.end());
  Matrix lambda(tr.size(), n);
  Vector terminal = Vector::Zero(n);  // λ(t_f) = ∂J/∂x(t_f)
  ocp::terminal_value(objective, m, tr.x.bottomRows(1).transpose(), &terminal);
  int upper = last;
  Vector dphi = Vector::Zero(n);  // ∂φ/∂x = e_θ − e_q
  dphi[m.theta_index()] = 1.0;
  dphi[m.q_index()] = -1.0;
  for (int j = static_cast<int>(jumps.size()); j >= 0; --j) {
    const int lower = j > 0 ? jumps[static_cast<std::size_t>(j) - 1].first : 0;
    if (upper > lower) {
      lambda.middleRows(lower, upper - lower + 1) = costates_along(m, tr, lower, upper, terminal);
    } else {
      lambda.row(lower) = terminal.transpose();
    }
    terminal = lambda.row(lower).transpose();
    if (j > 0) {
      const double sign = m.deflection(tr.x.row(lower).transpose()) >= 0.0 ? 1.0 : -1.0;
      terminal -= jumps[static_cast<std::size_t>(j) - 1].second * sign * dphi;
    }
    upper = lower;
  }
  return lambda;
}

/// Whether the trajectory leaves the branch it starts on (a torque limit engaging, friction
/// sticking): at a breakpoint a jump of the input can switch the branch without an event.
bool changes_branch(const model::JointModel& m, const sim::Trajectory& tr) {
  const model::Mode first = m.mode_at(tr.x.row(0).transpose(), tr.u.row(0).transpose());
  for (int k = 1; k < tr.size(); ++k)
    if (!(m.mode_at(tr.x.row(k).transpose(), tr.u.row(k).transpose()) == first)) return true;
  return false;
}

/// Every (kMinSamplesWithKinks − 1)/(kMinSamples − 1)-th sample of a fine trajectory, and all
/// samples within as many of a branch change: the Magnus steps are exact where the branch holds,
/// so only the kinks need the fine steps (a twentieth of the matrix exponentials on the QA throw).
sim::Trajectory fine_near_branch_changes(const model::JointModel& m, const sim::Trajectory& tr) {
  const int stride = (kMinSamplesWithKinks - 1) / (kMinSamples - 1), n = tr.size();
  std::vector<char> keep(static_cast<std::size_t>(n), 0);
  model::Mode before = m.mode_at(tr.x.row(0).transpose(), tr.u.row(0).transpose());
  for (int k = 0; k < n; ++k) {
    const model::Mode here = m.mode_at(tr.x.row(k).transpose(), tr.u.row(k).transpose());
    if (k % stride == 0 || k == n - 1) keep[static_cast<std::size_t>(k)] = 1;
    if (!(here == before))
      for (int j = std::max(0, k - stride); j <= std::min(n - 1, k + stride); ++j)
        keep[static_cast<std::size_t>(j)] = 1;
    before = here;
  }
  sim::Trajectory out;
  std::vector<int> rows;
  for (int k = 0; k < n; ++k)
    if (keep[static_cast<std::size_t>(k)]) rows.push_back(k);
  out.t.reserve(rows.size());
  out.x.resize(static_cast<Eigen::Index>(rows.size()), tr.x.cols());
  out.u.resize(static_cast<Eigen::Index>(rows.size()), tr.u.cols());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    out.t.push_back(tr.t[static_cast<std::size_t>(rows[r])]);
    out.x.row(static_cast<Eigen::Index>(r)) = tr.x.row(rows[r]);
    out.u.row(static_cast<Eigen::Index>(r)) = tr.u.row(rows[r]);
  }
  return out;
}

std::string fmt(const char* format, double a, double b = 0.0) {
  char buf[320];
  std::snprintf(buf, sizeof buf, format, a, b);
  return buf;
}

}  // namespace

void certify(const ocp::Problem& problem, const model::JointModel& m,
             const sim::ControlSchedule& control, const std::vector<LimitTouch>& touches,
             ocp::Solution& solution, double kkt_tolerance) {
  ocp::Optimality& o = solution.optimality;
  if (problem.objective.kind == ocp::ObjectiveKind::link_velocity_at) {
    // λ(t_f) = s e_q̇ + ν e_q with ν the multiplier of q(t_f) = position; only a hit free to
    // come earlier and later pins ν down (H(t_f) = 0: ν = −q̈/q̇, ocp::end_gradient), and before
    // t_f the link may ride close to the position (more multipliers). Tried with that ν on hits
    // known optimal in closed form (q̇ = v + ω φ_max), the check reported gains of 0.4–7 % (the
    // limit's multipliers are not unique there): not checked until that is understood.
    o.verdict = ocp::Verdict::local_only;
    o.note =
        "a hit ends at the position (a terminal constraint whose multiplier the costates lack) "
        "and keeps short of it before: the maximum principle is not checked";
    return;
  }
  // The answer's own grid if it is fine enough and the model has no kinks; otherwise the
  // command simulated again, finer where a kink was crossed on the way.
  auto simulate_on = [&](int samples) {
    sim::SimOptions options = problem.simulation;
    // The costates are second order in the sample spacing; a state accurate to 1e-8 is far
    // below what that leaves (and 5x cheaper than the default 1e-11 on the QA throw).
    options.rel_tol = std::max(options.rel_tol, kCostateRelTol);
    options.samples = samples;
    options.watch = nullptr;
    options.quadrature = {};
    return sim::simulate(m, m.initial_state(), control, options);
  };
  sim::SimResult run;
  const sim::Trajectory* tr = &solution.trajectory;
  if (solution.trajectory.size() < kMinSamples || m.event_count() > 0) {
    run = simulate_on(kMinSamples);
    if (run.ok && changes_branch(m, run.trajectory)) {
      run = simulate_on(kMinSamplesWithKinks);
      if (run.ok) run.trajectory = fine_near_branch_changes(m, run.trajectory);
    }
    if (!run.ok) {
      o.verdict = ocp::Verdict::not_checked;
      o.note = "the costates could not be computed: " + run.message;
      return;
    }
    tr = &run.trajectory;
  }
  const Matrix lambda = costates_with_jumps(m, problem.objective, *tr, touches);
  const std::vector<model::Range> bounds = problem.input_bounds();
  const int inputs = m.input_dim(), samples = tr->size();
  const double t_f = tr->t.back();
  const int n = m.state_dim();
  Vector f_here(n), f_there(n);
  /// λᵀ f(x, v): the Hamiltonian (eq. 5) at input v.
  auto hamiltonian = [&](int k, const Vector& x, const Vector& v, Vector& f) {
    m.f(x, v, m.mode_at(x, v), f);
    return lambda.row(k).dot(f);
  };
  // The largest gain of the Hamiltonian over each input's range, the others held: a needle
  // variation's first-order gain (the maximum principle asks it to be zero). On the bounds and
  // a grid between them — exact for inputs that enter f affinely (the optimum is a bound),
  // and for the clipped PD law (piecewise affine: a bound or a kink, which a grid of 16 cells
  // brackets; the kink itself is missed by at most a cell's slope).
  constexpr int kCells = 16;
  Vector gain_density(samples), near(samples);
  std::vector<double> s_motor(static_cast<std::size_t>(samples));
  double s_max = 0.0;
  for (int k = 0; k < samples; ++k) {
    const Vector x = tr->x.row(k).transpose(), u = tr->u.row(k).transpose();
    const double h_here = hamiltonian(k, x, u, f_here);
    double g = 0.0;
    for (int j = 0; j < inputs; ++j) {
      const auto& b = bounds[static_cast<std::size_t>(j)];
      Vector v = u;
      for (int c = 0; c <= kCells; ++c) {
        v[j] = b.min + (b.max - b.min) * c / kCells;
        g = std::max(g, hamiltonian(k, x, v, f_there) - h_here);
      }
    }
    gain_density[k] = g;
    // The motor input's switching function ∂H/∂u₁, for the worst disagreement's scale.
    Vector v = u;
    const double du = 1e-6 * (bounds[0].max - bounds[0].min);
    v[0] = u[0] + du;
    s_motor[static_cast<std::size_t>(k)] = (hamiltonian(k, x, v, f_there) - h_here) / du;
    s_max = std::max(s_max, std::abs(s_motor[static_cast<std::size_t>(k)]));
    const double limit = m.deflection_limit(u);
    near[k] = std::isfinite(limit) && std::abs(m.deflection(x)) >= (1.0 - kNearLimit) * limit;
  }
  // A joint range or motor velocity limit (issue 15) the motion reaches: the costates, integrated
  // back from t_f without that constraint's multipliers, hold only after its last contact.
  int state_contact = -1;
  if (m.has_state_bounds()) {
    const model::JointParams& jp = m.params();
    for (int k = 0; k < samples; ++k) {
      const Vector x = tr->x.row(k).transpose();
      const double range_margin =
          jp.link.range ? kNearStateBound * (jp.link.range->max - jp.link.range->min) : 0.0;
      const double velocity_margin =
          jp.motor.velocity_limit ? kNearStateBound * *jp.motor.velocity_limit : 0.0;
      if (m.range_excess(x) >= -range_margin || m.motor_velocity_excess(x) >= -velocity_margin)
        state_contact = k;
    }
    for (int k = 0; k <= state_contact; ++k) near[k] = 1.0;
  }
  Vector gain = Vector::Zero(samples);
  double worst = 0.0;
  // A switch between two samples: some input moves by more than a hundredth of its range (a
  // sampled command that moves smoothly moves less).
  auto jumps = [&](int a, int b) {
    for (int j = 0; j < inputs; ++j) {
      const auto& r = bounds[static_cast<std::size_t>(j)];
      if (std::abs(tr->u(a, j) - tr->u(b, j)) > 1e-2 * (r.max - r.min)) return true;
    }
    return false;
  };
  // A sample is checked where the limit is inactive at it and both neighbours (a switch or a
  // jump between two samples is resolved only to a sample).
  double near_time = 0.0, checked_time = 0.0, gain_integral = 0.0;
  for (int k = 0; k < samples; ++k) {
    const double h =
        0.5 * ((k + 1 < samples ? tr->t[k + 1] : tr->t[k]) - (k > 0 ? tr->t[k - 1] : tr->t[k]));
    near_time += near[k] * h;
    const bool switch_near = (k > 0 && jumps(k - 1, k)) || (k + 1 < samples && jumps(k, k + 1));
    const bool ok =
        !near[k] && !(k > 0 && near[k - 1]) && !(k + 1 < samples && near[k + 1]) && !switch_near;
    if (!ok) continue;
    checked_time += h;
    gain[k] = gain_density[k];
    if (gain[k] > 0.0 && s_max > 0.0)
      worst = std::max(worst, std::abs(s_motor[static_cast<std::size_t>(k)]) / s_max);
  }
  for (int k = 0; k + 1 < samples; ++k)
    gain_integral += 0.5 * (gain[k] + gain[k + 1]) * (tr->t[k + 1] - tr->t[k]);
  o.checked_share = checked_time / t_f;
  o.sign_gain = gain_integral;
  o.worst_disagreement = worst;
  // (b): ∂q̇(t_f)/∂τ = λ(τ)ᵀ (f(x, u⁻) − f(x, u⁺)) at each switch of the command (the STO
  // gradient in its costate form), on the sample at or after the switch.
  double residual = 0.0;
  bool any_switch = false;
  for (int seg = 1; seg < control.segment_count(); ++seg) {
    const Vector before = control.value(seg - 1) +
                          control.rate(seg - 1) * (control.start(seg) - control.start(seg - 1));
    if ((control.value(seg) - before).cwiseAbs().maxCoeff() <= 0.0) continue;
    any_switch = true;
    const auto it = std::lower_bound(tr->t.begin(), tr->t.end(), control.start(seg));
    const int k = std::clamp(static_cast<int>(it - tr->t.begin()), 0, samples - 1);
    const Vector x = tr->x.row(k).transpose();
    residual = std::max(residual, std::abs(hamiltonian(k, x, before, f_here) -
                                           hamiltonian(k, x, control.value(seg), f_there)));
  }
  if (any_switch) o.switch_residual = residual;
  // The gain is in the objective's unit: against the answer (and, for a velocity, the command).
  const double scale =
      problem.objective.kind == ocp::ObjectiveKind::throw_distance
          ? std::max(std::abs(solution.objective), 1e-3)
          : std::max(std::abs(solution.objective), std::max(std::abs(problem.motor_velocity.min),
                                                            std::abs(problem.motor_velocity.max)));
  const bool boundary_arc = near_time > kBoundaryArcShare * t_f && touches.empty();
  if (state_contact >= 0 && !(gain_integral > kCertificateGainTolerance * scale)) {
    o.verdict = ocp::Verdict::local_only;
    o.note =
        fmt("the motion reaches the joint range or the motor velocity limit until t = %.3g "
            "s; the costates before need that constraint's multipliers, which are not "
            "checked (%.0f %% of t_f checked after it)",
            tr->t[static_cast<std::size_t>(state_contact)], 100.0 * o.checked_share);
  } else if (boundary_arc) {
    o.verdict = ocp::Verdict::local_only;
    o.note =
        fmt("the command rides the deflection limit for %.3g s; the costates before it need "
            "the limit's multiplier measure, which is not checked",
            near_time);
  } else if (gain_integral > kCertificateGainTolerance * scale) {
    o.verdict = ocp::Verdict::inconsistent;
    o.note =
        fmt("on arcs where the limit is inactive u points away from the sign of dH/du: "
            "%.3g (the objective's unit) to gain at first order (%.2g of the answer)",
            gain_integral, gain_integral / scale);
  } else if (!std::isnan(o.kkt_residual) && o.kkt_residual > kkt_tolerance * scale / t_f) {
    o.verdict = ocp::Verdict::local_only;
    o.note = fmt("dH/du agrees with u, but the final search's KKT residual is %.3g rad/s^2",
                 o.kkt_residual);
  } else {
    o.verdict = ocp::Verdict::pmp_consistent;
    o.note =
        fmt("the maximum principle holds on %.1f %% of the horizon (the rest on the limit "
            "or at a switch); necessary conditions only",
            100.0 * o.checked_share);
  }
}

}  // namespace vsaopt::pmp
