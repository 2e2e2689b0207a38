// Rigid-body dynamics of serial chains (issue 16), each checked against something independent:
// KDL's ChainDynParam on random chains (M, C q̇, g), central differences (the AutoDiff
// derivatives, the tip point's velocity), the planar arms' closed forms, the power balance
// d(T + V)/dt = q̇ᵀτ, and one arm written both as a URDF and as a planar chain.

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <random>
#include <stdexcept>

#include "support/derivative_check.hpp"
#include "vsaopt/chain/rigid_body_dynamics.hpp"
#include "vsaopt/chain/urdf_chain.hpp"

namespace vsaopt {
namespace {

using chain::RigidChain;
using Eigen::Vector3d;
using Eigen::VectorXd;

/// A random chain of `n` bodies: joint origins anywhere within 0.5 m and any orientation, axes
/// in any direction, masses 0.1–2 kg, centres of mass within 0.3 m, inertias positive definite.
RigidChain random_chain(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto vec = [&] { return Vector3d(u(rng), u(rng), u(rng)); };
  RigidChain c;
  c.gravity = Vector3d(0.0, 0.0, -9.81) + 2.0 * vec();
  for (int i = 0; i < n; ++i) {
    chain::Body b;
    b.joint = "j" + std::to_string(i);
    b.link = "l" + std::to_string(i);
    b.joint_origin =
        Eigen::Translation3d(0.5 * vec()) *
        Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized());
    b.axis = vec().normalized();
    b.mass = 0.1 + 0.95 * (1.0 + u(rng));
    b.com = 0.3 * vec();
    const Eigen::Matrix3d a = Eigen::Matrix3d::Random() * 0.1;
    b.inertia = a * a.transpose() + 1e-3 * Eigen::Matrix3d::Identity();
    c.bodies.push_back(b);
  }
  return c;
}

/// n draws of `u`, one vector.
VectorXd random_vector(std::mt19937& rng, std::uniform_real_distribution<double>& u, int n) {
  VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = u(rng);
  return x;
}

/// The same chain as KDL builds it from a URDF (kdl_parser's construction): a segment per body,
/// its joint's origin and axis in the parent frame, its tip the body frame, its inertia there.
KDL::Chain kdl_chain(const RigidChain& c) {
  KDL::Chain k;
  for (const chain::Body& b : c.bodies) {
    const Eigen::Matrix3d r = b.joint_origin.linear();
    const Vector3d p = b.joint_origin.translation(), axis = r * b.axis;
    KDL::Frame tip(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                 r(2, 1), r(2, 2)),
                   KDL::Vector(p.x(), p.y(), p.z()));
    const Eigen::Matrix3d& i = b.inertia;
    k.addSegment(KDL::Segment(
        b.link,
        KDL::Joint(b.joint, KDL::Vector(p.x(), p.y(), p.z()),
                   KDL::Vector(axis.x(), axis.y(), axis.z()), KDL::Joint::RotAxis),
        tip,
        KDL::RigidBodyInertia(
            b.mass, KDL::Vector(b.com.x(), b.com.y(), b.com.z()),
            KDL::RotationalInertia(i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2)))));
  }
  return k;
}

KDL::JntArray jnt(const VectorXd& v) {
  KDL::JntArray a(static_cast<unsigned>(v.size()));
  a.data = v;
  return a;
}

TEST(ChainDynamics, MassCoriolisAndGravityMatchKdlOnRandomChains) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 5;
    const RigidChain c = random_chain(rng, n);
    const KDL::Chain k = kdl_chain(c);
    KDL::ChainDynParam oracle(k, KDL::Vector(c.gravity.x(), c.gravity.y(), c.gravity.z()));
    VectorXd q(n), v(n);
    for (int i = 0; i < n; ++i) {
      q[i] = u(rng);
      v[i] = u(rng);
    }
    KDL::JntSpaceInertiaMatrix m_kdl(static_cast<unsigned>(n));
    KDL::JntArray coriolis(static_cast<unsigned>(n)), gravity(static_cast<unsigned>(n));
    ASSERT_EQ(oracle.JntToMass(jnt(q), m_kdl), 0);
    ASSERT_EQ(oracle.JntToCoriolis(jnt(q), jnt(v), coriolis), 0);
    ASSERT_EQ(oracle.JntToGravity(jnt(q), gravity), 0);
    const Eigen::MatrixXd m = chain::mass_matrix(c, q);
    const VectorXd g = chain::bias_torque(c, q, VectorXd::Zero(n));
    const VectorXd cv = chain::bias_torque(c, q, v) - g;
    // Two recursions of a few dozen products each: agreement to rounding, 1e-10 of the size.
    const double scale = std::max(1.0, m_kdl.data.cwiseAbs().maxCoeff());
    EXPECT_LT((m - m_kdl.data).cwiseAbs().maxCoeff(), 1e-10 * scale) << "trial " << trial;
    EXPECT_LT((g - gravity.data).cwiseAbs().maxCoeff(),
              1e-10 * std::max(1.0, gravity.data.cwiseAbs().maxCoeff()))
        << "trial " << trial;
    EXPECT_LT((cv - coriolis.data).cwiseAbs().maxCoeff(),
              1e-10 * std::max(1.0, coriolis.data.cwiseAbs().maxCoeff()))
        << "trial " << trial;
  }
}

