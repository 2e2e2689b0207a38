// The user's own actuator and load (issue 15): measured (table) and MACCEPA springs, gravity
// and damping on the link, a start held at rest away from q = 0. Each against something
// independent: the closed form the table was sampled from, the MACCEPA formula as the issue
// prints it, central differences, the linearized frequency, and a second method.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "support/joint_variants.hpp"
#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/model/monotone_cubic.hpp"
#include "vsaopt/model/spring.hpp"
#include "vsaopt/sim/simulate.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sto/sensitivity.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt {
namespace {

using model::MonotoneCubic;
using model::Vector;

/// A table spring sampled from `spring` at `points` deflections over [−reach, reach].
model::SpringParams sampled_table(const model::SpringParams& spring, int points, double reach,
                                  bool extrapolate) {
  std::vector<double> phi, tau;
  for (int i = 0; i < points; ++i) {
    phi.push_back(-reach + 2.0 * reach * i / (points - 1));
    tau.push_back(model::spring_torque(spring, phi.back(), spring.preset()).tau);
  }
  model::SpringParams s;
  s.kind = model::SpringKind::table;
  s.table = std::make_shared<model::SpringTable>(MonotoneCubic(phi, tau), extrapolate);
  return s;
}

TEST(MonotoneCubic, IsExactOnStraightLinesAndContinuesAlongTheEndTangents) {
  const MonotoneCubic c({-1.0, -0.3, 0.0, 0.2, 1.1}, {-3.0, -0.9, 0.0, 0.6, 3.3});
  for (double x : {-1.7, -1.0, -0.5, -0.3, 0.0, 0.05, 0.9, 1.1, 2.0}) {
    EXPECT_NEAR(c.at(x).value, 3.0 * x, 1e-14);
    EXPECT_NEAR(c.at(x).slope, 3.0, 1e-13);
    EXPECT_NEAR(c.integral(0.0, x), 1.5 * x * x, 1e-14);
  }
}

TEST(MonotoneCubic, StaysMonotoneAndItsSlopeAndIntegralMatchDifferencesAndQuadrature) {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> step(0.01, 1.0), rise(0.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> x{-1.0}, y{-2.0};
    for (int i = 0; i < 7; ++i) {
      x.push_back(x.back() + step(rng));
      y.push_back(y.back() + (trial % 5 == 0 && i == 3 ? 0.0 : rise(rng)));  // with flat parts
    }
    const MonotoneCubic c(x, y);
    for (std::size_t k = 0; k < x.size(); ++k) EXPECT_DOUBLE_EQ(c.at(x[k]).value, y[k]);
    double previous = -INFINITY;
    const int n = 4000;
    const double a = x.front() - 0.2, b = x.back() + 0.2, h = (b - a) / n;
    for (int i = 0; i <= n; ++i) {
      const double xi = a + i * h;
      const model::CubicSample s = c.at(xi);
      EXPECT_GE(s.value, previous - 1e-12) << "trial " << trial << " at " << xi;  // monotone
      EXPECT_GE(s.slope, -1e-12);
      previous = s.value;
      // Central differences of one cubic: O(d² y''') ≈ 1e-12, plus rounding 1e-16/1e-7 · |y|.
      // Not across a knot, where y'' jumps (the scheme is C¹, not C²).
      const double d = 1e-7;
      const bool near_knot =
          std::any_of(x.begin(), x.end(), [&](double k) { return std::abs(k - xi) <= d; });
      if (!near_knot) {
        EXPECT_NEAR(s.slope, (c.at(xi + d).value - c.at(xi - d).value) / (2 * d), 2e-6);
      }
    }
    for (double k : x)  // C¹: the slope arriving at a knot is the slope leaving it
      EXPECT_NEAR(c.at(std::nextafter(k, -INFINITY)).slope, c.at(k).slope,
                  1e-9 * (1.0 + std::abs(c.at(k).slope)));
    // Simpson's rule is exact for a cubic: one panel per piece (the two linear continuations
    // and every knot interval) integrates the interpolant exactly from its values alone.
    std::vector<double> ends{a};
    ends.insert(ends.end(), x.begin(), x.end());
    ends.push_back(b);
    double integral = 0.0;
    for (std::size_t k = 0; k + 1 < ends.size(); ++k) {
      const double l = ends[k], r = ends[k + 1];
      integral += (r - l) / 6.0 * (c.at(l).value + 4.0 * c.at(0.5 * (l + r)).value + c.at(r).value);
    }
    EXPECT_NEAR(c.integral(a, b), integral, 1e-13 * (1.0 + std::abs(integral)))
        << "trial " << trial;
    EXPECT_NEAR(c.integral(x[2], x[5]) + c.integral(x[5], x[2]), 0.0, 1e-15);
  }
}

TEST(TableSpring, SampledFromALinearSpringGivesTheLinearJointsAnswer) {
  for (auto kind : {model::MotorKind::velocity_source, model::MotorKind::pt2_jtf}) {
    ocp::Problem linear;
    linear.source = "test";
    linear.joint = testing::linear_joint(kind);
    linear.motor_velocity = {-1.0, 1.0};
    linear.final_time = 1.2;
    ocp::Problem table = linear;
    table.joint.spring = sampled_table(linear.joint.spring, 11, 1.0, true);
    // Switching-time optimization takes both; the linear joint propagates exactly, the table's
    // by CVODES, so agreement is to the integrator's tolerance.
    const ocp::Solution a = sto::solve_switching_time(linear);
    const ocp::Solution b = sto::solve_switching_time(table);
    ASSERT_TRUE(ocp::answered(a.status) && ocp::answered(b.status)) << a.message << b.message;
    EXPECT_NEAR(b.objective, a.objective, 1e-9 * std::abs(a.objective)) << model::to_string(kind);
    ASSERT_EQ(a.switch_times.size(), b.switch_times.size());
    for (std::size_t k = 0; k < a.switch_times.size(); ++k)
      EXPECT_NEAR(a.switch_times[k], b.switch_times[k], 1e-7);
  }
}

TEST(TableSpring, OfTwoHundredOnePointsOfTheQaSpringGivesTheQaThrow) {
  ocp::Problem qa;
  qa.source = "test";
  qa.joint = model::qa_joint_preset();
  qa.motor_velocity = {-65.0 * std::numbers::pi / 180, 65.0 * std::numbers::pi / 180};
  qa.final_time = 0.38;
  ocp::Problem table = qa;
  table.joint.spring = sampled_table(qa.joint.spring, 201, 0.3, false);
  // The QA throw keeps φ ≤ σ = 9°: the table of the same spring needs that limit too.
  table.joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
  table.joint.deflection_limit.value = qa.joint.spring.sigma;
  sto::StoOptions o;
  o.switches = 1;
  const ocp::Solution a = sto::solve_switching_time(qa, o);
  const ocp::Solution b = sto::solve_switching_time(table, o);
  ASSERT_TRUE(ocp::answered(a.status) && ocp::answered(b.status)) << a.message << b.message;
  // 1e-4 rad/s (the bound): the cubic's error at h = 3 mrad is ~1e-7 of the torque.
  EXPECT_NEAR(b.objective, a.objective, 1e-4);
}

TEST(TableSpring, ErrorExtrapolationMakesTheRangeADeflectionLimit) {
  model::JointParams p = testing::linear_joint(model::MotorKind::velocity_source);
  p.spring.kind = model::SpringKind::table;
  p.spring.table = testing::measured_table(false);
  const model::JointModel m(p);
  const Vector u = Vector::Zero(2);  // the motor command (a second entry GCC cannot see unread)
  EXPECT_DOUBLE_EQ(m.deflection_limit(u), 0.3);
  p.spring.table = testing::measured_table(true);
  EXPECT_TRUE(std::isinf(model::JointModel(p).deflection_limit(u)));
}

TEST(Maccepa, TorqueIsTheFormulaAndStiffnessItsDerivative) {
  const model::SpringParams s = testing::maccepa_spring(0.7);
  const double k = 771.0, B = 0.03, C = 0.125, r = 0.01;
  for (double p : {0.0, 0.7, 1.5}) {
    for (double phi : {-2.5, -1.0, -0.2, 0.0, 1e-4, 0.3, 1.2, 3.0}) {
      const double L = std::sqrt(B * B + C * C - 2 * B * C * std::cos(phi));
      const double formula = k * B * C * std::sin(phi) * (1 + (r * p - (C - B)) / L);
      const model::SpringTorque t = model::spring_torque(s, phi, p);
      EXPECT_NEAR(t.tau, formula, 1e-13 * (1 + std::abs(formula)));
      const double h = 1e-6;
      EXPECT_NEAR(
          t.d_phi,
          (model::spring_torque(s, phi + h, p).tau - model::spring_torque(s, phi - h, p).tau) /
              (2 * h),
          1e-7);
      EXPECT_NEAR(
          t.d_s,
          (model::spring_torque(s, phi, p + h).tau - model::spring_torque(s, phi, p - h).tau) /
              (2 * h),
          1e-7);
      EXPECT_NEAR(
          model::spring_potential_rate(s, phi, p),
          (model::spring_potential(s, phi, p + h) - model::spring_potential(s, phi, p - h)) /
              (2 * h),
          1e-8);
    }
    // κ B C r p / (C − B): zero without pretension, where starts that use ω fall back.
    EXPECT_NEAR(model::stiffness_at_rest(s, p), k * B * C * r * p / (C - B), 1e-12);
  }
}

TEST(LinkLoad, TheInitialStateIsAStaticEquilibrium) {
  for (const auto& v : testing::all_variants()) {
    const model::JointModel m(v.params);
    const Vector x0 = m.initial_state();
    EXPECT_DOUBLE_EQ(x0[m.q_index()], v.params.initial_position) << v.name;
    Vector u = Vector::Zero(m.input_dim());  // the motor held still
    if (m.input_dim() == 2) u[1] = v.params.spring.preset();
    Vector xdot(m.state_dim());
    m.f(x0, u, m.mode_at(x0, u), xdot);
    // τ_J(φ0) = m g l sin q0 to the root finder's last bits of a ~1 N m torque.
    EXPECT_LT(xdot.lpNorm<Eigen::Infinity>(), 1e-10) << v.name << ": " << xdot.transpose();
  }
}

TEST(LinkLoad, SmallOscillationsUnderGravityHaveTheLinearizedFrequency) {
  // Velocity source held at θ = 0 (u = 0): M q̈ = −K_J q − m g l sin q, ω² = (K_J + m g l)/M.
  model::JointParams p = testing::linear_joint(model::MotorKind::velocity_source);
  p.link.gravity_torque = 60.0;
  const model::JointModel m(p);
  const double omega = std::sqrt((p.spring.stiffness + 60.0) / p.link_inertia);
  EXPECT_NEAR(m.natural_frequency(p.spring.stiffness), omega, 1e-14 * omega);
  const double eps = 1e-4, period = 2 * std::numbers::pi / omega;
  Vector x0 = Vector::Zero(3);
  x0[m.q_index()] = eps;
  sim::SimOptions o;
  o.samples = 2;
  o.rel_tol = 1e-12;
  o.abs_tol = 1e-16;
  Vector u(1);
  u << 0.0;
  const auto r =
      sim::simulate(m, x0, sim::ControlSchedule::piecewise_constant({0.0, period}, {u}), o);
  ASSERT_TRUE(r.ok) << r.message;
  // After one linearized period q is back at ε up to the sin q nonlinearity: the period of
  // sin's pendulum part lengthens by (m g l/(K + m g l)) ε²/16, a 1e-10 relative shift.
  EXPECT_NEAR(r.x_final[m.q_index()], eps, 1e-9 * eps);
  EXPECT_NEAR(r.x_final[m.q_dot_index()], 0.0, 1e-8 * eps * omega);
}

TEST(UserModels, AutoIsAtLeastCollocationAndStoAgreesWithCollocationOnAMaccepaThrow) {
  // MACCEPA at a fixed pretension (one input), velocity source, lever travel ±60°.
  ocp::Problem p;
  p.source = "test";
  p.joint = testing::linear_joint(model::MotorKind::velocity_source);
  p.joint.link_inertia = 2e-3;
  p.joint.spring = testing::maccepa_spring(1.5);
  p.motor_velocity = {-5.0, 5.0};
  p.final_time = 0.4;
  const ocp::Solution best = solve::solve(p);
  collocation::CollocationOptions co;
  const ocp::Solution direct = collocation::solve_collocation(p, co);
  ASSERT_TRUE(ocp::answered(best.status)) << best.message;
  ASSERT_TRUE(ocp::answered(direct.status)) << direct.message;
  EXPECT_GE(best.objective, direct.objective - 1e-3) << best.message;
  // No state constraint is active: the optimum is bang-bang and both methods find it.
  sto::StoOptions so;
  so.switches = static_cast<int>(best.switch_times.size());
  const ocp::Solution sto = sto::solve_switching_time(p, so);
  ASSERT_TRUE(ocp::answered(sto.status)) << sto.message;
  EXPECT_NEAR(sto.objective, direct.objective, 1e-4 * std::abs(direct.objective))
      << "STO " << sto.objective << " vs collocation " << direct.objective;
}

}  // namespace
}  // namespace vsaopt

