// Property tests (rapidcheck): laws that must hold for every joint, not just the presets.
// Each property draws random parameters and commands; a failure prints the shrunk case.

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>

#include "support/joint_variants.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/sim/exact_propagator.hpp"
#include "vsaopt/sim/joint_work.hpp"
#include "vsaopt/sim/simulate.hpp"
#include "vsaopt/sto/sensitivity.hpp"

namespace vsaopt {
namespace {

using model::MotorKind;
using model::Vector;

/// A double uniformly in [lo, hi] at 1e-6 resolution (rapidcheck shrinks integers well).
rc::Gen<double> in_range(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1'000'001),
                      [lo, hi](int k) { return lo + (hi - lo) * k / 1e6; });
}

rc::Gen<model::JointParams> linear_joint() {
  return rc::gen::apply(
      [](int kind, double M, double KJ, double B, double kp_scale, double damping) {
        model::JointParams p = testing::linear_joint(static_cast<MotorKind>(kind));
        p.link_inertia = M;
        p.spring.stiffness = KJ;
        p.motor.inertia = B;
        p.motor.kp = p.motor.kind == MotorKind::pt1 ? 10.0 * kp_scale : 1e3 * kp_scale * kp_scale;
        p.motor.kd = damping * 2.0 * std::sqrt(p.motor.kp * B);
        return p;
      },
      rc::gen::inRange(0, 4), in_range(0.2, 3.0), in_range(10.0, 800.0), in_range(0.05, 1.0),
      in_range(1.0, 10.0), in_range(0.5, 2.0));
}

rc::Gen<std::vector<double>> switch_times(double t_f) {
  return rc::gen::map(rc::gen::container<std::vector<int>>(rc::gen::inRange(1, 999)),
                      [t_f](std::vector<int> k) {
                        std::sort(k.begin(), k.end());
                        k.erase(std::unique(k.begin(), k.end()), k.end());
                        if (k.size() > 15) k.resize(15);
                        std::vector<double> t;
                        for (int v : k) t.push_back(t_f * v / 1000.0);
                        return t;
                      });
}

double rounding_bound(const model::Matrix& a, double t) {
  return 10.0 * std::numeric_limits<double>::epsilon() *
         std::max(1.0, (a * t).cwiseAbs().colwise().sum().maxCoeff());
}

// First-order rounding of a product: each factor carries ~ε‖A t‖‖Φ‖ from scaling and squaring,
// amplified by the other factor's norm (non-normal A makes ‖Φ‖ exceed 1 transiently).
RC_GTEST_PROP(Properties, TransitionMatrixIsASemigroup, ()) {
  const model::JointModel m(*linear_joint());
  const double t1 = *in_range(0.0, 1.5), t2 = *in_range(0.0, 1.5);
  const sim::ExactPropagator prop(m);
  const model::Matrix p1 = prop.transition(t1), p2 = prop.transition(t2);
  const model::Matrix lhs = prop.transition(t1 + t2);
  const model::Matrix rhs = p1 * p2;
  auto norm = [](const model::Matrix& x) { return x.cwiseAbs().colwise().sum().maxCoeff(); };
  const double tol =
      rounding_bound(prop.A(), t1 + t2) * norm(lhs) +
      norm(p1) * norm(p2) * (rounding_bound(prop.A(), t1) + rounding_bound(prop.A(), t2));
  RC_ASSERT((lhs - rhs).cwiseAbs().maxCoeff() <= tol);
}

RC_GTEST_PROP(Properties, SplittingAnArcChangesNothing, ()) {
  const model::JointModel m(*linear_joint());
  const double t_f = *in_range(0.1, 2.0);
  const auto times = *switch_times(t_f);
  const double split = *in_range(0.001, 0.999) * t_f;
  const auto plain = sim::bang_bang(times, sim::Level::upper, -1.0, 1.0, t_f);
  std::vector<double> bp = plain.breakpoints();
  std::vector<Vector> levels;
  for (int k = 0; k < plain.segment_count(); ++k) levels.push_back(plain.value(k));
  const int k = plain.segment_at(split);
  RC_PRE(split > plain.start(k) + 1e-9 && split < plain.end(k) - 1e-9);
  bp.insert(bp.begin() + k + 1, split);
  levels.insert(levels.begin() + k, plain.value(k));
  const auto split_control = sim::ControlSchedule::piecewise_constant(bp, levels);
  sim::SimOptions o;
  o.samples = 2;
  const Vector x0 = Vector::Zero(m.state_dim());
  const Vector a = sim::simulate(m, x0, plain, o).x_final;
  const Vector b = sim::simulate(m, x0, split_control, o).x_final;
  const double scale = std::max(1.0, a.cwiseAbs().maxCoeff());
  RC_ASSERT((a - b).cwiseAbs().maxCoeff() <=
            scale * (times.size() + 2) * rounding_bound(sim::ExactPropagator(m).A(), t_f));
}

