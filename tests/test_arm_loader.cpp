// Problem files of multi-joint arms (issue 16): the examples load, the URDF arm and the planar
// chain are the same arm, every wrong form is a one-line error naming file, line and key, and the
// CLI's check reads arms while sweep refuses them with exit 3.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <utility>

#include "support/cli_run.hpp"
#include "vsaopt/chain/rigid_body_dynamics.hpp"
#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/outputs.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt {
namespace {

const std::string kExamples = VSAOPT_SOURCE_DIR "/examples/";

TEST(ArmLoader, TheUrdfArmAndThePlanarChainAreOneArm) {
  const ocp::ArmProblem urdf = io::load_arm_problem(kExamples + "two_link_throw.yaml");
  const ocp::ArmProblem planar = io::load_arm_problem(kExamples + "two_link_planar.yaml");
  ASSERT_EQ(urdf.arm.chain.dof(), 2);
  ASSERT_EQ(planar.arm.chain.dof(), 2);
  EXPECT_EQ(urdf.arm.chain.bodies[1].joint, "elbow");
  EXPECT_EQ(urdf.arm.chain.tip_link, "hand");
  EXPECT_EQ(urdf.motor_velocity[1].max, 8.0);
  EXPECT_EQ(planar.motor_velocity[0].min, -8.0);
  EXPECT_EQ(urdf.arm.joints[0].motor.torque_limit, 10.0);
  EXPECT_EQ(urdf.arm.joints[1].spring.stiffness, 20.0);
  EXPECT_EQ(urdf.final_time, 0.5);
  // The same chain, and the objectives' points the same point: the hand's origin is the
  // forearm's end.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = (Eigen::VectorXd(2) << u(rng), u(rng)).finished();
    const Eigen::VectorXd v = (Eigen::VectorXd(2) << u(rng), u(rng)).finished();
    EXPECT_LT((chain::mass_matrix(urdf.arm.chain, q) - chain::mass_matrix(planar.arm.chain, q))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-15);
    EXPECT_LT(
        (chain::bias_torque(urdf.arm.chain, q, v) - chain::bias_torque(planar.arm.chain, q, v))
            .cwiseAbs()
            .maxCoeff(),
        1e-14);
    const auto a = chain::tip_point_motion(urdf.arm.chain, q, v, urdf.objective.point);
    const auto b = chain::tip_point_motion(planar.arm.chain, q, v, planar.objective.point);
    EXPECT_LT((a.velocity - b.velocity).norm(), 1e-14);
  }
  ASSERT_TRUE(urdf.objective.direction.has_value());
  EXPECT_EQ(*urdf.objective.direction, Eigen::Vector3d::UnitY());
}

/// The planar example's text with `from` replaced by `to` (which must occur in it).
std::string planar_with(const std::string& from, const std::string& to) {
  std::string text = R"(robot:
  planar_chain:
    - {name: shoulder, length: 0.25, mass: 0.42, com: 0.135, inertia: 2.18e-3}
    - {name: elbow, length: 0.25, mass: 0.23, com: 0.098, inertia: 1.78e-3}
  gravity: [0, -9.81, 0]
  joints:
    shoulder:
      motor: {model: velocity_source}
      spring: {model: linear, stiffness: 40}
    elbow:
      motor: {model: velocity_source}
      spring: {model: linear, stiffness: 20}
control:
  motor_velocity: 8 rad/s
horizon:
  final_time: 0.5
)";
  if (from.empty()) return text;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// The one-line message parse_arm_problem gives for `text` ("no error" if it gives none).
