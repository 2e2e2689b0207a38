// Switching-time optimization against the PMP optimum (linear joints), and on the QA-joint
// throw with the deflection limit φ ≤ σ: SLSQP with exact gradients against the paper's
// Nelder–Mead with the penalty (42)–(43).

#include <gtest/gtest.h>

#include <numbers>

#include "support/joint_variants.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/sto/switching_time.hpp"
#include "vsaopt/sto/velocity_window.hpp"

namespace vsaopt {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Sto, ReproducesThePmpOptimumOnLinearJoints) {
  for (auto kind : {model::MotorKind::velocity_source, model::MotorKind::pt1, model::MotorKind::pt2,
                    model::MotorKind::pt2_jtf}) {
    ocp::Problem p;
    p.joint = testing::linear_joint(kind);
    p.motor_velocity = {-1.0, 1.0};
    p.final_time = 1.2;
    p.simulation.samples = 11;
    const ocp::Solution exact = pmp::solve_pmp(p);
    sto::StoOptions o;
    o.switches = static_cast<int>(exact.switch_times.size());
    const ocp::Solution sto = sto::solve_switching_time(p, o);
    ASSERT_EQ(sto.status, ocp::Status::converged) << sto.message;
    // A local method started from half periods must land on the global optimum here; 1e-9
    // relative is the PMP's own cross-check tolerance.
    EXPECT_NEAR(sto.objective, exact.objective, 1e-9 * exact.objective) << model::to_string(kind);
    ASSERT_EQ(sto.switch_times.size(), exact.switch_times.size());
    for (std::size_t k = 0; k < exact.switch_times.size(); ++k)
      EXPECT_NEAR(sto.switch_times[k], exact.switch_times[k], 1e-6) << model::to_string(kind);
    EXPECT_EQ(sto.first_level, exact.first_level);
  }
}

ocp::Problem qa_throw(double v_deg_s, double t_f) {
  ocp::Problem p;
  p.source = "test";
  p.joint = model::qa_joint_preset();
  p.motor_velocity = {-v_deg_s * kDeg, v_deg_s * kDeg};
  p.final_time = t_f;
  p.simulation.samples = 101;
  return p;
}

// "Throwing with striking out once" at 65°/s, σ = 9°: the deflection limit is active at the
// optimum and both optimizers agree; no switch time on a fine grid does better while feasible.
/// The throw of issue 4's benchmark (65°/s, σ = 9°, t_f = 0.38 s, one back-swing) by `algorithm`.
ocp::Solution one_back_swing(sto::Algorithm algorithm = sto::Algorithm::slsqp) {
  sto::StoOptions o;
  o.algorithm = algorithm;
  o.switches = 1;
  return sto::solve_switching_time(qa_throw(65.0, 0.38), o);
}

TEST(Sto, QaThrowWithOneBackSwingReachesTheDeflectionLimit) {
  const ocp::Problem p = qa_throw(65.0, 0.38);
  const ocp::Solution a = one_back_swing();
  // Bang-bang touching the limit: the certificate finds that riding it would do better
  // (collocation does), so `suboptimal` — an answer all the same.
  ASSERT_TRUE(ocp::answered(a.status)) << a.message;
  EXPECT_EQ(a.first_level, sim::Level::lower);
  EXPECT_LE(a.deflection_excess, 1e-8);
  EXPECT_GT(a.deflection_excess, -1e-6) << "the limit should be active";
  const ocp::Solution b = one_back_swing(sto::Algorithm::nelder_mead);
  ASSERT_TRUE(ocp::answered(b.status)) << b.message;
  EXPECT_NEAR(a.objective, b.objective, 1e-6 * a.objective);
  EXPECT_LT(a.iterations, b.iterations);  // gradients pay

  // Brute force over the one switch time: nothing feasible beats the optimizer.
  const model::JointModel m = p.model();
  double best_feasible = 0.0;
  for (double tau = 0.0; tau <= 0.2; tau += 0.002) {
    const ocp::Solution s =
        ocp::evaluate(p, m,
                      sim::bang_bang({tau + 1e-9}, sim::Level::lower, p.motor_velocity.min,
                                     p.motor_velocity.max, p.final_time));
    if (s.deflection_excess <= 1e-9) best_feasible = std::max(best_feasible, s.objective);
  }
  EXPECT_GE(a.objective, best_feasible - 1e-9);
}

