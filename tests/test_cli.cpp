// The command line as a user meets it: exit statuses, JSON keys, files written whole or not.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "support/cli_run.hpp"
#include "vsaopt/io/outputs.hpp"
#include "vsaopt/io/problem_loader.hpp"

namespace {

namespace fs = std::filesystem;
using vsaopt::testing::CliRun;
using vsaopt::testing::run;
namespace io = vsaopt::io;
namespace ocp = vsaopt::ocp;

const std::string kExamples = VSAOPT_SOURCE_DIR "/examples/";

TEST(Cli, CheckPrintsTheProblemWithUnits) {
  const CliRun r = run("check " + kExamples + "case_d.yaml");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("kg m^2"), std::string::npos);
  EXPECT_NE(r.out.find("pt2_jtf"), std::string::npos);
}

// The progress line names what the chosen method does: switching-time optimization tries switch
// counts, collocation has none to try.
TEST(Cli, SolveProgressLineMatchesTheMethod) {
  const CliRun sto = run("solve " + kExamples + "qa_joint.yaml --json");
  ASSERT_EQ(sto.status, 0) << sto.err;
  EXPECT_NE(sto.err.find("global phase over 0 to 12 switches"), std::string::npos) << sto.err;
  const fs::path file = fs::path(::testing::TempDir()) / "vsaopt_cli_collocation.yaml";
  std::ofstream(file) << "joint: {link_inertia: 1, motor: {model: velocity_source},\n"
                         "        spring: {model: linear, stiffness: 100}}\n"
                         "control: {motor_velocity: 1}\nhorizon: {final_time: 0.5}\n"
                         "solver: {method: collocation, intervals: 20, refinements: 0}\n";
  const CliRun collocation = run("solve " + file.string() + " --json");
  ASSERT_EQ(collocation.status, 0) << collocation.err;
  EXPECT_EQ(nlohmann::json::parse(collocation.out)["method"], "collocation");
  EXPECT_EQ(collocation.err.find("switches"), std::string::npos) << collocation.err;
}

TEST(Cli, SimulateJsonHasTheContractKeys) {
  const CliRun r = run("simulate " + kExamples + "case_a.yaml --switch-times resonant --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"problem", "status", "method", "objective", "final_time", "switch_times",
                          "first_level", "max_abs_deflection", "solve_time_s", "iterations"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["problem"], "case-a");
  EXPECT_EQ(j["status"], "converged");
  // v ∫₀^{ω t_f} |sin| with ω t_f = 12: 3 full humps (6) + 1 − cos(12 − 3π).
  EXPECT_NEAR(j["objective"].get<double>(), 6.0 + 1.0 - std::cos(12.0 - 3.0 * std::numbers::pi),
              1e-9);
  EXPECT_EQ(j["switch_times"].size(), 3u);
}

TEST(Cli, OutWritesSummaryAndTrajectoryWithNamedColumns) {
  const fs::path dir = fs::path(::testing::TempDir()) / "vsaopt_cli_out";
  fs::remove_all(dir);
  const CliRun r = run("simulate " + kExamples +
                       "case_h.yaml --switch-times 0.2 --first-level lower "
                       "--out " +
                       dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir / "summary.json"));
  std::ifstream csv(dir / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "t,u,theta_d,theta,theta_dot,q,q_dot,phi,tau_j,stiffness,k_j,energy");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1001);
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
}

