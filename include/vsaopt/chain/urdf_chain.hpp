#pragma once
/// \file
/// A rigid chain from a URDF (urdfdom, Debian liburdfdom-dev): the revolute joints on the path
/// from the base link to the tip link, each carrying the rigid body after it. Fixed joints on the
/// path are folded into the body before them (their child's inertia lumped in); links off the
/// path are ignored.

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
/// neither revolute, continuous nor fixed, or a body has a non-positive mass or an inertia
/// tensor that is not positive definite.
RigidChain chain_from_urdf(const std::string& xml, const std::string& base_link,
                           const std::string& tip_link, const Eigen::Vector3d& gravity);

}  // namespace vsaopt::chain