namespace vsaopt {
namespace {

/// Case A's joint and throw (examples/case_a.yaml).
ocp::Problem case_a() {
  ocp::Problem p;
  p.source = "test";
  p.joint = testing::linear_joint(model::MotorKind::velocity_source);
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = 1.2;
  return p;
}

/// The torque-limited SEA with the measured spring (examples/sea_measured_spring.yaml).
ocp::Problem measured_sea() {
  ocp::Problem p;
  p.source = "test";
  p.joint = testing::linear_joint(model::MotorKind::pt2_jtf);
  p.joint.link_inertia = 0.05;
  p.joint.motor = {model::MotorKind::pt2_jtf, 0.05, 2000.0, 40.0, 10.0, std::nullopt};
  p.joint.spring = model::SpringParams{};
  p.joint.spring.kind = model::SpringKind::table;
  p.joint.spring.table = testing::measured_table(false);
  p.joint.link = {1.0, 0.01, std::nullopt};
  p.motor_velocity = {-6.0, 6.0};
  p.final_time = 0.6;
  return p;
}

/// The largest value of `column(x)` over the rows of a trajectory.
template <class F>
double max_over_rows(const sim::Trajectory& tr, F column) {
  double m = -INFINITY;
  for (int j = 0; j < tr.size(); ++j) m = std::max(m, column(Vector(tr.x.row(j).transpose())));
  return m;
}

TEST(JointRange, AThrowThatLeavesTheRangeGetsADifferentFeasibleAnswer) {
  const ocp::Problem free = case_a();
  const ocp::Solution unconstrained = solve::solve(free);
  ocp::Problem p = free;
  p.joint.link.range = model::Range{-0.3, 0.3};
  const model::JointModel m = p.model();
  ASSERT_GT(
      max_over_rows(unconstrained.trajectory, [&](const Vector& x) { return m.range_excess(x); }),
      0.3);  // the free optimum swings q to −0.79 rad
  p.solver.method = ocp::SolverMethod::collocation;
  const ocp::Solution s = solve::solve(p);
  ASSERT_TRUE(ocp::answered(s.status)) << s.message;
  EXPECT_LT(s.objective, unconstrained.objective - 1.0);
  // Every returned row and the simulated command keep the range (1e-6 rad, the bound).
  EXPECT_LE(max_over_rows(s.trajectory, [&](const Vector& x) { return m.range_excess(x); }), 1e-6);
  const ocp::Solution simulated = ocp::evaluate(p, m, collocation::command_of(s.trajectory, p));
  EXPECT_LE(simulated.range_excess, ocp::kRangeTolerance);
  EXPECT_NEAR(simulated.objective, s.objective, 1e-3 * s.objective);
  // A finer first mesh: the same optimum to the discretization error.
  collocation::CollocationOptions fine;
  fine.intervals = 300;
  const ocp::Solution finer = collocation::solve_collocation(p, fine);
  ASSERT_TRUE(ocp::answered(finer.status)) << finer.message;
  EXPECT_NEAR(finer.objective, s.objective, 2e-3 * s.objective);
  EXPECT_EQ(s.optimality.verdict, ocp::Verdict::local_only) << s.optimality.note;
}

TEST(JointRange, SwitchingTimesKeepItAndMatchCollocation) {
  // Case A within ±0.3 rad: the switching-time search keeps every arc's extremes of q inside
  // (q's extrema watched, their gradients exact). At four switches it reaches collocation's
  // command (the same four switches to 1 ms) and beats it by its discretization error.
  ocp::Problem p = case_a();
  p.joint.link.range = model::Range{-0.3, 0.3};
  const model::JointModel m = p.model();
  ocp::Problem by_collocation = p;
  by_collocation.solver.method = ocp::SolverMethod::collocation;
  const ocp::Solution direct = solve::solve(by_collocation);
  ASSERT_TRUE(ocp::answered(direct.status)) << direct.message;
  sto::StoOptions o;
  o.switches = 4;
  const ocp::Solution s = sto::solve_switching_time(p, o);
  ASSERT_EQ(s.status, ocp::Status::converged) << s.message;
  EXPECT_LE(s.range_excess, ocp::kRangeTolerance);
  EXPECT_GE(s.objective, direct.objective_simulated - 1e-9);
  EXPECT_NEAR(s.objective, direct.objective_simulated, 1e-3 * s.objective);
  ASSERT_EQ(s.switch_times.size(), direct.switch_times.size());
  for (std::size_t k = 0; k < s.switch_times.size(); ++k)
    EXPECT_NEAR(s.switch_times[k], direct.switch_times[k], 1e-3);
  // The range is active: without it the optimum is faster.
  const ocp::Solution free = solve::solve(case_a());
  EXPECT_GT(free.objective, s.objective + 1.0);
  // `auto` runs both (the certificate does not check the contacts) and returns the better.
  const ocp::Solution chosen = solve::solve(p);
  ASSERT_TRUE(ocp::answered(chosen.status)) << chosen.message;
  EXPECT_GE(chosen.objective, direct.objective_simulated - 1e-9);
  EXPECT_LE(chosen.range_excess, ocp::kRangeTolerance);
}

TEST(TableSpring, ACommandThatLeavesTheTableIsInfeasibleAndSaysWhere) {
  // The measured SEA (table over ±0.3 rad, extrapolation: error): one switch at 0.3 s swings φ
  // to 0.46 rad. A simulation past the table is no motion of the joint: infeasible, with the
  // table's range in the message. Its own optimum stays inside.
  ocp::Problem p = measured_sea();
  const model::JointModel m = p.model();
  const ocp::Solution out =
      ocp::evaluate(p, m,
                    sim::bang_bang({0.3}, sim::Level::upper, p.motor_velocity.min,
                                   p.motor_velocity.max, p.final_time));
  EXPECT_EQ(out.status, ocp::Status::infeasible);
  EXPECT_GT(out.max_abs_deflection, 0.4);
  EXPECT_NE(out.message.find("table [-0.3, 0.3] rad"), std::string::npos) << out.message;
  const ocp::Solution inside = ocp::evaluate(
      p, m,
      sim::bang_bang({0.05}, sim::Level::upper, p.motor_velocity.min, p.motor_velocity.max, 0.1));
  ASSERT_LT(inside.max_abs_deflection, 0.3);
  EXPECT_EQ(inside.status, ocp::Status::converged) << inside.message;
  // The same command with `extrapolation: linear` is a motion of the joint (end slopes).
  p.joint.spring.table = testing::measured_table(true);
  const ocp::Solution linear =
      ocp::evaluate(p, p.model(),
                    sim::bang_bang({0.3}, sim::Level::upper, p.motor_velocity.min,
                                   p.motor_velocity.max, p.final_time));
  EXPECT_EQ(linear.status, ocp::Status::converged) << linear.message;
}

TEST(MotorVelocityLimit, TheTorqueLimitedSeaKeepsItAndTheAnswerChanges) {
  ocp::Problem p = measured_sea();
  const ocp::Solution free = solve::solve(p);
  ASSERT_TRUE(ocp::answered(free.status)) << free.message;
  const model::JointModel free_model = p.model();
  const int i_theta_dot = free_model.theta_dot_index();
  const double fastest =
      max_over_rows(free.trajectory, [&](const Vector& x) { return std::abs(x[i_theta_dot]); });
  ASSERT_GT(fastest, 12.0);  // twice the 6 rad/s command: the clip winds θ_d − θ up
  p.joint.motor.velocity_limit = 8.0;
  const model::JointModel m = p.model();
  const ocp::Solution s = solve::solve(p);
  ASSERT_TRUE(ocp::answered(s.status)) << s.message;
  // auto runs the switching-time search (every arc's extremes of θ̇ kept) and collocation, and
  // returns the better: collocation's here, whose command rides the limit (15.17 rad/s against
  // the best bang-bang command's 14.06).
  EXPECT_EQ(s.method, "collocation");
  ocp::Problem by_sto = p;
  by_sto.solver.method = ocp::SolverMethod::switching_time;
  const ocp::Solution bang = solve::solve(by_sto);
  ASSERT_TRUE(ocp::answered(bang.status)) << bang.message;
  EXPECT_LE(bang.motor_velocity_excess, 8.0 * ocp::kMotorVelocityTolerance) << bang.message;
  EXPECT_GE(s.objective, bang.objective - 1e-9);
  EXPECT_LT(s.objective, free.objective - 0.5);
  EXPECT_LE(max_over_rows(s.trajectory, [&](const Vector& x) { return std::abs(x[i_theta_dot]); }),
            8.0 * (1.0 + ocp::kMotorVelocityTolerance));
  EXPECT_LE(s.motor_velocity_excess, 8.0 * ocp::kMotorVelocityTolerance) << s.message;
  EXPECT_LE(s.deflection_excess, 1e-4) << s.message;  // the table's range holds too
}

}  // namespace
}  // namespace vsaopt

