#pragma once
/// @file
/// The problems of the paper's experiments on the built-in presets, in one place: the figures,
/// the reproduction report and the benchmarks run exactly these, and the report's parameter
/// table states them from here.

#include "vsaopt/model/joint_params.hpp"
#include "vsaopt/ocp/problem.hpp"

namespace vsaopt::repro {

inline constexpr double kLinearVelocity = 1.0;    ///< v [rad/s], cases A–G
inline constexpr double kLinearFinalTime = 1.2;   ///< t_f [s], cases A–G
inline constexpr double kDeflectionLimit = 0.15;  ///< φ_max [rad], cases E, G (Fig. 6, design 1)
inline constexpr double kStiffnessMin = 25.0;     ///< K_J range [N m/rad], cases F, G
inline constexpr double kStiffnessMax = 400.0;
inline constexpr double kSigmaMinDeg = 3.0;  ///< σ range [deg] of the QA-joint (eq. 44)
inline constexpr double kSigmaMaxDeg = 15.0;
inline constexpr double kReleaseMin = 0.15, kReleaseMax = 0.8;  ///< free t_f range [s], Fig. 7–11

/// The two throws of Fig. 9: motor velocity [deg/s] and stiffness preset σ [deg].
struct ThrowSetting {
  double v_deg_s, sigma_deg;
};
inline constexpr ThrowSetting kFig9A{60.0, 3.0}, kFig9B{100.0, 11.0};

/// The linear examples of Table 1 (examples/case_a … case_d.yaml): the preset joint,
/// |u| ≤ kLinearVelocity, t_f = kLinearFinalTime, 601 output samples.
ocp::Problem linear_case(model::MotorKind motor);

/// `p` with |φ| ≤ phi_max (cases E, G).
ocp::Problem with_deflection_limit(ocp::Problem p, double phi_max = kDeflectionLimit);

/// `p` with K_J ∈ [kStiffnessMin, kStiffnessMax] as the second input (cases F, G).
ocp::Problem with_adjustable_stiffness(ocp::Problem p);

/// The QA-joint preset at stiffness σ and motor velocity v (both in degrees), φ ≤ σ, t_f fixed.
ocp::Problem qa_problem(double v_deg_s, double sigma_deg, double t_f);

/// The same with t_f free in [kReleaseMin, kReleaseMax] (the best release instant, Fig. 7–11)
/// and 601 output samples.
ocp::Problem qa_throw(double v_deg_s, double sigma_deg);

}  // namespace vsaopt::repro
