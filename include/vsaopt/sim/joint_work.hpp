#pragma once
/// @file
/// The work integrals of a joint, as a quadrature for the adaptive simulator.

#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt::sim {

/// Integrates [W_in, W_diss, W_s] = ∫ [P_in, P_diss, P_s] dt (JointModel::power) along a
/// simulation, so that E(t) − E(0) = W_in − W_diss + W_s can be checked (docs/theory.md, §3).
/// `model` must outlive the returned quadrature.
Quadrature joint_work_quadrature(const model::JointModel& model);

}  // namespace vsaopt::sim
