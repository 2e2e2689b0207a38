#pragma once
/// @file
/// The joint's time scale: how many natural periods a horizon spans. An optimal throw switches
/// about twice per period (eq. 10), so a horizon of millions of periods is a slip (1e6 for 1e-1)
/// that no method can resolve, and is refused before any solve (issue 20).

#include "vsaopt/model/joint_params.hpp"

namespace vsaopt::model {

/// Horizons beyond this many natural periods are bad input (docs/reliability.md, "Budgets"):
/// ~2e4 switches, and ~5e5 integrator steps per simulation of the QA-joint — past the default
/// 2e5 steps per segment, so no simulation of such a horizon would finish anyway.
inline constexpr double kMaxNaturalPeriods = 1e4;

/// ω = √(K(0, s)/M) at the joint's stiffest admissible setting: the preset and both ends of the
/// adjustable range (K at rest is monotone in s for both springs) [rad/s].
double stiffest_natural_frequency(const JointParams& joint);

/// t_f ω / (2π) with ω from stiffest_natural_frequency.
double natural_periods(const JointParams& joint, double t_f);

}  // namespace vsaopt::model
