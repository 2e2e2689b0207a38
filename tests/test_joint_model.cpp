// The joint model family against the paper's equations written out literally, and its
// Jacobians against central differences, on every variant.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/derivative_check.hpp"
#include "support/joint_variants.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/model/spring.hpp"

namespace vsaopt {
namespace {

using model::JointModel;
using model::Mode;
using model::Vector;

Vector random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> d(-scale, scale);
  Vector v(n);
  for (int i = 0; i < n; ++i) v[i] = d(rng);
  return v;
}

Vector random_input(std::mt19937& rng, const JointModel& m) {
  Vector u = random_vector(rng, m.input_dim(), 1.5);
  if (m.params().spring.adjustable) {
    const auto r = *m.params().spring.adjustable;
    u[1] = r.min + (r.max - r.min) * std::uniform_real_distribution<double>(0.1, 0.9)(rng);
  }
  return u;
}

// Tolerance 1e-6: central differences with h = 1e-6 are accurate to ~1e-9 relative here, so a
// sign or factor error (O(1) relative) cannot hide, while rounding cannot fail the test.
TEST(JointModel, JacobiansMatchCentralDifferencesOnEveryVariantAndBranch) {
  std::mt19937 rng(42);
  for (const auto& variant : testing::all_variants()) {
    const JointModel m(variant.params);
    for (int trial = 0; trial < 20; ++trial) {
      const Vector x = random_vector(rng, m.state_dim(), 0.2);
      const Vector u = random_input(rng, m);
      for (int sat : {-1, 0, 1}) {
        Mode mode = m.mode_at(x, u);
        mode.branch[0] = static_cast<std::int8_t>(m.params().motor.torque_limit ? sat : 0);
        model::Matrix fx(m.state_dim(), m.state_dim()), fu(m.state_dim(), m.input_dim());
        m.jacobians(x, u, mode, fx, fu);
        auto fx_of = [&](const Vector& xx) {
          Vector out(m.state_dim());
          m.f(xx, u, mode, out);
          return out;
        };
        auto fu_of = [&](const Vector& uu) {
          Vector out(m.state_dim());
          m.f(x, uu, mode, out);
          return out;
        };
        EXPECT_LT(testing::jacobian_error(fx, testing::central_difference(fx_of, x)), 1e-6)
            << variant.name << " df/dx, branch " << sat;
        EXPECT_LT(testing::jacobian_error(fu, testing::central_difference(fu_of, u)), 1e-6)
            << variant.name << " df/du, branch " << sat;
      }
    }
  }
}

// Event functions are affine in (x, u) here, so central differences are exact up to rounding;
// 1e-6 relative is the same bar as for f. The signs must agree with the branch mode_at picks.
TEST(JointModel, EventJacobiansAndSignsMatchTheEventFunctions) {
  std::mt19937 rng(7);
  int checked = 0;
  for (const auto& variant : testing::all_variants()) {
    const JointModel m(variant.params);
    const int ne = m.event_count();
    if (ne == 0) continue;
    for (int trial = 0; trial < 20; ++trial) {
      const Vector x = random_vector(rng, m.state_dim(), 0.2);
      const Vector u = random_input(rng, m);
      const Mode mode = m.mode_at(x, u);
      model::Matrix gx(ne, m.state_dim()), gu(ne, m.input_dim());
      m.event_jacobians(x, u, mode, gx, gu);
      auto g_of_x = [&](const Vector& xx) {
        Vector g(ne);
        m.events(xx, u, mode, g);
        return g;
      };
      auto g_of_u = [&](const Vector& uu) {
        Vector g(ne);
        m.events(x, uu, mode, g);
        return g;
      };
      EXPECT_LT(testing::jacobian_error(gx, testing::central_difference(g_of_x, x)), 1e-6)
          << variant.name;
      EXPECT_LT(testing::jacobian_error(gu, testing::central_difference(g_of_u, u)), 1e-6)
          << variant.name;
      const Vector g = g_of_x(x);
      for (int i = 0; i < ne; ++i) {
        const int sign = m.event_sign(i, mode);
        ASSERT_NE(sign, 0) << variant.name;
        EXPECT_GE(sign * g[i], 0.0) << variant.name << " event " << i;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

// Table 2, row 3, typed in from the paper as an independent statement of cases A–D.
Vector table2_row3(model::MotorKind kind, const model::JointParams& p, const Vector& x, double u) {
  const double w2 = p.spring.stiffness / p.link_inertia;
  const double B = p.motor.inertia, KP = p.motor.kp, KD = p.motor.kd, KJ = p.spring.stiffness;
  switch (kind) {
    case model::MotorKind::velocity_source:
      return Vector{{u, x[2], w2 * (x[0] - x[1])}};
    case model::MotorKind::pt1:
      return Vector{{x[1], KP / B * (u - x[1]), x[3], w2 * (x[0] - x[2])}};
    case model::MotorKind::pt2:
      return Vector{
          {u, x[2], (KD * (u - x[2]) + KP * (x[0] - x[1])) / B, x[4], w2 * (x[1] - x[3])}};
    case model::MotorKind::pt2_jtf:
      return Vector{{u, x[2], (KD * (u - x[2]) + KP * (x[0] - x[1]) - KJ * (x[1] - x[3])) / B, x[4],
                     w2 * (x[1] - x[3])}};
  }
  return {};
}

TEST(JointModel, LinearCasesEqualTable2Row3) {
  std::mt19937 rng(7);
  using model::MotorKind;
  for (MotorKind kind :
       {MotorKind::velocity_source, MotorKind::pt1, MotorKind::pt2, MotorKind::pt2_jtf}) {
    const model::JointParams p = testing::linear_joint(kind);
    const JointModel m(p);
    ASSERT_TRUE(m.is_linear());
    for (int trial = 0; trial < 10; ++trial) {
      const Vector x = random_vector(rng, m.state_dim(), 1.0);
      const Vector u = random_vector(rng, 1, 2.0);
      Vector xdot(m.state_dim());
      m.f(x, u, m.mode_at(x, u), xdot);
      const Vector expected = table2_row3(kind, p, x, u[0]);
      EXPECT_LT((xdot - expected).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + expected.norm()))
          << model::to_string(kind);
    }
  }
}

TEST(JointModel, StateLayoutsFollowTable2Row2) {
  using model::MotorKind;
  EXPECT_EQ(JointModel(testing::linear_joint(MotorKind::velocity_source)).layout().names(),
            (std::vector<std::string>{"theta", "q", "q_dot"}));
  EXPECT_EQ(JointModel(testing::linear_joint(MotorKind::pt1)).layout().names(),
            (std::vector<std::string>{"theta", "theta_dot", "q", "q_dot"}));
  EXPECT_EQ(JointModel(testing::linear_joint(MotorKind::pt2_jtf)).layout().names(),
            (std::vector<std::string>{"theta_d", "theta", "theta_dot", "q", "q_dot"}));
  EXPECT_EQ(JointModel(model::qa_joint_preset()).layout().index("q_dot"), 4);
}

TEST(Spring, QaTorqueEqualsEquation36AsPrinted) {
  const model::SpringParams s = model::qa_joint_preset().spring;
  for (double phi : {-0.2, -0.05, 0.0, 1e-7, 0.1, 0.25}) {
    for (double sigma : {0.05, 0.157, 0.26}) {
      const double printed =
          40.0 * (std::exp(15.0 * (phi - sigma)) - std::exp(15.0 * (-phi - sigma)));
      EXPECT_NEAR(model::spring_torque(s, phi, sigma).tau, printed,
                  1e-12 * (1 + std::abs(printed)));
    }
  }
}

// spring_torque evaluates sinh and cosh from one expm1 (the QA-joint's right-hand side is mostly
// this function). Against the library's sinh/cosh: a few ulps everywhere, including |cφ| ≪ 1
// (where e^x − e^{−x} would cancel) and far out where e^x alone is near overflow.
TEST(Spring, OneExpm1GivesSinhAndCoshToRounding) {
  const model::SpringParams s = model::qa_joint_preset().spring;
  const double sigma = 0.157, scale = 2.0 * s.a * std::exp(-s.c * sigma);
  for (double phi : {-40.0, -1.0, -0.2, -1e-3, -1e-9, -1e-300, 0.0, 1e-12, 1e-5, 0.05, 0.3, 40.0}) {
    const model::SpringTorque t = model::spring_torque(s, phi, sigma);
    const double tau = scale * std::sinh(s.c * phi), k = scale * s.c * std::cosh(s.c * phi);
    EXPECT_NEAR(t.tau, tau, 8e-16 * std::abs(tau)) << phi;
    EXPECT_NEAR(t.d_phi, k, 8e-16 * k) << phi;
    EXPECT_EQ(std::signbit(t.tau), std::signbit(phi)) << phi;
  }
  // The cached factor of a fixed preset gives the same numbers as computing it every time.
  const model::JointModel m(model::qa_joint_preset());
  model::Vector x = model::Vector::Zero(5), xdot(5), u = model::Vector::Constant(1, 0.3);
  x[m.theta_index()] = 0.12;
  m.f(x, u, m.mode_at(x, u), xdot);
  const double preset = model::qa_joint_preset().spring.preset();
  EXPECT_DOUBLE_EQ(xdot[m.q_dot_index()] * model::qa_joint_preset().link_inertia,
                   model::spring_torque(s, 0.12, preset).tau);
}

// f_and_jacobians shares one spring evaluation between f and the Jacobians; it must be exactly
// the two calls it replaces, on every variant and branch.
TEST(JointModel, FAndJacobiansTogetherEqualTheSeparateCalls) {
  for (const auto& variant : testing::all_variants()) {
    const model::JointModel m(variant.params);
    const int n = m.state_dim(), k = m.input_dim();
    model::Vector x = model::Vector::LinSpaced(n, 0.05, 0.4), u = model::Vector::Constant(k, 0.7);
    if (k > 1) u[1] = variant.params.spring.preset();
    const model::Mode mode = m.mode_at(x, u);
    model::Vector f1(n), f2(n);
    model::Matrix fx1(n, n), fu1(n, k), fx2(n, n), fu2(n, k);
    m.f(x, u, mode, f1);
    m.jacobians(x, u, mode, fx1, fu1);
    m.f_and_jacobians(x, u, mode, f2, fx2, fu2);
    EXPECT_EQ(f1, f2) << variant.name;
    EXPECT_EQ(fx1, fx2) << variant.name;
    EXPECT_EQ(fu1, fu2) << variant.name;
  }
}

// The forward sensitivities' right-hand side: ∂f/∂x applied along directions without forming
// it, against central differences of f along each direction (independent of the Jacobian code;
// same 1e-6 reasoning as above), on every variant and saturation branch; ẋ exactly f's.
TEST(JointModel, StateDerivativesAreDirectionalDifferencesOfF) {
  std::mt19937 rng(7);
  for (const auto& variant : testing::all_variants()) {
    const JointModel m(variant.params);
    const int n = m.state_dim();
    for (int trial = 0; trial < 10; ++trial) {
      const Vector x = random_vector(rng, n, 0.2);
      const Vector u = random_input(rng, m);
      model::Matrix directions(n, 3);
      for (int j = 0; j < 3; ++j) directions.col(j) = random_vector(rng, n, 1.0);
      for (int sat : {-1, 0, 1}) {
        Mode mode = m.mode_at(x, u);
        mode.branch[0] = static_cast<std::int8_t>(m.params().motor.torque_limit ? sat : 0);
        Vector xdot(n), f_alone(n);
        model::Matrix rates(n, 3);
        m.f_and_state_derivatives(x, u, mode, directions, xdot, rates);
        m.f(x, u, mode, f_alone);
        EXPECT_EQ(xdot, f_alone) << variant.name;
        for (int j = 0; j < 3; ++j) {
          auto along = [&](const Vector& t) {
            Vector out(n);
            m.f(x + t[0] * directions.col(j), u, mode, out);
            return out;
          };
          const model::Matrix fd = testing::central_difference(along, Vector::Zero(1));
          EXPECT_LT(testing::jacobian_error(rates.col(j), fd), 1e-6)
              << variant.name << " direction " << j << ", branch " << sat;
        }
      }
    }
  }
}

TEST(Spring, PotentialIsTheIntegralOfTorqueAndDerivativesMatch) {
  for (const auto& variant : testing::all_variants()) {
    const model::SpringParams& s = variant.params.spring;
    const double s0 = s.preset();
    for (double phi : {-0.2, -0.01, 0.03, 0.15}) {
      const double h = 1e-6;
      const double dV =
          (model::spring_potential(s, phi + h, s0) - model::spring_potential(s, phi - h, s0)) /
          (2 * h);
      const model::SpringTorque t = model::spring_torque(s, phi, s0);
      EXPECT_NEAR(dV, t.tau, 1e-7 * (1 + std::abs(t.tau))) << variant.name;
      const double hs = 1e-6 * std::max(1.0, std::abs(s0));
      const double dtau_ds =
          (model::spring_torque(s, phi, s0 + hs).tau - model::spring_torque(s, phi, s0 - hs).tau) /
          (2 * hs);
      EXPECT_NEAR(t.d_s, dtau_ds, 1e-6 * (1 + std::abs(dtau_ds))) << variant.name;
    }
    EXPECT_EQ(model::spring_potential(s, 0.0, s0), 0.0);
  }
}

TEST(JointModel, RejectsParametersNoJointCanHave) {
  model::JointParams p = testing::linear_joint(model::MotorKind::pt2);
  p.link_inertia = 0.0;
  EXPECT_THROW(JointModel{p}, std::invalid_argument);
  p = testing::linear_joint(model::MotorKind::pt2);
  p.motor.kd = std::nan("");
  EXPECT_THROW(JointModel{p}, std::invalid_argument);
}

TEST(JointModel, TorqueLimitBranchesFollowEquation38) {
  const JointModel m(model::qa_joint_preset());
  Vector x = Vector::Zero(5);
  Vector u(1);
  u[0] = 1.0;  // τ_d = K_D · 1 = 350 N m > 80 N m
  EXPECT_EQ(m.mode_at(x, u).branch[0], 1);
  EXPECT_DOUBLE_EQ(m.motor_torque(x, u, m.mode_at(x, u)), 80.0);
  u[0] = -1.0;
  EXPECT_EQ(m.mode_at(x, u).branch[0], -1);
  u[0] = 0.1;  // 35 N m
  EXPECT_EQ(m.mode_at(x, u).branch[0], 0);
  EXPECT_DOUBLE_EQ(m.motor_torque(x, u, m.mode_at(x, u)), 35.0);
}

}  // namespace
}  // namespace vsaopt
