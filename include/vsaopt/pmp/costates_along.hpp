#pragma once
/// @file
/// Costates integrated backwards along a stored trajectory of any model.

#include "vsaopt/model/dynamics.hpp"
#include "vsaopt/sim/trajectory.hpp"

namespace vsaopt::pmp {

/// λ̇ = −(∂f/∂x)ᵀ λ (eq. 8) backwards over the samples first … last of `trajectory`, from
/// λ(t_last) = `terminal`, with the model's own Jacobian: second-order Magnus steps
/// λ_k = exp(A_{k+½}ᵀ h_k) λ_{k+1}, A at the mean of the neighbouring samples. Exact for
/// piecewise-constant A; stable for the stiff PD-motor modes, where an explicit Runge–Kutta
/// scheme would need steps far below the sampling. Row k of the result is λ(t_{first+k})ᵀ.
model::Matrix costates_along(const model::Dynamics& model, const sim::Trajectory& trajectory,
                             int first, int last, const model::Vector& terminal);

}  // namespace vsaopt::pmp
