#pragma once
/// \file
/// A rigid chain from a URDF (urdfdom, Debian liburdfdom-dev): the revolute joints on the path
/// from the base link to the tip link, each carrying the rigid body after it. Links welded to a
/// body by fixed joints, on the path or off it (a hand, a sensor, a motor housing), are folded
/// into it (inertias lumped by parallel axes); links on the base's side do not move and are
/// ignored.

#include <stdexcept>
#include <string>

#include "vsaopt/chain/rigid_chain.hpp"

namespace vsaopt::chain {

/// What is wrong with a URDF for a chain: one line, naming the link or joint.
class UrdfError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The chain from `base_link` to `tip_link` of the URDF text `xml`. Throws UrdfError if the text
/// is no URDF, a link is missing, the tip is not a descendant of the base, a joint on the path is
/// neither revolute, continuous nor fixed or mimics another, a moving joint branches off a body
/// (or lies beyond the tip), a body has a negative mass or an inertia tensor that is not
/// positive semi-definite, or the chain's mass matrix at q = 0 is singular.
RigidChain chain_from_urdf(const std::string& xml, const std::string& base_link,
                           const std::string& tip_link, const Eigen::Vector3d& gravity);

}  // namespace vsaopt::chain
