// Problem files: every example loads with the values it states; mistakes give one line that
// names the file, the line, the key path and what was expected.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/model/spring.hpp"

namespace vsaopt::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(ProblemLoader, EveryExampleLoads) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(VSAOPT_SOURCE_DIR "/examples")) {
    if (entry.path().extension() != ".yaml") continue;
    // A multi-joint arm (robot:) has its own loader (tests/test_arm_loader.cpp).
    if (describes_arm(read_problem_text(entry.path().string())))
      EXPECT_NO_THROW(load_arm_problem(entry.path().string())) << entry.path();
    else
      EXPECT_NO_THROW(load_problem(entry.path().string())) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 9);  // case_a … case_h and qa_joint
}

// The examples restate the built-in presets so users can read them; they must not drift apart.
TEST(ProblemLoader, LinearExamplesEqualTheirPresets) {
  for (const char* name : {"case_a", "case_b", "case_c", "case_d"}) {
    const ocp::Problem p =
        load_problem(std::string(VSAOPT_SOURCE_DIR "/examples/") + name + ".yaml");
    const model::JointParams preset = *model::preset_by_name(name);
    EXPECT_EQ(p.joint.motor.kind, preset.motor.kind) << name;
    EXPECT_EQ(p.joint.link_inertia, preset.link_inertia) << name;
    EXPECT_EQ(p.joint.spring.stiffness, preset.spring.stiffness) << name;
    if (preset.motor.kind != model::MotorKind::velocity_source) {
      EXPECT_EQ(p.joint.motor.inertia, preset.motor.inertia) << name;
      EXPECT_EQ(p.joint.motor.kp, preset.motor.kp) << name;
      EXPECT_EQ(p.joint.motor.kd, preset.motor.kd) << name;
    }
  }
  const ocp::Problem h = load_problem(VSAOPT_SOURCE_DIR "/examples/case_h.yaml");
  const model::JointParams qa = model::qa_joint_preset();
  EXPECT_EQ(h.joint.link_inertia, qa.link_inertia);
  EXPECT_EQ(h.joint.motor.kp, qa.motor.kp);
  EXPECT_EQ(h.joint.motor.kd, qa.motor.kd);
  EXPECT_EQ(h.joint.motor.inertia, qa.motor.inertia);
  EXPECT_EQ(*h.joint.motor.torque_limit, *qa.motor.torque_limit);
  EXPECT_DOUBLE_EQ(h.joint.spring.sigma, qa.spring.sigma);
}

TEST(ProblemLoader, CaseHReadsUnitsAndPreset) {
  const ocp::Problem p = load_problem(VSAOPT_SOURCE_DIR "/examples/case_h.yaml");
  EXPECT_EQ(p.name, "case-h");
  EXPECT_EQ(p.joint.motor.kind, model::MotorKind::pt2_jtf);
  EXPECT_DOUBLE_EQ(*p.joint.motor.torque_limit, 80.0);
  EXPECT_DOUBLE_EQ(p.joint.spring.sigma, 9 * kDeg);
  EXPECT_DOUBLE_EQ(p.joint.spring.adjustable->min, 3 * kDeg);
  EXPECT_DOUBLE_EQ(p.motor_velocity.max, 65 * kDeg);
  EXPECT_DOUBLE_EQ(p.motor_velocity.min, -65 * kDeg);
  EXPECT_EQ(p.joint.deflection_limit.kind, model::DeflectionLimit::Kind::equals_sigma);
  EXPECT_EQ(p.model().input_dim(), 2);
}

TEST(ProblemLoader, PresetFillsEverythingNotGiven) {
  const ocp::Problem p = parse_problem(
      "joint: {preset: qa_joint, spring: {sigma: 3 deg}}\ncontrol: {motor_velocity: [-1, 2]}\n"
      "horizon: {final_time: 300 ms}\nsolver: {method: nelder_mead, switches: 1}\n",
      "mem.yaml");
  EXPECT_DOUBLE_EQ(p.joint.link_inertia, 1.2);
  EXPECT_DOUBLE_EQ(p.joint.spring.sigma, 3 * kDeg);
  EXPECT_DOUBLE_EQ(p.joint.spring.a, 40.0);
  EXPECT_DOUBLE_EQ(p.final_time, 0.3);
  EXPECT_DOUBLE_EQ(p.motor_velocity.min, -1.0);
  EXPECT_EQ(p.solver.method, ocp::SolverMethod::nelder_mead);
  EXPECT_EQ(*p.solver.switches, 1);
}

TEST(ProblemLoader, FinalTimeRangeMakesTfFree) {
  const ocp::Problem p = parse_problem(
      "joint: {preset: qa_joint}\ncontrol: {motor_velocity: 65 deg/s}\n"
      "horizon: {final_time: [200 ms, 0.8]}\n",
      "mem.yaml");
  ASSERT_TRUE(p.final_time_range.has_value());
  EXPECT_DOUBLE_EQ(p.final_time_range->min, 0.2);
  EXPECT_DOUBLE_EQ(p.final_time, 0.8);
  EXPECT_THROW(parse_problem("joint: {preset: qa_joint}\ncontrol: {motor_velocity: 1}\n"
                             "horizon: {final_time: [0.8, 0.2]}\n",
                             "mem.yaml"),
               InputError);
}

