// Budgets (issue 20): every method and loop stops at `solver.max_time` with status `time_limit`
// and the best point found so far; horizons beyond 1e4 natural periods are bad input.
//
// The wall-clock bounds below are the budget plus the report's grace (ocp::report_deadline,
// ≥ 0.25 s) plus 1.5 s: the granularity of the checks (256 integrator steps, one IPOPT
// iteration, one model evaluation's arcs) on a loaded 2-core machine, with room for the
// sanitizer build, ~20 times slower per step.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "support/cli_run.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/model/time_scale.hpp"
#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sto/switching_time.hpp"
#include "vsaopt/sto/velocity_window.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt {
namespace {

constexpr double kMargin = 1.5;  // s, see the file comment

ocp::Problem example(const std::string& name) {
  return io::load_problem(std::string(VSAOPT_SOURCE_DIR) + "/examples/" + name + ".yaml");
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double bound_for(double budget) { return budget + 0.25 + kMargin; }

/// The returned command, simulated on its own, reaches the returned q̇(t_f): a time_limit answer
/// is a real command, not a number from an unfinished search.
void expect_a_real_command(const ocp::Problem& p, const ocp::Solution& s) {
  ASSERT_TRUE(std::isfinite(s.objective)) << s.message;
  const auto command =
      sim::bang_bang(s.switch_times, s.first_level, p.motor_velocity.min, p.motor_velocity.max,
                     s.final_time, std::nullopt, s.rest_until);
  ocp::Problem unbounded = p;
  unbounded.solver.max_time = 600.0;
  const ocp::Solution again = ocp::evaluate(unbounded, p.model(), command);
  ASSERT_EQ(again.status, ocp::Status::converged) << again.message;
  // The report re-simulated the point at the problem's tolerance (rel_tol 1e-11).
  EXPECT_NEAR(again.objective, s.objective, 1e-8 * std::abs(s.objective));
}

// Issue 20's example: 1000 switches on the QA preset ran 51 s into max_iterations.
TEST(Budgets, AThousandSwitchesStopAtTheBudget) {
  ocp::Problem p = example("qa_joint");
  p.solver.switches = 1000;
  p.solver.max_time = 0.5;
  const auto t0 = std::chrono::steady_clock::now();
  const ocp::Solution s = solve::solve(p);
  const double took = seconds_since(t0);
  EXPECT_EQ(s.status, ocp::Status::time_limit) << s.message;
  EXPECT_LT(took, bound_for(0.5));
  EXPECT_NE(s.message.find("time budget (0.5 s) ran out"), std::string::npos) << s.message;
}

// The global phase stopped part-way returns its best command so far, feasible, and says so.
TEST(Budgets, TheGlobalPhaseReturnsItsBestCommandSoFar) {
  ocp::Problem p = example("qa_joint");
  p.solver.method = ocp::SolverMethod::switching_time;
  // Long enough for the first starts (the whole phase takes ~0.15 s in release), short
  // enough to stop it: the scan and a few starts.
  p.solver.max_time = 0.06;
  const auto t0 = std::chrono::steady_clock::now();
  const ocp::Solution s = solve::solve(p);
  EXPECT_LT(seconds_since(t0), bound_for(0.06));
  if (s.status != ocp::Status::time_limit) GTEST_SKIP() << "this machine finished in 0.06 s";
  if (!std::isfinite(s.objective)) GTEST_SKIP() << "no start finished in 0.06 s: " << s.message;
  if (s.message.find("not re-simulated") != std::string::npos)
    GTEST_SKIP() << "the report ran out of time too: " << s.message;
  expect_a_real_command(p, s);
  EXPECT_LE(s.deflection_excess, 1e-8);
  EXPECT_NE(s.message.find("keeps the deflection limit"), std::string::npos) << s.message;
  EXPECT_GT(s.optimality.starts, 0);
}

TEST(Budgets, NelderMeadStopsAtTheBudget) {
  ocp::Problem p = example("qa_joint");
  p.solver.method = ocp::SolverMethod::nelder_mead;
  p.solver.switches = 40;
  p.solver.max_time = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const ocp::Solution s = solve::solve(p);
  EXPECT_LT(seconds_since(t0), bound_for(0.3));
  EXPECT_EQ(s.status, ocp::Status::time_limit) << s.message;
}

// Case H (σ free, ~8 s by collocation): IPOPT stops at the deadline with its iterate.
TEST(Budgets, CollocationStopsAtTheBudget) {
  ocp::Problem p = example("case_h");
  p.solver.max_time = 0.5;
  const auto t0 = std::chrono::steady_clock::now();
  const ocp::Solution s = solve::solve(p);
  EXPECT_LT(seconds_since(t0), bound_for(0.5));
  EXPECT_EQ(s.status, ocp::Status::time_limit) << s.message;
  EXPECT_EQ(s.method, "collocation");
  EXPECT_GT(s.trajectory.size(), 0) << "IPOPT's iterate is returned";
}

// A long simulation stops at its deadline instead of running its steps.
TEST(Budgets, ASimulationStopsAtItsDeadline) {
  ocp::Problem p = example("qa_joint");
  // 1e5 periods (the loader would refuse it; here it only has to take long: ~6e6 steps).
  p.final_time = 1e5 * 2.0 * 3.14159265358979 / model::stiffest_natural_frequency(p.joint);
  p.simulation.max_steps = 1'000'000'000;
  p.solver.max_time = 0.2;
  const auto command = sim::bang_bang({}, sim::Level::upper, p.motor_velocity.min,
                                      p.motor_velocity.max, p.final_time);
  const auto t0 = std::chrono::steady_clock::now();
  const ocp::Solution s = ocp::evaluate(p, p.model(), command);
  EXPECT_LT(seconds_since(t0), bound_for(0.2));
  EXPECT_EQ(s.status, ocp::Status::time_limit) << s.message;
  EXPECT_NE(s.message.find("the time budget (0.2 s) ran out"), std::string::npos) << s.message;

  sim::SimOptions o = p.simulation;
  o.deadline = sim::Deadline::after(0.0);
  const sim::SimResult r =
      sim::simulate(p.model(), model::Vector::Zero(p.model().state_dim()), command, o);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.timed_out);
}

// The window's bisection has one budget for all its throws.
TEST(Budgets, TheVelocityWindowStopsAtTheBudget) {
  ocp::Problem p = example("qa_joint");
  p.solver.max_time = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const sto::VelocityWindow w = sto::velocity_window(p, 0.05, 5.0, 1e-6);
  EXPECT_LT(seconds_since(t0), bound_for(0.3));
  EXPECT_FALSE(w.ok);
  EXPECT_TRUE(w.timed_out) << w.message;
}

// A sweep whose points hit the budget completes, those points marked; a sweep budget leaves the
// points it never reached as rows too.
TEST(Budgets, SweepsMarkThePointsThatRanOutAndGoOn) {
  const std::string qa =
      "joint: {preset: qa_joint}\ncontrol: {motor_velocity: 65 deg/s}\n"
      "horizon: {final_time: 0.5}\nsolver: {switches: 1, max_time: 3}\n"
      "simulation: {samples: 11}\n";
  // One point with room to finish (35 ms in release, seconds under ASan beside the other), one
  // that cannot (1000 switches, 0.5 s): the sweep records both and goes on.
  std::vector<sweep::Point> points =
      sweep::expand(qa, "qa.yaml", {sweep::parse_axis("solver.max_time=600")});
  const auto hopeless = sweep::expand(
      qa, "qa.yaml",
      {sweep::parse_axis("solver.switches=1000"), sweep::parse_axis("solver.max_time=0.5")});
  points.insert(points.end(), hopeless.begin(), hopeless.end());
  const auto rows = sweep::run(points);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(ocp::answered(rows[0].solution.status)) << rows[0].solution.message;
  EXPECT_EQ(rows[1].solution.status, ocp::Status::time_limit) << rows[1].solution.message;
  EXPECT_NE(sweep::to_csv({sweep::parse_axis("solver.max_time=600,0.5")}, rows).find("time_limit"),
            std::string::npos);

  const auto many = sweep::expand(qa, "qa.yaml", {sweep::parse_axis("solver.switches=990:997:1")});
  const auto t0 = std::chrono::steady_clock::now();
  const auto cut = sweep::run(many, {}, sim::Deadline::after(0.3));
  EXPECT_LT(seconds_since(t0), bound_for(0.3));
  ASSERT_EQ(cut.size(), 8u);
  int not_started = 0;
  for (const auto& r : cut) {
    EXPECT_EQ(r.solution.status, ocp::Status::time_limit) << r.solution.message;
    not_started += r.solution.message.rfind("not started", 0) == 0;
  }
  EXPECT_GT(not_started, 0);
}

TEST(Budgets, ACancelFlagPassesADeadlineAndTravelsWithDerivedOnes) {
  // What the Python bindings' Ctrl-C relies on (python/interruptible.hpp).
  auto flag = std::make_shared<std::atomic<bool>>(false);
  const sim::Deadline cancellable = sim::Deadline{}.cancelled_by(flag);
  EXPECT_FALSE(cancellable.never());  // it can pass, though it has no time
  EXPECT_FALSE(cancellable.passed());
  EXPECT_TRUE(std::isinf(cancellable.remaining_s()));
  EXPECT_TRUE(sim::Deadline{}.never());
  // Derived deadlines keep the flag, whichever time is earlier.
  const sim::Deadline soon = sim::Deadline::after(3600.0);
  const sim::Deadline a = cancellable.earlier(soon), b = soon.earlier(cancellable);
  const sim::Deadline c = soon.cancelled_with(cancellable);
  const sim::Deadline budget =
      ocp::solve_deadline(example("case_a"), cancellable);  // solver.max_time from now
  const sim::Deadline grace = ocp::report_deadline(budget);
  for (const sim::Deadline& d : {a, b, c, budget, grace}) {
    EXPECT_FALSE(d.passed());
    EXPECT_GT(d.remaining_s(), 0.0);
  }
  EXPECT_FALSE(soon.cancelled_with(sim::Deadline{}).cancelled());
  flag->store(true);
  for (const sim::Deadline& d : {cancellable, a, b, c, budget, grace}) {
    EXPECT_TRUE(d.passed());
    EXPECT_TRUE(d.cancelled());
    EXPECT_EQ(d.remaining_s(), 0.0);
  }
  EXPECT_FALSE(soon.passed());  // the flag belongs to the deadlines that carry it
}

TEST(Budgets, ACancelledSweepMarksItsRowsAndCallsNoProgressForThem) {
  const std::string qa =
      "joint: {preset: qa_joint}\ncontrol: {motor_velocity: 65 deg/s}\n"
      "horizon: {final_time: 0.5}\nsolver: {switches: 1}\nsimulation: {samples: 11}\n";
  const auto points =
      sweep::expand(qa, "qa.yaml", {sweep::parse_axis("joint.spring.sigma=3,9deg")});
  auto flag = std::make_shared<std::atomic<bool>>(false);
  int calls = 0;
  const auto rows = sweep::run(
      points, [&](int, int) { ++calls; }, sim::Deadline{}.cancelled_by(flag), 1);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(calls, 2);
  for (const auto& r : rows) EXPECT_FALSE(r.cancelled);
  // The same points one at a time and on every core: the same answers.
  const auto parallel = sweep::run(points);
  for (std::size_t i = 0; i < rows.size(); ++i)
    EXPECT_EQ(rows[i].solution.objective, parallel[i].solution.objective);
  flag->store(true);
  calls = 0;
  const auto cut = sweep::run(
      points, [&](int, int) { ++calls; }, sim::Deadline{}.cancelled_by(flag), 1);
  EXPECT_EQ(calls, 0);
  for (const auto& r : cut) {
    EXPECT_TRUE(r.cancelled);
    EXPECT_EQ(r.solution.status, ocp::Status::time_limit);
    EXPECT_EQ(r.solution.message.rfind("not started", 0), 0u) << r.solution.message;
  }
}

TEST(Budgets, HorizonsBeyondTenThousandPeriodsAreBadInputAndBelowAreNot) {
  const ocp::Problem qa = example("qa_joint");
  const double period = 2.0 * 3.14159265358979 / model::stiffest_natural_frequency(qa.joint);
  auto with_horizon = [](double t_f) {
    return "joint: {preset: qa_joint}\ncontrol: {motor_velocity: 65 deg/s}\n"
           "horizon: {final_time: " +
           std::to_string(t_f) + "}\n";
  };
  EXPECT_NO_THROW(
      io::parse_problem(with_horizon(0.999 * model::kMaxNaturalPeriods * period), "ok"));
  try {
    io::parse_problem(with_horizon(1.001 * model::kMaxNaturalPeriods * period), "long.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.key(), "horizon.final_time");
    EXPECT_NE(std::string(e.what()).find("natural periods"), std::string::npos) << e.what();
  }
  // The stiffest setting counts: an adjustable linear spring up to 100x the preset.
  const std::string adjustable =
      "joint: {link_inertia: 1, motor: {model: velocity_source},\n"
      "        spring: {model: linear, stiffness: 1, adjustable: {min: 1, max: 100}}}\n"
      "control: {motor_velocity: 1}\nhorizon: {final_time: 10000}\n";  // 1.6e3 / 1.6e4 periods
  try {
    io::parse_problem(adjustable, "adjustable.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("about 1.6e+04 natural periods"), std::string::npos)
        << e.what();
  }
}

TEST(Budgets, TheDefaultBudgetIsSixtySecondsAndFilesCanSetIt) {
  EXPECT_EQ(example("qa_joint").solver.max_time, ocp::SolverSettings::kDefaultMaxTime);
#if !defined(__SANITIZE_ADDRESS__)
  EXPECT_EQ(ocp::SolverSettings::kDefaultMaxTime, 60.0);
#endif
  const ocp::Problem p = io::parse_problem(
      "joint: {preset: qa_joint}\ncontrol: {motor_velocity: 1}\nhorizon: {final_time: 0.5}\n"
      "solver: {max_time: 2 min}\n",
      "two_minutes.yaml");
  EXPECT_EQ(p.solver.max_time, 120.0);
}

// The CLI: --max-time over the file, exit 0 with the full JSON, progress lines on a long solve.
TEST(Budgets, TheCliHonorsMaxTimeAndReportsProgress) {
  const std::string file = ::testing::TempDir() + "/budget_qa_1000.yaml";
  {
    std::ofstream f(file);
    f << "joint: {preset: qa_joint}\ncontrol: {motor_velocity: 65 deg/s}\n"
         "horizon: {final_time: 0.5}\nsolver: {switches: 1000}\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  const testing::CliRun r = testing::run("solve " + file + " --json --max-time 2.5s");
  EXPECT_LT(seconds_since(t0), bound_for(2.5) + 1.0);  // + the process
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("status"), "time_limit");
  // Progress at most every 2 s on stderr, when a search reports (after every grid row and
  // evaluation, here ~2 s each): one line at least in 2.5 s.
  EXPECT_NE(r.err.find(" s: switching-time global phase"), std::string::npos) << r.err;

  const testing::CliRun bad = testing::run("solve " + file + " --max-time forever");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--max-time: expected a positive time"), std::string::npos) << bad.err;
  EXPECT_TRUE(bad.out.empty());
}

}  // namespace
}  // namespace vsaopt