// Issue 4's speed target is "a QA throw to 1e-6 relative optimality"; this checks the optimality
// independently: with one switch the optimum sits where the last swing's peak deflection meets σ
// (q̇(t_f) grows with the switch time there), so bisecting peak(τ) = σ with CVODES at rtol 1e-12
// — not the Runge–Kutta search integrator — gives τ* and q̇*. SLSQP must be within 1e-7 of q̇*
// (one decade inside the target), and stop soon after: 5 evaluations with the Newton step onto
// the active limit, 8 with the stall rule alone, 18 with neither (SLSQP creeping by 1e-14 s).
TEST(Sto, QaThrowIsOptimalAgainstABisectionOnTheActiveLimit) {
  const ocp::Problem p = qa_throw(65.0, 0.38);
  const ocp::Solution a = one_back_swing();
  ASSERT_TRUE(ocp::answered(a.status)) << a.message;
  // One local search (the global phase off) stops soon after reaching the limit.
  sto::StoOptions local;
  local.switches = 1;
  local.global_phase = false;
  EXPECT_LE(sto::solve_switching_time(p, local).iterations, 7);

  ocp::Problem reference = p;
  reference.simulation.method = sim::Method::adaptive;
  reference.simulation.rel_tol = 1e-12;
  reference.simulation.abs_tol = 1e-14;
  const model::JointModel m = p.model();
  auto throw_at = [&](double tau) {
    return ocp::evaluate(reference, m,
                         sim::bang_bang({tau}, sim::Level::lower, p.motor_velocity.min,
                                        p.motor_velocity.max, p.final_time));
  };
  double lo = 0.06, hi = 0.096;  // feasible / infeasible (peaks −0.028 and +0.0024 rad)
  ASSERT_LT(throw_at(lo).deflection_excess, 0.0);
  ASSERT_GT(throw_at(hi).deflection_excess, 0.0);
  while (hi - lo > 1e-13) {
    const double mid = 0.5 * (lo + hi);
    (throw_at(mid).deflection_excess <= 0.0 ? lo : hi) = mid;
  }
  const ocp::Solution best = throw_at(lo);
  EXPECT_NEAR(a.switch_times.at(0), lo, 1e-8);
  EXPECT_NEAR(a.objective, best.objective, 1e-7 * best.objective);

  // Issue 4's replanning throw: simulations at rtol 1e-6 (examples/qa_replanning.yaml) must give
  // a command within 1e-6 of the optimum (measured: 1.2e-7) and inside the limit to 1e-7 rad
  // (the deflection error at that tolerance, ~2e-8), in as few evaluations.
  ocp::Problem fast = p;
  fast.simulation.rel_tol = 1e-6;
  sto::StoOptions one = local;
  const ocp::Solution r = sto::solve_switching_time(fast, one);
  ASSERT_TRUE(ocp::answered(r.status)) << r.message;
  EXPECT_LE(r.iterations, 7);
  const ocp::Solution replanned = throw_at(r.switch_times.at(0));
  EXPECT_LT(std::abs(replanned.objective - best.objective), 1e-6 * best.objective);
  EXPECT_LT(replanned.deflection_excess, 1e-7);
}

// The best release instant: with t_f free in [0.25, 0.7] s the one-back-swing throw releases at
// 0.3800 s; no fixed t_f on a grid does better.
TEST(Sto, FreeFinalTimeFindsTheBestReleaseInstant) {
  ocp::Problem p = qa_throw(65.0, 0.7);
  p.final_time_range = model::Range{0.25, 0.7};
  sto::StoOptions o;
  o.switches = 1;
  const ocp::Solution free = sto::solve_switching_time(p, o);
  ASSERT_TRUE(ocp::answered(free.status)) << free.message;
  EXPECT_GT(free.final_time, 0.25);
  EXPECT_LT(free.final_time, 0.7);
  for (double t_f = 0.3; t_f <= 0.66; t_f += 0.06) {
    ocp::Problem fixed = qa_throw(65.0, t_f);
    const ocp::Solution s = sto::solve_switching_time(fixed, o);
    if (ocp::answered(s.status)) {
      EXPECT_GE(free.objective, s.objective - 1e-7) << "t_f = " << t_f;
    }
  }
}

TEST(Sto, AutoSwitchCountKeepsTheBestFeasible) {
  const ocp::Problem p = qa_throw(65.0, 0.38);
  sto::StoOptions one;
  one.switches = 1;
  sto::StoOptions automatic;
  automatic.max_switches = 3;
  const ocp::Solution s1 = sto::solve_switching_time(p, one);
  const ocp::Solution sa = sto::solve_switching_time(p, automatic);
  EXPECT_GE(sa.objective, s1.objective - 1e-9);
  EXPECT_LE(sa.deflection_excess, 1e-8);
}

