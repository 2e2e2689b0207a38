// Issue 13's randomized cross-check, far from the paper's throws: seeded random problems over the
// QA-joint (σ, motor velocity, fixed and free horizons), linear joints with a deflection limit
// (every motor model) and torque-limited PD motors. Each is solved by STO with 1 and 2 switches
// and by `auto`, against an independent brute force on the simulator (every one-switch command
// on a grid of 1000 switch times per first level; every two-switch command on a grid) and
// against collocation. VSAOPT_CROSSCHECK_COUNT sets how many (default 40: the release suite's
// sample; ctest's crosscheck_full runs the rest of the 200), VSAOPT_CROSSCHECK_FIRST where to
// begin, VSAOPT_CROSSCHECK_ONLY one case by its index (as the failure trace names it).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numbers>
#include <random>

#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Case {
  std::string name;
  ocp::Problem problem;
};

/// Seeded problems from the three families, in a fixed interleaving (QA, linear, torque-limited).
std::vector<Case> random_cases(int count, unsigned seed) {
  std::mt19937 rng(seed);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<>(a, b)(rng); };
  std::vector<Case> cases;
  for (int i = 0; i < count; ++i) {
    ocp::Problem p;
    p.source = "crosscheck";
    // rtol 1e-8: the brute force simulates ~4000 commands per problem; the same tolerance for
    // every method keeps the comparison fair (it resolves q̇ to ~1e-8 relative, far below the
    // 1e-6 margin asserted).
    p.simulation.rel_tol = 1e-8;
    p.simulation.samples = 11;
    char name[512];
    switch (i % 3) {
      case 0: {  // the QA-joint
        p.joint = model::qa_joint_preset();
        const double sigma = uniform(3.0, 15.0), v = uniform(20.0, 140.0);
        p.joint.spring.sigma = sigma * kDeg;
        p.motor_velocity = {-v * kDeg, v * kDeg};
        p.final_time = uniform(0.2, 1.0);
        if (uniform(0.0, 1.0) < 0.3) {
          const double lo = uniform(0.15, 0.5);
          p.final_time_range = model::Range{lo, lo + uniform(0.1, 0.5)};
          p.final_time = p.final_time_range->max;
        }
        std::snprintf(name, sizeof name, "qa sigma=%.9gdeg v=%.9gdeg/s t_f=%.9g (free from %.9g)",
                      sigma, v, p.final_time,
                      p.final_time_range ? p.final_time_range->min : p.final_time);
        break;
      }
      case 1: {  // a linear joint with a deflection limit, any motor model
        const auto kind = static_cast<model::MotorKind>(std::uniform_int_distribution<>(0, 3)(rng));
        p.joint.link_inertia = uniform(0.2, 2.0);
        p.joint.spring.stiffness = uniform(20.0, 200.0);
        p.joint.motor.kind = kind;
        if (kind != model::MotorKind::velocity_source) {
          p.joint.motor.inertia = uniform(0.1, 1.0);
          p.joint.motor.kp =
              kind == model::MotorKind::pt1 ? uniform(20.0, 100.0) : uniform(2e3, 1e4);
          p.joint.motor.kd = uniform(50.0, 200.0);
        }
        p.joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
        p.joint.deflection_limit.value = uniform(0.05, 0.5);
        const double v = uniform(0.5, 2.0);
        p.motor_velocity = {-v, v};
        p.final_time = uniform(0.3, 1.5);
        std::snprintf(name, sizeof name,
                      "linear %s M=%.9g K=%.9g B=%.9g kp=%.9g kd=%.9g phi_max=%.9g v=%.9g t_f=%.9g",
                      std::string(model::to_string(kind)).c_str(), p.joint.link_inertia,
                      p.joint.spring.stiffness, p.joint.motor.inertia, p.joint.motor.kp,
                      p.joint.motor.kd, p.joint.deflection_limit.value, v, p.final_time);
        break;
      }
      default: {  // a fast PD motor whose torque clip makes many switches pay
        p.joint.link_inertia = uniform(0.03, 0.1);
        p.joint.spring.stiffness = uniform(10.0, 40.0);
        p.joint.motor.kind = model::MotorKind::pt2_jtf;
        p.joint.motor.inertia = 0.01;
        p.joint.motor.kp = uniform(1000.0, 3000.0);
        p.joint.motor.kd = uniform(20.0, 60.0);
        p.joint.motor.torque_limit = uniform(4.0, 12.0);
        p.joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
        p.joint.deflection_limit.value = uniform(0.2, 0.5);
        const double v = uniform(4.0, 12.0);
        p.motor_velocity = {-v, v};
        p.final_time = uniform(0.3, 0.7);
        std::snprintf(name, sizeof name,
                      "torque-limited M=%.9g K=%.9g kp=%.9g kd=%.9g tau=%.9g phi_max=%.9g v=%.9g "
                      "t_f=%.9g",
                      p.joint.link_inertia, p.joint.spring.stiffness, p.joint.motor.kp,
                      p.joint.motor.kd, *p.joint.motor.torque_limit, p.joint.deflection_limit.value,
                      v, p.final_time);
        break;
      }
    }
    cases.push_back({name, std::move(p)});
  }
  return cases;
}

