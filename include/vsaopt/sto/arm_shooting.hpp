#pragma once
/// @file
/// Direct single shooting for a multi-joint arm (issue 16): each joint's motor command
/// piecewise constant on a uniform grid over [0, t_f], every level a variable within its bounds,
/// SLSQP with exact gradients (forward sensitivities to the levels) and each bound of a joint's
/// motion (deflection limit, range, PD motor velocity limit) as a constraint on its peak per
/// interval. No switching structure is assumed, so it
/// is the arm's second, independent method beside switching-time optimization, and its answer
/// shows where the bang-bang command's switches lie (arm_switching_time.cpp starts from it).

#include <vector>

#include "vsaopt/ocp/arm_evaluate.hpp"
#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/sto/arm_sensitivity.hpp"

namespace vsaopt::sto {

/// Levels on `intervals` equal intervals: levels[k * dof + i] is joint i's command on interval k
/// [rad/s] (interval-major, the order the sensitivities are carried in).
struct ArmGridCommand {
  int intervals = 0;
  std::vector<double> levels;
};

struct ArmShootingEvaluation {
  bool ok = false;
  bool timed_out = false;
  std::string message;
  double objective = 0.0;
  model::Vector gradient;      ///< ∂J/∂level, in the levels' order
  std::vector<ArmPeak> peaks;  ///< per interval, as ArmSwitchingEvaluation's per segment
  double limit_excess = 0.0;   ///< max over peaks of |value| − limit
};

/// The command as a schedule over the arm's inputs (adjustable springs at their presets).
sim::ControlSchedule arm_grid_schedule(const ocp::ArmProblem& problem, const chain::ArmModel& arm,
                                       const ArmGridCommand& command);

/// Simulates the command with the sensitivities S_c = ∂x/∂level_c: on its own interval
/// Ṡ_c = (∂f/∂x) S_c + ∂f/∂u_i, after it Ṡ_c = (∂f/∂x) S_c; ∂J/∂level_c = ∇Jᵀ S_c(t_f). Peaks
/// as in evaluate_arm_switching (the interval ends are fixed, so no own term). Arms with Coulomb
/// friction are refused.
ArmShootingEvaluation evaluate_arm_grid(const ocp::ArmProblem& problem, const chain::ArmModel& arm,
                                        const ArmGridCommand& command,
                                        const sim::SimOptions& options, bool with_gradients = true);

struct ArmShootingOptions {
  int intervals = 40;
  double search_rel_tol = 1e-8;        ///< of the simulations (the problem's own, if looser)
  double f_tolerance = 1e-9;           ///< relative, on the objective
  double constraint_tolerance = 1e-9;  ///< on |value| − limit [rad or rad/s]
  int max_evaluations = 300;
  ocp::RunControl run;
};

struct ArmShootingResult {
  ocp::Status status = ocp::Status::failed;
  std::string message;
  ArmGridCommand command;
  double objective = 0.0;  ///< at the search tolerance [m/s or rad/s]
  double excess = 0.0;     ///< max over the peaks of |value| − limit [rad or rad/s]
  int evaluations = 0;
};

/// Maximizes the objective over the grid's levels from `start` (default: every joint at the
/// middle of its bounds). Status `converged` (SLSQP's stop within the limits), `infeasible`,
/// `time_limit` or `failed`; the best point within the limits it evaluated.
ArmShootingResult solve_arm_shooting(const ocp::ArmProblem& problem,
                                     const ArmShootingOptions& options = {},
                                     const ArmGridCommand* start = nullptr);

/// A bang-bang command (for each joint, its level's sign against the middle of its bounds,
/// with each change of sign a switch at the interval boundary, moved into the interval by the
/// share of an intermediate level) read off a grid command: the shooting answer as a start for
/// switching-time optimization.
ocp::ArmCommand bang_bang_of(const ocp::ArmProblem& problem, const ArmGridCommand& command);

/// The grid command nearest a bang-bang one: each interval's level the command's mean over it.
ArmGridCommand grid_of(const ocp::ArmProblem& problem, const ocp::ArmCommand& command,
                       int intervals);

}  // namespace vsaopt::sto
