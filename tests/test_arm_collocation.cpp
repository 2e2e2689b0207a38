// The arm's collocation (issue 16): a one-link arm's NLP is the single joint's, a resolved answer
// re-simulates to its value and is not below switching-time optimization on a seeded random
// arm, the deflection back-off keeps a limit between the points, and what it cannot constrain
// yet is refused.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "support/joint_variants.hpp"
#include "support/one_link_arm.hpp"
#include "support/random_arms.hpp"
#include "vsaopt/collocation/arm_collocation.hpp"
#include "vsaopt/collocation/arm_transcription.hpp"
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

TEST(ArmCollocation, TheBackOffKeepsTheDeflectionLimitBetweenThePoints) {
  // A seeded random two-link arm whose shoulder deflection rides its limit. Seen when written:
  // without the back-off the resolved answer (15.126935 m/s) overshoots the limit between its
  // points by 3.1e-6 rad when simulated; with it the points keep 3.3e-5 rad inside and the
  // command 2.6e-5 rad inside, at 15.12664 m/s (2e-5 relative less).
  std::mt19937 rng(7);
  const ocp::ArmProblem p = testing::random_arm(rng, true, 2);
  const collocation::ArmTranscription transcription(p);
  ASSERT_FALSE(transcription.deflection_rows().empty());
  auto simulated = [&](const ocp::ArmSolution& s) {  // the command, by the accurate integrator
    ocp::ArmProblem at = p;
    at.final_time = s.final_time;
    return ocp::evaluate_arm(at, transcription.arm(),
                             collocation::command_of(s.trajectory, transcription.input_bounds()));
  };
  collocation::CollocationOptions options = collocation::arm_collocation_defaults();
#ifdef VSAOPT_SANITIZER_BUILD
  options.refinements = 1;  // the back-off's code once, for the memory checks (~10 s in release)
#else
  // The premise: without the back-off (no simulation between meshes) the answer's command
  // leaves the limit between the points.
  collocation::CollocationOptions plain = options;
  plain.resimulate = false;
  const ocp::ArmSolution over = collocation::solve_arm_collocation(p, plain);
  ASSERT_EQ(over.status, ocp::Status::converged) << over.message;
  const ocp::ArmSolution over_simulated = simulated(over);
  ASSERT_EQ(over_simulated.status, ocp::Status::converged) << over_simulated.message;
  EXPECT_GT(over_simulated.deflection_excess[0], ocp::kDeflectionTolerance);
#endif
  const ocp::ArmSolution s = collocation::solve_arm_collocation(p, options);
  ASSERT_TRUE(std::isfinite(s.objective_simulated)) << s.message;
  EXPECT_NE(s.message.find("kept inside the deflection limits"), std::string::npos) << s.message;
  // The answer's own deflection report and an independent simulation of its command agree, and
  // both keep every limit (the simulation's peaks are exact: φ̇ is watched).
  const ocp::ArmSolution again = simulated(s);
  ASSERT_EQ(again.status, ocp::Status::converged) << again.message;
  for (std::size_t i = 0; i < s.deflection_excess.size(); ++i) {
    EXPECT_LE(s.deflection_excess[i], ocp::kDeflectionTolerance) << "joint " << i;
    EXPECT_LE(again.deflection_excess[i], ocp::kDeflectionTolerance) << "joint " << i;
  }
#ifndef VSAOPT_SANITIZER_BUILD
  ASSERT_EQ(s.status, ocp::Status::converged) << s.message;
  // Resolved as before (the error estimate's 1e-5), and the margin costs about what it moves the
  // limit by, relative: far below 1e-3.
  EXPECT_NEAR(s.objective_simulated, s.objective, 1e-5 * std::abs(s.objective)) << s.message;
  EXPECT_LT(s.objective_simulated, over_simulated.objective);
  EXPECT_GT(s.objective_simulated, over_simulated.objective * (1.0 - 1e-3));
#endif
}

// On meshes too coarse to resolve the motion (4 and 8 intervals, no refinement) the back-off
// cannot always keep the limits between the points: such an answer is never `converged`, and
// its message says by how much its command exceeds a limit (theory.md §13). Seen when written:
// 7 of the 16 exceed, by 0.03–1.31 rad: six `max_iterations` (the mesh did not resolve them)
// and one `infeasible` (seed 6 on 4 intervals: the NLP resolved on its mesh, the back-off's
// rounds could not bring its command inside), the path an answered solve over a limit takes.
TEST(ArmCollocation, AnAnswerOverALimitSaysSoAndIsNeverConverged) {
#ifdef VSAOPT_SANITIZER_BUILD
  const std::vector<int> seeds = {8};
#else
  const std::vector<int> seeds = {1, 2, 3, 4, 5, 6, 7, 8};
#endif
  int over = 0, infeasible = 0;
  for (int seed : seeds)
    for (int intervals : {4, 8}) {
      std::mt19937 rng(static_cast<unsigned>(seed));
      const ocp::ArmProblem p = testing::random_arm(rng, true, 2);
      collocation::CollocationOptions options = collocation::arm_collocation_defaults();
      options.intervals = intervals;
      options.refinements = 0;
      const ocp::ArmSolution s = collocation::solve_arm_collocation(p, options);
      SCOPED_TRACE("seed " + std::to_string(seed) + ", " + std::to_string(intervals) +
                   " intervals: " + std::string(ocp::to_string(s.status)) + ", " + s.message);
      ASSERT_TRUE(std::isfinite(s.objective_simulated));
      if (s.largest_deflection_excess() <= ocp::kDirectDeflectionTolerance) continue;
      ++over;
      infeasible += s.status == ocp::Status::infeasible;
      EXPECT_NE(s.status, ocp::Status::converged);
      EXPECT_NE(s.message.find("the simulated command still exceeds a deflection limit by"),
                std::string::npos);
    }
  EXPECT_GT(over, 0);  // the premise: some of these answers do exceed a limit
#ifndef VSAOPT_SANITIZER_BUILD
  EXPECT_GT(infeasible, 0);  // and one of them was an answer, not a search cut short
#endif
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