namespace vsaopt {
namespace {

ocp::Objective ball_throw(double radius, double height) {
  ocp::Objective o;
  o.kind = ocp::ObjectiveKind::throw_distance;
  o.ball = {radius, height, 9.81};
  return o;
}

TEST(ThrowDistance, LandingPointAndGradientMatchTheFlightAndDifferences) {
  const model::JointModel m(testing::linear_joint(model::MotorKind::velocity_source));
  const ocp::Objective o = ball_throw(0.3, 1.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-1.5, 1.5), speed(-10.0, 10.0);
  for (int trial = 0; trial < 100; ++trial) {
    Vector x = Vector::Zero(3);
    x[m.q_index()] = angle(rng);
    x[m.q_dot_index()] = speed(rng);
    Vector g;
    const double d = ocp::terminal_value(o, m, x, &g);
    // The flight integrated step by step (semi-implicit Euler, h = 1e-6 s) from the release.
    const double q = x[m.q_index()], w = x[m.q_dot_index()];
    double px = 0.3 * std::sin(q), py = 1.0 - 0.3 * std::cos(q);
    const double vx = 0.3 * w * std::cos(q);
    double vy = 0.3 * w * std::sin(q);
    const double h = 1e-6;
    while (py > 0.0) {
      vy -= 9.81 * h;
      px += vx * h;
      py += vy * h;
    }
    EXPECT_NEAR(d, px, 1e-4 * (1.0 + std::abs(vx))) << "trial " << trial;  // O(h·|v|)
    for (int i : {m.q_index(), m.q_dot_index()}) {
      const double e = 1e-6;
      Vector xp = x, xm = x;
      xp[i] += e;
      xm[i] -= e;
      EXPECT_NEAR(g[i], (ocp::terminal_value(o, m, xp) - ocp::terminal_value(o, m, xm)) / (2 * e),
                  1e-7 * (1.0 + std::abs(g[i])));
    }
    EXPECT_EQ(g[m.theta_index()], 0.0);
  }
}

TEST(ThrowDistance, StoAndCollocationAgreeOnALinearJointAndBothPassTheCertificate) {
  ocp::Problem p = case_a();
  p.objective = ball_throw(0.3, 1.0);
  const ocp::Solution sto = sto::solve_switching_time(p);
  ocp::Problem by_collocation = p;  // through solve(), which certifies every answer
  by_collocation.solver.method = ocp::SolverMethod::collocation;
  const ocp::Solution direct = solve::solve(by_collocation);
  ASSERT_TRUE(ocp::answered(sto.status) && ocp::answered(direct.status))
      << sto.message << " | " << direct.message;
  // Two methods, one optimum (1.0932 m): collocation's discretization error is ~1e-6 m here.
  EXPECT_NEAR(sto.objective, direct.objective, 1e-5 * sto.objective);
  EXPECT_EQ(sto.optimality.verdict, ocp::Verdict::pmp_consistent) << sto.optimality.note;
  EXPECT_EQ(direct.optimality.verdict, ocp::Verdict::pmp_consistent) << direct.optimality.note;
  ASSERT_TRUE(sto.release.has_value());
  EXPECT_NEAR(sto.release->distance, sto.objective, 1e-12);
}

TEST(ThrowDistance, AFreeReleaseIsStationary) {
  // Case A's joint throwing a ball, the release instant free in [0.3, 2] s. Its deflection limit
  // caps the link's speed (q̇ ≤ v + ω φ_max = 2 rad/s, Sec. 4): more time buys no more speed,
  // only a choice of the release angle, so the release is a true free variable.
  ocp::Problem p = case_a();
  p.objective = ball_throw(0.3, 1.0);
  p.joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
  p.joint.deflection_limit.value = 0.1;
  p.final_time_range = model::Range{0.3, 2.0};
  p.final_time = 2.0;
  const ocp::Solution sto = sto::solve_switching_time(p);
  ASSERT_TRUE(ocp::answered(sto.status)) << sto.message;
  ASSERT_GT(sto.final_time, 0.3 + 1e-3);  // released inside the range
  ASSERT_LT(sto.final_time, 2.0 - 1e-3);
  // d(distance)/dt_f = 0 there: hold the last level a little longer or stop a little earlier
  // and the ball lands no farther (to second order).
  const model::JointModel m = p.model();
  auto landing = [&](double t_f) {
    ocp::Problem q = p;
    q.final_time_range.reset();
    q.final_time = t_f;
    std::vector<double> switches;
    for (double t : sto.switch_times) switches.push_back(std::min(t, t_f));
    return ocp::evaluate(q, m,
                         sim::bang_bang(switches, sto.first_level, p.motor_velocity.min,
                                        p.motor_velocity.max, t_f, std::nullopt, sto.rest_until))
        .objective;
  };
  const double dt = 1e-4;
  const double slope = (landing(sto.final_time + dt) - landing(sto.final_time - dt)) / (2 * dt);
  const double curvature =
      (landing(sto.final_time + dt) - 2 * landing(sto.final_time) + landing(sto.final_time - dt)) /
      (dt * dt);
  // The search stops within ~1e-6 s of the stationary instant: slope ≈ |curvature|·1e-6, and
  // the distance moves by ~2 m/s of ball speed per second of release elsewhere.
  EXPECT_LT(std::abs(slope), 1e-4 * std::max(1.0, std::abs(curvature))) << slope;
  EXPECT_LT(curvature, 0.0);  // a maximum
}

TEST(Hitting, CollocationReachesThePositionExactlyAtTfAndNotBefore) {
  ocp::Problem p = case_a();
  p.objective.kind = ocp::ObjectiveKind::link_velocity_at;
  p.objective.position = 0.5;
  p.final_time_range = model::Range{0.1, 1.2};
  p.solver.method = ocp::SolverMethod::collocation;
  const ocp::Solution s = solve::solve(p);
  ASSERT_TRUE(ocp::answered(s.status)) << s.message;
  const model::JointModel m = p.model();
  // The simulated command reaches 0.5 rad first at t_f (to 1e-3 of t_f) and not before.
  EXPECT_NEAR(s.hit_time, s.final_time, 1e-3 * s.final_time) << s.message;
  const sim::Trajectory& tr = s.trajectory;
  for (int j = 0; j + 1 < tr.size(); ++j) ASSERT_LT(tr.x(j, m.q_index()), 0.5) << "row " << j;
  EXPECT_NEAR(tr.x(tr.size() - 1, m.q_index()), 0.5, 1e-8);
  // Against the link-velocity optimum through the same position: the hit cannot be faster than
  // the fastest q̇(t_f) over every t_f in the range with q(t_f) free.
  ocp::Problem free = case_a();
  const double bound = solve::solve(free).objective;
  EXPECT_GT(s.objective, 0.5 * bound);
  EXPECT_LE(s.objective, bound + 1e-6);
}

}  // namespace
}  // namespace vsaopt

