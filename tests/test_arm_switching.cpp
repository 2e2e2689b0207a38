// The arm's switching-time optimization (issue 16): its switch-time gradients against central
// differences of re-simulated commands on seeded random arms.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <limits>
#include <random>

#include "support/arm_grid.hpp"
#include "support/joint_variants.hpp"
#include "support/one_link_arm.hpp"
#include "support/random_arms.hpp"
#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/ocp/solution.hpp"
#include "vsaopt/solve/arm_solve.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sto/arm_sensitivity.hpp"
#include "vsaopt/sto/arm_shooting.hpp"
#include "vsaopt/sto/arm_switching_time.hpp"

namespace vsaopt {
namespace {

const std::string kExamples = VSAOPT_SOURCE_DIR "/examples/";

/// A random command: 0–2 switches per joint, well inside (0, t_f) and apart.
ocp::ArmCommand random_command(std::mt19937& rng, int dof, double t_f) {
  ocp::ArmCommand c;
  for (int i = 0; i < dof; ++i) {
    const int count = std::uniform_int_distribution<>(0, 2)(rng);
    std::vector<double> tau;
    for (int k = 0; k < count; ++k)
      tau.push_back(t_f * std::uniform_real_distribution<>(0.1 + 0.4 * k, 0.45 + 0.4 * k)(rng));
    c.switch_times.push_back(tau);
    c.first.push_back(std::uniform_int_distribution<>(0, 1)(rng) ? sim::Level::upper
                                                                 : sim::Level::lower);
  }
  return c;
}

/// The objective and every peak as one vector, for the central differences.
template <class Evaluation>
model::Vector values_of(const Evaluation& e) {
  model::Vector v(1 + static_cast<Eigen::Index>(e.peaks.size()));
  v[0] = e.objective;
  for (std::size_t p = 0; p < e.peaks.size(); ++p)
    v[static_cast<Eigen::Index>(p) + 1] = e.peaks[p].abs_value;
  return v;
}

/// ∂(J, peaks)/∂p of one evaluation (`evaluate(p, with_gradients)`) against central
/// differences. The simulations run at 1e-12 relative, so a difference with step h carries
/// ~1e-12/h of the values' scale, and a truncation error of h²/6 times the third derivative.
/// Two steps, `h` and h/4: where they agree to 1e-5 of max(1, |∂|), the finer is the reference
/// and the sensitivities must match it to 2e-5. Where they do not, a peak moved to another
/// extremum within ±h (no derivative there) or the value curves too fast for either step; such
/// rows are counted, not checked, and must stay rare.
struct GradientCounts {
  int checked = 0, skipped = 0;
  /// Checked peak rows whose reference is not 0, per sto::BoundKind: a bound's gradient really
  /// compared, not only its placeholder rows (an interior peak without an extremum).
  std::array<int, 3> nontrivial{};
};
template <class Evaluate>
void check_gradients(const std::vector<double>& params, Evaluate&& evaluate, double h,
                     const std::string& label, GradientCounts& counts) {
  const auto e = evaluate(params, true);
  ASSERT_TRUE(e.ok) << label << ": " << e.message;
  const auto n = static_cast<Eigen::Index>(params.size());
  if (n == 0) return;
  model::Matrix analytic(1 + static_cast<Eigen::Index>(e.peaks.size()), n);
  analytic.row(0) = e.gradient.transpose();
  for (std::size_t p = 0; p < e.peaks.size(); ++p)
    analytic.row(static_cast<Eigen::Index>(p) + 1) = e.peaks[p].gradient.transpose();
  for (Eigen::Index j = 0; j < n; ++j) {
    auto at = [&](double step) {
      std::vector<double> moved = params;
      moved[static_cast<std::size_t>(j)] += step;
      const auto r = evaluate(moved, false);
      EXPECT_TRUE(r.ok) << r.message;
      return values_of(r);
    };
    auto central = [&](double step) -> model::Vector {
      return (at(step) - at(-step)) / (2.0 * step);
    };
    const model::Vector coarse = central(h), fine = central(h / 4.0);
    for (Eigen::Index r = 0; r < fine.size(); ++r) {
      const double scale = std::max(1.0, std::abs(fine[r]));
      if (std::abs(coarse[r] - fine[r]) > 1e-5 * scale) {
        ++counts.skipped;
        continue;
      }
      ++counts.checked;
      if (r > 0 && std::abs(fine[r]) > 1e-6)
        ++counts
              .nontrivial[static_cast<std::size_t>(e.peaks[static_cast<std::size_t>(r) - 1].kind)];
      EXPECT_LT(std::abs(analytic(r, j) - fine[r]), 2e-5 * scale)
          << label << ": row " << r << " (0 = objective), parameter " << j << ": analytic "
          << analytic(r, j) << ", central " << fine[r];
    }
  }
}

/// More than `at_least` rows compared, few skipped (under 5 %), and a non-zero gradient of every
/// kind of bound among them; the counts are printed.
void expect_enough_compared(const GradientCounts& counts, int at_least) {
  EXPECT_GT(counts.checked, at_least);
  EXPECT_LT(counts.skipped, counts.checked / 20)
      << "skipped " << counts.skipped << " of " << counts.checked;
  for (int kind = 0; kind < 3; ++kind)
    EXPECT_GT(counts.nontrivial[kind], 0) << "kind " << kind << " (0 deflection, 1 range, 2 motor)";
  std::printf("non-zero gradient rows compared: %d deflection, %d range, %d motor velocity\n",
              counts.nontrivial[0], counts.nontrivial[1], counts.nontrivial[2]);
}

sim::SimOptions exact_options(const ocp::ArmProblem& p) {
  sim::SimOptions o = p.simulation;
  o.rel_tol = 1e-12;
  o.abs_tol = 1e-13;
  return o;
}

/// The switch-time gradients of `command` (steps 1e-6 s).
void check_switch_gradients(const ocp::ArmProblem& problem, const ocp::ArmCommand& command,
                            const std::string& label, GradientCounts& counts) {
  const chain::ArmModel arm = problem.model();
  const sim::SimOptions o = exact_options(problem);
  check_gradients(
      sto::flat_switch_times(command),
      [&](const std::vector<double>& tau, bool gradients) {
        return sto::evaluate_arm_switching(problem, arm, sto::with_flat_switch_times(command, tau),
                                           o, gradients);
      },
      1e-6, label, counts);
}

TEST(ArmSwitching, GradientsMatchCentralDifferencesOnTheExample) {
  const ocp::ArmProblem p = io::load_arm_problem(kExamples + "two_link_throw.yaml");
  GradientCounts counts;
  check_switch_gradients(p, {{{0.08, 0.2}, {0.15, 0.3}}, {sim::Level::lower, sim::Level::lower}},
                         "two_link_throw", counts);
  EXPECT_GT(counts.checked, 10);
  EXPECT_LE(counts.skipped, 1);
}

TEST(ArmSwitching, GradientsMatchCentralDifferencesOnRandomArms) {
  std::mt19937 rng(20261221);
  GradientCounts counts;
#ifdef VSAOPT_SANITIZER_BUILD
  constexpr int kTrials = 2;  // ~15 s there
#else
  constexpr int kTrials = 12;
#endif
  for (int trial = 0; trial < kTrials; ++trial) {
    // Every other arm (the first, too: the sanitizer build runs fewer) with ranges and motor
    // velocity limits: their peaks' gradients too.
    ocp::ArmProblem p = testing::random_arm(rng);
    if (trial % 2 == 0) p = testing::with_state_bounds(p, rng);
    const ocp::ArmCommand c = random_command(rng, p.arm.chain.dof(), p.final_time);
    check_switch_gradients(p, c, "trial " + std::to_string(trial), counts);
  }
  expect_enough_compared(counts, 8 * kTrials);
}

// Direct shooting's gradients in the grid levels (steps 1e-4 rad/s) on seeded random arms with
// random levels on 6 intervals.
TEST(ArmShooting, GradientsMatchCentralDifferencesOnRandomArms) {
  std::mt19937 rng(1221);
  GradientCounts counts;
#ifdef VSAOPT_SANITIZER_BUILD
  constexpr int kTrials = 1;
#else
  constexpr int kTrials = 4;
#endif
  for (int trial = 0; trial < kTrials; ++trial) {
    ocp::ArmProblem p = testing::random_arm(rng);
    if (trial % 2 == 0) p = testing::with_state_bounds(p, rng);
    const chain::ArmModel arm = p.model();
    sto::ArmGridCommand c{6, {}};
    for (int k = 0; k < 6; ++k)
      for (const model::Range& r : p.motor_velocity)
        c.levels.push_back(std::uniform_real_distribution<>(r.min, r.max)(rng));
    const sim::SimOptions o = exact_options(p);
    check_gradients(
        c.levels,
        [&](const std::vector<double>& levels, bool gradients) {
          return sto::evaluate_arm_grid(p, arm, {6, levels}, o, gradients);
        },
        1e-4, "trial " + std::to_string(trial), counts);
  }
  expect_enough_compared(counts, 20 * kTrials);
}

// The grid command of a bang-bang one and the bang-bang reading of that: the same switches, on
// the grid and inside intervals (h = 12.5 ms: 0.065 s is 20 % into interval 5, 0.0725 s 80 %,
// 0.0025 s 20 % into the first), and the first level where a switch falls inside interval 0.
TEST(ArmShooting, BangBangAndGridCommandsReadEachOther) {
  const ocp::ArmProblem p = io::load_arm_problem(kExamples + "two_link_throw.yaml");
  const std::vector<ocp::ArmCommand> commands = {
      {{{0.0625, 0.3}, {0.2}}, {sim::Level::lower, sim::Level::upper}},
      {{{0.065, 0.3}, {0.0725}}, {sim::Level::lower, sim::Level::upper}},
      {{{0.0025, 0.2}, {0.0125, 0.4937}}, {sim::Level::lower, sim::Level::upper}}};
  for (const ocp::ArmCommand& c : commands) {
    const sto::ArmGridCommand g = sto::grid_of(p, c, 40);
    const ocp::ArmCommand back = sto::bang_bang_of(p, g);
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(back.first[i], c.first[i]) << "joint " << i << " of " << c.switch_times[0][0];
      ASSERT_EQ(back.switch_times[i].size(), c.switch_times[i].size()) << c.switch_times[0][0];
      for (std::size_t k = 0; k < c.switch_times[i].size(); ++k)
        EXPECT_NEAR(back.switch_times[i][k], c.switch_times[i][k], 1e-12);
    }
  }
  // The grid command simulates as the bang-bang one where the switches sit on the grid.
  const chain::ArmModel arm = p.model();
  const ocp::ArmCommand& on_grid = commands[0];
  const auto a = ocp::evaluate_arm(p, arm, ocp::arm_bang_bang(p, arm, on_grid, p.final_time));
  const auto b =
      ocp::evaluate_arm(p, arm, sto::arm_grid_schedule(p, arm, sto::grid_of(p, on_grid, 40)));
  EXPECT_NEAR(a.objective, b.objective, 1e-9 * std::abs(a.objective));
}

// An arm the gradients cannot take (Coulomb friction) is refused with status failed and the
// reason, by either count rule (automatic counts once crashed on an empty best command), and by
// auto; joint ranges and motor velocity limits are constraints, not reasons.
TEST(ArmSwitching, CoulombFrictionIsRefusedWithAReason) {
  ocp::ArmProblem p = io::load_arm_problem(kExamples + "two_link_throw.yaml");
  p.arm.joints[0].spring.friction.coulomb = 0.01;
  for (const std::vector<int>& counts : {std::vector<int>{}, std::vector<int>{1, 1}}) {
    sto::ArmStoOptions o;
    o.switches = counts;
    const ocp::ArmSolution s = sto::solve_arm_switching_time(p, o);
    EXPECT_EQ(s.status, ocp::Status::failed);
    EXPECT_NE(s.message.find("Coulomb"), std::string::npos) << s.message;
    EXPECT_EQ(sto::arm_solver_unsupported_reason(p), s.message);
  }
  EXPECT_NE(solve::arm_unsupported_reason(p, ocp::SolverMethod::automatic).find("Coulomb"),
            std::string::npos);
  ocp::ArmProblem bounded = io::load_arm_problem(kExamples + "two_link_throw.yaml");
  bounded.arm.joints[1].link.range = model::Range{-2.0, 2.0};
  bounded.arm.joints[0].motor.velocity_limit = 6.0;
  for (ocp::SolverMethod m : {ocp::SolverMethod::switching_time, ocp::SolverMethod::automatic})
    EXPECT_EQ(solve::arm_unsupported_reason(bounded, m), "");
}

/// The best feasible command of one switch per joint on a grid (every combination of first
/// levels, switch times at t_f/12 steps), at 1e-8 relative.
double grid_best(const ocp::ArmProblem& p) {
  const chain::ArmModel arm = p.model();
  sim::SimOptions o = p.simulation;
  o.rel_tol = 1e-8;
  return testing::best_one_switch_grid(p, [&](const ocp::ArmCommand& c) {
    const auto e = sto::evaluate_arm_switching(p, arm, c, o, false);
    return e.ok && e.limit_excess <= 0.0 ? e.objective : std::numeric_limits<double>::quiet_NaN();
  });
}

// Seeded random two-link arms (every motor kind, linear and QA springs, deflection limits on
// most joints, with and without gravity): the optimizer with one switch per joint is never below
// the brute-force grid of such commands (to 1e-6 relative: the grid's and the answer's
// simulations), its answer keeps every limit, and its value is the command's value.
TEST(ArmSwitching, NeverBelowABruteForceGridOnRandomArms) {
#ifdef VSAOPT_SANITIZER_BUILD
  GTEST_SKIP() << "~3 min under ASan; the evaluations it drives are checked there";
#endif
  std::mt19937 rng(1216);
  for (int trial = 0; trial < 4; ++trial) {
    const ocp::ArmProblem p = testing::random_arm(rng, true, 2);
    const double grid = grid_best(p);
    sto::ArmStoOptions o;
    o.switches = {1, 1};
    o.shooting_intervals = 0;  // its own test below; ~20 s per arm
    const ocp::ArmSolution s = sto::solve_arm_switching_time(p, o);
    if (!std::isfinite(grid)) {  // no grid command keeps the limits: an answer may not either
      EXPECT_TRUE(s.status == ocp::Status::converged || s.status == ocp::Status::infeasible);
      continue;
    }
    ASSERT_EQ(s.status, ocp::Status::converged) << "trial " << trial << ": " << s.message;
    EXPECT_GE(s.objective, grid - 1e-6 * std::abs(grid)) << "trial " << trial;
    for (std::size_t i = 0; i < s.deflection_excess.size(); ++i)
      EXPECT_LE(s.deflection_excess[i], ocp::kDeflectionTolerance) << "trial " << trial;
    const chain::ArmModel arm = p.model();
    const ocp::ArmSolution again =
        ocp::evaluate_arm(p, arm, ocp::arm_bang_bang(p, arm, s.command, p.final_time));
    EXPECT_EQ(again.objective, s.objective) << "trial " << trial;
  }
}

// A one-link arm's joint range is a constraint of the arm's switching-time optimization as of
// the single joint's (theory.md §12–13), which constrains q's extremes per arc by its own code:
// the same bang-bang optimum. Seen when written: 2.841300371 against 2.841300719 rad/s (1.2e-7
// relative; the single joint's extra switch lies at 1.8e-5 s), range active. (A PD motor's velocity
// limit is left to the random arms below: where it binds below the command's bound the optimum
// chatters, and the two global phases end on different bang-bang approximations of it.)
TEST(ArmSwitching, AOneLinkArmKeepsItsRangeAsTheSingleJointDoes) {
  model::JointParams joint = testing::linear_joint(model::MotorKind::velocity_source);
  joint.link.range = model::Range{-0.1, 0.1};  // binds: free, q̇(t_f) is 5.9 rad/s
  ocp::Problem single;
  single.source = "test";
  single.joint = joint;
  single.motor_velocity = {-1.0, 1.0};
  single.final_time = 0.9;
  single.solver.method = ocp::SolverMethod::switching_time;
  const ocp::Solution a = solve::solve(single);
  ASSERT_EQ(a.status, ocp::Status::converged) << a.message;
  const ocp::ArmProblem p = testing::one_link_arm(joint, 0.9);
  sto::ArmStoOptions o;
  o.max_switches_per_joint = 5;  // the single joint's answer has five
  const ocp::ArmSolution b = sto::solve_arm_switching_time(p, o);
  std::printf("arm %.10g rad/s (%s), single joint %.10g rad/s\n", b.objective,
              std::string(ocp::to_string(b.status)).c_str(), a.objective);
  ASSERT_EQ(b.status, ocp::Status::converged) << b.message;
  EXPECT_NEAR(b.objective, a.objective, 1e-6 * std::abs(a.objective));
  EXPECT_LE(b.range_excess[0], ocp::kRangeTolerance);
  EXPECT_GT(b.range_excess[0], -1e-3);  // active: the range is what holds the answer
}

// Seeded random two-link arms (every motor kind, deflection limits on most joints) whose joint
// ranges cut the free answer's swing (70–95 % of it) and whose PD motors are limited to 95 % of
// the free answer's peak |θ̇| (at least 1.01 times the command's bound, which a PD motor follows:
// below it no bang-bang command keeps the limit): with one switch per joint the answer keeps
// every bound in an independent simulation (ocp::evaluate_arm, its extremes located by watches),
// re-simulates to its value (exactly: the same simulation of the same command) and is never
// below the brute-force grid of such commands that keep the bounds (to 1e-6 relative, as for the
// deflection limits above).
TEST(ArmSwitching, KeepsRangesAndMotorVelocityLimitsAndIsNeverBelowTheGrid) {
#ifdef VSAOPT_SANITIZER_BUILD
  GTEST_SKIP() << "minutes under ASan; the one-link test above takes the same code there";
#endif
  std::mt19937 rng(1222);
  int compared = 0;
  sto::ArmStoOptions o;
  o.switches = {1, 1};
  o.shooting_intervals = 0;
  for (int trial = 0; trial < 3; ++trial) {
    // An arm whose free answer keeps its deflection limits (one switch per joint cannot always).
    ocp::ArmProblem p;
    ocp::ArmSolution free;
    for (int draw = 0; draw < 10 && free.status != ocp::Status::converged; ++draw) {
      p = testing::random_arm(rng, true, 2);
      free = sto::solve_arm_switching_time(p, o);
    }
    ASSERT_EQ(free.status, ocp::Status::converged) << "no arm of 10 kept its limits";
    const chain::ArmModel arm = p.model();
    for (int i = 0; i < 2; ++i) {
      auto& joint = p.arm.joints[static_cast<std::size_t>(i)];
      const Eigen::VectorXd q = free.trajectory.x.col(arm.q_index(i));
      const double q0 = q[0], swing = (q.array() - q0).abs().maxCoeff();
      const double reach = std::uniform_real_distribution<>(0.7, 0.95)(rng) * swing;
      joint.link.range = model::Range{q0 - reach, q0 + reach};
      // A PD motor follows its command to its bound: a limit below the bound leaves no
      // bang-bang command, so the limit cuts only the overshoot beyond it.
      if (const int v = arm.joint(i).theta_dot_index(); v >= 0)
        joint.motor.velocity_limit =
            std::max(1.01 * p.motor_velocity[static_cast<std::size_t>(i)].max,
                     0.95 * free.trajectory.x.col(arm.state_offset(i) + v).cwiseAbs().maxCoeff());
    }
    const chain::ArmModel bounded = p.model();
    // The premise: the free command leaves a bound.
    const ocp::ArmSolution free_again =
        ocp::evaluate_arm(p, bounded, ocp::arm_bang_bang(p, bounded, free.command, p.final_time));
    EXPECT_GT(free_again.limit_violation(bounded, ocp::kDeflectionTolerance), 1e3)
        << "trial " << trial;
    const ocp::ArmSolution s = sto::solve_arm_switching_time(p, o);
    const double grid = testing::best_grid_command_within_limits(p);
    std::printf("trial %d: free %.8g, bounded %.8g (%s), grid %.8g\n", trial, free.objective,
                s.objective, std::string(ocp::to_string(s.status)).c_str(), grid);
    if (!std::isfinite(grid)) {  // no grid command keeps the bounds: an answer may not either
      EXPECT_TRUE(s.status == ocp::Status::converged || s.status == ocp::Status::infeasible);
      continue;
    }
    ASSERT_EQ(s.status, ocp::Status::converged) << "trial " << trial << ": " << s.message;
    ++compared;
    EXPECT_GE(s.objective, grid - 1e-6 * std::abs(grid)) << "trial " << trial;
    const ocp::ArmSolution again =
        ocp::evaluate_arm(p, bounded, ocp::arm_bang_bang(p, bounded, s.command, p.final_time));
    EXPECT_EQ(again.objective, s.objective) << "trial " << trial;
    EXPECT_LE(again.limit_violation(bounded, ocp::kDeflectionTolerance), 1.0) << again.message;
  }
  EXPECT_GT(compared, 0);  // the premise: the grid bounded some answer
}

}  // namespace
}  // namespace vsaopt