TEST(ProblemLoader, DeflectionTableIsReadAndInterpolated) {
  const ocp::Problem p = parse_problem(R"(
joint:
  link_inertia: 1
  motor: {model: velocity_source}
  spring: {model: linear, stiffness: 100, adjustable: {min: 50, max: 200}}
  deflection_limit:
    table: [[50, 0.3], [200, 0.1]]
control: {motor_velocity: 1}
horizon: {final_time: 1}
)",
                                       "t.yaml");
  EXPECT_DOUBLE_EQ(p.joint.deflection_limit.at(125.0), 0.2);
  EXPECT_DOUBLE_EQ(p.joint.deflection_limit.at(10.0), 0.3);
}

struct BadCase {
  const char* what;
  std::string text;
  std::string fragment;  // must appear in the one-line message
};

const std::string kGoodJoint =
    "joint:\n  link_inertia: 1.0\n  motor:\n    model: velocity_source\n  spring:\n"
    "    model: linear\n    stiffness: 100\n";
const std::string kRest = "control:\n  motor_velocity: 1.0\nhorizon:\n  final_time: 0.8\n";

std::vector<BadCase> bad_cases() {
  return {
      {"empty file", "", "empty file"},
      {"not a map", "- 1\n- 2\n", "expected a map of keys"},
      {"syntax", "joint: [1, 2\n", "not valid YAML"},
      {"missing joint", kRest, "joint: missing"},
      {"missing horizon", kGoodJoint + "control:\n  motor_velocity: 1\n", "horizon: missing"},
      {"unknown top key", kGoodJoint + kRest + "solvr: {}\n", "mem.yaml:12: solvr: unknown key"},
      {"typo in motor",
       "joint:\n  link_inertia: 1\n  motor:\n    model: pt2\n    inertia: 1\n"
       "    kp: 1\n    kd: 1\n    torqe_limit: 5\n  spring: {model: linear, stiffness: 1}\n" +
           kRest,
       "joint.motor.torqe_limit: unknown key"},
      {"negative inertia",
       "joint:\n  link_inertia: -1\n  motor: {model: velocity_source}\n"
       "  spring: {model: linear, stiffness: 100}\n" +
           kRest,
       "mem.yaml:2: joint.link_inertia: expected a positive number [kg m^2], got '-1'"},
      {"zero final time", kGoodJoint + "control:\n  motor_velocity: 1\nhorizon:\n  final_time: 0\n",
       "horizon.final_time: expected a positive number [s]"},
      {"nan", kGoodJoint + "control:\n  motor_velocity: .nan\nhorizon:\n  final_time: 1\n",
       "control.motor_velocity: expected a positive number [rad/s]"},
      {"wrong unit", kGoodJoint + "control:\n  motor_velocity: 9 deg\nhorizon:\n  final_time: 1\n",
       "got '9 deg'"},
      {"empty range",
       kGoodJoint + "control:\n  motor_velocity: [1, 1]\nhorizon:\n  final_time: 1\n",
       "expected min < max"},
      {"unknown motor",
       "joint:\n  link_inertia: 1\n  motor: {model: stepper}\n  spring: {model: linear, stiffness: "
       "1}\n" +
           kRest,
       "joint.motor.model: expected one of velocity_source | pt1 | pt2 | pt2_jtf, got 'stepper'"},
      {"kp on velocity source",
       "joint:\n  link_inertia: 1\n  motor: {model: velocity_source, kp: 5}\n"
       "  spring: {model: linear, stiffness: 1}\n" +
           kRest,
       "joint.motor.kp: not used by motor model velocity_source"},
      {"missing kd",
       "joint:\n  link_inertia: 1\n  motor: {model: pt2, inertia: 1, kp: 1}\n"
       "  spring: {model: linear, stiffness: 1}\n" +
           kRest,
       "joint.motor.kd: missing"},
      {"sigma on linear", kGoodJoint + "    sigma: 0.1\n" + kRest,
       "joint.spring.sigma: belongs to spring model qa_exponential"},
      {"zero deflection limit", kGoodJoint + "  deflection_limit: 0\n" + kRest,
       "joint.deflection_limit: expected a positive number [rad]"},
      {"sigma limit on linear", kGoodJoint + "  deflection_limit: sigma\n" + kRest,
       "needs spring model qa_exponential"},
      {"duplicate key", kGoodJoint + kRest + "horizon:\n  final_time: 2\n",
       "horizon: duplicate key"},
      {"map for number",
       kGoodJoint + "control:\n  motor_velocity: {a: 1}\nhorizon:\n  final_time: 1\n", "got a map"},
      {"bad objective", kGoodJoint + kRest + "objective: energy\n",
       "objective: expected one of link_velocity"},
      {"bad switches", kGoodJoint + kRest + "solver:\n  switches: -3\n",
       "solver.switches: expected a whole number"},
      {"bad method", kGoodJoint + kRest + "solver:\n  method: newton\n",
       "solver.method: expected one of auto | pmp"},
      {"preset out of adjustable",
       "joint:\n  preset: qa_joint\n  spring:\n    adjustable: {min: 10 deg, max: 15 deg}\n" +
           kRest,
       "joint.spring.sigma: the preset must lie within adjustable"},
      {"exact on nonlinear",
       "joint: {preset: qa_joint}\n" + kRest + "simulation: {method: exact}\n",
       "simulation.method: 'exact' needs a linear joint"},
      {"huge number", kGoodJoint + "control:\n  motor_velocity: 1e400\nhorizon:\n  final_time: 1\n",
       "control.motor_velocity: expected a positive number"},
      {"unknown preset", "joint: {preset: dlr_hand}\n" + kRest,
       "joint.preset: expected one of qa_joint"},
      {"table not ascending",
       kGoodJoint + "  deflection_limit: {table: [[100, 0.1], [50, 0.2]]}\n" + kRest,
       "stiffness values must increase"},
  };
}

