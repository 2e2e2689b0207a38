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
/// Table: the monotone cubic through the measured points (MonotoneCubic), ∂τ_J/∂s = 0.
/// MACCEPA: τ_J = κ B C sin φ (1 + (r p − (C − B)) / √(B² + C² − 2 B C cos φ)), s = p.
/// Friction is not included here (see JointModel).
SpringTorque spring_torque(const SpringParams& spring, double phi, double s);

/// The factor 2a e^{−cs} of eq. (36) (1 for the linear spring): constant while s is, so a joint
/// with a fixed preset computes it once (spring_torque below) instead of at every evaluation.
double spring_scale(const SpringParams& spring, double s);
/// spring_torque with `scale` = spring_scale(spring, s) given.
SpringTorque spring_torque(const SpringParams& spring, double phi, double s, double scale);

/// Potential energy V(φ, s) = ∫₀^φ τ_J dφ, zero at φ = 0.
/// Linear: ½ K_J φ²; QA: (2a/c) e^{−cσ} (cosh(cφ) − 1); table: the interpolant's integral;
/// MACCEPA: ½ κ ΔL (ΔL + 2 r p), ΔL = L(φ) − (C − B) the spring's stretch by the deflection.
double spring_potential(const SpringParams& spring, double phi, double s);

/// ∂V/∂s at (φ, s): the power the stiffness actuator injects is ∂V/∂s · ṡ.
double spring_potential_rate(const SpringParams& spring, double phi, double s);

/// The deflection φ with τ_J(φ, s) = torque nearest 0 on the side the torque points to (the
/// static equilibrium of a held link). Throws std::invalid_argument if there is none: a torque
/// beyond a MACCEPA's peak, or beyond an end of a table that does not extrapolate is caught by
/// its deflection limit instead.
double spring_deflection_for(const SpringParams& spring, double torque, double s);

/// Stiffness at zero deflection, ∂τ_J/∂φ(0, s): K_J, 2ac e^{−cσ} for the QA-joint, the table's
/// slope at 0, κ B C r p / (C − B) for MACCEPA (zero at p = 0).
double stiffness_at_rest(const SpringParams& spring, double s);

}  // namespace vsaopt::model