namespace vsaopt {
namespace {

TEST(TableSpring, SettingsSampledFromALinearSpringAreThatVariableStiffnessJoint) {
  // K_J = s: the blend across settings is exact for a torque linear in s, so the table is the
  // linear joint with an adjustable K_J (case F): same f and Jacobians everywhere.
  model::JointParams linear = testing::linear_joint(model::MotorKind::pt2_jtf);
  linear.spring.adjustable = model::Range{25.0, 400.0};
  std::vector<double> settings{25.0, 60.0, 150.0, 400.0}, phi{-1.0, -0.2, 0.0, 0.5, 1.0};
  std::vector<model::MonotoneCubic> curves;
  for (double k : settings) {
    std::vector<double> tau;
    for (double p : phi) tau.push_back(k * p);
    curves.emplace_back(phi, tau);
  }
  model::JointParams table = linear;
  table.spring = model::SpringParams{};
  table.spring.kind = model::SpringKind::table;
  table.spring.table = std::make_shared<model::SpringTable>(settings, curves, true);
  table.spring.setting = linear.spring.stiffness;
  table.spring.adjustable = linear.spring.adjustable;
  const model::JointModel a(linear), b(table);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), k(25.0, 400.0);
  for (int trial = 0; trial < 200; ++trial) {
    Vector x(5), u(2);
    for (int i = 0; i < 5; ++i) x[i] = unit(rng);
    u << unit(rng), k(rng);
    const model::Mode mode = a.mode_at(x, u);
    Vector fa(5), fb(5);
    model::Matrix ax(5, 5), au(5, 2), bx(5, 5), bu(5, 2);
    a.f_and_jacobians(x, u, mode, fa, ax, au);
    b.f_and_jacobians(x, u, mode, fb, bx, bu);
    // Rounding of four-term blends of ~400 N m values: 1e-12 relative to the largest entry.
    EXPECT_LT((fa - fb).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + fa.lpNorm<Eigen::Infinity>()));
    EXPECT_LT((ax - bx).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + ax.lpNorm<Eigen::Infinity>()));
    EXPECT_LT((au - bu).lpNorm<Eigen::Infinity>(), 1e-12 * (1 + au.lpNorm<Eigen::Infinity>()));
    const double phi_x = x[a.theta_index()] - x[a.q_index()];
    EXPECT_NEAR(model::spring_potential(table.spring, phi_x, u[1]),
                model::spring_potential(linear.spring, phi_x, u[1]), 1e-12 * u[1]);
  }
}

