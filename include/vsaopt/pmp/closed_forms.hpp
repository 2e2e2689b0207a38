#pragma once
/// @file
/// The paper's closed-form switching functions for cases B and C (Sec. 3), as printed, so that
/// tests can hold them against the costates computed from the model's Jacobian. Case A's
/// closed form (eq. 9–10) is in resonant_law.hpp.

#include "vsaopt/model/joint_params.hpp"

namespace vsaopt::pmp {

/// Eq. (11), case B (PT1 motor): λ₂(t) =
/// @f[ \frac{B^2 K_J e^{K_P (t - t_f)/B} - B^2 K_J \cos(\omega(t-t_f))
///          - B K_P \sin(\omega(t-t_f))\sqrt{K_J M}}{K_P^2 M + K_J B^2} @f]
/// The switching function of case B is (K_P/B) λ₂, of the same sign.
double case_b_lambda2(const model::JointParams& joint, double t, double t_f);

/// Eq. (12)–(13), case C (PT2 motor without torque feedback): the switching function
/// λ₁ + (K_D/B) λ₃, with X₂ = √(K_D² − 4 K_P B) taken complex when the motor is underdamped (the
/// sum is real). As printed, X₃ and X₄ multiply the wrong exponentials (docs/errata.md, E5):
/// the corrected form pairs X₃ with e^{(t−t_f)(X₂+K_D)/(2B)} and X₄ with e^{(t−t_f)(−X₂+K_D)/(2B)}.
double case_c_switching(const model::JointParams& joint, double t, double t_f);
/// Eq. (12) exactly as printed, kept for the test that shows the misprint.
double case_c_switching_as_printed(const model::JointParams& joint, double t, double t_f);

}  // namespace vsaopt::pmp