RC_GTEST_PROP(Properties, ExactAndAdaptiveSimulationAgree, ()) {
  const model::JointModel m(*linear_joint());
  const double t_f = *in_range(0.1, 1.5);
  const auto control = sim::bang_bang(*switch_times(t_f), sim::Level::lower, -1.0, 1.0, t_f);
  sim::SimOptions o;
  o.samples = 2;
  o.method = sim::Method::exact;
  const Vector exact = sim::simulate(m, Vector::Zero(m.state_dim()), control, o).x_final;
  o.method = sim::Method::adaptive;
  const sim::SimResult adaptive = sim::simulate(m, Vector::Zero(m.state_dim()), control, o);
  RC_ASSERT(adaptive.ok);
  // rtol 1e-11 per step keeps the global error below 1e-8 (at 1e-10 this property failed for
  // stiff random motors: up to 4.8e-8).
  RC_ASSERT((exact - adaptive.x_final).cwiseAbs().maxCoeff() <=
            1e-8 * std::max(1.0, exact.cwiseAbs().maxCoeff()));
}

RC_GTEST_PROP(Properties, LinearOptimumScalesWithVAndGrowsWithFinalTime, ()) {
  ocp::Problem p;
  p.joint = *linear_joint();
  p.final_time = *in_range(0.05, 2.0);
  const double v = *in_range(0.1, 5.0), k = *in_range(0.1, 10.0), extra = *in_range(0.0, 0.5);
  p.motor_velocity = {-v, v};
  pmp::PmpOptions fast;
  fast.dense_output = false;
  const ocp::Solution base = pmp::solve_pmp(p, fast);
  RC_ASSERT(base.status == ocp::Status::optimal);
  p.motor_velocity = {-k * v, k * v};
  RC_ASSERT(std::abs(pmp::solve_pmp(p, fast).objective - k * base.objective) <=
            1e-10 * std::max(1.0, k * base.objective));
  p.motor_velocity = {-v, v};
  p.final_time += extra;
  RC_ASSERT(pmp::solve_pmp(p, fast).objective >= base.objective * (1 - 1e-12) - 1e-12);
}

// Switch-time gradients (forward sensitivities) equal central differences on random linear
// joints and random commands. The differences carry the exponential's rounding, ~ε‖A t_f‖|q̇|,
// divided by h — for the stiffest random motors (‖A‖ up to ~2e6 1/s²) that, not the truncation
// (ρh)²/6 ≈ 4e-7, is what limits them (the seed found a case at 5e-5 of the gradient). So the
// bar is 1e-5 of the gradient plus that rounding term.
RC_GTEST_PROP(Properties, SwitchTimeGradientsEqualCentralDifferences, ()) {
  const model::JointModel m(*linear_joint());
  const double t_f = *in_range(0.2, 1.2);
  std::vector<double> tau = *switch_times(t_f);
  RC_PRE(!tau.empty() && tau.size() <= 6);
  for (std::size_t k = 0; k + 1 < tau.size(); ++k) RC_PRE(tau[k + 1] - tau[k] > 1e-6);
  RC_PRE(tau.front() > 1e-6 && tau.back() < t_f - 1e-6);
  const sto::SwitchingEvaluation e =
      sto::evaluate_switching(m, tau, sim::Level::upper, -1.0, 1.0, t_f, {});
  RC_ASSERT(e.ok);
  const double scale = std::max(1.0, e.gradient.cwiseAbs().maxCoeff());
  const double h = 1e-6;
  const double noise =
      rounding_bound(sim::ExactPropagator(m).A(), t_f) * std::max(1.0, std::abs(e.q_dot)) / h;
  for (std::size_t j = 0; j < tau.size(); ++j) {
    std::vector<double> up = tau, down = tau;
    up[j] += h;
    down[j] -= h;
    const double numeric =
        (sto::evaluate_switching(m, up, sim::Level::upper, -1.0, 1.0, t_f, {}, false).q_dot -
         sto::evaluate_switching(m, down, sim::Level::upper, -1.0, 1.0, t_f, {}, false).q_dot) /
        (2 * h);
    RC_ASSERT(std::abs(e.gradient[static_cast<Eigen::Index>(j)] - numeric) <= 1e-5 * scale + noise);
  }
}

RC_GTEST_PROP(Properties, EnergyBalancesOnRandomModels, ()) {
  model::JointParams p = *rc::gen::oneOf(linear_joint(), rc::gen::just(model::qa_joint_preset()));
  p.spring.friction.viscous = *in_range(0.0, 0.5);
  if (p.spring.kind == model::SpringKind::qa_exponential) {
    p.spring.friction.coulomb = *in_range(0.0, 1.0);
    p.spring.sigma = *in_range(0.05, 0.26);
  }
  if (p.motor.kind != MotorKind::velocity_source && *rc::gen::arbitrary<bool>())
    p.motor.torque_limit = *in_range(10.0, 100.0);
  const model::JointModel m(p);
  const double t_f = *in_range(0.1, 0.8);
  const double v = p.spring.kind == model::SpringKind::qa_exponential ? 1.0 : 2.0;
  const auto control = sim::bang_bang(*switch_times(t_f), sim::Level::upper, -v, v, t_f);
  sim::SimOptions o;
  o.samples = 2;
  o.quadrature = sim::joint_work_quadrature(m);
  const sim::SimResult r = sim::simulate(m, Vector::Zero(m.state_dim()), control, o);
  RC_ASSERT(r.ok);
  const double stored = m.energy(r.x_final, p.spring.preset()).total();
  const double w_in = r.quadrature_final[0], w_diss = r.quadrature_final[1];
  const double scale = std::max({1e-3, std::abs(w_in), std::abs(w_diss)});
  RC_ASSERT(std::abs(stored - (w_in - w_diss)) <= 1e-7 * scale);
  RC_ASSERT(w_diss >= -1e-12);
}

}  // namespace
}  // namespace vsaopt
