#pragma once
/// @file
/// The window of motor velocities in which a joint can be "thrown with striking out once"
/// (Sec. 6.1): fast enough to reach the deflection limit with one back-swing, slow enough that
/// the limit can still be kept.

#include <string>

#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt::sto {

struct VelocityWindow {
  bool ok = false;  ///< a window of positive width was found (else the message says why not)
  std::string message;
  /// Lowest motor velocity at which the best one-back-swing throw reaches |φ| = φ_max [rad/s].
  double v_min = 0.0;
  /// Highest motor velocity at which a one-back-swing throw keeps |φ| ≤ φ_max and still releases
  /// the link faster than the motor (speed gain ≥ 1) [rad/s].
  double v_max = 0.0;
  int solves = 0;
  bool timed_out = false;  ///< the budget ran out (message: how far the bisection got)
};

/// Bisection on the symmetric motor velocity bound between `v_low` and `v_high` [rad/s], to
/// `resolution`, each test an optimal one-switch throw of `problem` (its t_f or t_f range, its
/// deflection limit). Both tests are monotone in v for the joints tried (the optimal deflection
/// grows with v); the result says so if a bracket end already fails. The whole bisection has one
/// budget, the problem's `solver.max_time` (or options.run.deadline, if earlier).
VelocityWindow velocity_window(const ocp::Problem& problem, double v_low, double v_high,
                               double resolution, const StoOptions& options = {});

}  // namespace vsaopt::sto