// Fast one-back-swing throws with a rest first (t_f = 0.5 s fixed): at 104 and 106°/s the
// back-swing is shorter than one cell of the scan's grid, the grid commands near the optimum
// sit just past the limit, and the global phase used to polish only the best one inside it into
// an interior local optimum (3.7372 rad/s at 106°/s). A brute force over the rest's end and the
// back-swing's length (2 ms by 1 ms) must not beat the answer.
TEST(Sto, ShortBackSwingsAreFoundFromGridCommandsJustPastTheLimit) {
  for (double v : {104.0, 106.0}) {
    const ocp::Problem p = qa_throw(v, 0.5);
    sto::StoOptions o;
    o.switches = 1;
    o.first_level = sim::Level::lower;
    const ocp::Solution s = sto::solve_switching_time(p, o);
    ASSERT_TRUE(ocp::answered(s.status)) << s.message;
    ASSERT_LE(s.deflection_excess, 1e-8);
    double brute = -1.0;
    ocp::Problem coarse = p;
    coarse.simulation.samples = 2;  // the peaks are located exactly whatever the grid
    const model::JointModel m = p.model();
    for (double rest = 0.22; rest <= 0.26 + 1e-9; rest += 0.002) {
      for (double swing = 0.005; swing <= 0.020 + 1e-9; swing += 0.001) {
        const ocp::Solution b =
            ocp::evaluate(coarse, m,
                          sim::bang_bang({rest + swing}, sim::Level::lower, p.motor_velocity.min,
                                         p.motor_velocity.max, p.final_time, std::nullopt, rest));
        if (b.status == ocp::Status::converged && b.deflection_excess <= 0.0)
          brute = std::max(brute, b.objective);
      }
    }
    EXPECT_GT(brute, 3.7) << v;  // 3.7525 at 106°/s
    EXPECT_GE(s.objective, brute - 1e-9) << v << "°/s: the brute force finds " << brute;
  }
}

// Issue 19, item 1: `vsaopt window examples/qa_joint.yaml` (t_f = 0.5 s fixed) once gave a
// window of zero width. The bisection against a brute force over whole degrees per second
// around both ends, with the window's own tests (one back-swing, first level lower).
TEST(Sto, VelocityWindowAtAFixedHorizonMatchesABruteForce) {
  const ocp::Problem p = qa_throw(65.0, 0.5);
  const sto::VelocityWindow w = sto::velocity_window(p, 30 * kDeg, 120 * kDeg, 0.25 * kDeg);
  ASSERT_TRUE(w.ok) << w.message;
  auto throw_at = [&](double v_deg_s) {
    ocp::Problem q = qa_throw(v_deg_s, 0.5);
    q.simulation.samples = 51;
    sto::StoOptions o;
    o.switches = 1;
    o.first_level = sim::Level::lower;
    return sto::solve_switching_time(q, o);
  };
  auto reaches = [](const ocp::Solution& s) {
    return (ocp::answered(s.status) && s.deflection_excess > -1e-6) ||
           s.status == ocp::Status::infeasible;
  };
  auto keeps = [](const ocp::Solution& s, double v) {
    return ocp::answered(s.status) && s.objective >= v;
  };
  // v_min: the first whole degree per second that reaches the limit bounds it from above.
  double first_reaching = 0.0;
  for (double v = 34; v <= 42 && first_reaching == 0.0; v += 1)
    if (reaches(throw_at(v))) first_reaching = v;
  ASSERT_GT(first_reaching, 0.0);
  EXPECT_LE(w.v_min, (first_reaching + 0.25) * kDeg);
  EXPECT_GT(w.v_min, (first_reaching - 1.0 - 0.25) * kDeg);
  double last_keeping = 0.0;
  for (double v = 104; v <= 114; v += 1)
    if (keeps(throw_at(v), v * kDeg)) last_keeping = v;
  ASSERT_GT(last_keeping, 0.0);
  EXPECT_GE(w.v_max, (last_keeping - 0.25) * kDeg);
  EXPECT_LT(w.v_max, (last_keeping + 1.0 + 0.25) * kDeg);
  EXPECT_GT(w.v_max - w.v_min, 60 * kDeg);  // 37.3 to 109.1°/s
}

// Sec. 6.1's velocity window for σ = 9° with t_f free: the 5°/s grid of the sweep puts the
// limit first reached between 35 and 40°/s and last kept between 105 and 110°/s.
TEST(Sto, VelocityWindowBracketsWhatTheGridShows) {
  ocp::Problem p = qa_throw(65.0, 0.8);
  p.final_time_range = model::Range{0.15, 0.8};
  // 5°/s resolution keeps the run short (it also runs under ASan); bisection returns v_min
  // within 5°/s above and v_max within 5°/s below the 0.5°/s values (36.7 and 109.0°/s).
  // The bisection has one budget: 3 s in release, 108 s under ASan, past the default 60 s.
  p.solver.max_time = 1800.0;
  const sto::VelocityWindow w = sto::velocity_window(p, 30 * kDeg, 120 * kDeg, 5 * kDeg);
  ASSERT_TRUE(w.ok) << w.message;
  EXPECT_GT(w.v_min, 35 * kDeg);
  EXPECT_LT(w.v_min, 42 * kDeg);
  EXPECT_GT(w.v_max, 103 * kDeg);
  EXPECT_LT(w.v_max, 110 * kDeg);
}

TEST(Sto, FailedSimulationsBecomeAStatus) {
  ocp::Problem p = qa_throw(65.0, 0.38);
  p.simulation.max_steps = 10;
  sto::StoOptions o;
  o.switches = 1;
  EXPECT_EQ(sto::solve_switching_time(p, o).status, ocp::Status::failed);
}

}  // namespace
}  // namespace vsaopt
