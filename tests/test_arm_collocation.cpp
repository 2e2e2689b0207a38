// The arm's collocation (issue 16): a one-link arm's NLP is the single joint's, a resolved answer
// re-simulates to its value and is not below switching-time optimization on a seeded random
// arm, the deflection back-off keeps a limit between the points, and joint ranges and motor
// velocity limits are kept like the single joint's, never below a brute-force grid.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "support/arm_grid.hpp"
#include "support/joint_variants.hpp"
#include "support/nlp_check.hpp"
#include "support/one_link_arm.hpp"
#include "support/random_arms.hpp"
#include "vsaopt/collocation/arm_collocation.hpp"
#include "vsaopt/collocation/arm_transcription.hpp"
#include "vsaopt/collocation/hermite_simpson.hpp"
#include "vsaopt/solve/solve.hpp"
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

// The arm's NLP derivatives, the Hessian's structure included (only the directions along which
// the model's Jacobian changes are differenced, and only the entries that can be non-zero are
// kept), against central differences of the constraints and of the Lagrangian's gradient on
// seeded random arms: every motor kind, linear, QA and measured springs, some motors clipped at a
// torque limit, some springs adjustable, some horizons free. The NLP's Hessian is itself a central
// difference of the analytic Jacobians, the reference one of the analytic gradient: both ~1e-10
// relative to the largest entry (measured 1e-11 to 2e-10). Leaving out one differenced direction
// (tried) gives 8e-9 to 3e-8: the entries of a light link sit far below a stiff motor's, hence
// 1e-9.
TEST(ArmCollocation, NlpDerivativesMatchCentralDifferencesOnRandomArms) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    ocp::ArmProblem p = testing::random_arm(rng);
    for (model::JointParams& j : p.arm.joints) {
      if (trial % 2 == 1 && j.motor.kind != model::MotorKind::velocity_source)
        j.motor.torque_limit = 0.5;
      if (trial % 3 == 2 && j.spring.kind == model::SpringKind::linear)
        j.spring.adjustable = model::Range{0.5 * j.spring.stiffness, 1.5 * j.spring.stiffness};
    }
    if (trial % 2 == 0) p.final_time_range = model::Range{0.8 * p.final_time, p.final_time};
    // The last two: the first joint's spring a measured table of ±0.03 rad (straight beyond its
    // knots, so its curvature is found only by probes within them), the states near it.
    const bool narrow_table = trial >= 4;
    if (narrow_table) {
      std::vector<double> phi, tau;
      for (int k = -4; k <= 4; ++k) {
        phi.push_back(0.0075 * k);
        tau.push_back(40.0 * 0.0075 * k * (1.0 + 300.0 * 0.0075 * 0.0075 * k * k));
      }
      p.arm.joints[0].spring = model::SpringParams{};
      p.arm.joints[0].spring.kind = model::SpringKind::table;
      p.arm.joints[0].spring.table =
          std::make_shared<model::SpringTable>(model::MonotoneCubic(phi, tau), true);
      p.arm.joints[0].deflection_limit = model::DeflectionLimit{};
      p.arm.chain.gravity.setZero();  // the soft table need not hold the arm up
    }
    const double spread = narrow_table ? 0.01 : 0.3;
    const auto transcription = std::make_shared<collocation::ArmTranscription>(p);
    const model::Dynamics& arm = transcription->dynamics();
    const collocation::Mesh mesh = collocation::uniform_mesh(3);
    const int n = arm.state_dim(), m = arm.input_dim(), points = 2 * mesh.intervals() + 1;
    collocation::Vector z(points * (n + m) + (p.final_time_range ? 1 : 0));
    std::vector<model::Mode> modes;
    const std::vector<model::Range>& bounds = transcription->input_bounds();
    for (int j = 0; j < points; ++j) {
      auto x = z.segment(j * (n + m), n);
      auto u = z.segment(j * (n + m) + n, m);
      for (int i = 0; i < n; ++i) x[i] = transcription->initial_state()[i] + spread * d(rng);
      for (int i = 0; i < m; ++i) {
        const model::Range& r = bounds[static_cast<std::size_t>(i)];
        u[i] = 0.5 * (r.min + r.max) + 0.4 * (r.max - r.min) * d(rng);
      }
      modes.push_back(arm.mode_at(x, u));
    }
    if (p.final_time_range) z[z.size() - 1] = 0.9 * p.final_time;
    const collocation::HermiteSimpson nlp(transcription, mesh, modes, 1e-5);
    ASSERT_EQ(nlp.variable_count(), z.size());
    collocation::Vector mu(nlp.constraint_count());
    for (Eigen::Index i = 0; i < mu.size(); ++i) mu[i] = 10.0 * d(rng);
    ASSERT_TRUE(testing::hessian_is_lower(nlp));
    const testing::NlpDerivativeErrors e = testing::nlp_derivative_errors(nlp, z, mu);
    // A table's cubic pieces meet with a jump in τ'': a central difference across a knot is
    // O(h) off there (measured up to 8.5e-10), hence 1e-8 on those arms; without the small
    // probes their Hessian error was 1 (tried).
    const double tolerance = narrow_table ? 1e-8 : 1e-9;
    EXPECT_LT(e.jacobian, tolerance) << "trial " << trial;
    EXPECT_LT(e.hessian, tolerance) << "trial " << trial;
    std::printf("trial %d: %d states, Jacobian error %.2g, Hessian error %.2g\n", trial, n,
                e.jacobian, e.hessian);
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
  EXPECT_NE(s.message.find("kept inside the limits (j0's phi by"), std::string::npos) << s.message;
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