TEST(ProblemLoader, BadInputsGiveOneLineNamingFileKeyAndExpectation) {
  for (const BadCase& c : bad_cases()) {
    try {
      parse_problem(c.text, "mem.yaml");
      ADD_FAILURE() << c.what << ": no error";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.fragment), std::string::npos) << c.what << ": got '" << msg << "'";
      EXPECT_EQ(msg.rfind("mem.yaml", 0), 0u) << c.what << ": " << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << c.what;
    }
  }
}

TEST(ProblemLoader, MissingAndOversizedFilesAreInputErrors) {
  EXPECT_THROW(load_problem("/nonexistent/problem.yaml"), InputError);
  const std::string big = ::testing::TempDir() + "/big.yaml";
  {
    std::ofstream out(big);
    out << "name: '" << std::string(kMaxProblemFileBytes + 10, 'x') << "'\n";
  }
  try {
    load_problem(big);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("larger than"), std::string::npos);
  }
}

TEST(ProblemLoader, ReadsTheUsersOwnSpringLoadRangeAndStart) {
  const ocp::Problem t = parse_problem(
      "joint:\n  link_inertia: 0.05\n  motor: {model: velocity_source, velocity_limit: 120 deg/s}\n"
      "  spring: {model: table, deflection: [-10 deg, 0, 10 deg], torque: [-5, 0, 5],\n"
      "           extrapolation: linear}\n"
      "  link: {gravity_torque: 2, damping: 0.01, range: [-90 deg, 90 deg]}\n"
      "control: {motor_velocity: 3}\nhorizon: {final_time: 0.5}\ninitial_state: {q: 30 deg}\n",
      "t.yaml");
  ASSERT_EQ(t.joint.spring.kind, model::SpringKind::table);
  EXPECT_NEAR(t.joint.spring.table->first(), -10 * kDeg, 1e-15);
  EXPECT_TRUE(t.joint.spring.table->extrapolate());
  EXPECT_DOUBLE_EQ(t.joint.link.gravity_torque, 2.0);
  EXPECT_DOUBLE_EQ(t.joint.link.damping, 0.01);
  EXPECT_NEAR(t.joint.link.range->max, 90 * kDeg, 1e-15);
  EXPECT_NEAR(t.joint.initial_position, 30 * kDeg, 1e-15);
  // The velocity source's θ̇ is its command: 120°/s narrows |u| <= 3 rad/s.
  EXPECT_NEAR(t.motor_velocity.max, 120 * kDeg, 1e-15);
  EXPECT_NEAR(t.motor_velocity.min, -120 * kDeg, 1e-15);
  // At rest at 30°: the spring holds m g l sin q = 1 N m.
  const model::JointModel m = t.model();
  EXPECT_NEAR(model::spring_torque(t.joint.spring, m.deflection(m.initial_state()), 0.0).tau, 1.0,
              1e-12);

  const ocp::Problem mac = parse_problem(
      "joint:\n  link_inertia: 2.0e-3\n  motor: {model: velocity_source}\n"
      "  spring: {model: maccepa, spring_constant: 771, lever: 0.03, pin_distance: 0.125,\n"
      "           drum_radius: 0.01, pretension: 30 deg, adjustable: {min: 0, max: 90 deg}}\n"
      "control: {motor_velocity: 5}\nhorizon: {final_time: 0.5}\n",
      "m.yaml");
  ASSERT_EQ(mac.joint.spring.kind, model::SpringKind::maccepa);
  EXPECT_DOUBLE_EQ(mac.joint.spring.maccepa.spring_constant, 771.0);
  EXPECT_NEAR(mac.joint.spring.pretension, 30 * kDeg, 1e-15);
  EXPECT_NEAR(mac.joint.spring.preset(), 30 * kDeg, 1e-15);
  EXPECT_EQ(mac.input_bounds().size(), 2u);
}

}  // namespace
}  // namespace vsaopt::io