TEST(ChainDynamics, ForwardDynamicsDerivativesMatchCentralDifferences) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  // Up to five joints: chains of more than four take the heap-allocated path of the recursions.
  for (int trial = 0; trial < 15; ++trial) {
    const int n = 1 + trial % 5;
    const RigidChain c = random_chain(rng, n);
    const VectorXd q = random_vector(rng, u, n), v = random_vector(rng, u, n),
                   tau = random_vector(rng, u, n);
    const chain::ForwardDynamics fd = chain::forward_dynamics(c, q, v, tau);
    // τ(q, q̇, q̈) = inverse_dynamics, so the forward dynamics must invert it.
    EXPECT_LT((chain::inverse_dynamics<double>(c, q, v, fd.q_ddot) - tau).norm(), 1e-10);
    using testing::central_difference;
    const Eigen::MatrixXd d_q = central_difference(
        [&](const VectorXd& x) { return chain::forward_dynamics(c, x, v, tau, false).q_ddot; }, q);
    const Eigen::MatrixXd d_v = central_difference(
        [&](const VectorXd& x) { return chain::forward_dynamics(c, q, x, tau, false).q_ddot; }, v);
    const Eigen::MatrixXd d_tau = central_difference(
        [&](const VectorXd& x) { return chain::forward_dynamics(c, q, v, x, false).q_ddot; }, tau);
    // Central differences at h = 1e-6 are good to ~1e-8 of these smooth functions' size.
    EXPECT_LT(testing::jacobian_error(fd.d_q, d_q), 1e-6) << "trial " << trial;
    EXPECT_LT(testing::jacobian_error(fd.d_q_dot, d_v), 1e-6) << "trial " << trial;
    EXPECT_LT(testing::jacobian_error(fd.d_tau, d_tau), 1e-6) << "trial " << trial;
  }
}

// Vectors of the wrong size are an error naming the function, never a read past their end.
TEST(ChainDynamics, WrongSizesAreRefused) {
  std::mt19937 rng(18);
  const RigidChain c = random_chain(rng, 2);
  const VectorXd two = VectorXd::Zero(2), one = VectorXd::Zero(1);
  EXPECT_THROW((void)chain::mass_matrix(c, one), std::invalid_argument);
  EXPECT_THROW((void)chain::forward_dynamics(c, two, one, two), std::invalid_argument);
  EXPECT_THROW((void)chain::inverse_dynamics<double>(c, two, two, one), std::invalid_argument);
  try {
    (void)chain::mass_matrix(c, one);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mass_matrix"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW((void)chain::forward_dynamics(c, two, two, two));
}

TEST(ChainDynamics, PowerOfTheTorquesIsTheRateOfKineticPlusPotentialEnergy) {
  std::mt19937 rng(18);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 8; ++trial) {
    const int n = 1 + trial % 4;
    const RigidChain c = random_chain(rng, n);
    const VectorXd q = random_vector(rng, u, n), v = random_vector(rng, u, n),
                   tau = random_vector(rng, u, n);
    const VectorXd a = chain::forward_dynamics(c, q, v, tau, false).q_ddot;
    // E along the motion through (q, q̇) with q̈ = a, by central differences in time: the
    // second-order Taylor path agrees with the motion to O(h³), so dE/dt to O(h²).
    auto energy_at = [&](double t) {
      const VectorXd qt = q + t * v + 0.5 * t * t * a, vt = v + t * a;
      return chain::kinetic_energy(c, qt, vt) + chain::gravity_potential(c, qt);
    };
    const double h = 1e-5;
    const double rate = (energy_at(h) - energy_at(-h)) / (2.0 * h);
    EXPECT_NEAR(rate, v.dot(tau), 1e-6 * std::max(1.0, std::abs(v.dot(tau)))) << "trial " << trial;
  }
}

