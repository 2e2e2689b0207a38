#include "vsaopt/model/presets.hpp"

#include <numbers>

namespace vsaopt::model {

JointParams qa_joint_preset() {
  constexpr double deg = std::numbers::pi / 180.0;
  JointParams p;
  p.link_inertia = 1.2;  // reconstructed
  p.motor.kind = MotorKind::pt2_jtf;
  p.motor.inertia = 0.3;      // reconstructed
  p.motor.kp = 1.0e5;         // reconstructed
  p.motor.kd = 350.0;         // reconstructed
  p.motor.torque_limit = 80;  // reconstructed
  p.spring.kind = SpringKind::qa_exponential;
  p.spring.a = 40.0;  // eq. (36)
  p.spring.c = 15.0;  // eq. (36)
  p.spring.sigma = 9.0 * deg;
  p.deflection_limit.kind = DeflectionLimit::Kind::equals_sigma;  // eq. (44)
  return p;
}

JointParams linear_case_preset(MotorKind motor) {
  JointParams p;
  p.link_inertia = 1.0;
  p.motor.kind = motor;
  if (motor != MotorKind::velocity_source) {
    p.motor.inertia = 0.5;
    p.motor.kp = motor == MotorKind::pt1 ? 50.0 : 1.0e4;
    p.motor.kd = motor == MotorKind::pt1 ? 0.0 : 150.0;
  }
  p.spring.kind = SpringKind::linear;
  p.spring.stiffness = 100.0;
  return p;
}

std::vector<std::string_view> preset_names() {
  return {"qa_joint", "case_a", "case_b", "case_c", "case_d"};
}

std::optional<JointParams> preset_by_name(std::string_view name) {
  if (name == "qa_joint") return qa_joint_preset();
  if (name == "case_a") return linear_case_preset(MotorKind::velocity_source);
  if (name == "case_b") return linear_case_preset(MotorKind::pt1);
  if (name == "case_c") return linear_case_preset(MotorKind::pt2);
  if (name == "case_d") return linear_case_preset(MotorKind::pt2_jtf);
  return std::nullopt;
}

}  // namespace vsaopt::model
