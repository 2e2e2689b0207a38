// Exact, CVODES and Runge–Kutta simulation against closed forms and against each other.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "support/joint_variants.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/sim/exact_propagator.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt {
namespace {

using model::JointModel;
using model::MotorKind;
using model::Vector;
using sim::ControlSchedule;
using sim::Level;
using sim::Method;
using sim::SimOptions;

SimOptions with_method(Method m, int samples = 201) {
  SimOptions o;
  o.method = m;
  o.samples = samples;
  return o;
}

double max_abs_diff(const model::Matrix& a, const model::Matrix& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

std::vector<double> random_switches(std::mt19937& rng, double t_f, int n) {
  std::uniform_real_distribution<double> d(0.01 * t_f, 0.99 * t_f);
  std::vector<double> t(static_cast<std::size_t>(n));
  for (double& v : t) v = d(rng);
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

// Case A with θ = v t: M q̈ = K_J (v t − q) from rest gives q̇ = v (1 − cos ωt).
TEST(Simulation, CaseAConstantCommandMatchesClosedForm) {
  const model::JointParams p = testing::linear_joint(MotorKind::velocity_source);
  const JointModel m(p);
  const double v = 0.7, t_f = 1.3, omega = std::sqrt(p.spring.stiffness / p.link_inertia);
  const ControlSchedule c = sim::bang_bang({}, Level::upper, -v, v, t_f);
  // Exact: only the exponential's rounding (~1e-15 relative); adaptive ones: rtol 1e-11 → 1e-8.
  for (const auto& [method, tol] :
       {std::pair{Method::exact, 1e-13}, {Method::adaptive, 1e-8}, {Method::runge_kutta, 1e-8}}) {
    const sim::SimResult r = sim::simulate(m, Vector::Zero(3), c, with_method(method));
    ASSERT_TRUE(r.ok) << r.message;
    for (int j = 0; j < r.trajectory.size(); ++j) {
      const double t = r.trajectory.t[static_cast<std::size_t>(j)];
      EXPECT_NEAR(r.trajectory.x(j, m.q_dot_index()), v * (1 - std::cos(omega * t)), tol) << t;
      EXPECT_NEAR(r.trajectory.x(j, m.theta_index()), v * t, tol);
    }
  }
}

// The bar: exact and adaptive agree to 1e-8 on every linear model (both adaptive back
// ends).
TEST(Simulation, ExactAndAdaptiveAgreeOnLinearModels) {
  std::mt19937 rng(3);
  for (const auto& variant : testing::all_variants()) {
    const JointModel m(variant.params);
    if (!m.is_linear()) continue;
    for (int trial = 0; trial < 5; ++trial) {
      const double t_f = 0.5 + trial * 0.3;
      const auto c = sim::bang_bang(random_switches(rng, t_f, 1 + trial * 2),
                                    trial % 2 ? Level::upper : Level::lower, -1.0, 1.0, t_f);
      const auto exact =
          sim::simulate(m, Vector::Zero(m.state_dim()), c, with_method(Method::exact));
      for (Method method : {Method::adaptive, Method::runge_kutta}) {
        const auto adaptive = sim::simulate(m, Vector::Zero(m.state_dim()), c, with_method(method));
        ASSERT_TRUE(exact.ok && adaptive.ok) << exact.message << adaptive.message;
        const double scale = std::max(1.0, exact.trajectory.x.cwiseAbs().maxCoeff());
        EXPECT_LT(max_abs_diff(exact.trajectory.x, adaptive.trajectory.x) / scale, 1e-8)
            << variant.name << " method " << static_cast<int>(method);
        EXPECT_LT((exact.x_final - adaptive.x_final).cwiseAbs().maxCoeff() / scale, 1e-8);
        EXPECT_EQ(exact.trajectory.u, adaptive.trajectory.u);
      }
    }
  }
}

TEST(Simulation, RampedSampledControlExactAndAdaptiveAgree) {
  const JointModel m(testing::linear_joint(MotorKind::pt2_jtf));
  const std::vector<double> t{0.0, 0.2, 0.45, 0.8};
  const std::vector<Vector> u{Vector{{0.0}}, Vector{{1.0}}, Vector{{-0.5}}, Vector{{0.3}}};
  const auto c = ControlSchedule::sampled(t, u, sim::Hold::linear);
  const auto exact = sim::simulate(m, Vector::Zero(5), c, with_method(Method::exact));
  for (Method method : {Method::adaptive, Method::runge_kutta}) {
    const auto adaptive = sim::simulate(m, Vector::Zero(5), c, with_method(method));
    ASSERT_TRUE(exact.ok && adaptive.ok);
    EXPECT_LT(max_abs_diff(exact.trajectory.x, adaptive.trajectory.x), 1e-8);
    EXPECT_LT(max_abs_diff(exact.trajectory.u, adaptive.trajectory.u), 1e-14);  // ramp rounding
  }
  EXPECT_NEAR(exact.trajectory.u(100, 0), c.at(exact.trajectory.t[100])[0], 1e-15);
}

// Rounding in scaling-and-squaring grows with ‖A t‖ (the PD motor's K_P/B ≈ 2e4 1/s² dominates),
// so exact results agree to about ε‖A t‖, not ε; 10 ε ‖A t‖₁ is the bound used below.
double exponential_rounding(const model::Matrix& a, double t) {
  return 10.0 * std::numeric_limits<double>::epsilon() *
         std::max(1.0, (a * t).cwiseAbs().colwise().sum().maxCoeff());
}

TEST(ExactPropagator, TransitionMatrixIsASemigroup) {
  for (MotorKind kind : {MotorKind::velocity_source, MotorKind::pt1, MotorKind::pt2_jtf}) {
    const JointModel m(testing::linear_joint(kind));
    const sim::ExactPropagator prop(m);
    for (auto [t1, t2] : {std::pair{0.1, 0.25}, {0.013, 1.7}}) {
      const model::Matrix lhs = prop.transition(t1 + t2);
      const model::Matrix rhs = prop.transition(t1) * prop.transition(t2);
      EXPECT_LT(max_abs_diff(lhs, rhs),
                exponential_rounding(prop.A(), t1 + t2) * std::max(1.0, lhs.cwiseAbs().maxCoeff()));
    }
  }
}

TEST(Simulation, SplittingAnArcWithoutChangingTheControlChangesNothing) {
  const JointModel m(testing::linear_joint(MotorKind::pt2));
  const auto one =
      ControlSchedule::piecewise_constant({0.0, 0.3, 0.9}, {Vector{{1.0}}, Vector{{-1.0}}});
  const auto split = ControlSchedule::piecewise_constant(
      {0.0, 0.17, 0.3, 0.61, 0.9}, {Vector{{1.0}}, Vector{{1.0}}, Vector{{-1.0}}, Vector{{-1.0}}});
  const double exact_tol = exponential_rounding(sim::ExactPropagator(m).A(), 0.9);
  for (Method method : {Method::exact, Method::adaptive, Method::runge_kutta}) {
    const auto a = sim::simulate(m, Vector::Zero(5), one, with_method(method));
    const auto b = sim::simulate(m, Vector::Zero(5), split, with_method(method));
    EXPECT_LT((a.x_final - b.x_final).cwiseAbs().maxCoeff(),
              method == Method::exact ? exact_tol : 1e-8);
  }
}

// Each located kink lies on the saturation boundary τ_d = ±τ_max (eq. 38), and tightening the
// tolerance moves the result by less than the looser tolerance promises.
TEST(Simulation, TorqueLimitKinksAreLocatedAsEvents) {
  const JointModel m(model::qa_joint_preset());
  const double v = 65.0 * std::numbers::pi / 180.0;
  const auto c = sim::bang_bang({0.2}, Level::lower, -v, v, 0.5);
  for (Method method : {Method::adaptive, Method::runge_kutta}) {
    SimOptions loose = with_method(method);
    const auto r = sim::simulate(m, Vector::Zero(5), c, loose);
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_GE(r.events.size(), 2u);  // saturation at each command jump ends smoothly later
    for (const sim::Crossing& e : r.events) {
      const double tau_d = m.desired_motor_torque(e.x, c.at(e.t));
      EXPECT_NEAR(std::abs(tau_d), 80.0, 1e-6) << "event at t = " << e.t;
    }
    SimOptions tight = loose;
    tight.rel_tol = 1e-12;
    tight.abs_tol = 1e-14;
    const auto r2 = sim::simulate(m, Vector::Zero(5), c, tight);
    EXPECT_LT((r.x_final - r2.x_final).cwiseAbs().maxCoeff(), 1e-8);
  }
}

// The two adaptive back ends share nothing but the model: on the QA-joint (nonlinear spring,
// six torque-clip kinks) at tight tolerances they must find the same kinks and the same state.
// Tolerances: the kink times to 1e-9 s and the final state to 1e-9 (CVODES at rtol 1e-12 is
// accurate to ~1e-10 on this throw, Runge–Kutta to ~1e-12 against its own rtol 1e-13 run).
TEST(Simulation, RungeKuttaAndCvodesAgreeOnTheQaJoint) {
  const JointModel m(model::qa_joint_preset());
  const double v = 65.0 * std::numbers::pi / 180.0;
  const auto c = sim::bang_bang({0.2}, Level::lower, -v, v, 0.5);
  SimOptions o = with_method(Method::adaptive, 51);
  o.rel_tol = 1e-12;
  o.abs_tol = 1e-14;
  o.watch = [&m](const Vector& x, const Vector& u) { return m.deflection_rate(x, u); };
  const auto cvodes = sim::simulate(m, Vector::Zero(5), c, o);
  o.method = Method::runge_kutta;
  const auto rk = sim::simulate(m, Vector::Zero(5), c, o);
  ASSERT_TRUE(cvodes.ok && rk.ok) << cvodes.message << rk.message;
  ASSERT_EQ(cvodes.events.size(), rk.events.size());
  for (std::size_t i = 0; i < rk.events.size(); ++i) {
    EXPECT_EQ(cvodes.events[i].index, rk.events[i].index);
    EXPECT_EQ(cvodes.events[i].direction, rk.events[i].direction);
    EXPECT_NEAR(cvodes.events[i].t, rk.events[i].t, 1e-9);
  }
  ASSERT_EQ(cvodes.watch_crossings.size(), rk.watch_crossings.size());
  for (std::size_t i = 0; i < rk.watch_crossings.size(); ++i)
    EXPECT_NEAR(cvodes.watch_crossings[i].t, rk.watch_crossings[i].t, 1e-8);
  EXPECT_LT((cvodes.x_final - rk.x_final).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(max_abs_diff(cvodes.trajectory.x, rk.trajectory.x), 1e-9);
  EXPECT_EQ(cvodes.trajectory.u, rk.trajectory.u);
}

// States beyond `error_controlled_states` follow the steps the leading ones choose: appending a
// second joint driven 1000 times harder must not change the steps, nor the leading states'
// result. Runge–Kutta's max norm skips them exactly (same steps, same numbers); CVODES' weighted
// RMS norm still divides by all ten components (√2 looser), so there the steps only stay close.
TEST(Simulation, PartialErrorControlLeavesTheStepsToTheLeadingStates) {
  const JointModel m(model::qa_joint_preset());
  const double v = 65.0 * std::numbers::pi / 180.0;
  const auto c = sim::bang_bang({0.2}, Level::lower, -v, v, 0.5);
  for (Method method : {Method::adaptive, Method::runge_kutta}) {
    SimOptions o = with_method(method, 2);
    o.rel_tol = 1e-9;
    const auto alone = sim::simulate(m, Vector::Zero(5), c, o);
    ASSERT_TRUE(alone.ok) << alone.message;
    // The joint and a copy of it, the copy 1000 times faster (scaled right-hand side).
    struct Twice final : model::Dynamics {
      const JointModel& base;
      model::StateLayout names{
          {"theta_d", "theta", "theta_dot", "q", "q_dot", "a", "b", "c", "d", "e"}};
      explicit Twice(const JointModel& b) : base(b) {}
      const model::StateLayout& layout() const override { return names; }
      int input_dim() const override { return 1; }
      bool is_linear() const override { return false; }
      void f(const model::ConstVectorRef& x, const model::ConstVectorRef& u, const model::Mode& md,
             model::VectorRef xdot) const override {
        base.f(x.head(5), u, md, xdot.head(5));
        base.f(x.tail(5), 1000.0 * u, base.mode_at(x.tail(5), 1000.0 * u), xdot.tail(5));
      }
      void jacobians(const model::ConstVectorRef& x, const model::ConstVectorRef& u,
                     const model::Mode& md, model::MatrixRef fx,
                     model::MatrixRef fu) const override {
        fx.setZero();
        fu.setZero();
        base.jacobians(x.head(5), u, md, fx.topLeftCorner(5, 5), fu.topRows(5));
        base.jacobians(x.tail(5), 1000.0 * u, base.mode_at(x.tail(5), 1000.0 * u),
                       fx.bottomRightCorner(5, 5), fu.bottomRows(5));
        fu.bottomRows(5) *= 1000.0;
      }
      int event_count() const override { return base.event_count(); }
      void events(const model::ConstVectorRef& x, const model::ConstVectorRef& u,
                  const model::Mode& md, model::VectorRef g) const override {
        base.events(x.head(5), u, md, g);
      }
      model::Mode mode_at(const model::ConstVectorRef& x,
                          const model::ConstVectorRef& u) const override {
        return base.mode_at(x.head(5), u);
      }
      void on_event(int i, int d, model::Mode& md) const override { base.on_event(i, d, md); }
    } twice(m);
    o.error_controlled_states = 5;
    const auto both = sim::simulate(twice, Vector::Zero(10), c, o);
    ASSERT_TRUE(both.ok) << both.message;
    if (method == Method::runge_kutta) {
      EXPECT_EQ(both.steps, alone.steps);
      EXPECT_EQ(both.x_final.head(5), alone.x_final);
    } else {
      EXPECT_LT(std::abs(both.steps - alone.steps), alone.steps / 4);
      // Two CVODES runs on different step sequences: each is ~4e-8 off at rtol 1e-9 (theory.md
      // §4's table), so they agree to that, not better (1e-8 held only until the Jacobian's
      // rounding changed: 1.6e-8).
      EXPECT_LT((both.x_final.head(5) - alone.x_final).cwiseAbs().maxCoeff(), 5e-8);
    }
    o.error_controlled_states = 0;
    const auto all = sim::simulate(twice, Vector::Zero(10), c, o);
    EXPECT_GT(all.steps, alone.steps) << "the copy steers the steps when it is controlled";
  }
}

// Runge–Kutta unless the joint is stiff on the horizon (then CVODES' implicit methods).
TEST(Simulation, FastestAdaptiveMethodKeepsStiffJointsOnCvodes) {
  model::JointParams p = model::qa_joint_preset();
  EXPECT_EQ(sim::fastest_adaptive_method(JointModel(p), 0.5), Method::runge_kutta);
  p.motor.kp = 1e11;  // |λ| ≈ √(K_P/B) ≈ 6e5 1/s: ~1e5 explicit steps for stability alone
  EXPECT_EQ(sim::fastest_adaptive_method(JointModel(p), 0.5), Method::adaptive);
}

TEST(Simulation, WatchFunctionZerosAreDeflectionExtrema) {
  const JointModel m(testing::linear_joint(MotorKind::pt2_jtf));
  const auto c = sim::bang_bang({0.3, 0.6}, Level::upper, -1.0, 1.0, 1.0);
  for (Method method : {Method::exact, Method::adaptive, Method::runge_kutta}) {
    SimOptions o = with_method(method);
    o.watch = [&m](const Vector& x, const Vector& u) { return m.deflection_rate(x, u); };
    const auto r = sim::simulate(m, Vector::Zero(5), c, o);
    ASSERT_TRUE(r.ok);
    ASSERT_GE(r.watch_crossings.size(), 2u);
    for (const auto& w : r.watch_crossings)
      EXPECT_NEAR(m.deflection_rate(w.x, c.at(w.t)), 0.0, 1e-7) << w.t;
  }
}

TEST(Simulation, FailureIsReportedNotThrown) {
  const JointModel m(model::qa_joint_preset());
  for (Method method : {Method::adaptive, Method::runge_kutta}) {
    SimOptions o = with_method(method);
    o.max_steps = 10;
    const auto r =
        sim::simulate(m, Vector::Zero(5), sim::bang_bang({}, Level::upper, -1, 1, 0.5), o);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.message.find("integration failed"), std::string::npos) << r.message;
  }
  // A state that leaves the doubles: the spring torque overflows at φ ≈ 47 rad.
  SimOptions o = with_method(Method::runge_kutta);
  Vector x0 = Vector::Zero(5);
  x0[m.theta_index()] = 60.0;
  const auto r = sim::simulate(m, x0, sim::bang_bang({}, Level::upper, -1, 1, 0.5), o);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.message.empty());
}

TEST(Simulation, InconsistentArgumentsThrow) {
  const JointModel qa(model::qa_joint_preset());
  const auto c = sim::bang_bang({}, Level::upper, -1, 1, 0.5);
  EXPECT_THROW(sim::simulate(qa, Vector::Zero(5), c, with_method(Method::exact)),
               std::invalid_argument);
  EXPECT_THROW(sim::simulate(qa, Vector::Zero(3), c), std::invalid_argument);
  EXPECT_THROW(sim::bang_bang({0.6}, Level::upper, -1, 1, 0.5), std::invalid_argument);
  SimOptions with_work = with_method(Method::runge_kutta);
  with_work.quadrature.size = 1;
  with_work.quadrature.integrand = [](const Vector&, const Vector&, const Vector&,
                                      const model::Mode&, model::VectorRef out) { out[0] = 1.0; };
  EXPECT_THROW(sim::simulate(qa, Vector::Zero(5), c, with_work), std::invalid_argument);
}

}  // namespace
}  // namespace vsaopt
