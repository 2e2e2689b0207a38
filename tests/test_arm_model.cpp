// The elastic arm (issue 16, chain::ArmModel): a one-link arm is the single joint of the same
// link inertia, for every variant of the joint family; the arm's Jacobians against central
// differences; the energy it stores changes at the rate of the power put in (pointwise, every
// variant as the actuation of a two-link arm); the start at rest holds gravity.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "support/derivative_check.hpp"
#include "support/joint_variants.hpp"
#include "support/random_arms.hpp"
#include "vsaopt/chain/arm_model.hpp"
#include "vsaopt/ocp/arm_evaluate.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt {
namespace {

using model::Vector;

/// A one-link planar arm whose inertia about its joint is the variant's link inertia M
/// (I_c + m l_c² = M, with m l_c = m g l / g for its gravity), gravity along −y.
chain::ArmParams one_link_arm(const model::JointParams& joint) {
  const double g = 9.81, m = 0.5;
  // With gravity: m g l_c = m g l of the single joint; without: l_c = 0.1 m.
  const double com = joint.link.gravity_torque > 0.0 ? joint.link.gravity_torque / (m * g) : 0.1;
  chain::PlanarLink link{"joint", 0.3, m, com, joint.link_inertia - m * com * com};
  chain::ArmParams arm;
  const bool hangs = joint.link.gravity_torque > 0.0;
  arm.chain = chain::planar_chain({link}, Eigen::Vector3d(0.0, hangs ? -g : 0.0, 0.0));
  arm.joints = {joint};
  // The chain's q = 0 lies along x, the single joint's hangs down: q_arm = q_joint − π/2.
  arm.joints[0].initial_position = joint.initial_position - std::numbers::pi / 2;
  return arm;
}

/// A random state near a start x0: the angles (θ_d, θ, q) of each joint moved together by up to
/// 0.2 rad and apart by up to 0.02 rad (a stiff spring's deflection stays realistic), every
/// rate within 2 rad/s.
Vector random_state(std::mt19937& rng, const Vector& x0, const model::StateLayout& layout) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector x = x0;
  const double common = 0.2 * u(rng);
  for (int i = 0; i < layout.size(); ++i) {
    const std::string& name = layout.name(i);
    const bool rate = name.size() >= 4 && name.substr(name.size() - 4) == "_dot";
    x[i] += rate ? 2.0 * u(rng) : common + 0.02 * u(rng);
  }
  return x;
}

/// −π/2 on every angle of the joint's state (q, θ, θ_d): the chain's q = 0 lies along x.
Vector angle_shift(const model::JointModel& j) {
  Vector shift = Vector::Zero(j.state_dim());
  for (int i : {j.q_index(), j.theta_index(), j.theta_d_index()})
    if (i >= 0) shift[i] = -std::numbers::pi / 2;
  return shift;
}

Vector input_for(const model::JointModel& j, double velocity) {
  Vector u(j.input_dim());
  u[0] = velocity;
  if (j.input_dim() > 1) u[1] = j.params().spring.preset();
  return u;
}

