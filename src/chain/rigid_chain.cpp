#include "vsaopt/chain/rigid_chain.hpp"

namespace vsaopt::chain {

RigidChain planar_chain(const std::vector<PlanarLink>& links, const Eigen::Vector3d& gravity) {
  RigidChain chain;
  chain.gravity = gravity;
  double previous_length = 0.0;
  for (const PlanarLink& l : links) {
    Body b;
    b.joint = l.name;
    b.link = l.name;
    b.joint_origin = Eigen::Translation3d(previous_length, 0.0, 0.0);
    b.axis = Eigen::Vector3d::UnitZ();
    b.mass = l.mass;
    b.com = Eigen::Vector3d(l.com, 0.0, 0.0);
    // Only the moment about z acts in the plane. The other two carry no load while the chain
    // stays planar; equal to it, they keep the tensor a physical one (triangle inequalities).
    b.inertia = Eigen::Vector3d(l.inertia, l.inertia, l.inertia).asDiagonal();
    chain.bodies.push_back(b);
    previous_length = l.length;
  }
  if (!links.empty()) chain.tip_link = links.back().name;
  return chain;
}

}  // namespace vsaopt::chain