TEST(Cli, BadInputExitsTwoWithOneLineAndWritesNothing) {
  const fs::path dir = fs::path(::testing::TempDir()) / "vsaopt_cli_bad";
  fs::remove_all(dir);
  const std::string bad = ::testing::TempDir() + "/bad_problem.yaml";
  {
    std::ofstream out(bad);
    out << "joint:\n  link_inertia: 0\n";
  }
  const CliRun r = run("simulate " + bad + " --out " + dir.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(bad + ":2: joint.link_inertia: expected a positive number"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_TRUE(r.out.empty());
}

TEST(Cli, BadFlagsExitTwo) {
  EXPECT_EQ(run("simulate " + kExamples + "case_a.yaml --switch-times 0.5,0.1").status, 2);
  EXPECT_EQ(run("simulate " + kExamples + "case_a.yaml --switch-times 2.0").status, 2);
  EXPECT_EQ(run("simulate " + kExamples + "case_a.yaml --first-level middle").status, 2);
  EXPECT_EQ(run("simulate " + kExamples + "case_a.yaml --stiffness 5").status, 2);
  EXPECT_EQ(run("frobnicate").status, 2);
  EXPECT_EQ(run("").status, 2);
}

TEST(Cli, SolveLinearCaseWritesCostatesAndSwitchingFunction) {
  const fs::path dir = fs::path(::testing::TempDir()) / "vsaopt_cli_solve";
  fs::remove_all(dir);
  const CliRun r = run("solve " + kExamples + "case_d.yaml --json --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "optimal");
  EXPECT_EQ(j["method"], "pmp");
  EXPECT_NEAR(j["objective"].get<double>(), j["objective_adjoint"].get<double>(), 1e-9);
  std::ifstream csv(dir / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find(",lambda_theta_d,lambda_theta,lambda_theta_dot,lambda_q,lambda_q_dot,"
                        "switching_function"),
            std::string::npos)
      << header;
}

TEST(Cli, FigureWritesItsCsv) {
  const fs::path dir = fs::path(::testing::TempDir()) / "vsaopt_cli_fig";
  fs::remove_all(dir);
  EXPECT_EQ(run("figure 4 --out " + dir.string()).status, 0);
  EXPECT_TRUE(fs::exists(dir / "fig04.csv"));
  EXPECT_EQ(run("figure 42 --out " + dir.string()).status, 2);
}

TEST(Cli, SolveNonlinearJointBySwitchingTimeOptimization) {
  const std::string file = ::testing::TempDir() + "/qa_throw.yaml";
  {
    std::ofstream out(file);
    out << "joint: {preset: qa_joint}\ncontrol: {motor_velocity: 65 deg/s}\n"
           "horizon: {final_time: 0.38}\nsolver: {switches: 1}\n";
  }
  const CliRun r = run("solve " + file + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "switching_time");
  // The bang-bang throw touches the limit; riding it does better (the certificate says so).
  EXPECT_EQ(j["status"], "suboptimal");
  EXPECT_EQ(j["optimality"]["verdict"], "inconsistent");
  EXPECT_EQ(j["first_level"], "lower");
  EXPECT_LE(j["deflection_excess"].get<double>(), 1e-8);
  EXPECT_GT(j["speed_gain"].get<double>(), 2.5);
}

// Collocation points of a sweep run on the TBB pool while IPOPT solves take turns (one MUMPS
// at a time, ipopt_adapter.cpp): every row must still be a converged solve.
TEST(Cli, SweepOfCollocationProblemsRunsInParallel) {
  const std::string file = ::testing::TempDir() + "/case_f_sweep.yaml";
  {
    std::ofstream out(file);
    out << "joint: {motor: {model: velocity_source}, link_inertia: 1, spring: {model: linear, "
           "stiffness: 100, adjustable: {min: 25, max: 400}}}\n"
           "control: {motor_velocity: 1}\nhorizon: {final_time: 0.4}\n"
           "solver: {intervals: 20, refinements: 1}\n";
  }
  const fs::path dir = fs::path(::testing::TempDir()) / "vsaopt_cli_sweep_collocation";
  fs::remove_all(dir);
  const CliRun r =
      run("sweep " + file + " --set control.motor_velocity=0.5,1,1.5,2 --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream csv(dir / "sweep.csv");
  std::string line;
  std::getline(csv, line);
  int converged = 0;
  std::vector<double> objective;
  while (std::getline(csv, line)) {
    converged += line.find(",converged,collocation,") != std::string::npos;
    objective.push_back(std::stod(line.substr(line.find("collocation,") + 12)));
  }
  EXPECT_EQ(converged, 4);
  // For a fixed K_J(t) the dynamics are linear in (u, x), so the optimum scales with v; IPOPT
  // may end in different local optima of the stiffness schedule (measured: 2 rad/s gives 1.9973
  // times 1 rad/s), so the bar is 1 %.
  ASSERT_EQ(objective.size(), 4u);
  EXPECT_NEAR(objective[3] / objective[1], 2.0, 2e-2);  // 1 % of the ratio 2
  EXPECT_LT(objective[0], objective[1]);
  EXPECT_LT(objective[2], objective[3]);
}

TEST(Cli, SweepWritesOneRowPerPointAndRejectsBadKeys) {
  const fs::path dir = fs::path(::testing::TempDir()) / "vsaopt_cli_sweep";
  fs::remove_all(dir);
  const CliRun r = run("sweep " + kExamples +
                       "case_d.yaml --set horizon.final_time=0.4:1.2:0.4 "
                       "--set control.motor_velocity=1,2 --out " +
                       dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream csv(dir / "sweep.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + 6);
  EXPECT_NE(r.err.find("6/6 points"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("points/s, about 0 s left"), std::string::npos) << r.err;  // issue 19.8
  const fs::path bad_dir = fs::path(::testing::TempDir()) / "vsaopt_cli_sweep_bad";
  fs::remove_all(bad_dir);
  const CliRun bad =
      run("sweep " + kExamples + "case_d.yaml --set horizon.final_tme=1 --out " + bad_dir.string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("horizon.final_tme: unknown key; did you mean 'final_time'?"),
            std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(bad_dir));
}

// Issue 19, item 2: on case H (σ an input, φ ≤ σ) the limit moves; the report and the summary
// said "limit 0.15708 rad", the 9° preset's, beside |φ| = 15°.
TEST(Cli, AMovingLimitIsReportedAsOne) {
  const ocp::Problem p = io::load_problem(kExamples + "case_h.yaml");
  ocp::Solution s;
  s.status = ocp::Status::converged;
  s.objective = 2.0;
  s.max_abs_deflection = 0.261803;  // 15°, at σ = 15°
  s.deflection_excess = 1.2e-6;
  const std::string report = io::solution_report(p, s);
  EXPECT_EQ(report.find("limit 0.15708 rad"), std::string::npos) << report;
  EXPECT_NE(
      report.find("limit phi_max(s(t)) moves with the stiffness: max(|phi| - phi_max) 1.2e-06 rad"),
      std::string::npos)
      << report;
  const auto j = nlohmann::json::parse(io::summary_json(p, s));
  EXPECT_TRUE(j["deflection_limit"].is_null());
  EXPECT_TRUE(j["deflection_limit_moves"].get<bool>());
  const ocp::Problem fixed = io::load_problem(kExamples + "qa_joint.yaml");  // σ constant
  const auto k = nlohmann::json::parse(io::summary_json(fixed, s));
  EXPECT_NEAR(k["deflection_limit"].get<double>(), 0.15708, 1e-5);
  EXPECT_FALSE(k["deflection_limit_moves"].get<bool>());
}

// Issue 19, item 1: the README's example has a window (it once printed 109.3 to 109.3 deg/s with
// "ok": true); an empty window is an answer with "ok": false, exit 0.
TEST(Cli, WindowOfTheReadmeExampleAndAnEmptyOne) {
  const CliRun r = run("window " + kExamples + "qa_joint.yaml --json --resolution 2deg/s");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["ok"].get<bool>()) << j.dump();
  EXPECT_NEAR(j["v_min_deg_s"].get<double>(), 37.3, 2.0);   // brute force: 37 to 38 deg/s
  EXPECT_NEAR(j["v_max_deg_s"].get<double>(), 109.1, 2.0);  // brute force: 109 to 110 deg/s
  const CliRun e =
      run("window " + kExamples + "qa_joint.yaml --json --from 120deg/s --to 200deg/s");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto k = nlohmann::json::parse(e.out);
  EXPECT_FALSE(k["ok"].get<bool>());
  EXPECT_FALSE(k["message"].get<std::string>().empty());
}

// Issue 19, item 3: a bad --out is found before the work (case H takes 8 s by collocation).
TEST(Cli, AnUnwritableOutIsFoundBeforeTheWork) {
  const fs::path blocker = fs::path(::testing::TempDir()) / "cli_not_a_folder";
  { std::ofstream(blocker) << "x"; }
  const std::string out = (blocker / "sub").string();
  for (const std::string& command :
       {"solve " + kExamples + "case_h.yaml --out " + out,
        "sweep " + kExamples + "case_h.yaml --set control.motor_velocity=1,2 --out " + out,
        "reproduce --out " + out}) {
    const auto t0 = std::chrono::steady_clock::now();
    const CliRun r = run(command);
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 1) << command << ": " << r.err;
    EXPECT_NE(r.err.find("cannot create the output folder"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("is not a folder"), std::string::npos) << r.err;
    // Before: 8 s (solve), 14 s (sweep), 30 s (reproduce) of work, then the error.
    EXPECT_LT(took, 5.0) << command;
  }
}

// Issue 19, item 4: --set and --method on solve, validated like the file.
TEST(Cli, SolveTakesSetAndMethodOverTheFile) {
  const CliRun r = run("solve " + kExamples +
                       "case_a.yaml --json --set horizon.final_time=0.6 --set "
                       "control.motor_velocity=2 --method switching_time");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "switching_time");
  EXPECT_DOUBLE_EQ(j["final_time"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j["motor_velocity"][1].get<double>(), 2.0);

  const CliRun bad_value = run("solve " + kExamples + "case_a.yaml --set horizon.final_time=-1");
  EXPECT_EQ(bad_value.status, 2);
  EXPECT_NE(bad_value.err.find("horizon.final_time: expected a positive number"), std::string::npos)
      << bad_value.err;
  const CliRun bad_method = run("solve " + kExamples + "case_a.yaml --method magic");
  EXPECT_EQ(bad_method.status, 2);
  EXPECT_NE(bad_method.err.find("solver.method: expected one of auto | pmp"), std::string::npos)
      << bad_method.err;
  const CliRun a_list = run("solve " + kExamples + "case_a.yaml --set horizon.final_time=1,2");
  EXPECT_EQ(a_list.status, 2);
  EXPECT_NE(a_list.err.find("one value per key"), std::string::npos) << a_list.err;
  // A bracketed value is one value, a YAML list: t_f free in a range.
  const CliRun free_t_f = run("solve " + kExamples +
                              "case_a.yaml --json --method switching_time --set "
                              "'horizon.final_time=[0.6, 1.2]'");
  ASSERT_EQ(free_t_f.status, 0) << free_t_f.err;
  const double t_f = nlohmann::json::parse(free_t_f.out)["final_time"].get<double>();
  EXPECT_GE(t_f, 0.6);
  EXPECT_LE(t_f, 1.2);
  const CliRun nested =
      run("solve " + kExamples + "case_a.yaml --set 'horizon.final_time=[0.6, [1.2]]'");
  EXPECT_EQ(nested.status, 2);
  EXPECT_NE(nested.err.find("horizon.final_time: expected a list of values"), std::string::npos)
      << nested.err;
}

// Issue 19, item 6: - reads standard input for check, simulate and solve.
TEST(Cli, DashReadsTheProblemFromStandardInput) {
  const std::string file = kExamples + "case_a.yaml";
  const CliRun checked = run("check -", file);
  ASSERT_EQ(checked.status, 0) << checked.err;
  EXPECT_NE(checked.out.find("case-a (<stdin>)"), std::string::npos) << checked.out;
  const CliRun solved = run("solve - --json", file);
  ASSERT_EQ(solved.status, 0) << solved.err;
  EXPECT_EQ(nlohmann::json::parse(solved.out)["status"], "optimal");
  const CliRun simulated = run("simulate - --switch-times resonant --json", file);
  ASSERT_EQ(simulated.status, 0) << simulated.err;
  const CliRun bad = run(
      "check -", std::string(VSAOPT_SOURCE_DIR) + "/tests/bad_inputs/19_negative_final_time.yaml");
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err.rfind("vsaopt: <stdin>:11: horizon.final_time:", 0), 0u) << bad.err;
}

TEST(Cli, SolveWithAMethodThatCannotTakeTheProblemSaysWhy) {
  const std::string file = ::testing::TempDir() + "/case_e_pmp.yaml";
  {
    std::ofstream out(file);
    out << "joint: {motor: {model: velocity_source}, link_inertia: 1, "
           "spring: {model: linear, stiffness: 100}, deflection_limit: 0.1}\n"
           "control: {motor_velocity: 1}\nhorizon: {final_time: 1}\nsolver: {method: pmp}\n";
  }
  const CliRun r = run("solve " + file);
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.err.find("state constraint"), std::string::npos) << r.err;
}

// Two inputs (case H: σ as the second input) go to collocation under `auto`, and the JSON says
// what the command reaches when simulated.
TEST(Cli, SolveTwoInputJointByCollocation) {
  const std::string file = ::testing::TempDir() + "/case_f_small.yaml";
  {
    std::ofstream out(file);
    out << "joint: {motor: {model: velocity_source}, link_inertia: 1, spring: {model: linear, "
           "stiffness: 100, adjustable: {min: 25, max: 400}}}\n"
           "control: {motor_velocity: 1}\nhorizon: {final_time: 0.5}\nsolver: {intervals: 40}\n";
  }
  const CliRun r = run("solve " + file + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "collocation");
  EXPECT_EQ(j["status"], "converged");
  EXPECT_NEAR(j["objective_simulated"].get<double>(), j["objective"].get<double>(),
              1e-2 * j["objective"].get<double>());
}

}  // namespace