std::string error_of(const std::string& text) {
  try {
    io::parse_arm_problem(text, "arm.yaml", kExamples);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ArmLoader, EveryWrongFormIsOneLineNamingTheKey) {
  EXPECT_EQ(error_of(planar_with("", "")), "no error");
  const std::vector<std::pair<std::string, std::string>> cases = {
      // a joint of the chain without its actuation, and one that is not in the chain
      {planar_with(
           "    elbow:\n      motor: {model: velocity_source}\n      spring: {model: linear, "
           "stiffness: 20}\n",
           ""),
       "robot.joints.elbow: missing; expected the actuation of the chain's joint 'elbow'"},
      {planar_with("    elbow:", "    wrist:"), "robot.joints.wrist: unknown key"},
      // the chain is the link: its keys are refused on a joint
      {planar_with("spring: {model: linear, stiffness: 40}",
                   "spring: {model: linear, stiffness: 40}\n      link_inertia: 1"),
       "robot.joints.shoulder.link_inertia: unknown key"},
      {planar_with("spring: {model: linear, stiffness: 40}",
                   "spring: {model: linear, stiffness: 40}\n      link: {gravity_torque: 1}"),
       "robot.joints.shoulder.link.gravity_torque: in an arm gravity acts on the chain"},
      // the chain itself
      {planar_with("  gravity: [0, -9.81, 0]", "  gravity: [0, -9.81]"),
       "robot.gravity: expected three numbers [x, y, z] [m/s^2]"},
      {planar_with("length: 0.25, mass: 0.42", "length: -0.25, mass: 0.42"),
       "robot.planar_chain[0].length"},
      {planar_with("{name: elbow,", "{name: shoulder,"),
       "robot.planar_chain[1].name: a second link named 'shoulder'"},
      {planar_with("  planar_chain:", "  urdf: two_link_throw.urdf\n  planar_chain:"),
       "robot.planar_chain: expected urdf or planar_chain, not both"},
      // URDF files: missing, and with a wrong link
      {planar_with("  planar_chain:\n    - {name: shoulder, length: 0.25, mass: 0.42, com: 0.135, "
                   "inertia: 2.18e-3}\n    - {name: elbow, length: 0.25, mass: 0.23, com: 0.098, "
                   "inertia: 1.78e-3}\n",
                   "  urdf: no_such.urdf\n  base_link: base\n  tip_link: hand\n"),
       "robot.urdf: cannot read the URDF file"},
      {planar_with("  planar_chain:\n    - {name: shoulder, length: 0.25, mass: 0.42, com: 0.135, "
                   "inertia: 2.18e-3}\n    - {name: elbow, length: 0.25, mass: 0.23, com: 0.098, "
                   "inertia: 1.78e-3}\n",
                   "  urdf: two_link_throw.urdf\n  base_link: bass\n  tip_link: hand\n"),
       "no link named 'bass' (base_link)"},
      // commands and objectives
      {planar_with("  motor_velocity: 8 rad/s", "  motor_velocity: {shoulder: 8 rad/s}"),
       "control.motor_velocity.elbow: missing"},
      {planar_with("  final_time: 0.5\n",
                   "  final_time: 0.5\nobjective: {joint_velocity: wrist}\n"),
       "objective.joint_velocity"},
      {planar_with("  final_time: 0.5\n",
                   "  final_time: 0.5\nobjective: {tip_speed: {direction: [0, 0, 0]}}\n"),
       "objective.tip_speed.direction: expected a non-zero direction"},
      // a spring that cannot hold the arm where it starts, under gravity
      {planar_with("stiffness: 40}\n    elbow:",
                   "stiffness: 40}\n      deflection_limit: 0.01\n    elbow:"),
       "robot.joints: joint 'shoulder': holding the link there needs a deflection"},
  };
  for (const auto& [text, fragment] : cases) {
    const std::string message = error_of(text);
    EXPECT_NE(message.find(fragment), std::string::npos)
        << "expected '" << fragment << "', got '" << message << "'";
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.rfind("arm.yaml:", 0), 0u) << message;
  }
}

TEST(ArmLoader, TheReportsFrequencyOfAOneLinkArmIsTheSingleJoints) {
  // One link hanging along +x (gravity along +x): ω² = (K_J + m g l_c) / (I_c + m l_c²), as
  // JointModel::natural_frequency gives the single joint with m g l = m g l_c.
  const std::string text = R"(robot:
  planar_chain:
    - {name: only, length: 0.3, mass: 0.5, com: 0.12, inertia: 2.0e-3}
  gravity: [9.81, 0, 0]
  joints:
    only: {motor: {model: velocity_source}, spring: {model: linear, stiffness: 3}}
control: {motor_velocity: 1}
horizon: {final_time: 1}
)";
  const std::string report = io::arm_problem_report(io::parse_arm_problem(text, "one.yaml", "."));
  const auto at = report.find("omega at rest");
  ASSERT_NE(at, std::string::npos) << report;
  const double printed = std::stod(report.substr(report.find_first_of("0123456789", at)));
  const double expected = std::sqrt((3.0 + 0.5 * 9.81 * 0.12) / (2.0e-3 + 0.5 * 0.12 * 0.12));
  EXPECT_NEAR(printed, expected, 1e-5 * expected);  // printed to six digits
}

TEST(ArmLoader, AVelocitySourcesLimitNarrowsItsCommand) {
  std::string text = planar_with(
      "      motor: {model: velocity_source}\n      spring: {model: linear, "
      "stiffness: 20}",
      "      motor: {model: velocity_source, velocity_limit: 5}\n      "
      "spring: {model: linear, stiffness: 20}");
  const ocp::ArmProblem p = io::parse_arm_problem(text, "arm.yaml", kExamples);
  EXPECT_EQ(p.motor_velocity[0].max, 8.0);
  EXPECT_EQ(p.motor_velocity[1].max, 5.0);
  EXPECT_EQ(p.motor_velocity[1].min, -5.0);
}

