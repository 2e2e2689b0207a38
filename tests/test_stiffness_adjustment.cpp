// Sec. 6.2 and Appendix A: the stiffness law (47), its effect, and the adjoint check.

#include <gtest/gtest.h>

#include <numbers>

#include "vsaopt/model/presets.hpp"
#include "vsaopt/model/stiffness_law.hpp"
#include "vsaopt/sim/simulate.hpp"
#include "vsaopt/sto/stiffness_adjustment.hpp"

namespace vsaopt {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

ocp::Problem adjustable_qa(double v_deg_s, double t_f) {
  ocp::Problem p;
  p.source = "test";
  p.joint = model::qa_joint_preset();
  p.joint.spring.adjustable = model::Range{3 * kDeg, 15 * kDeg};
  p.motor_velocity = {-v_deg_s * kDeg, v_deg_s * kDeg};
  p.final_time = t_f;
  return p;
}

// The constant-σ optimum of the one-back-swing throw at 65°/s (Sto tests): τ = 0.0932614 s,
// t_f = 0.3800 s.
sto::AdjustmentResult throw_65(double time_constant = 0.0) {
  return sto::stiffness_adjustment(adjustable_qa(65.0, 0.38), {0.0932614}, sim::Level::lower,
                                   time_constant);
}

TEST(StiffnessLaw, KeepsTheDeflectionAtItsLimitAndRaisesTheReleaseVelocity) {
  const sto::AdjustmentResult r = throw_65();
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_GT(r.q_dot_adjusted, 1.2 * r.q_dot_constant);  // the paper: ~20 % (measured 29 %)
  for (int j = 0; j < r.adjusted.size(); ++j) {
    const double t = r.adjusted.t[static_cast<std::size_t>(j)];
    const double phi = r.adjusted.x(j, 1) - r.adjusted.x(j, 3);
    const double sigma = r.adjusted.u(j, 1);
    EXPECT_LE(phi, sigma + 1e-9) << t;  // (44) holds throughout
    if (t > r.t_b && phi > 3 * kDeg + 1e-6) {
      EXPECT_NEAR(sigma, phi, 1e-12) << t;  // (47): σ follows φ
    }
  }
}

// A QA spring on another motor has no λ* (and fewer states): refused with a reason, not run.
TEST(StiffnessLaw, RefusesMotorsWithoutTorqueFeedback) {
  ocp::Problem p = adjustable_qa(65.0, 0.38);
  p.joint.motor.kind = model::MotorKind::velocity_source;
  const sto::AdjustmentResult r =
      sto::stiffness_adjustment(p, {0.0932614}, sim::Level::lower, 0.0, 101);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("pt2_jtf"), std::string::npos) << r.message;
}

TEST(StiffnessLaw, ASlowerStiffnessActuatorGainsLess) {
  double previous = throw_65(0.0).q_dot_adjusted;
  for (double lag : {0.005, 0.02, 0.05}) {
    const double q = throw_65(lag).q_dot_adjusted;
    EXPECT_LT(q, previous) << lag;
    previous = q;
  }
  EXPECT_GT(previous, throw_65().q_dot_constant);  // still better than no adjustment
}

TEST(StiffnessLaw, JacobianOfTheClosedLoopMatchesCentralDifferences) {
  const model::JointModel base(adjustable_qa(65, 0.38).joint);
  for (double lag : {0.0, 0.01}) {
    const model::StiffnessLawJoint law(base, lag);
    model::Vector z(6);
    z << 0.3, 0.25, 0.4, 0.12, 1.5, 0.14;  // φ = 0.13 rad: σ* follows φ
    const model::Vector u = model::Vector::Constant(1, 1.0);
    const model::Mode mode = law.mode_at(z, u);
    model::Matrix fz(6, 6), fu(6, 1);
    law.jacobians(z, u, mode, fz, fu);
    for (int i = 0; i < 6; ++i) {
      model::Vector zp = z, zm = z, fp(6), fm(6);
      const double h = 1e-7;
      zp[i] += h;
      zm[i] -= h;
      law.f(zp, u, mode, fp);
      law.f(zm, u, mode, fm);
      const model::Vector numeric = (fp - fm) / (2 * h);
      EXPECT_LT((fz.col(i) - numeric).cwiseAbs().maxCoeff(), 1e-5 * (1 + numeric.norm()))
          << "lag " << lag << " column " << i;
    }
  }
}