TEST(TableSpring, SettingsSampledFromTheQaSpringConvergeToItBetweenSettings) {
  // At the table's own deflections only the blend across settings errs: halving the settings'
  // spacing must shrink its error about eightfold (cubic Hermite with three-point slopes is
  // third order), and every blend stays increasing in φ.
  const model::SpringParams qa = model::qa_joint_preset().spring;
  const double deg = 0.017453292519943295;
  auto worst_error = [&](const model::SpringParams& t) {
    double worst = 0.0;
    for (double s = 3.0; s <= 15.0; s += 0.1)
      for (int i = 0; i <= 20; ++i) {
        const double phi = -0.3 + 0.03 * i;
        const double exact = model::spring_torque(qa, phi, s * deg).tau;
        worst = std::max(worst, std::abs(model::spring_torque(t, phi, s * deg).tau - exact) /
                                    (1.0 + std::abs(exact)));
      }
    return worst;
  };
  const model::SpringParams coarse = testing::qa_sampled_at_settings(5),
                            fine = testing::qa_sampled_at_settings(9);
  const double e5 = worst_error(coarse), e9 = worst_error(fine);
  EXPECT_LT(e5, 0.1) << e5;  // 3° apart: c Δσ = 0.79 in the exponent of e^{−cσ}
  EXPECT_LT(e9, e5 / 6.0) << e5 << " -> " << e9;
  EXPECT_GT(coarse.table->least_stiffness().slope, 0.0);
  EXPECT_GT(fine.table->least_stiffness().slope, 0.0);
}

}  // namespace
}  // namespace vsaopt

