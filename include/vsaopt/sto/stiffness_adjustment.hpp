#pragma once
/// @file
/// Sec. 6.2 and Appendix A: a throw with the stiffness law (47) switched on at the instant of
/// maximal deflection, compared with the same throw at constant stiffness, and the adjoint check
/// that the law satisfies the maximum principle (λ* ≥ 0 on [t_b, t_f]).

#include <string>
#include <vector>

#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/sim/control_schedule.hpp"
#include "vsaopt/sim/trajectory.hpp"

namespace vsaopt::sto {

struct AdjustmentResult {
  bool ok = false;
  std::string message;
  double t_b = 0.0;             ///< instant of maximal deflection: the law starts here [s]
  double q_dot_constant = 0.0;  ///< q̇(t_f) at constant stiffness [rad/s]
  /// With the law the spring keeps pushing longer, so the link is fastest later or earlier than
  /// at constant stiffness: the adjusted throw is released at its own best instant, where the
  /// deflection returns to 0 (q̈ = τ_J/M = 0), and compared there.
  double t_release = 0.0;       ///< release of the adjusted throw [s]
  double q_dot_adjusted = 0.0;  ///< q̇(t_release) with the law from t_b [rad/s]
  sim::Trajectory constant;     ///< base joint at the preset stiffness on [0, t_f]
  sim::Trajectory adjusted;     ///< base joint states on [0, t_release], u = [θ̇_d, σ]
  /// Appendix A on the samples of `adjusted` with t ≥ t_b: costates of the base joint
  /// (σ an input) integrated backwards from λ(t_release) = e_q̇ with the model's own Jacobian,
  /// λ* = λ_q̇/M − λ_θ̇/B (eq. 45) and ∂H/∂σ = λᵀ ∂f/∂σ.
  std::vector<double> check_t, lambda_star, dh_dsigma;
  model::Matrix check_costates;  ///< row k = λ(check_t[k])ᵀ
  bool lambda_star_nonnegative = false;
  double lambda_star_min = 0.0;
};

/// `problem` must be the QA-joint with an adjustable σ (its range gives σ_min, σ_max of (47));
/// the command is the bang-bang with `switch_times` starting on `first`, and the constant
/// stiffness is the spring's preset. `time_constant` > 0 makes the stiffness actuator a
/// first-order lag. `samples` is the output grid.
AdjustmentResult stiffness_adjustment(const ocp::Problem& problem,
                                      const std::vector<double>& switch_times, sim::Level first,
                                      double time_constant = 0.0, int samples = 2001);

}  // namespace vsaopt::sto