TEST(ArmModel, OneLinkIsTheSingleJointForEveryVariant) {
  std::mt19937 rng(1601);
  std::size_t compared = 0;
  for (const testing::Variant& v : testing::all_variants()) {
    SCOPED_TRACE(v.name);
    if (v.params.link_inertia <= 0.5 * 0.1 * 0.1) continue;  // no room for the test's l_c
    const model::JointModel single(v.params);
    chain::ArmParams params = one_link_arm(v.params);
    if (params.chain.bodies[0].inertia(2, 2) <= 0.0) continue;  // m l_c² above M: no such link
    const chain::ArmModel arm(params);
    ++compared;
    ASSERT_EQ(arm.state_dim(), single.state_dim());
    ASSERT_EQ(arm.event_count(), single.event_count());
    const int n = single.state_dim();
    // The same motion in either convention: the arm's angles (q, θ and θ_d) are the joint's
    // less π/2.
    const Vector shift = angle_shift(single);
    EXPECT_LT((arm.initial_state() - (single.initial_state() + shift)).cwiseAbs().maxCoeff(),
              1e-12);
    for (int trial = 0; trial < 5; ++trial) {
      const Vector x = random_state(rng, single.initial_state(), single.layout());
      const Vector u = input_for(single, 0.7);
      const model::Mode mode = single.mode_at(x, u);
      EXPECT_EQ(arm.mode_at(x + shift, u), mode);
      Vector f_single(n), f_arm(n);
      Eigen::MatrixXd fx_single(n, n), fu_single(n, u.size()), fx_arm(n, n), fu_arm(n, u.size());
      single.f_and_jacobians(x, u, mode, f_single, fx_single, fu_single);
      arm.f_and_jacobians(x + shift, u, mode, f_arm, fx_arm, fu_arm);
      // The same arithmetic but for M = I_c + m l_c² and g through the chain: to rounding.
      const double scale = std::max(1.0, f_single.cwiseAbs().maxCoeff());
      EXPECT_LT((f_arm - f_single).cwiseAbs().maxCoeff(), 1e-12 * scale) << "trial " << trial;
      EXPECT_LT((fx_arm - fx_single).cwiseAbs().maxCoeff(),
                1e-12 * std::max(1.0, fx_single.cwiseAbs().maxCoeff()))
          << "trial " << trial;
      EXPECT_LT((fu_arm - fu_single).cwiseAbs().maxCoeff(),
                1e-12 * std::max(1.0, fu_single.cwiseAbs().maxCoeff()))
          << "trial " << trial;
      if (single.event_count() > 0) {
        Vector g_single(single.event_count()), g_arm(arm.event_count());
        single.events(x, u, mode, g_single);
        arm.events(x + shift, u, mode, g_arm);
        EXPECT_LT((g_arm - g_single).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, g_single.norm()));
      }
    }
  }
  // Of 18: the two MACCEPA joints' 2e-3 kg m² leave no room for the test's m l_c² = 5e-3.
  EXPECT_GE(compared, 16u);
}

