#pragma once
/// @file
/// The outcome of a solve, as every solver and the CLI report it.

#include <optional>
#include <string_view>

namespace vsaopt::ocp {

enum class Status {
  optimal,    ///< proven optimal (necessary and sufficient conditions hold)
  converged,  ///< a local method met its tolerances (or a simulation completed)
  /// A local method met its tolerances, but the optimality certificate found the necessary
  /// conditions violated (Solution::optimality says where), or the answer's re-simulation ends
  /// a hit earlier than the search did: a better command exists.
  suboptimal,
  max_iterations,  ///< stopped by an iteration limit
  /// Stopped by the wall-clock budget (`solver.max_time`) with the best point found so far,
  /// which may not keep the limit (the message says which).
  time_limit,
  infeasible,  ///< no admissible solution was found (e.g. a violated deflection limit)
  singular,    ///< a singular arc: the switching function vanishes on an interval
  failed,      ///< numerical failure; the message says why
};

std::string_view to_string(Status status);
/// True for the statuses that carry a usable answer: optimal, converged, suboptimal.
bool answered(Status status);
std::optional<Status> status_from_string(std::string_view text);

}  // namespace vsaopt::ocp