/// The planar two-link arm of issue 16 (link sizes of examples/two_link_throw).
std::vector<chain::PlanarLink> two_links() {
  return {{"shoulder", 0.25, 0.42, 0.135, 2.18e-3}, {"elbow", 0.25, 0.23, 0.098, 1.78e-3}};
}

TEST(ChainDynamics, PlanarArmsHaveTheirClosedForms) {
  const Vector3d g(0.0, -9.81, 0.0);
  // One link: M = I_c + m l_c², g(q) = m g l_c cos q (q = 0 along x, gravity along −y).
  const chain::PlanarLink l{"only", 0.3, 0.5, 0.12, 2e-3};
  const RigidChain one = chain::planar_chain({l}, g);
  for (double q : {-1.0, 0.0, 0.4, 2.5}) {
    const VectorXd qv = VectorXd::Constant(1, q);
    EXPECT_NEAR(chain::mass_matrix(one, qv)(0, 0), l.inertia + l.mass * l.com * l.com, 1e-15);
    EXPECT_NEAR(chain::bias_torque(one, qv, VectorXd::Zero(1))[0],
                l.mass * 9.81 * l.com * std::cos(q), 1e-14);
  }
  // Two links: the textbook M(q) and Coriolis terms (Spong, Hutchinson and Vidyasagar, §7.4).
  const auto links = two_links();
  const RigidChain two = chain::planar_chain(links, Vector3d::Zero());
  const double m1 = links[0].mass, m2 = links[1].mass, l1 = links[0].length;
  const double c1 = links[0].com, c2 = links[1].com, i1 = links[0].inertia, i2 = links[1].inertia;
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 10; ++trial) {
    const VectorXd q = (VectorXd(2) << u(rng), u(rng)).finished();
    const VectorXd v = (VectorXd(2) << u(rng), u(rng)).finished();
    const double cos2 = std::cos(q[1]), sin2 = std::sin(q[1]);
    Eigen::Matrix2d m;
    m(0, 0) = m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cos2) + i1 + i2;
    m(0, 1) = m(1, 0) = m2 * (c2 * c2 + l1 * c2 * cos2) + i2;
    m(1, 1) = m2 * c2 * c2 + i2;
    const double h = -m2 * l1 * c2 * sin2;
    const Eigen::Vector2d coriolis(h * v[1] * v[1] + 2.0 * h * v[0] * v[1], -h * v[0] * v[0]);
    EXPECT_LT((chain::mass_matrix(two, q) - m).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((chain::bias_torque(two, q, v) - coriolis).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(ChainDynamics, TipPointVelocityIsTheRateOfItsPosition) {
  std::mt19937 rng(20);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 6; ++trial) {
    const int n = 1 + trial % 3;
    RigidChain c = random_chain(rng, n);
    c.tip_offset =
        Eigen::Translation3d(0.1, -0.2, 0.05) * Eigen::AngleAxisd(0.3, Vector3d::UnitX());
    VectorXd q(n), v(n);
    for (int i = 0; i < n; ++i) {
      q[i] = u(rng);
      v[i] = u(rng);
    }
    const Vector3d point(0.2, 0.1, -0.1);
    const chain::PointMotion pm = chain::tip_point_motion(c, q, v, point);
    const double h = 1e-6;
    const Vector3d rate =
        (chain::tip_pose(c, q + h * v) * point - chain::tip_pose(c, q - h * v) * point) / (2.0 * h);
    EXPECT_LT((pm.velocity - rate).norm(), 1e-8 * std::max(1.0, rate.norm())) << "trial " << trial;
    // dv/dq at fixed q-dot (the tip-speed objective's gradient) against central differences of
    // v: truncation h^2 |d3v| ~ 1e-12 and rounding 1e-16/h ~ 1e-10 (h = 1e-6).
    for (int k = 0; k < n; ++k) {
      const VectorXd e = VectorXd::Unit(n, k);
      const Vector3d dv = (chain::tip_point_motion(c, q + h * e, v, point).velocity -
                           chain::tip_point_motion(c, q - h * e, v, point).velocity) /
                          (2.0 * h);
      EXPECT_LT((pm.velocity_d_q.col(k) - dv).norm(), 1e-8 * std::max(1.0, dv.norm()))
          << "trial " << trial << ", joint " << k;
    }
  }
  // The planar arm stretched along x: its end at (0.5, 0, 0), moving along y at l q̇.
  const RigidChain arm = chain::planar_chain(two_links(), Vector3d::Zero());
  const chain::PointMotion end = chain::tip_point_motion(
      arm, VectorXd::Zero(2), (VectorXd(2) << 1.0, 0.0).finished(), Vector3d(0.25, 0.0, 0.0));
  EXPECT_LT((end.position - Vector3d(0.5, 0.0, 0.0)).norm(), 1e-15);
  EXPECT_LT((end.velocity - Vector3d(0.0, 0.5, 0.0)).norm(), 1e-15);
}

/// The two-link arm as a URDF: a base, two links along x with their joints about z, and a hand
/// welded to the forearm's end (a fixed joint, folded into the forearm).
std::string two_link_urdf(const std::string& elbow_type = "revolute") {
  return R"(<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="upper_arm">
    <inertial><origin xyz="0.135 0 0"/><mass value="0.42"/>
      <inertia ixx="2.18e-3" iyy="2.18e-3" izz="2.18e-3" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="forearm">
    <inertial><origin xyz="0.098 0 0"/><mass value="0.23"/>
      <inertia ixx="1.78e-3" iyy="1.78e-3" izz="1.78e-3" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="hand"/>
  <link name="elsewhere"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper_arm"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="10"/></joint>
  <joint name="elbow" type=")" +
         elbow_type + R"("><parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="10" velocity="10"/></joint>
  <joint name="wrist" type="fixed"><parent link="forearm"/><child link="hand"/>
    <origin xyz="0.25 0 0"/></joint>
  <joint name="side" type="fixed"><parent link="base"/><child link="elsewhere"/></joint>
</robot>)";
}