// Every answer re-simulates to its value: where the check's simulation fails (here: one
// integrator step per control segment, far too few for the stiff PD motor), the NLP's answer is
// unchecked and takes the check's status, never `converged`.
TEST(ArmCollocation, AnAnswerWhoseCheckCannotSimulateIsNotConverged) {
  ocp::ArmProblem p = testing::one_link_arm(testing::linear_joint(model::MotorKind::pt2_jtf), 0.5);
  const chain::ArmModel arm = p.model();
  ocp::ArmCommand hold;
  hold.switch_times = {{}};
  hold.first = {sim::Level::upper};
  const ocp::ArmSolution start = ocp::evaluate_arm(p, arm, ocp::arm_bang_bang(p, arm, hold, 0.5));
  ASSERT_EQ(start.status, ocp::Status::converged) << start.message;
  p.simulation.max_steps = 1;
  collocation::CollocationOptions options = collocation::arm_collocation_defaults();
  options.refinements = 0;
  const ocp::ArmSolution s = collocation::solve_arm_collocation(p, options, &start.trajectory);
  ASSERT_NE(s.message.find("simulating the command failed"), std::string::npos) << s.message;
  EXPECT_EQ(s.status, ocp::Status::failed) << s.message;
  EXPECT_TRUE(std::isnan(s.objective_simulated));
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

// A one-link arm's joint range and PD motor velocity limit are kept as the single joint's
// methods keep them (theory.md §12–13): the velocity source with a range against switching-time
// optimization (bang-bang arcs, the range kept per arc: an independent method), the PD motor with
// both against the single joint's collocation (its own back-off rule). Seen when written:
// 2.8409601 against 2.8413007 rad/s (1.2e-4 relative: the points 2.5e-5 rad inside the range and
// the mesh's local error), 2.6030254 against 2.6030513 rad/s (1e-5; 2.6027446 before the relaxing
// round, whose margins shrink θ̇'s from 2.8e-4 to 8.9e-5 rad/s: the relaxing round is what passes
// the 1e-4); both commands keep the bounds in an independent simulation, and both are active.
TEST(ArmCollocation, AOneLinkArmKeepsItsRangeAndMotorVelocityLimitAsTheSingleJointDoes) {
  for (model::MotorKind motor : {model::MotorKind::velocity_source, model::MotorKind::pt2_jtf}) {
    const bool pd = motor != model::MotorKind::velocity_source;
#ifdef VSAOPT_SANITIZER_BUILD
    if (pd) continue;  // ~10 s in release: the memory checks take the velocity source's path
#endif
    model::JointParams joint = testing::linear_joint(motor);
    joint.link.range = model::Range{-0.1, 0.1};  // both bind: free, q̇(t_f) is 5.9 rad/s
    if (pd) joint.motor.velocity_limit = 0.8;
    ocp::Problem single;
    single.source = "test";
    single.joint = joint;
    single.motor_velocity = {-1.0, 1.0};
    single.final_time = 0.9;
    single.solver.method = pd ? ocp::SolverMethod::collocation : ocp::SolverMethod::switching_time;
    const ocp::Solution a = solve::solve(single);
    ASSERT_EQ(a.status, ocp::Status::converged) << a.message;
    const ocp::ArmProblem p = testing::one_link_arm(joint, 0.9);
    const ocp::ArmSolution b = collocation::solve_arm_collocation(p);
    ASSERT_EQ(b.status, ocp::Status::converged) << b.message;
    std::printf("%s: arm %.8g rad/s, single joint %.8g rad/s (%s)\n", pd ? "pt2_jtf" : "velocity",
                b.objective_simulated, a.objective, a.method.c_str());
    EXPECT_NEAR(b.objective_simulated, a.objective, (pd ? 1e-4 : 5e-4) * std::abs(a.objective));
    const chain::ArmModel arm = p.model();
    const collocation::ArmTranscription transcription(p);
    const ocp::ArmSolution again = ocp::evaluate_arm(
        p, arm, collocation::command_of(b.trajectory, transcription.input_bounds()));
    EXPECT_LE(again.range_excess[0], ocp::kRangeTolerance);
    EXPECT_GT(again.range_excess[0], -1e-3);  // active: the range is what holds the answer
    if (pd) {
      EXPECT_LE(again.motor_velocity_excess[0], ocp::kMotorVelocityTolerance * 0.8);
      EXPECT_GT(again.motor_velocity_excess[0], -1e-3 * 0.8);  // active too
    }
  }
}

// Joint ranges are state bounds of the arm's NLP at its points, backed off so that the motion
// between them keeps them too (theory.md §13). On seeded random two-link arms with velocity-source
// motors (the first two of the seed of the resolved answer above) whose ranges cut the free
// answer's swing, the answer keeps every range in an independent simulation of its command and is
// not below the best range-keeping command of one switch per joint on a grid (a brute-force lower
// bound on the optimum). Seen when written: free 14.598 and 13.187 m/s, with the ranges 10.632 and
// 9.0514 m/s (the second's command 3.8e-5 rad inside j0's range after the relaxing round; 9.0455
// before it, 1.1e-3 inside), 3–5 s each; the grid's
// best 9.5058 m/s on the first, none in range on the second (its j0 range is ±0.47 rad).
TEST(ArmCollocation, KeepsJointRangesAndIsNotBelowABruteForceGrid) {
#ifdef VSAOPT_SANITIZER_BUILD
  GTEST_SKIP() << "~20 s in release; the one-link test above takes the same code under ASan";
#endif
  const int arms = 2;
  std::mt19937 rng(11);
  int compared = 0;
  for (int trial = 0; trial < arms; ++trial) {
    ocp::ArmProblem p = testing::random_arm(rng, false, 2);
    for (auto& j : p.arm.joints) j.motor.kind = model::MotorKind::velocity_source;
    p.final_time = 0.25;
    const ocp::ArmSolution free = collocation::solve_arm_collocation(p);
    ASSERT_TRUE(std::isfinite(free.objective_simulated)) << free.message;
    // Each range: the joint's start ± 40–80 % of how far the free answer swings it.
    const chain::ArmModel free_arm = p.model();
    for (int i = 0; i < 2; ++i) {
      const Eigen::VectorXd q = free.trajectory.x.col(free_arm.q_index(i));
      const double q0 = q[0], swing = (q.array() - q0).abs().maxCoeff();
      const double reach = std::uniform_real_distribution<>(0.4, 0.8)(rng) * swing;
      p.arm.joints[static_cast<std::size_t>(i)].link.range = model::Range{q0 - reach, q0 + reach};
    }
    const ocp::ArmSolution s = collocation::solve_arm_collocation(p);
    ASSERT_TRUE(std::isfinite(s.objective_simulated)) << "trial " << trial << ": " << s.message;
    const chain::ArmModel arm = p.model();
    const collocation::ArmTranscription transcription(p);
    auto simulated = [&](const ocp::ArmSolution& answer) {
      return ocp::evaluate_arm(
          p, arm, collocation::command_of(answer.trajectory, transcription.input_bounds()));
    };
    // The premise: the free answer's command swings past a range.
    const ocp::ArmSolution free_again = simulated(free);
    EXPECT_GT(std::max(free_again.range_excess[0], free_again.range_excess[1]), 1e-3);
    const ocp::ArmSolution again = simulated(s);
    ASSERT_EQ(again.status, ocp::Status::converged) << again.message;
    std::printf("trial %d: free %.8g m/s, ranged %.8g m/s (%s), range excess %.3g, %.3g rad\n",
                trial, free.objective_simulated, s.objective_simulated,
                std::string(ocp::to_string(s.status)).c_str(), again.range_excess[0],
                again.range_excess[1]);
    EXPECT_EQ(again.objective, s.objective_simulated) << "trial " << trial;
    ASSERT_EQ(s.status, ocp::Status::converged) << "trial " << trial << ": " << s.message;
    for (int i = 0; i < 2; ++i)
      EXPECT_LE(again.range_excess[static_cast<std::size_t>(i)], ocp::kRangeTolerance)
          << "trial " << trial << ", joint " << i;
    const double grid = testing::best_grid_command_within_limits(p);
    std::printf("trial %d: best grid command in range %.8g m/s\n", trial, grid);
    if (!std::isfinite(grid)) continue;  // no grid command keeps the ranges: nothing to compare
    ++compared;
    EXPECT_GE(s.objective_simulated, grid - 1e-4 * std::abs(grid)) << "trial " << trial;
  }
  EXPECT_GT(compared, 0);  // the premise: the grid bounded some answer
}

}  // namespace
}  // namespace vsaopt
