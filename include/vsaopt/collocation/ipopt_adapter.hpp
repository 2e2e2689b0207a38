#pragma once
/// @file
/// Solving an `Nlp` with IPOPT. This header does not include IPOPT; its .cpp is the only file
/// that does (DESIGN.md).

#include "vsaopt/collocation/nlp.hpp"

namespace vsaopt::collocation {

/// Runs IPOPT from `start` (its z; with `warm_start`, its multipliers as well).
/// Return codes map to: success → converged; "solved to acceptable level" → converged with a
/// message; infeasible → infeasible; iteration limit → max_iterations; IPOPT's CPU-time limit
/// or the deadline → time_limit (with the iterate reached); anything else → failed. Never
/// throws; calls are serialized (see the .cpp for why), and the wait for the lock counts
/// towards the deadline.
NlpResult solve_with_ipopt(const Nlp& nlp, const NlpPoint& start, const NlpSettings& settings);

}  // namespace vsaopt::collocation