TEST(UrdfChain, TheTwoLinkArmIsThePlanarChain) {
  const Vector3d g(0.0, -9.81, 0.0);
  const RigidChain from_urdf = chain::chain_from_urdf(two_link_urdf(), "base", "hand", g);
  const RigidChain planar = chain::planar_chain(two_links(), g);
  ASSERT_EQ(from_urdf.dof(), 2);
  EXPECT_EQ(from_urdf.bodies[0].joint, "shoulder");
  EXPECT_EQ(from_urdf.bodies[1].joint, "elbow");
  ASSERT_TRUE(from_urdf.bodies[1].limits.has_value());
  EXPECT_EQ(from_urdf.bodies[1].limits->max, 2.5);
  // The hand's frame is the forearm's end: the tip point at the origin of `hand`.
  EXPECT_LT(
      (chain::tip_pose(from_urdf, VectorXd::Zero(2)).translation() - Vector3d(0.5, 0, 0)).norm(),
      1e-15);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 10; ++trial) {
    const VectorXd q = (VectorXd(2) << u(rng), u(rng)).finished();
    const VectorXd v = (VectorXd(2) << u(rng), u(rng)).finished();
    EXPECT_LT(
        (chain::mass_matrix(from_urdf, q) - chain::mass_matrix(planar, q)).cwiseAbs().maxCoeff(),
        1e-15);
    EXPECT_LT((chain::bias_torque(from_urdf, q, v) - chain::bias_torque(planar, q, v))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-14);
  }
}

TEST(UrdfChain, AFixedJointFoldsItsLinkIntoTheBodyBefore) {
  // A point mass welded at the forearm's end adds m l² about the elbow at q = 0.
  std::string xml = two_link_urdf();
  xml.replace(xml.find(R"(<link name="hand"/>)"), std::string(R"(<link name="hand"/>)").size(),
              R"(<link name="hand"><inertial><mass value="0.1"/>
      <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>)");
  const RigidChain with_hand = chain::chain_from_urdf(xml, "base", "hand", Vector3d::Zero());
  const RigidChain without =
      chain::chain_from_urdf(two_link_urdf(), "base", "hand", Vector3d::Zero());
  const VectorXd q = VectorXd::Zero(2);
  const double added =
      chain::mass_matrix(with_hand, q)(1, 1) - chain::mass_matrix(without, q)(1, 1);
  EXPECT_NEAR(added, 0.1 * 0.25 * 0.25, 1e-15);
  EXPECT_NEAR(with_hand.bodies[1].mass, 0.33, 1e-15);
}

