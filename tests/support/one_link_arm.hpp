#pragma once
// A single joint as a one-link planar arm (issue 16): the chain's M = I_c + m l_c² equals the
// joint's link inertia, no gravity, the objective its joint velocity — so that an arm method's
// answer can be compared with the single joint's.

#include "vsaopt/chain/rigid_body_dynamics.hpp"
#include "vsaopt/ocp/arm_problem.hpp"

namespace vsaopt::testing {

/// The single joint `joint` (no gravity) as a one-link planar arm "only" of the same inertia,
/// its motor command in [−1, 1] rad/s, over t_f.
inline ocp::ArmProblem one_link_arm(const model::JointParams& joint, double t_f) {
  ocp::ArmProblem p;
  p.source = "test";
  p.arm.chain = chain::planar_chain({{"only", 0.3, 0.5, 0.1, joint.link_inertia - 0.5 * 0.1 * 0.1}},
                                    Eigen::Vector3d::Zero());
  p.arm.joints = {joint};
  p.motor_velocity = {{-1.0, 1.0}};
  p.final_time = t_f;
  p.objective.kind = ocp::ArmObjectiveKind::joint_velocity;
  return p;
}

}  // namespace vsaopt::testing
