#pragma once
/// @file
/// Solving an `Nlp` with IPOPT. This header does not include IPOPT; its .cpp is the only file
/// that does (DESIGN.md).

#include <string>

#include "vsaopt/collocation/nlp.hpp"
#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/ocp/status.hpp"

namespace vsaopt::collocation {

struct IpoptSettings {
  double tolerance = 1e-9;    ///< IPOPT's `tol` (scaled KKT error)
  int max_iterations = 3000;  ///< IPOPT's `max_iter`
  double max_cpu_time_s = 120.0;
  int print_level = 0;      ///< 0 = silent; 5 = IPOPT's usual iteration log on stdout
  bool warm_start = false;  ///< start from the multipliers in `start` too
  /// Checked after every iteration (IPOPT's intermediate callback): past the deadline IPOPT
  /// stops with its current iterate; progress hears of every iteration (q̇ = −F, feasible when
  /// the primal infeasibility is below `tolerance`).
  ocp::RunControl run;
};

struct NlpResult {
  ocp::Status status = ocp::Status::failed;
  std::string message;  ///< IPOPT's return code in words, when it is not plain success
  NlpPoint point;
  double objective = 0.0;
  int iterations = 0;
};

/// Runs IPOPT from `start` (its z; with `warm_start`, its multipliers as well).
/// Return codes map to: success → converged; "solved to acceptable level" → converged with a
/// message; infeasible → infeasible; iteration limit → max_iterations; IPOPT's CPU-time limit
/// or the deadline → time_limit (with the iterate reached); anything else → failed. Never
/// throws; calls are serialized (see the .cpp for why), and the wait for the lock counts
/// towards the deadline.
NlpResult solve_with_ipopt(const Nlp& nlp, const NlpPoint& start, const IpoptSettings& settings);

}  // namespace vsaopt::collocation
