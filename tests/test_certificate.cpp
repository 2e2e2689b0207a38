// The optimality certificate (pmp::certify) against what it can be checked by exactly, and the
// global phase on the examples issue 13 was filed with.

#include <gtest/gtest.h>

#include <numbers>

#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/pmp/certificate.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

ocp::Problem example(const std::string& name) {
  return io::load_problem(std::string(VSAOPT_SOURCE_DIR) + "/examples/" + name + ".yaml");
}

// On a linear joint the costates do not depend on the command, and q̇(t_f) = ∫ s u dt is linear
// in it: the certificate's first-order gain of any command is exactly its gap to the PMP
// optimum, ∫ s (u* − u) dt. A command with every switch 50 ms late must show that gap (within
// 10 %: the samples next to each of its switches are not checked, ~2 of the ~40 on which it
// loses), and the PMP optimum itself none.
TEST(Certificate, FirstOrderGainIsTheGapToThePmpOptimumOnALinearJoint) {
  const ocp::Problem p = example("case_d");
  const model::JointModel m = p.model();
  const ocp::Solution best = pmp::solve_pmp(p);
  ASSERT_EQ(best.status, ocp::Status::optimal);
  std::vector<double> late = best.switch_times;
  for (double& t : late) t += 0.05;
  const auto command =
      sim::bang_bang(late, best.first_level, p.motor_velocity.min, p.motor_velocity.max, 1.2);
  ocp::Solution s = ocp::evaluate(p, m, command);
  pmp::certify(p, m, command, {}, s);
  const double gap = best.objective - s.objective;
  ASSERT_GT(gap, 0.1);
  EXPECT_EQ(s.optimality.verdict, ocp::Verdict::inconsistent) << s.optimality.note;
  EXPECT_NEAR(s.optimality.sign_gain, gap, 0.1 * gap);

  const auto optimal = sim::bang_bang(best.switch_times, best.first_level, p.motor_velocity.min,
                                      p.motor_velocity.max, 1.2);
  ocp::Solution o = ocp::evaluate(p, m, optimal);
  pmp::certify(p, m, optimal, {}, o);
  EXPECT_EQ(o.optimality.verdict, ocp::Verdict::pmp_consistent) << o.optimality.note;
  EXPECT_LT(o.optimality.sign_gain, 1e-6 * best.objective);
  EXPECT_GT(o.optimality.checked_share, 0.99);
}

// The switching-time global phase on case D without a limit finds the PMP optimum from its
// starts and certifies it; its switch residual (∂q̇/∂τ by the costates) vanishes there.
TEST(Certificate, GlobalPhaseFindsAndCertifiesTheLinearOptimum) {
  ocp::Problem p = example("case_d");
  p.simulation.samples = 11;
  const ocp::Solution exact = pmp::solve_pmp(p);
  const ocp::Solution s = sto::solve_switching_time(p);
  ASSERT_EQ(s.status, ocp::Status::converged) << s.message;
  EXPECT_NEAR(s.objective, exact.objective, 1e-9 * exact.objective);
  EXPECT_EQ(s.optimality.verdict, ocp::Verdict::pmp_consistent) << s.optimality.note;
  EXPECT_GT(s.optimality.starts, 3);
  // ∂q̇/∂τ through λ on a 1001-sample grid: a switch lies up to one sample (1.2 ms) from the
  // sample where it is read, and |ṡ Δu| ~ 2 ω ≈ 28 rad/s² per ms there.
  EXPECT_LT(s.optimality.switch_residual, 0.05);
  // SLSQP stops within x_tolerance 1e-10 s of the optimum; ∂q̇/∂τ changes by ~ω²v·Δτ ≈ 1e-8
  // there, rounding and the search tolerance 1e-9 add ~1e-5 (measured 1.3e-5). The verdict's
  // own bar is 1e-4 q̇/t_f = 6.5e-4.
  EXPECT_LT(s.optimality.kkt_residual, 1e-4);
}