TEST(ArmModel, ABangBangCommandMovesTheOneLinkArmAsTheSingleJoint) {
  // The linear PT2 joint with a torque limit (a kink the simulator must locate in both models),
  // simulated by each model's own choice of method: exact propagation for the linear single
  // joint, an adaptive integrator for the arm.
  model::JointParams p = testing::linear_joint(model::MotorKind::pt2);
  p.motor.torque_limit = 40.0;
  const model::JointModel single(p);
  const chain::ArmModel arm(one_link_arm(p));
  const auto command = sim::bang_bang({0.2, 0.45}, sim::Level::upper, -1.0, 1.0, 0.7);
  sim::SimOptions o;
  o.rel_tol = 1e-11;
  o.abs_tol = 1e-13;
  const sim::SimResult a = sim::simulate(single, single.initial_state(), command, o);
  const sim::SimResult b = sim::simulate(arm, arm.initial_state(), command, o);
  ASSERT_TRUE(a.ok) << a.message;
  ASSERT_TRUE(b.ok) << b.message;
  const Vector shift = angle_shift(single);
  // Two integrations to 1e-11: the final states agree to ~1e-9 of their size.
  EXPECT_LT((b.x_final - (a.x_final + shift)).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_GT(std::abs(a.x_final[single.q_dot_index()]), 0.5);  // it moved
}

/// Joint 1's bang-bang command (switches at 0.2 and 0.45 s, then t_f = 0.7 s) with joint 2's
/// motor held (u_2 = 0) or, for a one-joint model, alone.
sim::ControlSchedule shoulder_throw(bool two_inputs) {
  std::vector<Vector> levels;
  for (double level : {1.0, -1.0, 1.0}) {
    Vector u = Vector::Zero(two_inputs ? 2 : 1);
    u[0] = level;
    levels.push_back(u);
  }
  return sim::ControlSchedule::piecewise_constant({0.0, 0.2, 0.45, 0.7}, levels);
}

/// A two-link planar arm, no gravity: link 1 of inertia M about its joint (I_c + m l_c²) with
/// the linear velocity-source joint's actuation, link 2 as given with a velocity-source joint of
/// stiffness `k2` (a spring on a link of its own).
chain::ArmParams arm_with_second_link(double m, chain::PlanarLink second, double k2) {
  const model::JointParams a = testing::linear_joint(model::MotorKind::velocity_source);
  const double mass = 0.5, com = 0.1;
  chain::ArmParams arm;
  arm.chain = chain::planar_chain({{"shoulder", 0.25, mass, com, m - mass * com * com}, second},
                                  Eigen::Vector3d::Zero());
  model::JointParams elbow = a;
  elbow.spring.stiffness = k2;
  arm.joints = {a, elbow};
  return arm;
}

TEST(ArmModel, ANegligibleSecondLinkLeavesTheFirstJointsAnswer) {
  // Link 2 of 1 mg and 1 mm (3.5e-13 kg m² about its joint) on a spring of 3.5e-11 N m/rad (its
  // own frequency 10 rad/s): what it puts back on joint 1 (its spring torque, its inertia and
  // Coriolis terms, m_2 l_1² ~ 6e-8 of M) leaves q̇_1(t_f) the single joint's to ~1e-7.
  const model::JointParams a = testing::linear_joint(model::MotorKind::velocity_source);
  const model::JointModel single(a);
  const chain::ArmModel arm(
      arm_with_second_link(a.link_inertia, {"elbow", 1e-3, 1e-6, 5e-4, 1e-13}, 3.5e-11));
  sim::SimOptions o;
  o.rel_tol = 1e-10;
  o.abs_tol = 1e-12;
  const sim::SimResult one =
      sim::simulate(single, single.initial_state(), shoulder_throw(false), o);
  const sim::SimResult two = sim::simulate(arm, arm.initial_state(), shoulder_throw(true), o);
  ASSERT_TRUE(one.ok && two.ok) << one.message << two.message;
  const double expected = one.x_final[single.q_dot_index()];
  EXPECT_GT(std::abs(expected), 1.0);
  // Measured: 2.3e-7 relative.
  EXPECT_NEAR(two.x_final[arm.q_dot_index(0)], expected, 1e-6 * std::abs(expected));
}

TEST(ArmModel, AStiffHeldSecondJointMakesAOneJointArmOfTheCombinedInertia) {
  // Joint 2 held (u_2 = 0) on a stiff spring: the arm turns as one body about joint 1, of
  // inertia I_1 + m_1 l_c1² + I_2 + m_2 (l_1 + l_c2)². The residual compliance of joint 2 moves
  // q̇_1 by O(1/k_2) or less: ten times stiffer, more than three times closer.
  const model::JointParams a = testing::linear_joint(model::MotorKind::velocity_source);
  const chain::PlanarLink second{"elbow", 0.25, 0.23, 0.098, 1.78e-3};
  const double m = a.link_inertia;
  model::JointParams combined = a;
  combined.link_inertia = m + second.inertia + second.mass * std::pow(0.25 + second.com, 2);
  const model::JointModel single(combined);
  sim::SimOptions o;
  o.rel_tol = 1e-10;
  o.abs_tol = 1e-12;
  const sim::SimResult one =
      sim::simulate(single, single.initial_state(), shoulder_throw(false), o);
  ASSERT_TRUE(one.ok) << one.message;
  const double expected = one.x_final[single.q_dot_index()];
  double previous = 0.0;
  for (double k2 : {1e4, 1e5}) {
    const chain::ArmModel arm(arm_with_second_link(m, second, k2));
    const sim::SimResult two = sim::simulate(arm, arm.initial_state(), shoulder_throw(true), o);
    ASSERT_TRUE(two.ok) << two.message;
    const double error = std::abs(two.x_final[arm.q_dot_index(0)] - expected);
    // Measured: 4.1e-6 and 2.3e-7 of q̇_1 (2.17 rad/s) at k_2 = 1e4 and 1e5 N m/rad.
    EXPECT_LT(error, 0.1 / k2 * std::abs(expected)) << "k2 " << k2;
    if (previous > 0.0) {
      EXPECT_LT(error, 0.3 * previous) << "k2 " << k2;
    }
    previous = error;
  }
}

/// A two-link arm (the link sizes) actuated by `joint` at both joints, gravity along −y,
/// starting at rest at (0.3, −0.5) rad.
chain::ArmModel two_link_arm(const model::JointParams& joint) {
  chain::ArmParams arm;
  arm.chain = chain::planar_chain(
      {{"shoulder", 0.25, 0.42, 0.135, 2.18e-3}, {"elbow", 0.25, 0.23, 0.098, 1.78e-3}},
      Eigen::Vector3d(0.0, -9.81, 0.0));
  arm.joints = {joint, joint};
  arm.joints[0].initial_position = 0.3;
  arm.joints[1].initial_position = -0.5;
  return chain::ArmModel(arm);
}

/// The variants whose springs can hold the two-link arm at rest where it starts.
std::vector<testing::Variant> arm_variants() {
  std::vector<testing::Variant> out;
  for (const testing::Variant& v : testing::all_variants()) {
    try {
      two_link_arm(v.params);
      out.push_back(v);
    } catch (const std::invalid_argument&) {
      // (a spring too soft for the arm's gravity, or a deflection limit in the way)
    }
  }
  return out;
}

TEST(ArmModel, JacobiansMatchCentralDifferencesOnATwoLinkArm) {
  std::mt19937 rng(1602);
  const auto variants = arm_variants();
  EXPECT_GE(variants.size(), 16u);  // of 18: two springs cannot hold the arm where it starts
  for (const testing::Variant& v : variants) {
    SCOPED_TRACE(v.name);
    const chain::ArmModel arm = two_link_arm(v.params);
    const int n = arm.state_dim();
    Vector u(arm.input_dim());
    for (int i = 0; i < arm.dof(); ++i)
      u.segment(arm.input_offset(i), arm.joint(i).input_dim()) =
          input_for(arm.joint(i), i == 0 ? 0.8 : -0.6);
    for (int trial = 0; trial < 3; ++trial) {
      const Vector x = random_state(rng, arm.initial_state(), arm.layout());
      const model::Mode mode = arm.mode_at(x, u);  // held fixed: f is smooth on one branch
      Vector xdot(n);
      Eigen::MatrixXd fx(n, n), fu(n, u.size());
      arm.f_and_jacobians(x, u, mode, xdot, fx, fu);
      auto f_of_x = [&](const Vector& z) {
        Vector r(n);
        arm.f(z, u, mode, r);
        return r;
      };
      auto f_of_u = [&](const Vector& w) {
        Vector r(n);
        arm.f(x, w, mode, r);
        return r;
      };
      // Central differences at 1e-6 are good to ~1e-8 of the rates' size (stiff springs make
      // entries of 1e4–1e5).
      EXPECT_LT(testing::jacobian_error(fx, testing::central_difference(f_of_x, x)), 1e-6)
          << "trial " << trial;
      EXPECT_LT(testing::jacobian_error(fu, testing::central_difference(f_of_u, u)), 1e-6)
          << "trial " << trial;
    }
  }
}

TEST(ArmModel, StoredEnergyChangesAtTheRateOfThePowerPutIn) {
  // dE/dt along f = motor power − friction − damping + the stiffness actuators' power, at every
  // point: E by central differences along (ẋ, ṡ), the power from the joints' own balance.
  std::mt19937 rng(1603);
  for (const testing::Variant& v : arm_variants()) {
    SCOPED_TRACE(v.name);
    const chain::ArmModel arm = two_link_arm(v.params);
    const int n = arm.state_dim();
    for (int trial = 0; trial < 3; ++trial) {
      const Vector x = random_state(rng, arm.initial_state(), arm.layout());
      Vector u(arm.input_dim()), u_rate = Vector::Zero(arm.input_dim());
      for (int i = 0; i < arm.dof(); ++i) {
        const int k = arm.input_offset(i);
        u.segment(k, arm.joint(i).input_dim()) = input_for(arm.joint(i), i == 0 ? 0.8 : -0.6);
        if (arm.joint(i).input_dim() > 1) u_rate[k + 1] = 0.1 * u[k + 1];  // a stiffness ramp
      }
      const model::Mode mode = arm.mode_at(x, u);
      Vector xdot(n);
      arm.f(x, u, mode, xdot);
      auto stiffness = [&](const Vector& w) {
        Vector s(arm.dof());
        for (int i = 0; i < arm.dof(); ++i)
          s[i] = arm.joint(i).stiffness_variable(
              w.segment(arm.input_offset(i), arm.joint(i).input_dim()));
        return s;
      };
      // A step of 1e-6 rad along the fastest component: the difference's truncation error stays
      // ~1e-12 relative whatever the rates' size.
      const double h = 1e-6 / std::max(1.0, xdot.cwiseAbs().maxCoeff());
      const double rate = (arm.energy(x + h * xdot, stiffness(u + h * u_rate)) -
                           arm.energy(x - h * xdot, stiffness(u - h * u_rate))) /
                          (2.0 * h);
      const double power = arm.net_power(x, u, u_rate, mode);
      EXPECT_NEAR(rate, power, 1e-6 * std::max(1.0, std::abs(power))) << "trial " << trial;
    }
  }
}

// Along simulated bang-bang commands of seeded random arms (every motor kind, linear and QA
// springs, gravity or none, two and three links): the stored energy's change equals the net
// power put in, integrated by CVODE's quadrature beside the state. rtol 1e-11 on both; the
// balance is a difference of terms of the size of the work done, so 1e-7 of the largest leaves
// three digits of margin, while a missing term (the chain's gravity work, a motor's reaction)
// would be off by percent.
TEST(ArmModel, EnergyBalanceHoldsAlongRandomCommands) {
  std::mt19937 rng(2112);
  for (int trial = 0; trial < 6; ++trial) {
    const ocp::ArmProblem p = testing::random_arm(rng, false);
    const chain::ArmModel arm = p.model();
    ocp::ArmCommand c;
    for (int i = 0; i < arm.dof(); ++i) {
      std::vector<double> tau;
      for (double t = 0.0;;) {
        t += std::uniform_real_distribution<>(0.05, 0.25)(rng) * p.final_time;
        if (t >= p.final_time) break;
        tau.push_back(t);
      }
      c.switch_times.push_back(tau);
      c.first.push_back(rng() % 2 ? sim::Level::upper : sim::Level::lower);
    }
    const sim::ControlSchedule control = ocp::arm_bang_bang(p, arm, c, p.final_time);
    sim::SimOptions o;
    o.samples = 2;
    o.quadrature.size = 1;
    o.quadrature.integrand = [&arm](const Vector& x, const Vector& u, const Vector& u_rate,
                                    const model::Mode& mode, model::VectorRef out) {
      out[0] = arm.net_power(x, u, u_rate, mode);
    };
    const sim::SimResult r = sim::simulate(arm, arm.initial_state(), control, o);
    ASSERT_TRUE(r.ok) << "trial " << trial << ": " << r.message;
    Vector s(arm.dof());
    for (int i = 0; i < arm.dof(); ++i) s[i] = arm.joint(i).params().spring.preset();
    const double stored = arm.energy(r.x_final, s) - arm.energy(arm.initial_state(), s);
    const double work = r.quadrature_final[0];
    EXPECT_NEAR(stored, work, 1e-7 * std::max({1e-3, std::abs(stored), std::abs(work)}))
        << "trial " << trial << ": " << arm.dof() << " links";
    EXPECT_GT(std::abs(work), 1e-3) << "the command does work";
  }
}

TEST(ArmModel, TheStartIsAtRestHoldingGravity) {
  for (const testing::Variant& v : arm_variants()) {
    SCOPED_TRACE(v.name);
    // (With Coulomb friction too: at a standstill the arm judges the friction's sign from its own
    // accelerations, which balance there, so the friction holds.)
    const chain::ArmModel arm = two_link_arm(v.params);
    Vector u(arm.input_dim());
    for (int i = 0; i < arm.dof(); ++i)
      u.segment(arm.input_offset(i), arm.joint(i).input_dim()) = input_for(arm.joint(i), 0.0);
    Vector xdot(arm.state_dim());
    arm.f(arm.initial_state(), u, arm.mode_at(arm.initial_state(), u), xdot);
    EXPECT_LT(xdot.cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(ArmModel, ARangeAwayFromZeroHoldsTheStartAndOneWithoutItIsRefused) {
  model::JointParams elbow = testing::linear_joint(model::MotorKind::velocity_source);
  elbow.link.range = model::Range{0.2, 1.0};  // an elbow that bends one way only
  chain::ArmParams arm;
  arm.chain = chain::planar_chain(
      {{"shoulder", 0.25, 0.42, 0.135, 2.18e-3}, {"elbow", 0.25, 0.23, 0.098, 1.78e-3}},
      Eigen::Vector3d::Zero());
  arm.joints = {testing::linear_joint(model::MotorKind::velocity_source), elbow};
  arm.joints[1].initial_position = 0.5;
  const chain::ArmModel inside(arm);
  EXPECT_NEAR(inside.initial_state()[inside.q_index(1)], 0.5, 1e-15);
  arm.joints[1].initial_position = 1.5;
  EXPECT_THROW(chain::ArmModel{arm}, std::invalid_argument);
}

}  // namespace
}  // namespace vsaopt
