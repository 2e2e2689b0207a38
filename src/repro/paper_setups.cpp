#include "vsaopt/repro/paper_setups.hpp"

#include <numbers>

#include "vsaopt/model/presets.hpp"

namespace vsaopt::repro {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

ocp::Problem linear_case(model::MotorKind motor) {
  ocp::Problem p;
  p.source = "preset";
  p.joint = model::linear_case_preset(motor);
  p.motor_velocity = {-kLinearVelocity, kLinearVelocity};
  p.final_time = kLinearFinalTime;
  p.simulation.samples = 601;
  return p;
}

ocp::Problem with_deflection_limit(ocp::Problem p, double phi_max) {
  p.joint.deflection_limit = model::DeflectionLimit{};
  p.joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
  p.joint.deflection_limit.value = phi_max;
  return p;
}

ocp::Problem with_adjustable_stiffness(ocp::Problem p) {
  p.joint.spring.adjustable = model::Range{kStiffnessMin, kStiffnessMax};
  return p;
}

ocp::Problem qa_problem(double v_deg_s, double sigma_deg, double t_f) {
  ocp::Problem p;
  p.source = "preset qa_joint";
  p.joint = model::qa_joint_preset();
  p.joint.spring.sigma = sigma_deg * kDeg;
  p.motor_velocity = {-v_deg_s * kDeg, v_deg_s * kDeg};
  p.final_time = t_f;
  return p;
}

ocp::Problem qa_throw(double v_deg_s, double sigma_deg) {
  ocp::Problem p = qa_problem(v_deg_s, sigma_deg, kReleaseMax);
  p.final_time_range = model::Range{kReleaseMin, kReleaseMax};
  p.simulation.samples = 601;
  return p;
}

}  // namespace vsaopt::repro