/// The best feasible value of bang-bang commands with `switches` ∈ {1, 2} switch times on a
/// grid over (0, t_f) (1000 per first level for one switch, 40 × 40 / 2 for two), every one
/// simulated by ocp::evaluate (exact peaks); t_f free: also over 8 release instants (with 200
/// and 20 × 20 / 2 switch times). −∞ if none keeps the limit.
double brute_force(const ocp::Problem& problem, int switches) {
  // rtol 1e-6: within 2e-7 of the value and 2e-8 rad of the peak (theory.md §7), inside the
  // 1e-6 asserted; the solvers run at the problem's 1e-8.
  ocp::Problem p = problem;
  p.simulation.rel_tol = 1e-6;
  const model::JointModel m = p.model();
  std::vector<double> ends{p.final_time};
  if (p.final_time_range)
    for (int k = 0; k < 8; ++k)
      ends.push_back(p.final_time_range->min +
                     (p.final_time_range->max - p.final_time_range->min) * k / 7.0);
  const int grid =
      switches == 1 ? (p.final_time_range ? 200 : 1000) : (p.final_time_range ? 20 : 40);
  double best = -std::numeric_limits<double>::infinity();
  auto consider = [&](const std::vector<double>& tau, sim::Level first, double t_f) {
    const ocp::Solution s = ocp::evaluate(
        p, m, sim::bang_bang(tau, first, p.motor_velocity.min, p.motor_velocity.max, t_f));
    if (s.status == ocp::Status::converged && s.deflection_excess <= ocp::kDeflectionTolerance)
      best = std::max(best, s.objective);
  };
  for (double t_f : ends)
    for (sim::Level first : {sim::Level::lower, sim::Level::upper})
      for (int i = 1; i <= grid; ++i) {
        const double t1 = t_f * i / (grid + 1);
        if (switches == 1) {
          consider({t1}, first, t_f);
          continue;
        }
        for (int j = i + 1; j <= grid; ++j) consider({t1, t_f * j / (grid + 1)}, first, t_f);
      }
  return best;
}

/// Relative margin with a floor of 1 rad/s: values near zero compare absolutely.
double margin(double relative, double reference) {
  return relative * std::max(1.0, std::abs(reference));
}

int env_int(const char* name, int fallback) {
  const char* env = std::getenv(name);
  return env ? std::max(0, std::atoi(env)) : fallback;
}

