// The paper's closed forms and Table 2 against costates from the model's own Jacobian.
// Each mismatch found here is an erratum listed in docs/errata.md.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "support/joint_variants.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/pmp/closed_forms.hpp"
#include "vsaopt/pmp/linear_costates.hpp"
#include "vsaopt/pmp/resonant_law.hpp"
#include "vsaopt/sim/exact_propagator.hpp"

namespace vsaopt {
namespace {

using model::MotorKind;
using model::Vector;

model::JointParams random_joint(std::mt19937& rng, MotorKind kind) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  model::JointParams p = testing::linear_joint(kind);
  p.link_inertia = uni(0.5, 2.0);
  p.spring.stiffness = uni(50.0, 500.0);
  p.motor.inertia = uni(0.1, 1.0);
  p.motor.kp = kind == MotorKind::pt1 ? uni(10.0, 200.0) : uni(1e3, 1e5);
  // Damping from 0.6 to 1.6 times critical: underdamped and overdamped motors both occur.
  p.motor.kd = uni(0.6, 1.6) * 2.0 * std::sqrt(p.motor.kp * p.motor.inertia);
  return p;
}

pmp::LinearCostates costates_of(const model::JointModel& m, double t_f) {
  const sim::ExactPropagator prop(m);
  Vector c = Vector::Zero(m.state_dim());
  c[m.q_dot_index()] = 1.0;
  return pmp::LinearCostates(prop.A(), prop.B(), c, t_f);
}

// Tolerance: λ from the matrix exponential is exact to ~ε‖A(t_f − t)‖ (≤ 1e-11 relative here);
// 1e-8 relative to the function's size is far below any misprint's effect (O(1) near t_f).
constexpr double kClosedFormTol = 1e-8;

TEST(ClosedForms, CaseALambda1CorrectedEquation9) {
  const model::JointModel m(testing::linear_joint(MotorKind::velocity_source));
  const auto lc = costates_of(m, 1.1);
  for (double t : {0.0, 0.2, 0.5, 0.93, 1.09}) {
    EXPECT_NEAR(lc.lambda(t)[0], pmp::case_a_lambda1(10.0, t, 1.1), kClosedFormTol * 10.0);
    EXPECT_NEAR(lc.switching(t), pmp::case_a_lambda1(10.0, t, 1.1), kClosedFormTol * 10.0);
  }
}

TEST(ClosedForms, CaseBEquation11HoldsAsPrinted) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const model::JointParams p = random_joint(rng, MotorKind::pt1);
    const double t_f = std::uniform_real_distribution<double>(0.2, 2.0)(rng);
    const auto lc = costates_of(model::JointModel(p), t_f);
    for (double frac : {0.0, 0.31, 0.77, 0.97, 0.999}) {
      const double t = frac * t_f;
      EXPECT_NEAR(lc.lambda(t)[1], pmp::case_b_lambda2(p, t, t_f), kClosedFormTol);
    }
  }
}

TEST(ClosedForms, CaseCEquation12HoldsWithX3AndX4Exchanged) {
  std::mt19937 rng(6);
  int printed_wrong = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const model::JointParams p = random_joint(rng, MotorKind::pt2);
    const double t_f = std::uniform_real_distribution<double>(0.2, 2.0)(rng);
    const auto lc = costates_of(model::JointModel(p), t_f);
    // Near t_f the motor's exponential modes matter; far from it only cos/sin remain.
    for (double before_end : {1e-4, 1e-3, 5e-3, 0.1, 0.5 * t_f}) {
      const double t = t_f - before_end;
      const double s = lc.switching(t);
      const double scale = std::max(1.0, std::abs(s));
      EXPECT_NEAR(pmp::case_c_switching(p, t, t_f), s, kClosedFormTol * scale);
      if (std::abs(pmp::case_c_switching_as_printed(p, t, t_f) - s) > 1e-3 * scale) ++printed_wrong;
    }
  }
  EXPECT_GT(printed_wrong, 20) << "eq. (12) as printed should miss near t_f (erratum E5)";
}

