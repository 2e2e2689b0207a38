#pragma once
/// \file
/// Simulating a command of a multi-joint arm and summarizing it (issue 16): the arm's
/// counterpart of ocp::evaluate, so that every method's arm answers will be reported alike.

#include <limits>
#include <string>
#include <vector>

#include "vsaopt/ocp/arm_problem.hpp"
#include "vsaopt/ocp/status.hpp"
#include "vsaopt/sim/control_schedule.hpp"
#include "vsaopt/sim/trajectory.hpp"

namespace vsaopt::ocp {

/// A bang-bang command per joint: its switch times (ascending, inside (0, t_f)) and its first
/// level; every adjustable spring held at its preset.
struct ArmCommand {
  std::vector<std::vector<double>> switch_times;  ///< per joint [s]
  std::vector<sim::Level> first;                  ///< per joint
};

/// The command as one schedule over the arm's inputs, its breakpoints the union of the joints'.
/// Throws std::invalid_argument for switch times outside (0, t_f) or not increasing.
sim::ControlSchedule arm_bang_bang(const ArmProblem& problem, const chain::ArmModel& arm,
                                   const ArmCommand& command, double t_f);

/// The objective's unit: "m/s" for a tip speed, "rad/s" for a joint velocity.
const char* arm_objective_unit(const ArmObjective& objective);

/// The objective at the state x [m/s for a tip speed, rad/s for a joint velocity].
double arm_objective(const ArmProblem& problem, const chain::ArmModel& arm, const model::Vector& x);

/// ∇J(x) of arm_objective: e_q̇ for a joint velocity; for a tip speed along d,
/// dᵀ ∂v/∂q on the q entries and dᵀ J(q) on the q̇ entries (d = v/|v| for the norm).
model::Vector arm_objective_gradient(const ArmProblem& problem, const chain::ArmModel& arm,
                                     const model::Vector& x);

struct ArmSolution {
  Status status = Status::failed;
  std::string message;
  double objective = 0.0;
  double final_time = 0.0;
  ArmCommand command;
  std::vector<double> max_abs_deflection;  ///< per joint, exact (its φ̇ watched) [rad]
  std::vector<double> deflection_excess;  ///< per joint, max |φ| − φ_max (−∞ without) [rad]
  /// Per joint, how far q leaves its range (`link.range`; its extremes located at q̇ = 0); −∞
  /// without a range [rad].
  std::vector<double> range_excess;
  /// Per joint, max |θ̇| − its PD motor's velocity limit (extremes located at θ̈ = 0); −∞ without
  /// one (a velocity source's command is bounded by the loader instead) [rad/s].
  std::vector<double> motor_velocity_excess;
  Eigen::Vector3d tip_position = Eigen::Vector3d::Zero();  ///< of the objective's point at t_f [m]
  Eigen::Vector3d tip_velocity = Eigen::Vector3d::Zero();  ///< [m/s]
  sim::Trajectory trajectory;
  double solve_time_s = 0.0;
  std::string method = "simulate";  ///< or "switching_time", "collocation"
  int evaluations = 0;              ///< simulations of the arm in all
  int iterations = 0;               ///< NLP iterations (collocation)
  /// Collocation: the value of its command simulated by the accurate integrator (NaN where not
  /// simulated); `objective` is the NLP's.
  double objective_simulated = std::numeric_limits<double>::quiet_NaN();
  /// ‖∇J − Σ μ_i ∇c_i‖∞ at the answer, over the constraints active there [units of J per s];
  /// NaN where no search ran.
  double kkt_residual = std::numeric_limits<double>::quiet_NaN();
  /// The value direct shooting reached (sto/arm_shooting.hpp), an independent lower bound on
  /// the optimum where it kept the limits; NaN where it did not run.
  double shooting_objective = std::numeric_limits<double>::quiet_NaN();

  /// The largest of deflection_excess, or 0 where every joint keeps its limit (or none was
  /// simulated) [rad]: the answer keeps the limits to a tolerance t ≥ 0 iff this is ≤ t.
  double largest_deflection_excess() const;
  /// The same of range_excess [rad].
  double largest_range_excess() const;
  /// How far the simulated motion leaves the joints' bounds, each excess in units of its
  /// tolerance — `deflection_tolerance` [rad] for the deflection limits, ocp::kRangeTolerance for
  /// the joint ranges, ocp::kMotorVelocityTolerance times the limit for the motor velocities —
  /// and the largest of them: ≤ 1 keeps every bound; 0 where nothing was simulated. One number,
  /// so that two answers can be ranked by how far out they are.
  double limit_violation(const chain::ArmModel& arm, double deflection_tolerance) const;
};

/// Simulates `control` from the arm's start (the problem's simulation options) and summarizes
/// it: status converged, or failed with the simulator's message; a deflection limit, joint
/// range or motor velocity limit exceeded (beyond ocp::kDeflectionTolerance, kRangeTolerance,
/// kMotorVelocityTolerance) is said in the message, as for one joint.
ArmSolution evaluate_arm(const ArmProblem& problem, const chain::ArmModel& arm,
                         const sim::ControlSchedule& control);

}  // namespace vsaopt::ocp
