// The conclusions the paper draws at the end of Sec. 3, checked on the case A–D presets
// (v = 1 rad/s, t_f = 1.2 s). docs/errata.md records where we differ.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "vsaopt/model/presets.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"

namespace vsaopt {
namespace {

using model::MotorKind;

ocp::Problem preset_problem(MotorKind kind, double t_f = 1.2) {
  ocp::Problem p;
  p.source = "preset";
  p.joint = model::linear_case_preset(kind);
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = t_f;
  return p;
}

constexpr std::array<MotorKind, 4> kCases{MotorKind::velocity_source, MotorKind::pt1,
                                          MotorKind::pt2, MotorKind::pt2_jtf};

// "It is possible to significantly exceed the motor maximum velocity with only some switching
// cycles" and "Motor dynamics do not influence the principal switching structure".
TEST(Section3Claims, FewSwitchesExceedTheMotorVelocityWithTheSameStructure) {
  const ocp::Solution a = pmp::solve_pmp(preset_problem(MotorKind::velocity_source));
  for (MotorKind kind : kCases) {
    const ocp::Solution s = pmp::solve_pmp(preset_problem(kind));
    EXPECT_GT(s.objective, 7.0) << model::to_string(kind);  // > 7x the motor's speed
    EXPECT_EQ(s.switch_times.size(), 3u) << model::to_string(kind);
    EXPECT_EQ(s.first_level, a.first_level) << model::to_string(kind);
  }
}

// "Every delay element leads to a phase shift of the switching times": the PT1 motor's lag
// B/K_P = 10 ms moves every switch earlier by about that much.
TEST(Section3Claims, MotorLagShiftsTheSwitchesEarlier) {
  const ocp::Solution a = pmp::solve_pmp(preset_problem(MotorKind::velocity_source));
  const ocp::Solution b = pmp::solve_pmp(preset_problem(MotorKind::pt1));
  const model::JointParams pb = model::linear_case_preset(MotorKind::pt1);
  const double lag = pb.motor.inertia / pb.motor.kp;
  for (std::size_t k = 0; k < a.switch_times.size(); ++k) {
    const double shift = a.switch_times[k] - b.switch_times[k];
    // For a first-order lag the phase at ω is atan(ωT); the time shift atan(ωT)/ω ≈ T(1 − (ωT)²/3).
    EXPECT_NEAR(shift, std::atan(10.0 * lag) / 10.0, 1e-9) << k;
  }
}

// "Adding the influence of the elastic joint torque does not significantly affect the result,
// as the switching basically occurs during the fully relaxed moment of the joint."
TEST(Section3Claims, TorqueFeedbackBarelyMattersAndSwitchesComeNearlyRelaxed) {
  const ocp::Solution c = pmp::solve_pmp(preset_problem(MotorKind::pt2));
  const ocp::Solution d = pmp::solve_pmp(preset_problem(MotorKind::pt2_jtf));
  EXPECT_LT(std::abs(d.objective - c.objective) / c.objective, 0.02);  // measured 0.84 %
  const model::JointModel m(model::linear_case_preset(MotorKind::pt2_jtf));
  for (double t_switch : d.switch_times) {
    // Nearest output sample to the switch (grid step 1.2 ms; |φ̇| ≤ 1 rad/s moves φ ≤ 1.2 mrad).
    const int j = static_cast<int>(std::lround(t_switch / 1.2 * (d.trajectory.size() - 1)));
    const double phi = m.deflection(d.trajectory.x.row(j).transpose());
    EXPECT_LT(std::abs(phi), 0.1 * d.max_abs_deflection) << t_switch;  // measured 8.5 %
  }
}

// "Insufficient motor dynamics lead to a saturation of the characteristic velocity increase
// curve (not described for brevity)." Not with these models: the link is undamped, so any motor
// with gain |G(iω)| > 0 at the joint's eigenfrequency adds about 2 v |G(iω)| per half period
// for ever. A slow PT1 motor (T = 0.1 s, ωT = 1) gains 2/√2 per half period, not zero.
TEST(Section3Claims, WithoutDampingASlowMotorDoesNotSaturate) {
  ocp::Problem p = preset_problem(MotorKind::pt1);
  p.joint.motor.kp = p.joint.motor.inertia / 0.1;
  const double half_period = std::numbers::pi / 10.0;
  double previous = 0.0;
  for (int k = 1; k <= 20; ++k) {
    p.final_time = k * half_period;
    const double j = pmp::solve_pmp(p).objective;
    if (k > 10) {
      EXPECT_NEAR(j - previous, 2.0 / std::sqrt(2.0), 0.02) << k;
    }
    previous = j;
  }
}

}  // namespace
}  // namespace vsaopt
