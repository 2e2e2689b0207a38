#pragma once
/// @file
/// Solving an `Nlp` with IPOPT. This header does not include IPOPT; its .cpp is the only file
/// that does (DESIGN.md).

#include <string>

#include "vsaopt/collocation/nlp.hpp"
#include "vsaopt/ocp/status.hpp"

namespace vsaopt::collocation {

struct IpoptSettings {
  double tolerance = 1e-9;    ///< IPOPT's `tol` (scaled KKT error)
  int max_iterations = 3000;  ///< IPOPT's `max_iter`
  double max_cpu_time_s = 120.0;
  int print_level = 0;      ///< 0 = silent; 5 = IPOPT's usual iteration log on stdout
  bool warm_start = false;  ///< start from the multipliers in `start` too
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
/// message; infeasible → infeasible; iteration or time limit → max_iterations; anything else
/// → failed. Never throws; calls are serialized (see the .cpp for why).
NlpResult solve_with_ipopt(const Nlp& nlp, const NlpPoint& start, const IpoptSettings& settings);

}  // namespace vsaopt::collocation