/// Issue 13's series-elastic joint with a torque-limited PD motor (M = 0.05, pt2_jtf with
/// B = 0.01, K_P = 2000, K_D = 40, 8 N m; |φ| ≤ 0.3 rad; t_f = 0.6 s) at stiffness K_J and motor
/// velocity v.
ocp::Problem torque_limited_joint(double stiffness, double v) {
  ocp::Problem p;
  p.source = "issue 13";
  p.joint.link_inertia = 0.05;
  p.joint.spring.stiffness = stiffness;
  p.joint.motor = {model::MotorKind::pt2_jtf, 0.01, 2000.0, 40.0, 8.0, std::nullopt};
  p.joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
  p.joint.deflection_limit.value = 0.3;
  p.motor_velocity = {-v, v};
  p.final_time = 0.6;
  p.simulation.samples = 11;
  return p;
}

// The joint is symmetric: a command and its mirror reach ±q̇. The global phase tries both first
// levels, so the answer is never the negative one (issue 13: −31.16 rad/s, "converged").
TEST(Certificate, MirroredCommandIsAStartOfItsOwn) {
  const ocp::Problem p = torque_limited_joint(36.0, 12.0);
  const ocp::Solution s = sto::solve_switching_time(p);
  ASSERT_TRUE(ocp::answered(s.status)) << s.message;
  EXPECT_GT(s.objective, 31.16);  // the mirrored old answer
  EXPECT_NE(s.status, ocp::Status::converged) << "the clip makes an interior command pay";
}

// Issue 13's QA-joint examples with one switch: 0.663 rad/s (σ = 8°, 85°/s, t_f = 0.47 s) and
// 0.746 rad/s (σ = 13°, 95°/s, t_f = 0.65 s) are reachable, so the answer is at least that; and
// since the joint may rest at u = 0 first, no fixed-t_f answer is below the best throw released
// earlier (t_f free in [0.2, t_f]).
TEST(Certificate, OneSwitchQaThrowsAwayFromThePaperAndTheRestFirst) {
  for (const auto& [sigma, v, t_f, reachable] :
       {std::tuple{8.0, 85.0, 0.47, 0.663}, std::tuple{13.0, 95.0, 0.65, 0.746}}) {
    ocp::Problem p;
    p.source = "issue 13";
    p.joint = model::qa_joint_preset();
    p.joint.spring.sigma = sigma * kDeg;
    p.motor_velocity = {-v * kDeg, v * kDeg};
    p.final_time = t_f;
    p.simulation.samples = 11;
    p.simulation.rel_tol = 1e-9;
    sto::StoOptions one;
    one.switches = 1;
    const ocp::Solution fixed = sto::solve_switching_time(p, one);
    ASSERT_TRUE(ocp::answered(fixed.status)) << fixed.message;
    EXPECT_GT(fixed.objective, reachable);
    EXPECT_LE(fixed.deflection_excess, 1e-8);
    ocp::Problem free = p;
    free.final_time_range = model::Range{0.2, t_f};
    const ocp::Solution earlier = sto::solve_switching_time(free, one);
    ASSERT_TRUE(ocp::answered(earlier.status)) << earlier.message;
    EXPECT_GE(fixed.objective, earlier.objective - 1e-7 * earlier.objective)
        << "released at " << earlier.final_time << " s; fixed rests until " << fixed.rest_until;
    if (fixed.rest_until > 0.0) {
      // The rest is real: the same command simulated from the schedule gives the same value.
      const ocp::Solution again =
          ocp::evaluate(p, p.model(),
                        sim::bang_bang(fixed.switch_times, fixed.first_level, p.motor_velocity.min,
                                       p.motor_velocity.max, t_f, std::nullopt, fixed.rest_until));
      EXPECT_NEAR(again.objective, fixed.objective, 1e-12);
    }
  }
}

// Issue 13: with K_J = 10 no bang-bang command with few switches keeps |φ| ≤ 0.3 rad, but the
// joint can be driven within it: `auto` must not say `infeasible` while collocation finds one.
TEST(Certificate, AutoFallsBackToCollocationBeforeSayingInfeasible) {
  const ocp::Problem p = torque_limited_joint(10.0, 6.0);
  const ocp::Solution s = solve::solve(p);
  EXPECT_TRUE(ocp::answered(s.status)) << ocp::to_string(s.status) << ": " << s.message;
  EXPECT_GT(s.objective, 6.0) << s.message;
}

}  // namespace
}  // namespace vsaopt