// `solve --set KEY=VALUE` on an arm: the key is set in the file's text and read by the loader,
// as for a joint (sweep::with_settings_text): the setting changes only what it names, and a bad
// key or value is one line naming the file, the setting and the key, exit 2.
TEST(ArmLoader, SetChangesOnlyItsKeyAndIsCheckedLikeTheFile) {
  std::ifstream in(kExamples + "two_link_throw.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const ocp::ArmProblem file = io::parse_arm_problem(text, "two_link_throw.yaml", kExamples);
  const sweep::SetText set =
      sweep::with_settings_text(text, "two_link_throw.yaml",
                                {{"robot.joints.shoulder.spring.stiffness", "60"},
                                 {"control.motor_velocity.elbow", "5 rad/s"}});
  EXPECT_EQ(set.label,
            "robot.joints.shoulder.spring.stiffness=60, control.motor_velocity.elbow=5 rad/s");
  const ocp::ArmProblem changed = io::parse_arm_problem(set.text, "two_link_throw.yaml", kExamples);
  EXPECT_EQ(changed.arm.joints[0].spring.stiffness, 60.0);
  EXPECT_EQ(changed.motor_velocity[1].max, 5.0);
  // Everything else as in the file.
  EXPECT_EQ(changed.arm.joints[1].spring.stiffness, file.arm.joints[1].spring.stiffness);
  EXPECT_EQ(changed.motor_velocity[0].max, file.motor_velocity[0].max);
  EXPECT_EQ(changed.arm.joints[0].motor.torque_limit, file.arm.joints[0].motor.torque_limit);
  EXPECT_EQ(changed.final_time, file.final_time);
  EXPECT_EQ(changed.arm.chain.bodies.size(), file.arm.chain.bodies.size());
  EXPECT_EQ(changed.arm.chain.bodies[1].mass, file.arm.chain.bodies[1].mass);
  for (const auto& [setting, said] :
       {std::pair{std::string("robot.joints.shoulder.spring.stiffnes=60"),
                  std::string("unknown key")},
        {"robot.joints.shoulder.spring.stiffness=-3", "expected a positive number [N m/rad]"},
        {"control.motor_velocity.wrist=3", "wrist"}}) {
    const testing::CliRun bad =
        testing::run("solve " + kExamples + "two_link_throw.yaml --set " + setting);
    EXPECT_EQ(bad.status, 2) << setting << ": " << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
    EXPECT_NE(bad.err.find("two_link_throw.yaml [" + setting + "]"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find(said), std::string::npos) << bad.err;
    EXPECT_TRUE(bad.out.empty()) << bad.out;
  }
  // A valid setting reaches the solve (a PD motor velocity limit: its excess is in the answer for
  // that joint alone), and --method still applies.
  const testing::CliRun limited =
      testing::run("solve " + kExamples + "two_link_throw.yaml --method switching_time " +
                   "--max-time 2 --json --set robot.joints.shoulder.motor.velocity_limit=5");
  EXPECT_EQ(limited.status, 0) << limited.err;
  const nlohmann::json answer = nlohmann::json::parse(limited.out);
  EXPECT_EQ(answer["method"], "switching_time");
  ASSERT_EQ(answer["joints"].size(), 2u);
  EXPECT_TRUE(answer["joints"][0]["motor_velocity_excess"].is_number()) << answer["joints"][0];
  EXPECT_TRUE(answer["joints"][1]["motor_velocity_excess"].is_null()) << answer["joints"][1];
}

TEST(ArmLoader, CheckReadsAnArmAndSweepRefusesItWithExitThree) {
  const testing::CliRun check = testing::run("check " + kExamples + "two_link_throw.yaml");
  EXPECT_EQ(check.status, 0) << check.err;
  EXPECT_NE(check.out.find("joint elbow (carries link forearm)"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("omega at rest"), std::string::npos) << check.out;
  const testing::CliRun sweep =
      testing::run("sweep " + kExamples + "two_link_throw.yaml --set horizon.final_time=0.4,0.5");
  EXPECT_EQ(sweep.status, 3) << sweep.err;
  EXPECT_NE(sweep.err.find("multi-joint arm"), std::string::npos) << sweep.err;
  EXPECT_TRUE(sweep.out.empty());
}

}  // namespace
}  // namespace vsaopt
