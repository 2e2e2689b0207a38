#pragma once
// Every variant of the joint model family that the "same check over every variant" tests run on.

#include <string>
#include <vector>

#include "vsaopt/model/joint_params.hpp"
#include "vsaopt/model/presets.hpp"

namespace vsaopt::testing {

struct Variant {
  std::string name;
  model::JointParams params;
};

/// The illustrative cases A–D of the presets (and of examples/case_a.yaml … case_d.yaml).
inline model::JointParams linear_joint(model::MotorKind motor) {
  return model::linear_case_preset(motor);
}

inline std::vector<Variant> all_variants() {
  using model::MotorKind;
  std::vector<Variant> v{
      {"A_velocity_source", linear_joint(MotorKind::velocity_source)},
      {"B_pt1", linear_joint(MotorKind::pt1)},
      {"C_pt2", linear_joint(MotorKind::pt2)},
      {"D_pt2_jtf", linear_joint(MotorKind::pt2_jtf)},
  };
  model::JointParams f = linear_joint(MotorKind::velocity_source);
  f.spring.adjustable = model::Range{25.0, 400.0};
  v.push_back({"F_variable_stiffness", f});
  model::JointParams d_fric = linear_joint(MotorKind::pt2_jtf);
  d_fric.spring.friction = {0.3, 0.0};
  v.push_back({"D_viscous_friction", d_fric});
  model::JointParams a_fric = linear_joint(MotorKind::velocity_source);
  a_fric.spring.friction = {0.2, 0.0};
  v.push_back({"A_viscous_friction", a_fric});
  model::JointParams c_lim = linear_joint(MotorKind::pt2);
  c_lim.motor.torque_limit = 40.0;
  v.push_back({"C_torque_limit", c_lim});
  v.push_back({"QA_joint", model::qa_joint_preset()});
  model::JointParams h = model::qa_joint_preset();
  h.spring.adjustable = model::Range{0.05236, 0.2618};
  v.push_back({"H_qa_adjustable", h});
  model::JointParams qf = model::qa_joint_preset();
  qf.spring.friction = {0.5, 1.0};
  v.push_back({"QA_coulomb_friction", qf});
  model::JointParams b_lim = linear_joint(MotorKind::pt1);
  b_lim.motor.torque_limit = 20.0;
  v.push_back({"B_torque_limit", b_lim});
  return v;
}

}  // namespace vsaopt::testing
