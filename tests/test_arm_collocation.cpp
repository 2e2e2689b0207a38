// The arm's collocation (issue 16): a one-link arm's NLP is the single joint's, a resolved answer
// re-simulates to its value and is not below switching-time optimization on a seeded random
// arm, and what it cannot constrain yet is refused.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "support/joint_variants.hpp"
#include "support/one_link_arm.hpp"
#include "support/random_arms.hpp"
#include "vsaopt/collocation/arm_collocation.hpp"
#include "vsaopt/sto/arm_switching_time.hpp"

namespace vsaopt {
namespace {

TEST(ArmCollocation, AOneLinkArmGivesTheSingleJointsCollocation) {
  for (model::MotorKind motor : {model::MotorKind::velocity_source, model::MotorKind::pt2_jtf}) {
    model::JointParams joint = testing::linear_joint(motor);
    joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
    joint.deflection_limit.value = 0.05;
    ocp::Problem single;
    single.source = "test";
    single.joint = joint;
    single.motor_velocity = {-1.0, 1.0};
    single.final_time = 0.9;
    // One uniform mesh: the same NLP on both sides (the chain's M = I_c + m l_c² is the joint's
    // inertia to rounding), solved by IPOPT for the arm and by the internal solver (a QP) for the
    // joint, each to a scaled KKT error of 1e-9: the values agree to ~1e-8, 1e-7 allowed.
    // Not re-simulated: on this coarse mesh the simulated command falls 1e-4 short of the NLP,
    // which the arm reports as unresolved (status max_iterations) — the NLPs are compared here.
    collocation::CollocationOptions options;
    options.refinements = 0;
    options.resimulate = false;
    const ocp::Solution a = collocation::solve_collocation(single, options);
    const ocp::ArmSolution b =
        collocation::solve_arm_collocation(testing::one_link_arm(joint, 0.9), options);
    ASSERT_EQ(a.status, ocp::Status::converged) << a.message;
    ASSERT_EQ(b.status, ocp::Status::converged) << b.message;
    EXPECT_NEAR(b.objective, a.objective, 1e-7 * std::abs(a.objective));
  }
}

TEST(ArmCollocation, AResolvedAnswerReSimulatesToItsValueAndIsNotBelowSwitchingTime) {
  // A seeded random two-link arm with velocity-source motors and no deflection limits, whose
  // answer is found in ~6 s here. Seen when written: collocation 14.5983 m/s (simulated 14.5983),
  // switching-time optimization 13.98 m/s (its global phase's switch counts).
  std::mt19937 rng(11);
  ocp::ArmProblem p = testing::random_arm(rng, false, 2);
  for (auto& j : p.arm.joints) j.motor.kind = model::MotorKind::velocity_source;
  p.final_time = 0.25;
#ifdef VSAOPT_SANITIZER_BUILD
  // There the full refinement and the switching-time comparison took 185 s: one round of
  // refinement exercises the same code for the memory checks; the release build checks values.
  collocation::CollocationOptions once = collocation::arm_collocation_defaults();
  once.refinements = 1;
  const ocp::ArmSolution quick = collocation::solve_arm_collocation(p, once);
  EXPECT_TRUE(std::isfinite(quick.objective_simulated)) << quick.message;
  return;
#endif
  const ocp::ArmSolution c = collocation::solve_arm_collocation(p);
  ASSERT_EQ(c.status, ocp::Status::converged) << c.message;
  // The local error estimate held every interval to 1e-5: the NLP's motion is the simulated
  // one to about that, relative.
  EXPECT_NEAR(c.objective_simulated, c.objective, 1e-5 * std::abs(c.objective)) << c.message;
  sto::ArmStoOptions so;
  so.shooting_intervals = 0;
  const ocp::ArmSolution t = sto::solve_arm_switching_time(p, so);
  ASSERT_EQ(t.status, ocp::Status::converged) << t.message;
  EXPECT_GE(c.objective_simulated, t.objective - 1e-3 * std::abs(t.objective));
  std::printf("collocation %.8g m/s (simulated %.8g), switching-time %.8g m/s\n", c.objective,
              c.objective_simulated, t.objective);
  // Each joint's bang-bang reading has its first level and switch times inside (0, t_f).
  ASSERT_EQ(c.command.switch_times.size(), 2u);
  for (const auto& times : c.command.switch_times)
    for (double s : times) EXPECT_TRUE(s > 0.0 && s < p.final_time) << s;
}

TEST(ArmCollocation, RefusesJointRangesItCannotYetKeep) {
  std::mt19937 rng(3);
  ocp::ArmProblem p = testing::random_arm(rng, false, 2);
  p.arm.joints[1].link.range = model::Range{-1.0, 1.0};
  const ocp::ArmSolution s = collocation::solve_arm_collocation(p);
  EXPECT_EQ(s.status, ocp::Status::failed);
  EXPECT_NE(s.message.find("joint 'j1'"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("not yet constraints"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace vsaopt
