#include "vsaopt/chain/urdf_chain.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <mutex>

#include "vsaopt/chain/rigid_body_dynamics.hpp"

namespace vsaopt::chain {
namespace {

Eigen::Isometry3d isometry_of(const urdf::Pose& p) {
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
  p.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

/// Mass, centre of mass and inertia about it of a link, in a frame where the link's frame is
/// `link_in_frame`.
struct MassProperties {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

MassProperties mass_of(const urdf::Link& link, const Eigen::Isometry3d& link_in_frame) {
  MassProperties m;
  if (!link.inertial) return m;
  const urdf::Inertial& in = *link.inertial;
  const Eigen::Isometry3d inertial = link_in_frame * isometry_of(in.origin);
  Eigen::Matrix3d i;
  i << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  m.mass = in.mass;
  m.com = inertial.translation();
  m.inertia = inertial.linear() * i * inertial.linear().transpose();
  return m;
}

/// Two rigidly joined bodies as one: masses add, the inertias move to the common centre of
/// mass (parallel axes, I + m (|d|² E − d dᵀ)).
MassProperties lumped(const MassProperties& a, const MassProperties& b) {
  MassProperties out;
  out.mass = a.mass + b.mass;
  if (out.mass <= 0.0) {
    out.inertia = a.inertia + b.inertia;  // massless: no centre of mass to move them to
    return out;
  }
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  auto shifted = [&](const MassProperties& p) {
    const Eigen::Vector3d d = p.com - out.com;
    return Eigen::Matrix3d(
        p.inertia + p.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  out.inertia = shifted(a) + shifted(b);
  return out;
}

/// Lumps into `mass` every link welded by fixed joints to `link` off the chain (`link_in_body`:
/// its frame in the body's), not following `next`, the chain's own next joint. A moving joint
/// there would carry mass the chain cannot represent: an error rather than a lost link.
void lump_welded(const urdf::ModelInterface& model, const urdf::Link& link,
                 const Eigen::Isometry3d& link_in_body, const std::string& next,
                 MassProperties& mass) {
  for (const urdf::JointSharedPtr& j : link.child_joints) {
    if (j->name == next) continue;
    if (j->type != urdf::Joint::FIXED)
      throw UrdfError("joint '" + j->name +
                      "' moves links off the chain from base to tip (a "
                      "branch, or links beyond the tip): cut them from the URDF or fix the joint");
    const urdf::LinkConstSharedPtr child = model.getLink(j->child_link_name);
    if (!child) throw UrdfError("joint '" + j->name + "' has no child link");
    const Eigen::Isometry3d t = link_in_body * isometry_of(j->parent_to_joint_origin_transform);
    mass = lumped(mass, mass_of(*child, t));
    lump_welded(model, *child, t, "", mass);
  }
}

std::string joint_kind(int type) {
  switch (type) {
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    default:
      return "unknown";
  }
}

}  // namespace

RigidChain chain_from_urdf(const std::string& xml, const std::string& base_link,
                           const std::string& tip_link, const Eigen::Vector3d& gravity) {
  {
    // urdfdom reports parse errors through console_bridge on stderr; ours is the one line.
    static std::once_flag quiet;
    std::call_once(quiet,
                   [] { console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE); });
  }
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) throw UrdfError("not a valid URDF (urdfdom could not parse it)");
  const urdf::LinkConstSharedPtr base = model->getLink(base_link);
  if (!base) throw UrdfError("no link named '" + base_link + "' (base_link)");
  const urdf::LinkConstSharedPtr tip = model->getLink(tip_link);
  if (!tip) throw UrdfError("no link named '" + tip_link + "' (tip_link)");
  // The path, walked up from the tip to the base.
  std::vector<urdf::JointConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = tip; l->name != base_link;) {
    if (!l->parent_joint)
      throw UrdfError("tip link '" + tip_link + "' is not a descendant of base link '" + base_link +
                      "'");
    path.push_back(l->parent_joint);
    l = model->getLink(l->parent_joint->parent_link_name);
    if (!l) throw UrdfError("joint '" + path.back()->name + "' has no parent link");
  }
  std::reverse(path.begin(), path.end());

  RigidChain chain;
  chain.gravity = gravity;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // fixed joints since the last body
  MassProperties body_mass;                                   // of the current body, lumped
  auto close_body = [&] {
    if (chain.bodies.empty()) return;
    Body& b = chain.bodies.back();
    b.mass = body_mass.mass;
    b.com = body_mass.com;
    b.inertia = body_mass.inertia;
  };
  for (std::size_t k = 0; k < path.size(); ++k) {
    const urdf::JointConstSharedPtr& j = path[k];
    const std::string next = k + 1 < path.size() ? path[k + 1]->name : std::string();
    const urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
    const Eigen::Isometry3d origin = isometry_of(j->parent_to_joint_origin_transform);
    if (j->mimic)
      throw UrdfError("joint '" + j->name + "' mimics joint '" + j->mimic->joint_name +
                      "': a chain's joints move independently");
    if (j->type == urdf::Joint::FIXED) {
      pending = pending * origin;
      // Welded to the current body, with what is welded to it (on the base side nothing moves).
      if (!chain.bodies.empty()) {
        body_mass = lumped(body_mass, mass_of(*child, pending));
        lump_welded(*model, *child, pending, next, body_mass);
      }
      continue;
    }
    if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS)
      throw UrdfError("joint '" + j->name + "' is " + joint_kind(j->type) +
                      "; a chain has revolute, continuous or fixed joints only");
    const Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
    if (!(axis.norm() > 0.0) || !axis.allFinite())
      throw UrdfError("joint '" + j->name + "' has a zero axis");
    close_body();
    Body b;
    b.joint = j->name;
    b.link = child->name;
    b.joint_origin = pending * origin;
    b.axis = axis.normalized();
    if (j->type == urdf::Joint::REVOLUTE && j->limits && j->limits->lower < j->limits->upper)
      b.limits = model::Range{j->limits->lower, j->limits->upper};
    chain.bodies.push_back(b);
    pending = Eigen::Isometry3d::Identity();
    body_mass = mass_of(*child, pending);
    lump_welded(*model, *child, pending, next, body_mass);
  }
  close_body();
  chain.tip_offset = pending;
  chain.tip_link = tip_link;
  if (chain.bodies.empty())
    throw UrdfError("no revolute joint between '" + base_link + "' and '" + tip_link + "'");
  for (const Body& b : chain.bodies) {
    if (!(b.mass >= 0.0) || !b.inertia.allFinite())
      throw UrdfError("link '" + b.link + "' has a negative mass or a non-finite inertia");
    if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(b.inertia).eigenvalues().minCoeff() <
        -1e-12 * std::max(1.0, b.inertia.norm()))
      throw UrdfError("link '" + b.link + "' has an inertia tensor that is not positive");
  }
  // Every joint must move some inertia, else q̈ is undetermined: M(0) positive definite.
  const Eigen::LLT<Eigen::MatrixXd> m(mass_matrix(chain, Eigen::VectorXd::Zero(chain.dof())));
  if (m.info() != Eigen::Success || !(m.matrixL().toDenseMatrix().diagonal().minCoeff() > 1e-12))
    throw UrdfError("the chain's mass matrix at q = 0 is singular: a joint between '" + base_link +
                    "' and '" + tip_link + "' moves no mass or inertia");
  return chain;
}

}  // namespace vsaopt::chain
