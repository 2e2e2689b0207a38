// Case A's closed-form optimum (eq. 9–10, sign corrected — docs/errata.md E1) against simulation.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/joint_variants.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/pmp/resonant_law.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt {
namespace {

double simulate_law(const model::JointModel& m, double v, double t_f) {
  const pmp::BangBangLaw law =
      pmp::resonant_switching(m.natural_frequency(m.params().spring.preset()), t_f);
  const auto c = sim::bang_bang(law.switch_times, law.first_level, -v, v, t_f);
  return sim::simulate(m, model::Vector::Zero(m.state_dim()), c).x_final[m.q_dot_index()];
}

// J* = v ∫₀^{t_f} |λ₁| dt = v ∫₀^{ω t_f} |sin s| ds (the value of the PMP control for case A).
double integral_abs_sin(double a) {
  const double n = std::floor(a / std::numbers::pi);
  return 2.0 * n + (1.0 - std::cos(a - n * std::numbers::pi));
}

TEST(ResonantLaw, CaseAValueEqualsTheIntegralOfTheSwitchingFunction) {
  const model::JointModel m(testing::linear_joint(model::MotorKind::velocity_source));
  const double omega = 10.0, v = 0.8;
  for (double t_f : {0.1, 0.3, std::numbers::pi / omega, 0.77, 1.2, 2.5}) {
    EXPECT_NEAR(simulate_law(m, v, t_f), v * integral_abs_sin(omega * t_f), 1e-12) << t_f;
  }
}

// The check: at t_f = π/ω the link is twice as fast as the motor.
TEST(ResonantLaw, HalfPeriodDoublesTheLinkVelocity) {
  const model::JointModel m(testing::linear_joint(model::MotorKind::velocity_source));
  EXPECT_NEAR(simulate_law(m, 1.0, std::numbers::pi / 10.0), 2.0, 1e-12);
}

// The law as printed in eq. (10), sgn(sin(ω(t − t_f))), is the mirror image: it drives q̇(t_f)
// to −J*. This is the test behind erratum E1.
TEST(ResonantLaw, PrintedSignOfEquation10MinimizesInstead) {
  const model::JointModel m(testing::linear_joint(model::MotorKind::velocity_source));
  const double t_f = 0.77, v = 1.0;
  const auto law = pmp::resonant_switching(10.0, t_f);
  const sim::Level printed =
      law.first_level == sim::Level::upper ? sim::Level::lower : sim::Level::upper;
  const auto c = sim::bang_bang(law.switch_times, printed, -v, v, t_f);
  const double q_dot = sim::simulate(m, model::Vector::Zero(3), c).x_final[2];
  EXPECT_NEAR(q_dot, -simulate_law(m, v, t_f), 1e-12);
  EXPECT_LT(q_dot, 0.0);
  EXPECT_NEAR(pmp::case_a_lambda1(10.0, 0.0, t_f), 10.0 * std::sin(10.0 * t_f), 1e-15);
}

}  // namespace
}  // namespace vsaopt
