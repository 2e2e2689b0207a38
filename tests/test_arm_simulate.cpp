// Simulating a multi-joint arm's command (issue 16, ocp::evaluate_arm and `vsaopt simulate`):
// a one-link arm's answer is the single joint's (ocp::evaluate, an independent code path), the
// per-joint bang-bang levels are where the switch times put them, the tip speed is the planar
// arm's closed-form velocity, and the CLI writes what file-format.md says.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <utility>
#include <vector>

#include "support/cli_run.hpp"
#include "support/joint_variants.hpp"
#include "support/one_link_arm.hpp"
#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/ocp/arm_evaluate.hpp"
#include "vsaopt/ocp/solution.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt {
namespace {

const std::string kExamples = VSAOPT_SOURCE_DIR "/examples/";

TEST(ArmSimulate, AOneLinkArmGivesTheSingleJointsAnswer) {
  for (model::MotorKind motor : {model::MotorKind::velocity_source, model::MotorKind::pt2_jtf}) {
    model::JointParams joint = testing::linear_joint(motor);
    joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
    joint.deflection_limit.value = 0.05;          // exceeded: the excess is compared too
    joint.link.range = model::Range{-0.1, 0.12};  // left, as is the PD motor's velocity limit
    joint.motor.velocity_limit = 0.8;  // (a velocity source's bounds its command, not θ̇):
    ocp::Problem single;
    single.source = "test";
    single.joint = joint;
    single.motor_velocity = {-1.0, 1.0};
    single.final_time = 0.9;
    single.simulation.rel_tol = 1e-11;
    single.simulation.abs_tol = 1e-13;
    const std::vector<double> tau = {0.2, 0.5};
    const ocp::Solution a = ocp::evaluate(single, single.model(),
                                          sim::bang_bang(tau, sim::Level::lower, -1.0, 1.0, 0.9));
    ocp::ArmProblem arm_problem = testing::one_link_arm(joint, 0.9);
    arm_problem.simulation = single.simulation;
    const chain::ArmModel arm = arm_problem.model();
    const ocp::ArmSolution b = ocp::evaluate_arm(
        arm_problem, arm, ocp::arm_bang_bang(arm_problem, arm, {{tau}, {sim::Level::lower}}, 0.9));
    ASSERT_EQ(b.status, ocp::Status::converged) << b.message;
    // Exact propagation against an adaptive integration, both to 1e-11: ~1e-9 of the values.
    EXPECT_NEAR(b.objective, a.objective, 1e-8 * std::abs(a.objective));
    EXPECT_NEAR(b.max_abs_deflection[0], a.max_abs_deflection, 1e-8);
    EXPECT_NEAR(b.deflection_excess[0], a.deflection_excess, 1e-8);
    EXPECT_GT(b.deflection_excess[0], 0.0);
    EXPECT_NE(b.message.find("joint 'only' exceeds its deflection limit"), std::string::npos);
    // The extremes of q and θ̇, located by watches on q̇ and θ̈ in the arm's one simulation and by
    // separate zero searches for the joint (ocp::evaluate).
    EXPECT_NEAR(b.range_excess[0], a.range_excess, 1e-8);
    EXPECT_GT(b.range_excess[0], 1e-3);
    EXPECT_NE(b.message.find("joint 'only' leaves its range by"), std::string::npos) << b.message;
    if (motor == model::MotorKind::velocity_source) {
      EXPECT_EQ(b.motor_velocity_excess[0], -std::numeric_limits<double>::infinity());
      continue;
    }
    EXPECT_NEAR(b.motor_velocity_excess[0], a.motor_velocity_excess, 1e-8);
    EXPECT_GT(b.motor_velocity_excess[0], 1e-3);
    EXPECT_NE(b.message.find("joint 'only' exceeds its motor velocity limit by"), std::string::npos)
        << b.message;
  }
}

// The extremes of the second joint's q and θ̇ are located by watches on its own slice of the
// arm's state: on an output grid of 11 samples the reported excesses bound every value of a
// 40 001-sample simulation without watches, and are reached by one of them to the dense grid's
// resolution (12.5 µs steps: ~1e-7 rad, 1e-4 rad/s near an extremum).
TEST(ArmSimulate, TheSecondJointsExtremesAreLocatedBetweenSamples) {
  ocp::ArmProblem p = io::load_arm_problem(kExamples + "two_link_planar.yaml");
  p.arm.joints[1].link.range = model::Range{-0.4, 0.4};
  p.arm.joints[1].motor.velocity_limit = 6.0;
  p.simulation.samples = 11;
  const chain::ArmModel arm = p.model();
  const sim::ControlSchedule u = ocp::arm_bang_bang(
      p, arm, {{{0.1, 0.3}, {0.2}}, {sim::Level::lower, sim::Level::upper}}, p.final_time);
  const ocp::ArmSolution located = ocp::evaluate_arm(p, arm, u);
  ASSERT_EQ(located.status, ocp::Status::converged) << located.message;
  sim::SimOptions dense = p.simulation;
  dense.samples = 40001;
  const sim::SimResult run = sim::simulate(arm, arm.initial_state(), u, dense);
  ASSERT_TRUE(run.ok) << run.message;
  double range = -1e300, velocity = -1e300;
  const model::JointModel& elbow = arm.joint(1);
  for (int r = 0; r < run.trajectory.size(); ++r) {
    const model::Vector x = run.trajectory.x.row(r).transpose();
    const auto xi = x.segment(arm.state_offset(1), elbow.state_dim());
    range = std::max(range, elbow.range_excess(xi));
    velocity = std::max(velocity, elbow.motor_velocity_excess(xi));
  }
  EXPECT_GT(range, 1e-2);  // the premise: both bounds are left, between the coarse samples
  EXPECT_GT(velocity, 1e-2);
  EXPECT_GE(located.range_excess[1], range - 1e-9);
  EXPECT_NEAR(located.range_excess[1], range, 1e-6);
  EXPECT_GE(located.motor_velocity_excess[1], velocity - 1e-9);
  EXPECT_NEAR(located.motor_velocity_excess[1], velocity, 1e-3);
  EXPECT_EQ(located.range_excess[0], -std::numeric_limits<double>::infinity());  // no bounds
  EXPECT_EQ(located.motor_velocity_excess[0], -std::numeric_limits<double>::infinity());
  EXPECT_NE(located.message.find("joint 'elbow' leaves its range by"), std::string::npos)
      << located.message;
}

TEST(ArmSimulate, EachJointSwitchesWhereItsTimesSay) {
  const ocp::ArmProblem p = io::load_arm_problem(kExamples + "two_link_planar.yaml");
  const chain::ArmModel arm = p.model();
  const ocp::ArmCommand c{{{0.1, 0.3}, {0.2}}, {sim::Level::lower, sim::Level::upper}};
  const sim::ControlSchedule u = ocp::arm_bang_bang(p, arm, c, p.final_time);
  // shoulder: lower, upper at 0.1, lower at 0.3; elbow: upper, lower at 0.2.
  const std::vector<std::tuple<double, double, double>> expected = {
      {0.05, -8, 8}, {0.15, 8, 8}, {0.25, 8, -8}, {0.4, -8, -8}};
  for (const auto& [t, shoulder, elbow] : expected) {
    EXPECT_EQ(u.at(t)[arm.input_offset(0)], shoulder) << "t " << t;
    EXPECT_EQ(u.at(t)[arm.input_offset(1)], elbow) << "t " << t;
  }
  EXPECT_THROW(
      ocp::arm_bang_bang(p, arm, {{{0.3, 0.1}, {}}, {sim::Level::upper, sim::Level::upper}},
                         p.final_time),
      std::invalid_argument);
}

TEST(ArmSimulate, TheTipSpeedIsThePlanarArmsClosedFormVelocity) {
  ocp::ArmProblem p = io::load_arm_problem(kExamples + "two_link_planar.yaml");
  const chain::ArmModel arm = p.model();
  const ocp::ArmSolution s = ocp::evaluate_arm(
      p, arm,
      ocp::arm_bang_bang(p, arm, {{{0.15}, {0.25}}, {sim::Level::lower, sim::Level::lower}},
                         p.final_time));
  ASSERT_EQ(s.status, ocp::Status::converged) << s.message;
  const model::Vector x = s.trajectory.x.row(s.trajectory.size() - 1).transpose();
  const double q1 = x[arm.q_index(0)], q2 = x[arm.q_index(1)];
  const double v1 = x[arm.q_dot_index(0)], v2 = x[arm.q_dot_index(1)], l = 0.25;
  // The end of the forearm: v = (−l s1 q̇1 − l s12 (q̇1 + q̇2), l c1 q̇1 + l c12 (q̇1 + q̇2)).
  const double vy = l * std::cos(q1) * v1 + l * std::cos(q1 + q2) * (v1 + v2);
  const double vx = -l * std::sin(q1) * v1 - l * std::sin(q1 + q2) * (v1 + v2);
  EXPECT_NEAR(s.objective, vy, 1e-12 * std::max(1.0, std::abs(vy)));  // direction +y
  EXPECT_NEAR(s.tip_velocity.x(), vx, 1e-12 * std::max(1.0, std::abs(vx)));
  EXPECT_NEAR(s.tip_position.x(), l * std::cos(q1) + l * std::cos(q1 + q2), 1e-12);
  EXPECT_GT(std::abs(vy), 0.1);  // it moved
}

TEST(ArmSimulate, TheCliWritesTheSummaryAndTheTrajectory) {
  namespace fs = std::filesystem;
  const fs::path out = fs::path(::testing::TempDir()) / "vsaopt_arm_simulate";
  fs::remove_all(out);
  const testing::CliRun r =
      testing::run("simulate " + kExamples +
                   "two_link_throw.yaml --switch-times 'shoulder=0.1,0.25;elbow=0.3' "
                   "--first-level 'shoulder=lower' --out " +
                   out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream summary_file(out / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(summary_file);
  EXPECT_EQ(j["objective_unit"], "m/s");
  ASSERT_EQ(j["joints"].size(), 2u);
  EXPECT_EQ(j["joints"][0]["name"], "shoulder");
  EXPECT_EQ(j["joints"][0]["first_level"], "lower");
  EXPECT_EQ(j["joints"][1]["first_level"], "upper");
  EXPECT_EQ(j["joints"][0]["switch_times"].size(), 2u);
  EXPECT_EQ(j["tip"]["velocity"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["objective"].get<double>(), j["tip"]["velocity"][1].get<double>());
  std::ifstream csv(out / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  for (const char* column : {"t,u_shoulder,u_elbow,", ",shoulder.q_dot,", ",phi_elbow,tau_j_elbow",
                             ",tip_vy,tip_vz", ",origin_x_elbow,origin_y_elbow,origin_z_elbow"})
    EXPECT_NE(header.find(column), std::string::npos) << header;
  // The elbow's origin is the upper arm's end: 0.25 m from the shoulder at every row.
  std::string row;
  std::getline(csv, row);
  {
    std::vector<double> v;
    std::stringstream in(row);
    for (std::string f; std::getline(in, f, ',');) v.push_back(std::stod(f));
    std::vector<std::string> names;
    std::stringstream h(header);
    for (std::string f; std::getline(h, f, ',');) names.push_back(f);
    auto at = [&](const std::string& n) {
      return v[static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin())];
    };
    EXPECT_NEAR(std::hypot(at("origin_x_elbow") - at("origin_x_shoulder"),
                           at("origin_y_elbow") - at("origin_y_shoulder")),
                0.25, 1e-12);
  }
  // `vsaopt plot` draws the arm's view: commands, velocities, deflections and the stick figure.
  const testing::CliRun plot = testing::run("plot " + out.string());
  ASSERT_EQ(plot.status, 0) << plot.err;
  for (const char* image : {"trajectory.png", "trajectory.svg"})
    EXPECT_GT(fs::file_size(out / image), 10000u) << image;
  std::ifstream svg(out / "trajectory.svg");
  const std::string drawing((std::istreambuf_iterator<char>(svg)),
                            std::istreambuf_iterator<char>());
  for (const char* label : {"motor command", "deflection", "arm at 10 instants", "tip velocity"})
    EXPECT_NE(drawing.find(label), std::string::npos) << label;
  // Wrong forms of the per-joint flags: one line, exit 2, nothing written.
  for (const std::string flags : {"--switch-times 'wrist=0.1'", "--switch-times 'elbow=0.7'",
                                  "--first-level 'elbow=middle'", "--stiffness 9deg"}) {
    const testing::CliRun bad =
        testing::run("simulate " + kExamples + "two_link_throw.yaml " + flags);
    EXPECT_EQ(bad.status, 2) << flags << ": " << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
    EXPECT_TRUE(bad.out.empty()) << bad.out;
  }
  // Joint ranges (here the URDF's limits) are constraints of both methods: within 5 s each
  // answers (exit 0; time_limit or better), and the summary has each joint's range excess.
  {
    const auto dir = std::filesystem::path(::testing::TempDir());
    const auto file = dir / "vsaopt_arm_ranged.yaml";
    std::ifstream in(kExamples + "two_link_throw.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string urdf = "urdf: two_link_throw.urdf";
    text.replace(text.find(urdf), urdf.size(),
                 "urdf: " + kExamples + "two_link_throw.urdf\n  use_urdf_limits: true");
    std::ofstream(file) << text;
#ifndef VSAOPT_SANITIZER_BUILD
    // (Under ASan the 5 s went to the first guess's four simulations and five NLP iterations,
    // and the simulation of the command ran past its 0.5 s grace: nothing to check. The one-link
    // tests take the same code there.)
    for (const std::string method : {"switching_time", "auto"}) {
      const auto ranged_out = dir / ("vsaopt_arm_ranged_" + method);
      std::filesystem::remove_all(ranged_out);
      const testing::CliRun solved = testing::run("solve " + file.string() + " --method " + method +
                                                  " --max-time 5 --out " + ranged_out.string());
      EXPECT_EQ(solved.status, 0) << method << ": " << solved.err;
      // The table says how far inside its range each joint stays (or by how much it leaves).
      EXPECT_NE(solved.out.find("\n  range          shoulder: "), std::string::npos) << solved.out;
      std::ifstream ranged_summary(ranged_out / "summary.json");
      const nlohmann::json answer = nlohmann::json::parse(ranged_summary);
      if (method == "switching_time") {
        EXPECT_EQ(answer["method"], "switching_time");
      }
      if (method == "auto") {
        EXPECT_NE(answer["message"].get<std::string>().find("; switching-time optimization "),
                  std::string::npos)
            << answer["message"];  // both methods ran
      }
      ASSERT_EQ(answer["joints"].size(), 2u);
      for (const nlohmann::json& joint : answer["joints"]) {
        ASSERT_TRUE(joint.contains("range_excess")) << joint;  // the command was simulated
        EXPECT_TRUE(joint["range_excess"].is_number()) << joint;
        EXPECT_TRUE(joint["motor_velocity_excess"].is_null()) << joint;  // no velocity limit
      }
      EXPECT_EQ(answer["units"]["range_excess"], "rad");
    }
#endif
  }
  // solve takes an arm by auto, switching_time or collocation: other methods exit 3.
  EXPECT_EQ(testing::run("solve " + kExamples + "two_link_throw.yaml --method pmp").status, 3);
}

// `vsaopt solve --method switching_time` of an arm within a budget of 2 s (the whole global phase
// takes ~1 min): the best
// command so far, status time_limit, exit 0, a summary with each joint's switch times that
// `simulate` reproduces.
TEST(ArmSimulate, SolveWithinABudgetReportsTheBestCommandSoFar) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "vsaopt_arm_solve";
  std::filesystem::remove_all(dir);
  const testing::CliRun r = testing::run(
      "solve " + kExamples + "two_link_throw.yaml --method switching_time --max-time 2 --out " +
      dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("time_limit"), std::string::npos) << r.out;
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "switching_time");
  EXPECT_EQ(j["status"], "time_limit");
  EXPECT_GT(j["evaluations"].get<int>(), 0);
  std::string times, levels;
  for (const auto& joint : j["joints"]) {
    ASSERT_TRUE(joint.contains("switch_times") && joint.contains("first_level")) << joint;
    std::string list;
    for (const auto& t : joint["switch_times"]) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%s%.17g", list.empty() ? "" : ",", t.get<double>());
      list += buf;
    }
    if (!list.empty()) times += joint["name"].get<std::string>() + "=" + list + ";";
    levels +=
        joint["name"].get<std::string>() + "=" + joint["first_level"].get<std::string>() + ";";
  }
  const testing::CliRun again =
      testing::run("simulate " + kExamples + "two_link_throw.yaml --json --switch-times '" + times +
                   "' --first-level '" + levels + "'");
  ASSERT_EQ(again.status, 0) << again.err;
  const nlohmann::json k = nlohmann::json::parse(again.out);
  EXPECT_NEAR(k["objective"].get<double>(), j["objective"].get<double>(),
              1e-9 * std::abs(j["objective"].get<double>()));
  // The summary itself is a command: the same simulation as the flags (both carry the times to
  // the last bit: JSON and %.17g round-trip a double), without copying them out by hand.
  const testing::CliRun from_file =
      testing::run("simulate " + kExamples + "two_link_throw.yaml --json --command " +
                   (dir / "summary.json").string());
  ASSERT_EQ(from_file.status, 0) << from_file.err;
  const nlohmann::json f = nlohmann::json::parse(from_file.out);
  EXPECT_EQ(f["objective"].get<double>(), k["objective"].get<double>());
  EXPECT_EQ(f["joints"], k["joints"]);
}

// `simulate --command FILE`: every wrong form of the file is one line naming the file and the
// entry, exit 2, nothing written.
TEST(ArmSimulate, EveryWrongCommandFileIsOneLineNamingTheEntry) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "vsaopt_arm_command_files";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::vector<std::pair<std::string, std::string>> files = {
      {"not json", "expected JSON"},
      {R"({"final_time": 0.7, "joints": [{"name": "elbow", "first_level": "lower"}]})",
       "final_time: the command is for t_f = 0.7 s"},
      {R"({"command": "sampled", "joints": [{"name": "elbow", "switch_times": [0.2]}]})",
       "command: a collocation answer"},
      {R"({"switch_times": [0.1]})", "joints: expected a list of joints"},
      {R"({"joints": [{"name": "wrist"}]})", "joints[0].name: 'wrist' is not a joint"},
      {R"({"joints": [{"name": "elbow", "first_level": "lower"}, {"name": "elbow", "first_level": "upper"}]})",
       "joints[1].name: joint 'elbow'"},
      {R"({"joints": [{"name": "elbow", "switch_times": [0.3, 0.2]}]})",
       "joints[0].switch_times[1]: joint 'elbow': expected increasing times"},
      {R"({"joints": [{"name": "elbow", "switch_times": "0.1"}]})",
       "joints[0].switch_times: expected a list of times"},
      {R"({"joints": [{"name": "elbow", "first_level": "mid"}]})",
       "joints[0].first_level: joint 'elbow': expected upper or lower"},
      {R"({"final_time": 1e400, "joints": []})", "expected JSON"},  // beyond a double
      {R"({"final_time": "0.5 s", "joints": [{"name": "elbow"}]})", "final_time: expected"},
      {R"({"joints": []})", "joints: expected a list of joints"},
      {R"({"status": "failed", "joints": [{"name": "elbow"}]})", "status: a failed answer"},
      {R"({"joints": [{"name": "elbow"}]})", "joints[0]: joint 'elbow' holds no command"},
      {R"({"joints": ["elbow"]})", "joints[0].name: expected the joint's name"},
      {R"({"joints": [{"name": "elbow", "switch_times": [0.1, "0.2"]}]})",
       "joints[0].switch_times: expected a list of times"},
      {R"({"joints": [{"name": "elbow", "switch_times": [0.1, 0.5]}]})",
       "joints[0].switch_times[1]: joint 'elbow': expected increasing times inside (0, t_f = 0.5 "
       "s), got 0.5 s"},
      {R"({"joints": [{"name": "a\nb"}]})", "joints[0].name: 'a?b' is not a joint"}};
  for (std::size_t k = 0; k < files.size(); ++k) {
    const fs::path file = dir / ("command_" + std::to_string(k) + ".json");
    std::ofstream(file) << files[k].first;
    const fs::path out = dir / ("out_" + std::to_string(k));
    const testing::CliRun bad =
        testing::run("simulate " + kExamples + "two_link_throw.yaml " + "--command " +
                     file.string() + " --out " + out.string());
    EXPECT_EQ(bad.status, 2) << files[k].first << ": " << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
    EXPECT_NE(bad.err.find(file.string() + ": " + files[k].second), std::string::npos) << bad.err;
    EXPECT_FALSE(fs::exists(out)) << files[k].first;
  }
  // A joint the file leaves out does not switch and starts on its upper level, as with flags.
  const fs::path partial = dir / "partial.json";
  std::ofstream(partial) << R"({"joints": [{"name": "elbow", "switch_times": [0.3]}]})";
  const testing::CliRun a = testing::run(
      "simulate " + kExamples + "two_link_throw.yaml --json --command " + partial.string());
  const testing::CliRun b = testing::run("simulate " + kExamples +
                                         "two_link_throw.yaml --json --switch-times 'elbow=0.3'");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(a.out)["objective"], nlohmann::json::parse(b.out)["objective"]);
  // The whole command comes from one place; a single joint has no --command yet.
  for (const std::string& args :
       {"two_link_throw.yaml --command " + partial.string() + " --switch-times 'elbow=0.1'",
        "two_link_throw.yaml --command " + partial.string() + " --first-level lower",
        "case_d.yaml --command " + partial.string()}) {
    const testing::CliRun r = testing::run("simulate " + kExamples + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("--command: "), std::string::npos) << r.err;
  }
}