TEST(CrossCheck, GlobalPhaseBeatsBruteForceAndCollocationOnRandomProblems) {
  // Cases FIRST … LAST − 1 of one seeded sequence of COUNT: the release suite runs 0 … 39, ctest's
  // four crosscheck_full shards 40 … 199, so together they are the 200 without running any twice
  // (in shards so that ctest's two jobs share them: one case uses one core).
  const int count = env_int("VSAOPT_CROSSCHECK_COUNT", 40);
  const std::vector<Case> cases = random_cases(count, 20261216);
  const int first = env_int("VSAOPT_CROSSCHECK_FIRST", 0);
  const int last = std::min(env_int("VSAOPT_CROSSCHECK_LAST", count), count);
  std::map<std::string, int> winners;
  int direct_compared = 0, suboptimal = 0, solved = 0, unfinished = 0;
  double brute_s = 0.0, sto_s = 0.0, auto_s = 0.0, collocation_s = 0.0;
  const char* only = std::getenv("VSAOPT_CROSSCHECK_ONLY");  // one case, by index, to debug
  for (std::size_t index = 0; index < cases.size(); ++index) {
    if (static_cast<int>(index) < first || static_cast<int>(index) >= last) continue;
    if (only && std::atoi(only) != static_cast<int>(index)) continue;
    const Case& c = cases[index];
    const ocp::Problem& p = c.problem;
    ++solved;
    SCOPED_TRACE("case " + std::to_string(index) + ": " + c.name);
    const auto t0 = std::chrono::steady_clock::now();
    auto secs = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    const double brute1 = brute_force(p, 1), brute2 = brute_force(p, 2);
    const double t_brute = secs();
    for (int n : {1, 2}) {
      sto::StoOptions o;
      o.switches = n;
      const ocp::Solution s = sto::solve_switching_time(p, o);
      const double brute = n == 1 ? brute1 : brute2;
      if (!std::isfinite(brute)) continue;  // no grid command keeps the limit
      // max_iterations: the best start's search ran out of evaluations (SLSQP crawling along a
      // limit); its command is still compared.
      ASSERT_TRUE(ocp::answered(s.status) || s.status == ocp::Status::max_iterations)
          << n << " switches: " << ocp::to_string(s.status) << ", " << s.message;
      unfinished += s.status == ocp::Status::max_iterations;
      // STO refines the grid's best point (or finds a better basin): never below it.
      EXPECT_GE(s.objective, brute - margin(1e-6, brute))
          << n << " switches: " << s.objective << " (from " << s.optimality.winning_start
          << ", t_f " << s.final_time << ", first switch "
          << (s.switch_times.empty() ? 0.0 : s.switch_times[0]) << ") vs brute force " << brute;
    }
    const double t_sto = secs();
    ocp::Problem automatic = p;
    automatic.solver.method = ocp::SolverMethod::automatic;
    const ocp::Solution a = solve::solve(automatic);
    ASSERT_TRUE(ocp::answered(a.status) || a.status == ocp::Status::max_iterations) << a.message;
    unfinished += a.status == ocp::Status::max_iterations;
    ++winners[a.method == "collocation" ? "collocation" : a.optimality.winning_start];
    suboptimal += a.status == ocp::Status::suboptimal;
    // No answer called converged or optimal that its own certificate contradicts.
    if (a.status == ocp::Status::converged || a.status == ocp::Status::optimal) {
      EXPECT_NE(a.optimality.verdict, ocp::Verdict::inconsistent) << a.optimality.note;
    }
    const double t_auto = secs();
    double reference = std::max(brute1, brute2);
    // Collocation: the value auto found while doubting its bang-bang answer, or a run of its
    // own where auto trusted it (the independent check that the trust was earned).
    double direct = a.optimality.collocation_value, excess = a.optimality.collocation_excess;
    if (std::isnan(direct)) {
      const ocp::Solution col = collocation::solve_collocation(p);
      if (ocp::answered(col.status)) {
        direct = col.objective_simulated;
        excess = col.deflection_excess;
      }
    }
    if (!(excess <= ocp::kDirectDeflectionTolerance)) direct = std::nan("");
    if (std::isfinite(direct)) {
      ++direct_compared;
      reference = std::max(reference, direct);
    }
    brute_s += t_brute;
    sto_s += t_sto - t_brute;
    auto_s += t_auto - t_sto;
    collocation_s += secs() - t_auto;
    if (std::isfinite(reference)) {
      EXPECT_GE(a.objective, reference - margin(1e-4, reference))
          << "auto " << a.objective << " (" << a.method << ", " << a.message << ") vs brute force "
          << std::max(brute1, brute2) << ", collocation " << direct;
    }
  }
  std::printf(
      "%d problems; collocation compared on %d; auto suboptimal on %d; max_iterations in %d "
      "solves; winners:",
      solved, direct_compared, suboptimal, unfinished);
  for (const auto& [source, n] : winners) std::printf(" %s %d,", source.c_str(), n);
  std::printf(
      "\ntime: brute force %.1f s, STO 1 and 2 switches %.1f s, auto %.1f s, collocation "
      "%.1f s\n",
      brute_s, sto_s, auto_s, collocation_s);
}

}  // namespace
}  // namespace vsaopt
