#pragma once
/// \file
/// Rigid-body dynamics of a serial chain (issue 16): M(q) q̈ + C(q, q̇) q̇ + g(q) = τ, by the
/// recursive Newton–Euler algorithm (Luh, Walker and Paul 1980; Featherstone, "Rigid Body
/// Dynamics Algorithms", 2008, §5.3) in body-frame 3-vectors, templated on the scalar so that
/// Eigen's AutoDiff gives exact first derivatives (docs/architecture.md, "Chains": why not KDL,
/// which has no derivatives, and why not Pinocchio, which Debian 12 does not package). KDL's
/// ChainDynParam is the independent oracle of the tests.

#include <Eigen/Core>

#include "vsaopt/chain/rigid_chain.hpp"

namespace vsaopt::chain {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

/// τ = M(q) q̈ + C(q, q̇) q̇ + g(q): the joint torques that give the accelerations q̈, by the
/// recursive Newton–Euler algorithm. `with_gravity = false` drops g(q) (the mass matrix's
/// columns). Defined for double and Eigen::AutoDiffScalar in rigid_body_dynamics.cpp.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> inverse_dynamics(
    const RigidChain& chain, const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& q,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& q_dot,
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& q_ddot, bool with_gravity = true);

/// M(q), column j the torques of q̈ = e_j at rest without gravity: n Newton–Euler passes that
/// share one set of body rotations (a chain of the arms issue 16 is about has two or three
/// joints, where this costs less than setting up the composite-rigid-body algorithm's second
/// recursion).
Matrix mass_matrix(const RigidChain& chain, const Vector& q);

/// C(q, q̇) q̇ + g(q): the inverse dynamics at q̈ = 0.
Vector bias_torque(const RigidChain& chain, const Vector& q, const Vector& q_dot);

/// The partial derivatives of τ(q, q̇, q̈) = inverse_dynamics in q and q̇ at fixed q̈ (AutoDiff).
struct InverseDynamicsDerivatives {
  Vector tau;
  Matrix d_q;      ///< ∂τ/∂q
  Matrix d_q_dot;  ///< ∂τ/∂q̇
};
InverseDynamicsDerivatives inverse_dynamics_derivatives(const RigidChain& chain, const Vector& q,
                                                        const Vector& q_dot, const Vector& q_ddot);

/// q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q)) and its derivatives. From τ(q, q̇, q̈(q, q̇, τ)) = τ:
/// ∂q̈/∂q = −M⁻¹ ∂τ_ID/∂q, ∂q̈/∂q̇ = −M⁻¹ ∂τ_ID/∂q̇, ∂q̈/∂τ = M⁻¹, with ∂τ_ID the inverse
/// dynamics' derivatives at the forward dynamics' q̈ (Carpentier and Mansard 2018, §III).
struct ForwardDynamics {
  Vector q_ddot;
  Matrix d_q;      ///< ∂q̈/∂q
  Matrix d_q_dot;  ///< ∂q̈/∂q̇
  Matrix d_tau;    ///< ∂q̈/∂τ = M⁻¹
};
/// `with_derivatives = false` leaves the three matrices empty.
ForwardDynamics forward_dynamics(const RigidChain& chain, const Vector& q, const Vector& q_dot,
                                 const Vector& tau, bool with_derivatives = true);

/// The kinetic energy ½ q̇ᵀ M(q) q̇ and the gravity potential −Σ m_i gᵀ c_i(q) (zero at the
/// base's origin) [J]: the energy balance's link terms.
double kinetic_energy(const RigidChain& chain, const Vector& q, const Vector& q_dot);
double gravity_potential(const RigidChain& chain, const Vector& q);

/// The pose of the tip link's frame in the base frame.
Eigen::Isometry3d tip_pose(const RigidChain& chain, const Vector& q);

/// The origin of every joint (column i: joint i's, on its axis) in the base frame [m]: the arm's
/// stick figure.
Eigen::Matrix<double, 3, Eigen::Dynamic> joint_origins(const RigidChain& chain, const Vector& q);

/// Position [m] and velocity [m/s] in the base frame of a point fixed in the tip link's frame,
/// and the Jacobian ∂v/∂q̇ (3 × n), with v = J(q) q̇, and ∂v/∂q at fixed q̇ (3 × n): rotating
/// joint k turns everything beyond it about its axis a_k, so with r_i = p − o_i,
///   ∂v/∂q_k = (Σ_{i<k} q̇_i a_i) × (a_k × r_k) + a_k × Σ_{i≥k} q̇_i (a_i × r_i).
struct PointMotion {
  Eigen::Vector3d position;
  Eigen::Vector3d velocity;
  Eigen::Matrix<double, 3, Eigen::Dynamic> jacobian;
  Eigen::Matrix<double, 3, Eigen::Dynamic> velocity_d_q;
};
PointMotion tip_point_motion(const RigidChain& chain, const Vector& q, const Vector& q_dot,
                             const Eigen::Vector3d& point);

}  // namespace vsaopt::chain
