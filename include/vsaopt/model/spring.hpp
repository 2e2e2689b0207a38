#pragma once
/// @file
/// The elastic characteristic τ_J(φ, s) of the joint spring and its potential energy.
/// s is the stiffness variable: K_J for the linear spring, σ for the QA-joint (eq. 36).

#include "vsaopt/model/joint_params.hpp"

namespace vsaopt::model {

/// τ_J, ∂τ_J/∂φ and ∂τ_J/∂s at one point, computed together (they share the exponentials).
struct SpringTorque {
  double tau = 0.0;
  double d_phi = 0.0;  ///< local stiffness ∂τ_J/∂φ [N m/rad]
  double d_s = 0.0;    ///< ∂τ_J/∂s
};

/// Linear: @f$ \tau_J = K_J \varphi @f$.
/// QA-joint, eq. (36): @f$ \tau_J = a(e^{c(\varphi-\sigma)} - e^{c(-\varphi-\sigma)})
///                              = 2a\,e^{-c\sigma}\sinh(c\varphi) @f$.
/// Friction is not included here (see JointModel).
SpringTorque spring_torque(const SpringParams& spring, double phi, double s);

/// The factor 2a e^{−cs} of eq. (36) (1 for the linear spring): constant while s is, so a joint
/// with a fixed preset computes it once (spring_torque below) instead of at every evaluation.
double spring_scale(const SpringParams& spring, double s);
/// spring_torque with `scale` = spring_scale(spring, s) given.
SpringTorque spring_torque(const SpringParams& spring, double phi, double s, double scale);

/// Potential energy V(φ, s) = ∫₀^φ τ_J dφ, zero at φ = 0.
/// Linear: ½ K_J φ²; QA: (2a/c) e^{−cσ} (cosh(cφ) − 1).
double spring_potential(const SpringParams& spring, double phi, double s);

/// Stiffness at zero deflection, ∂τ_J/∂φ(0, s): K_J, or 2ac e^{−cσ} for the QA-joint.
double stiffness_at_rest(const SpringParams& spring, double s);

}  // namespace vsaopt::model