namespace vsaopt {
namespace {

TEST(LinkLoad, AStartHeldUnderGravityIsWhereEveryMethodStarts) {
  // Case A's joint hanging under m g l = 30 N m, held at rest at q = 0.6 rad: the switching-time
  // search's own value (its sensitivities' integration) must equal a plain simulation of its
  // command from that start, and collocation must find the same optimum.
  ocp::Problem p = case_a();
  p.joint.link.gravity_torque = 30.0;
  p.joint.initial_position = 0.6;
  const ocp::Solution sto = sto::solve_switching_time(p);
  ASSERT_TRUE(ocp::answered(sto.status)) << sto.message;
  const model::JointModel m = p.model();
  ASSERT_EQ(sto.rest_until, 0.0);  // the search's evaluation below knows no rest
  const auto e = sto::evaluate_switching(m, sto.switch_times, sto.first_level, -1.0, 1.0,
                                         sto.final_time, p.simulation, false, nullptr, p.objective);
  ASSERT_TRUE(e.ok) << e.message;
  const ocp::Solution simulated =
      ocp::evaluate(p, m,
                    sim::bang_bang(sto.switch_times, sto.first_level, -1.0, 1.0, sto.final_time,
                                   std::nullopt, sto.rest_until));
  // Both integrate the same command at the default 1e-11 tolerance.
  EXPECT_NEAR(e.q_dot, simulated.objective, 1e-8 * std::abs(simulated.objective));
  EXPECT_NEAR(sto.objective, simulated.objective, 1e-8 * std::abs(simulated.objective));
  ocp::Problem by_collocation = p;
  by_collocation.solver.method = ocp::SolverMethod::collocation;
  const ocp::Solution direct = solve::solve(by_collocation);
  ASSERT_TRUE(ocp::answered(direct.status)) << direct.message;
  EXPECT_NEAR(direct.objective, sto.objective, 1e-4 * std::abs(sto.objective));
  EXPECT_NE(sto.optimality.verdict, ocp::Verdict::inconsistent) << sto.optimality.note;
}

TEST(Hitting, ACommandThatStopsShortIsAMissAndALateOneIsNoHit) {
  // u = 1 on case A's joint reaches 0.5 rad at t* ≈ 0.415 s.
  ocp::Problem p = case_a();
  p.objective.kind = ocp::ObjectiveKind::link_velocity_at;
  p.objective.position = 0.5;
  const model::JointModel m = p.model();
  auto run = [&](double t_f) {
    return ocp::evaluate(p, m, sim::bang_bang({}, sim::Level::upper, -1.0, 1.0, t_f));
  };
  const ocp::Solution reached = run(0.6);
  ASSERT_EQ(reached.status, ocp::Status::converged) << reached.message;
  const double t_hit = reached.hit_time;
  EXPECT_GT(t_hit, 0.3);
  EXPECT_LT(t_hit, 0.5);
  // Ending 1 % before the hit: beyond the hold of kHitTimeTolerance, a miss.
  const ocp::Solution short_of_it = run(0.99 * t_hit);
  EXPECT_EQ(short_of_it.status, ocp::Status::infeasible) << short_of_it.message;
  EXPECT_TRUE(std::isnan(short_of_it.objective));
  // Ending a hundredth of the tolerance before it: the hold finds the hit, and says so.
  const ocp::Solution just_short = run(t_hit * (1.0 - 1e-5));
  EXPECT_EQ(just_short.status, ocp::Status::converged);
  EXPECT_NEAR(just_short.hit_time, t_hit, 1e-9);
  EXPECT_NE(just_short.message.find("after t_f"), std::string::npos) << just_short.message;
}

}  // namespace
}  // namespace vsaopt
