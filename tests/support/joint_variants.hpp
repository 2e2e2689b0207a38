#pragma once
// Every variant of the joint model family that the "same check over every variant" tests run on.

#include <memory>
#include <string>
#include <vector>

#include "vsaopt/model/joint_params.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/model/spring.hpp"

namespace vsaopt::testing {

struct Variant {
  std::string name;
  model::JointParams params;
};

/// The illustrative cases A–D of the presets (and of examples/case_a.yaml … case_d.yaml).
inline model::JointParams linear_joint(model::MotorKind motor) {
  return model::linear_case_preset(motor);
}

/// The measured progressive spring of examples/sea_measured_spring.yaml.
inline std::shared_ptr<const model::SpringTable> measured_table(bool extrapolate) {
  return std::make_shared<model::SpringTable>(
      model::MonotoneCubic({-0.3, -0.2, -0.1, -0.05, 0, 0.05, 0.1, 0.2, 0.3},
                           {-14.0, -6.5, -2.3, -1.05, 0, 1.03, 2.28, 6.4, 14.2}),
      extrapolate);
}

/// A measured adjustable spring: the QA spring (36) sampled at 21 deflections on each of `count`
/// settings of σ spread evenly over 3° … 15° (no preset, no adjustable range).
inline model::SpringParams qa_sampled_at_settings(int count) {
  const model::SpringParams qa = model::qa_joint_preset().spring;
  std::vector<double> settings, phi;
  std::vector<model::MonotoneCubic> curves;
  for (int j = 0; j < count; ++j)
    settings.push_back((3.0 + 12.0 * j / (count - 1)) * 0.017453292519943295);
  for (int i = 0; i <= 20; ++i) phi.push_back(-0.3 + 0.03 * i);
  for (double s : settings) {
    std::vector<double> tau;
    for (double p : phi) tau.push_back(model::spring_torque(qa, p, s).tau);
    curves.emplace_back(phi, tau);
  }
  model::SpringParams out;
  out.kind = model::SpringKind::table;
  out.table = std::make_shared<model::SpringTable>(settings, curves, true);
  return out;
}

/// Five settings 3° apart, preset 8°, σ adjustable over all of them.
inline model::SpringParams qa_sampled_settings() {
  model::SpringParams out = qa_sampled_at_settings(5);
  const std::vector<double>& settings = out.table->settings();
  // Between settings: a central difference across one (where ∂²τ/∂σ² jumps) would be O(h) off.
  out.setting = 8.0 * 0.017453292519943295;
  out.adjustable = model::Range{settings.front(), settings.back()};
  return out;
}

/// MACCEPA with the geometry of examples/maccepa_throw.yaml (Van Ham et al.'s κ, B, C, r).
inline model::SpringParams maccepa_spring(double pretension) {
  model::SpringParams s;
  s.kind = model::SpringKind::maccepa;
  s.maccepa = {771.0, 0.03, 0.125, 0.01};
  s.pretension = pretension;
  return s;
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
  // Issue 15: measured and MACCEPA springs, loads on the link, a start away from q = 0.
  model::JointParams table = linear_joint(MotorKind::pt2_jtf);
  table.link_inertia = 0.05;
  table.spring = model::SpringParams{};
  table.spring.kind = model::SpringKind::table;
  table.spring.table = measured_table(true);
  table.link.gravity_torque = 1.0;
  table.link.damping = 0.01;
  table.initial_position = 0.4;
  v.push_back({"D_table_spring_gravity", table});
  model::JointParams mac = linear_joint(MotorKind::velocity_source);
  mac.link_inertia = 2e-3;
  mac.spring = maccepa_spring(0.5);
  mac.spring.adjustable = model::Range{0.0, 1.5};
  v.push_back({"A_maccepa_adjustable", mac});
  model::JointParams mac_pt1 = linear_joint(MotorKind::pt1);
  mac_pt1.link_inertia = 2e-3;
  mac_pt1.spring = maccepa_spring(1.0);
  mac_pt1.link.gravity_torque = 0.05;
  mac_pt1.link.damping = 1e-3;
  mac_pt1.initial_position = -0.3;
  v.push_back({"B_maccepa_gravity", mac_pt1});
  model::JointParams qa_load = model::qa_joint_preset();
  qa_load.link.gravity_torque = 3.0;
  qa_load.link.damping = 0.05;
  qa_load.initial_position = 0.5;
  v.push_back({"H_qa_gravity_damping", qa_load});
  model::JointParams a_damp = linear_joint(MotorKind::velocity_source);
  a_damp.link.damping = 0.4;
  v.push_back({"A_link_damping", a_damp});
  model::JointParams h_table = model::qa_joint_preset();
  h_table.spring = qa_sampled_settings();
  h_table.deflection_limit = model::DeflectionLimit{};
  v.push_back({"H_table_with_settings", h_table});
  return v;
}

}  // namespace vsaopt::testing