/// KDL's chain built from urdfdom's model directly, as kdl_parser does (a segment per link on
/// the path, fixed joints as segments of their own): independent of chain_from_urdf's folding.
KDL::Frame kdl_frame(const urdf::Pose& p) {
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

KDL::Chain kdl_from_urdfdom(const std::string& xml, const std::vector<std::string>& path) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  KDL::Chain k;
  for (const std::string& name : path) {
    const urdf::LinkConstSharedPtr l = model->getLink(name);
    const urdf::JointConstSharedPtr j = l->parent_joint;
    const KDL::Frame o = kdl_frame(j->parent_to_joint_origin_transform);
    const KDL::Joint joint =
        j->type == urdf::Joint::FIXED
            ? KDL::Joint(j->name, KDL::Joint::None)
            : KDL::Joint(j->name, o.p, o.M * KDL::Vector(j->axis.x, j->axis.y, j->axis.z),
                         KDL::Joint::RotAxis);
    KDL::RigidBodyInertia inertia;
    if (l->inertial) {
      const urdf::Inertial& in = *l->inertial;
      const KDL::Frame io = kdl_frame(in.origin);
      const KDL::RigidBodyInertia about_com =
          io.M * KDL::RigidBodyInertia(
                     in.mass, KDL::Vector::Zero(),
                     KDL::RotationalInertia(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz));
      inertia = KDL::RigidBodyInertia(in.mass, io.p, about_com.getRotationalInertia());
    }
    k.addSegment(KDL::Segment(name, joint, o, inertia));
  }
  return k;
}

/// A URDF with every convention in play: rpy on every origin, anisotropic inertias with
/// products, a fixed joint before the first revolute one and one between, a tip offset, a
/// non-unit axis, a continuous joint.
const char* kGeneralUrdf = R"(<robot name="general">
  <link name="world"/>
  <link name="base"><inertial><mass value="5"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0.1 0.02 -0.03" rpy="0.3 -0.7 1.1"/><mass value="0.8"/>
     <inertia ixx="0.01" iyy="0.02" izz="0.015" ixy="0.001" ixz="-0.002" iyz="0.0005"/></inertial></link>
  <link name="mount"><inertial><origin xyz="0.05 0.0 0.01" rpy="0.2 0.1 -0.4"/><mass value="0.3"/>
     <inertia ixx="0.002" iyy="0.001" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.07 -0.01 0.02" rpy="-0.5 0.4 0.2"/><mass value="0.5"/>
     <inertia ixx="0.004" iyy="0.006" izz="0.005" ixy="0.0002" ixz="0" iyz="-0.0003"/></inertial></link>
  <link name="tool"><inertial><origin xyz="0.02 0 0"/><mass value="0.2"/>
     <inertia ixx="0.0003" iyy="0.0002" izz="0.0004" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="w" type="fixed"><parent link="world"/><child link="base"/><origin xyz="0.1 0.2 0.3" rpy="0.4 0.5 0.6"/></joint>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/><axis xyz="0 1 2"/></joint>
  <joint name="m" type="fixed"><parent link="l1"/><child link="mount"/><origin xyz="0.3 0 0.05" rpy="1.0 0.3 -0.2"/></joint>
  <joint name="j2" type="revolute"><parent link="mount"/><child link="l2"/><origin xyz="0.1 0.05 0" rpy="-0.3 0.8 0.1"/><axis xyz="1 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="t" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0.2 0 0" rpy="0 0 0.5"/></joint>
</robot>)";

