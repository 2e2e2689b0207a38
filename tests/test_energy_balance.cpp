// Energy balance on every variant: the stored energy at t_f equals the work the motor (and the
// stiffness actuator) put in minus what friction took out, integrated independently by CVODES
// quadrature along the trajectory.

#include <gtest/gtest.h>

#include <random>

#include "support/joint_variants.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/sim/joint_work.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt {
namespace {

using model::JointModel;
using model::Vector;

sim::ControlSchedule random_ramped_control(std::mt19937& rng, const JointModel& m, double t_f) {
  std::uniform_real_distribution<double> level(-1.0, 1.0);
  std::vector<double> t;
  std::vector<Vector> u;
  const int n = 7;
  for (int i = 0; i < n; ++i) {
    t.push_back(t_f * i / (n - 1));
    Vector ui(m.input_dim());
    ui[0] = level(rng);
    if (m.params().spring.adjustable) {
      const auto r = *m.params().spring.adjustable;
      ui[1] = r.min + (r.max - r.min) * (0.5 + 0.4 * level(rng));
    }
    u.push_back(ui);
  }
  // Alternate hold types so both piecewise-constant and ramped inputs are covered; for an
  // adjustable spring a jump in s would move V discontinuously, so ramps only there.
  const bool ramp = m.params().spring.adjustable || rng() % 2 == 0;
  return sim::ControlSchedule::sampled(t, u, ramp ? sim::Hold::linear : sim::Hold::zero_order);
}

TEST(EnergyBalance, HoldsOnEveryVariant) {
  std::mt19937 rng(11);
  for (const auto& variant : testing::all_variants()) {
    const JointModel m(variant.params);
    for (int trial = 0; trial < 3; ++trial) {
      const auto control = random_ramped_control(rng, m, 0.6 + 0.2 * trial);
      sim::SimOptions o;
      o.samples = 11;
      o.quadrature = sim::joint_work_quadrature(m);
      const sim::SimResult r = sim::simulate(m, m.initial_state(), control, o);
      ASSERT_TRUE(r.ok) << variant.name << ": " << r.message;
      // From the joint's rest state (not zero where it starts held against gravity).
      const double stored =
          m.energy(r.x_final, m.stiffness_variable(control.at(control.final_time()))).total() -
          m.energy(m.initial_state(), m.stiffness_variable(control.at(0.0))).total();
      const Vector& w = r.quadrature_final;
      const double balance = w[0] - w[1] + w[2];
      // rtol 1e-11 on states and quadratures; the balance is a difference of O(1) J terms, so
      // 1e-7 J relative to the largest term leaves three digits of margin, while a missing
      // term (reaction work, friction, stiffness work) would be off by percent.
      const double scale = std::max({1e-3, std::abs(w[0]), std::abs(w[1]), std::abs(w[2])});
      EXPECT_NEAR(stored, balance, 1e-7 * scale)
          << variant.name << " trial " << trial << ": W_in " << w[0] << ", W_diss " << w[1]
          << ", W_stiff " << w[2];
      if (variant.params.spring.friction.active()) {
        EXPECT_GT(w[1], 0.0) << variant.name;
      }
    }
  }
}

}  // namespace
}  // namespace vsaopt
