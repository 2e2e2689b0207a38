#pragma once
/// \file
/// A multi-joint arm's problem (issue 16): the arm, each joint's command bounds, the horizon and
/// what the throw maximizes. What a `robot:` problem file holds (docs/file-format.md, "Arms").

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "vsaopt/chain/arm_model.hpp"
#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt::ocp {

enum class ArmObjectiveKind {
  tip_speed,       ///< the speed of a point of the tip link at t_f (along a direction, or |v|)
  joint_velocity,  ///< q̇_i(t_f) of one joint
};

struct ArmObjective {
  ArmObjectiveKind kind = ArmObjectiveKind::tip_speed;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< in the tip link's frame [m]
  std::optional<Eigen::Vector3d> direction;         ///< unit, in the base frame; none: |v|
  int joint = 0;                                    ///< for joint_velocity: its index
};

/// `solver:` of an arm file: how `vsaopt solve` searches (sto::ArmStoOptions).
struct ArmSolver {
  /// auto (collocation, then switching-time optimization from its reading; solve/arm_solve.hpp),
  /// switching_time or collocation.
  SolverMethod method = SolverMethod::automatic;
  /// Switches per joint; empty: the global phase's counts (one per joint, more while it pays).
  std::vector<int> switches;
  int shooting_intervals = 40;  ///< direct shooting's grid (0: no shooting)
  /// The wall-clock budget of one solve [s]: longer than a single joint's 60 s, since the
  /// two-link example's auto solve uses ~4.6 min of it here (docs/performance.md).
  double max_time = kDefaultMaxTime;
#if defined(__SANITIZE_ADDRESS__)
  static constexpr double kDefaultMaxTime = 20 * 300.0;
#else
  static constexpr double kDefaultMaxTime = 300.0;
#endif
};

struct ArmProblem {
  std::string name;
  std::string source;
  chain::ArmParams arm;
  std::vector<model::Range> motor_velocity;  ///< per joint: bounds on θ̇_d,i [rad/s]
  double final_time = 0.0;                   ///< [s]; with a range, its upper end
  std::optional<model::Range> final_time_range;
  ArmObjective objective;
  sim::SimOptions simulation;
  ArmSolver solver;

  chain::ArmModel model() const { return chain::ArmModel(arm); }
};

}  // namespace vsaopt::ocp