// Table 2, row 5 (adjoint systems) and row 7 (switching functions) typed in as printed, held
// against −(∂f/∂x)ᵀ λ and (∂f/∂u)ᵀ λ of the model. The mismatches must be exactly the errata.
std::vector<double> table2_row5_as_printed(MotorKind kind, const model::JointParams& p,
                                           const Vector& l) {
  const double w2 = p.spring.stiffness / p.link_inertia, B = p.motor.inertia, KP = p.motor.kp,
               KJ = p.spring.stiffness;
  switch (kind) {
    case MotorKind::velocity_source:
      return {-l[2] * w2, l[2] * w2, -l[1]};
    case MotorKind::pt1:
      return {-l[3] * w2, -l[0] + KP / B * l[1], l[3] * w2, -l[2]};
    case MotorKind::pt2:
      return {-l[2] * KP / B, l[2] * (KP / B - l[4] * w2), -l[1] + l[2] * KP / B, l[4] * w2, -l[3]};
    case MotorKind::pt2_jtf:
      return {-l[2] * KP / B, l[2] * (KP / B + KJ / B) - l[4] * w2, -l[1] + l[2] * KP / B,
              -l[2] * KP / B + l[4] * w2, -l[3]};
  }
  return {};
}

double table2_row7_as_printed(MotorKind kind, const model::JointParams& p, const Vector& l) {
  switch (kind) {
    case MotorKind::velocity_source:
      return l[0];
    case MotorKind::pt1:
      return l[1];  // a sign rule: ∂H/∂u = (K_P/B) λ₂ has the sign of λ₂
    case MotorKind::pt2:
    case MotorKind::pt2_jtf:
      return l[0] + p.motor.kp / p.motor.inertia * l[2];
  }
  return 0;
}

TEST(Table2, MisprintedEntriesAreExactlyTheListedErrata) {
  std::mt19937 rng(9);
  // (case, 1-based row-5 component) pairs that disagree with the model; "7" marks row 7.
  std::set<std::pair<MotorKind, int>> found;
  for (MotorKind kind :
       {MotorKind::velocity_source, MotorKind::pt1, MotorKind::pt2, MotorKind::pt2_jtf}) {
    for (int trial = 0; trial < 10; ++trial) {
      const model::JointParams p = random_joint(rng, kind);
      const model::JointModel m(p);
      const sim::ExactPropagator prop(m);
      Vector l = Vector::Random(m.state_dim());
      const Vector lambda_dot = -prop.A().transpose() * l;
      const std::vector<double> printed = table2_row5_as_printed(kind, p, l);
      for (int i = 0; i < m.state_dim(); ++i) {
        const double scale = std::max(1.0, std::abs(lambda_dot[i]));
        if (std::abs(printed[static_cast<std::size_t>(i)] - lambda_dot[i]) > 1e-9 * scale)
          found.insert({kind, i + 1});
      }
      const double s = prop.B().col(0).dot(l);
      const double s_printed = table2_row7_as_printed(kind, p, l);
      const bool same_rule = kind == MotorKind::pt1
                                 ? (s > 0) == (s_printed > 0)
                                 : std::abs(s - s_printed) <= 1e-9 * std::max(1.0, std::abs(s));
      if (!same_rule) found.insert({kind, 7});
    }
  }
  const std::set<std::pair<MotorKind, int>> errata{
      {MotorKind::pt2, 2},  // E6: λ̇₂ = λ₃K_P/B − λ₅ω², printed λ₃(K_P/B − λ₅ω²)
      {MotorKind::pt2, 3},      // E7: λ̇₃ = −λ₂ + λ₃K_D/B, printed K_P/B
      {MotorKind::pt2_jtf, 3},  // E7 again in column D
      {MotorKind::pt2_jtf, 4},  // E8: λ̇₄ = −λ₃K_J/B + λ₅ω², printed −λ₃K_P/B + λ₅ω²
      {MotorKind::pt2, 7},      // E4: switching function λ₁ + (K_D/B)λ₃, printed K_P/B
      {MotorKind::pt2_jtf, 7},  // E4 again in column D
  };
  EXPECT_EQ(found, errata);
}

}  // namespace
}  // namespace vsaopt
