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

std::vector<std::string_view> preset_names() { return {"qa_joint"}; }

std::optional<JointParams> preset_by_name(std::string_view name) {
  if (name == "qa_joint") return qa_joint_preset();
  return std::nullopt;
}

}  // namespace vsaopt::model
