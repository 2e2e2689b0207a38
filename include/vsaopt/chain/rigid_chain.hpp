#pragma once
/// \file
/// A serial chain of rigid bodies joined by revolute joints (issue 16): the constant parameters
/// of the link side of a multi-joint elastic arm, M(q) q̈ + C(q, q̇) q̇ + g(q) = τ. Read from a
/// URDF (chain/urdf_chain.hpp) or built from a planar chain's link table (planar_chain below).
/// Per-solve scratch lives with the algorithms (chain/rigid_body_dynamics.hpp), as Pinocchio
/// keeps its `Model` apart from its `Data`.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "vsaopt/model/joint_params.hpp"

namespace vsaopt::chain {

/// One body of the chain and the revolute joint that carries it.
struct Body {
  std::string joint;  ///< the joint's name (the key of `robot.joints` in a problem file)
  std::string link;   ///< the body's (URDF link's) name
  /// The joint frame at q = 0 in the previous body's frame (the base frame for the first body):
  /// the body's frame is joint_origin · Rot(axis, q).
  Eigen::Isometry3d joint_origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit, in the body's frame
  double mass = 0.0;                                ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();    ///< centre of mass in the body frame [m]
  /// Inertia about the centre of mass, axes of the body frame [kg m²].
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  /// The URDF joint's limits [rad], if it has them (used only with `use_urdf_limits`).
  std::optional<model::Range> limits;
};

/// The chain from the base to the tip link. Angles follow the base frame: q = 0 is the pose
/// the joint origins describe.
struct RigidChain {
  std::vector<Body> bodies;
  /// The tip link's frame in the last body's frame (fixed joints after the last revolute one).
  Eigen::Isometry3d tip_offset = Eigen::Isometry3d::Identity();
  std::string tip_link;  ///< its name (a planar chain's: its last link's)
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  ///< in the base frame [m/s²]

  int dof() const { return static_cast<int>(bodies.size()); }
  /// The joints' names, base to tip (the keys of `robot.joints`).
  std::vector<std::string> joint_names() const {
    std::vector<std::string> names;
    for (const Body& b : bodies) names.push_back(b.joint);
    return names;
  }
};

/// One link of a planar chain: its joint axis is z, the link lies along its x axis at q = 0 and
/// the next joint sits at (length, 0, 0). `com` is the centre of mass's distance from the joint
/// along the link, `inertia` the moment about the z axis through it (as in URDF).
struct PlanarLink {
  std::string name;
  double length = 0.0;   ///< [m]
  double mass = 0.0;     ///< [kg]
  double com = 0.0;      ///< [m]
  double inertia = 0.0;  ///< [kg m²]
};

/// The rigid chain of a planar arm (`robot.planar_chain`): joint i at the end of link i − 1,
/// every axis along the base's z. The tip frame is the last link's joint frame (its x along the
/// link), so a tip point (length, 0, 0) is the end of the arm.
RigidChain planar_chain(const std::vector<PlanarLink>& links, const Eigen::Vector3d& gravity);

}  // namespace vsaopt::chain