// λ(t) = ∂q̇(t_release)/∂x(t): perturb the state at a time inside [t_b, t_release], re-simulate
// the joint with the recorded σ(t) as an input, and difference. An independent check of the
// backward Magnus integration used for Appendix A.
TEST(AdjointCheck, CostatesEqualTheSensitivityOfTheReleaseVelocity) {
  const sto::AdjustmentResult r = throw_65();
  ASSERT_TRUE(r.ok);
  const model::JointModel m(adjustable_qa(65, 0.38).joint);
  const int offset = r.adjusted.size() - static_cast<int>(r.check_t.size());
  const int k = static_cast<int>(r.check_t.size()) / 3;
  const int j0 = offset + k;
  std::vector<double> t;
  std::vector<model::Vector> u;
  for (int j = j0; j < r.adjusted.size(); ++j) {
    t.push_back(r.adjusted.t[static_cast<std::size_t>(j)] -
                r.adjusted.t[static_cast<std::size_t>(j0)]);
    u.push_back(r.adjusted.u.row(j).transpose());
  }
  const auto control = sim::ControlSchedule::sampled(t, u, sim::Hold::linear);
  sim::SimOptions o;
  o.samples = 2;
  const model::Vector x0 = r.adjusted.x.row(j0).transpose();
  for (int i = 0; i < 5; ++i) {
    const double h = 1e-6;
    model::Vector xp = x0, xm = x0;
    xp[i] += h;
    xm[i] -= h;
    const double dq = (sim::simulate(m, xp, control, o).x_final[4] -
                       sim::simulate(m, xm, control, o).x_final[4]) /
                      (2 * h);
    // Magnus steps of ~50 µs and the linear hold of σ agree to ~1e-4 of λ's scale (~1).
    EXPECT_NEAR(r.check_costates(k, i), dq, 2e-3 * std::max(1.0, std::abs(dq))) << "state " << i;
  }
}

// The paper: "λ* ≥ 0 holds during the entire adjustment phase". With the reconstructed joint it
// does not: λ* < 0 from t_b for about the first third of the release (the link is still slow
// there and a softer spring would store more), then positive to the release. The check reports
// it; docs/theory.md discusses it.
TEST(AdjointCheck, ReportsWhereLambdaStarIsNegative) {
  const sto::AdjustmentResult r = throw_65();
  ASSERT_TRUE(r.ok);
  EXPECT_FALSE(r.lambda_star_nonnegative);
  EXPECT_LT(r.lambda_star.front(), 0.0);
  EXPECT_GT(r.lambda_star.back(), 0.0);
  // At release λ = e_q̇, so λ* = 1/M.
  EXPECT_NEAR(r.lambda_star.back(), 1.0 / 1.2, 1e-12);
}

}  // namespace
}  // namespace vsaopt

namespace vsaopt {
namespace {

// Appendix A, (A.1)–(A.5), against −(∂f/∂x)ᵀλ of the QA model. The printed equations use
// constants a_S, a_R, b_S, b_R that the paper never defines, so only their structure can be
// held against the model; with the ideal spring τ' = ∂τ_J/∂φ the corrected system is
//   λ̇₁ = −λ₃ K_P/B                 (A.1, as printed)
//   λ̇₂ = λ₃ (K_P + τ')/B − λ₅ τ'/M  (A.2 lacks the λ₅ term)
//   λ̇₃ = −λ₂ + λ₃ K_D/B            (A.3 prints K_P/B, as Table 2 does: E7)
//   λ̇₄ = (λ₅/M − λ₃/B) τ'          (A.4 prints λ₅/M + λ₃/B)
//   λ̇₅ = −λ₄                        (A.5, as printed)
TEST(AppendixA, AdjointSystemFromTheJacobianHasTheCorrectedStructure) {
  const model::JointModel m(model::qa_joint_preset());
  const auto& p = m.params();
  const double B = p.motor.inertia, M = p.link_inertia, KP = p.motor.kp, KD = p.motor.kd;
  model::Vector x(5);
  x << 0.1801, 0.18, 0.8, 0.05, 1.0;  // τ_m,d = 45 N m (unsaturated), φ = 0.13 rad
  const model::Vector u = model::Vector::Constant(1, 0.9);
  const model::Mode mode = m.mode_at(x, u);
  ASSERT_EQ(mode.branch[0], 0);
  model::Matrix fx(5, 5), fu(5, 1);
  m.jacobians(x, u, mode, fx, fu);
  const double tau_prime = 2 * p.spring.a * p.spring.c * std::exp(-p.spring.c * p.spring.sigma) *
                           std::cosh(p.spring.c * m.deflection(x));
  for (int trial = 0; trial < 5; ++trial) {
    const model::Vector l = model::Vector::Random(5);
    const model::Vector ld = -fx.transpose() * l;
    const double tol = 1e-9 * (1 + ld.norm());
    EXPECT_NEAR(ld[0], -l[2] * KP / B, tol);
    EXPECT_NEAR(ld[1], l[2] * (KP + tau_prime) / B - l[4] * tau_prime / M, tol);
    EXPECT_NEAR(ld[2], -l[1] + l[2] * KD / B, tol);
    EXPECT_NEAR(ld[3], (l[4] / M - l[2] / B) * tau_prime, tol);
    EXPECT_NEAR(ld[4], -l[3], tol);
    // The printed (A.4) sign would be off by 2 λ₃ τ'/B — far outside the tolerance.
    EXPECT_GT(std::abs(ld[3] - (l[4] / M + l[2] / B) * tau_prime), 1e3 * tol);
  }
}

}  // namespace
}  // namespace vsaopt