// `vsaopt solve --method collocation` of an arm within 6 s (10 s under ASan): exit 0, a summary
// whose command is the sampled one (its crossings a reading), whose objective is what the command
// does when simulated, and a trajectory of the collocation points.
TEST(ArmSimulate, CollocationWithinABudgetReportsItsSimulatedCommand) {
  // The answer is simulated within 10 % of the budget past its deadline (ocp::report_deadline):
  // enough here, not under AddressSanitizer, where the sampled command's simulation (a
  // breakpoint every 1/8 interval) reached t = 0.06 s of 0.5 in 0.3 s and 0.40 s in 6 s. There
  // the answer must say that its command was not simulated. In release that simulation takes
  // 0.15–0.35 s on the 2-core machines this runs on (a 3 s budget's 0.3 s failed 1 run in 3 on
  // the slower one): 6 s leaves it 0.6 s.
#ifdef VSAOPT_SANITIZER_BUILD
  const std::string budget = "10";
#else
  const std::string budget = "6";
#endif
  const auto dir = std::filesystem::path(::testing::TempDir()) / "vsaopt_arm_collocation";
  std::filesystem::remove_all(dir);
  const testing::CliRun r =
      testing::run("solve " + kExamples + "two_link_throw.yaml --method collocation --max-time " +
                   budget + " --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "collocation");
  EXPECT_EQ(j["command"], "sampled");
  EXPECT_GT(j["iterations"].get<int>(), 0);
#ifdef VSAOPT_SANITIZER_BUILD
  if (!j["objective_simulated"].is_number()) {
    EXPECT_EQ(j["status"], "time_limit");
    EXPECT_NE(j["message"].get<std::string>().find("simulating the command failed"),
              std::string::npos)
        << j["message"];
    return;
  }
#endif
  ASSERT_TRUE(j["objective_simulated"].is_number()) << j.dump(2);
  if (j["status"] == "time_limit" || j["status"] == "max_iterations")
    EXPECT_EQ(j["objective"].get<double>(), j["objective_simulated"].get<double>());
  else
    EXPECT_NEAR(j["objective"].get<double>(), j["objective_simulated"].get<double>(),
                1e-4 * std::abs(j["objective"].get<double>()));
  EXPECT_TRUE(std::filesystem::exists(dir / "trajectory.csv"));
  EXPECT_NE(r.out.find("NLP iterations"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vsaopt
