#pragma once
/// @file
/// Built-in joint parameter sets.

#include <optional>
#include <string_view>
#include <vector>

#include "vsaopt/model/joint_params.hpp"

namespace vsaopt::model {

/// The DLR QA-joint of Sec. 6 with a PT2 motor, joint torque feedback and the torque limit (38).
/// From the paper: a = 40 N m, c = 15 rad⁻¹ (eq. 36), σ ∈ [3°, 15°] and φ ≤ σ (eq. 44).
/// RECONSTRUCTED (the paper gives none of them): M = 1.2 kg m², B = 0.3 kg m², K_P = 1e5 N m/rad,
/// K_D = 350 N m s/rad, τ_m,max = 80 N m. The preset stiffness is σ = 9° (the paper's "moderate"
/// preset of Sec. 6.2). Change these only with evidence; see docs/theory.md.
JointParams qa_joint_preset();

/// Illustrative linear joints for cases A–D (the paper gives no numbers for them): M = 1 kg m²,
/// K_J = 100 N m/rad (ω = 10 rad/s); PT1: B = 0.5 kg m², K_P = 50 N m s/rad; PT2 (with or
/// without torque feedback): B = 0.5 kg m², K_P = 1e4 N m/rad (100 K_J, cf. footnote 2),
/// K_D = 150 N m s/rad. examples/case_a.yaml … case_d.yaml state the same values.
JointParams linear_case_preset(MotorKind motor);

/// The names `preset_by_name` knows.
std::vector<std::string_view> preset_names();
std::optional<JointParams> preset_by_name(std::string_view name);

}  // namespace vsaopt::model