TEST(UrdfChain, AGeneralUrdfMatchesKdlBuiltFromUrdfdom) {
  const Vector3d g(0.3, -1.0, -9.81);
  const RigidChain c = chain::chain_from_urdf(kGeneralUrdf, "world", "tool", g);
  ASSERT_EQ(c.dof(), 2);
  const KDL::Chain k = kdl_from_urdfdom(kGeneralUrdf, {"base", "l1", "mount", "l2", "tool"});
  KDL::ChainDynParam oracle(k, KDL::Vector(g.x(), g.y(), g.z()));
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 5; ++trial) {
    const VectorXd q = (VectorXd(2) << u(rng), u(rng)).finished();
    const VectorXd v = (VectorXd(2) << u(rng), u(rng)).finished();
    KDL::JntSpaceInertiaMatrix m(2);
    KDL::JntArray gravity(2), coriolis(2);
    ASSERT_EQ(oracle.JntToMass(jnt(q), m), 0);
    ASSERT_EQ(oracle.JntToGravity(jnt(q), gravity), 0);
    ASSERT_EQ(oracle.JntToCoriolis(jnt(q), jnt(v), coriolis), 0);
    const VectorXd g_ours = chain::bias_torque(c, q, VectorXd::Zero(2));
    EXPECT_LT((chain::mass_matrix(c, q) - m.data).cwiseAbs().maxCoeff(), 1e-12) << trial;
    EXPECT_LT((g_ours - gravity.data).cwiseAbs().maxCoeff(), 1e-12) << trial;
    EXPECT_LT((chain::bias_torque(c, q, v) - g_ours - coriolis.data).cwiseAbs().maxCoeff(), 1e-12)
        << trial;
  }
}

TEST(UrdfChain, LinksWeldedOffThePathJoinTheirBody) {
  // A 3 kg housing welded to the first link beside the path, 1 m out along x: the body is 4 kg
  // and its inertia about the joint grows by 3 kg · 1 m².
  const std::string with_side = R"(<robot name="r"><link name="b"/>
   <link name="a1"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
   <link name="side"><inertial><origin xyz="1 0 0"/><mass value="3"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
   <joint name="j1" type="revolute"><parent link="b"/><child link="a1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
   <joint name="s" type="fixed"><parent link="a1"/><child link="side"/></joint>
  </robot>)";
  const RigidChain c = chain::chain_from_urdf(with_side, "b", "a1", Vector3d::Zero());
  EXPECT_NEAR(c.bodies[0].mass, 4.0, 1e-15);
  EXPECT_NEAR(chain::mass_matrix(c, VectorXd::Zero(1))(0, 0), 1.0 + 3.0, 1e-14);
}

TEST(UrdfChain, BadChainsAreOneLineErrors) {
  auto message = [](const std::string& xml, const std::string& base, const std::string& tip) {
    try {
      chain::chain_from_urdf(xml, base, tip, Vector3d::Zero());
    } catch (const chain::UrdfError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto has = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos && text.find('\n') == std::string::npos;
  };
  EXPECT_TRUE(has(message("<robot", "base", "hand"), "not a valid URDF"));
  EXPECT_TRUE(has(message(two_link_urdf(), "bass", "hand"), "no link named 'bass' (base_link)"));
  EXPECT_TRUE(has(message(two_link_urdf(), "base", "foot"), "no link named 'foot' (tip_link)"));
  EXPECT_TRUE(has(message(two_link_urdf(), "forearm", "elsewhere"),
                  "tip link 'elsewhere' is not a descendant of base link 'forearm'"));
  EXPECT_TRUE(
      has(message(two_link_urdf("prismatic"), "base", "hand"),
          "joint 'elbow' is prismatic; a chain has revolute, continuous or fixed joints only"));
  EXPECT_TRUE(has(message(two_link_urdf(), "base", "base"), "no revolute joint between"));
  // The elbow mimicking the shoulder, and a joint moving links off the chain (beyond the tip).
  std::string mimic = two_link_urdf();
  mimic.replace(mimic.find(R"(<limit lower="-2.5")"), 0, R"(<mimic joint="shoulder"/>)");
  EXPECT_TRUE(has(message(mimic, "base", "hand"), "joint 'elbow' mimics joint 'shoulder'"));
  EXPECT_TRUE(has(message(two_link_urdf(), "base", "upper_arm"),
                  "joint 'elbow' moves links off the chain from base to tip"));
  std::string massless = two_link_urdf();
  for (const std::string mass : {R"(<mass value="0.42"/>)", R"(<mass value="0.23"/>)"})
    massless.replace(massless.find(mass), mass.size(), R"(<mass value="0"/>)");
  for (const std::string izz : {R"(izz="2.18e-3")", R"(izz="1.78e-3")"})
    massless.replace(massless.find(izz), izz.size(), R"(izz="0")");
  EXPECT_TRUE(has(message(massless, "base", "hand"), "moves no mass or inertia"));
}

}  // namespace
}  // namespace vsaopt
