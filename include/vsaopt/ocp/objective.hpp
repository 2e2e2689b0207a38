#pragma once
/// @file
/// What a motion maximizes (issue 15): the link velocity at t_f (eq. 4, the paper's), the link
/// velocity where the link first reaches a position (hitting), or the distance a ball released
/// from the link at t_f flies (throwing). Each is a function of the state at t_f.

#include <Eigen/Core>
#include <string_view>

#include "vsaopt/model/joint_model.hpp"

namespace vsaopt::ocp {

enum class ObjectiveKind {
  link_velocity,     ///< q̇(t_f), eq. (4)
  link_velocity_at,  ///< s q̇ at the first instant q reaches `position` (s: the way to it)
  throw_distance,    ///< x where a ball released at t_f lands on the floor y = 0
};

/// A ball at `radius` on the link, the joint's axis at `height` above the floor: with q = 0
/// pointing down it sits at (r sin q, h − r cos q) and leaves with r q̇ (cos q, sin q).
struct ThrowGeometry {
  double radius = 0.0;    ///< r [m]
  double height = 0.0;    ///< h [m], > r: the ball never starts below the floor
  double gravity = 9.81;  ///< g [m/s²]
};

struct Objective {
  ObjectiveKind kind = ObjectiveKind::link_velocity;
  double position = 0.0;  ///< the target q [rad] (link_velocity_at)
  ThrowGeometry ball;     ///< (throw_distance)
};

/// The release of a throw: where, how fast and how far.
struct Release {
  double angle = 0.0;     ///< q(t_f) [rad]
  double speed = 0.0;     ///< r q̇(t_f) [m/s], signed
  double distance = 0.0;  ///< x at landing [m]
};

std::string_view to_string(ObjectiveKind kind);
/// "rad/s" or "m".
std::string_view objective_unit(ObjectiveKind kind);

/// The objective's value J(x) of a state x at the end of the motion, and ∂J/∂x into
/// `gradient` (resized to the state dimension) if given. For link_velocity_at, x is the state at
/// the hit: J = s q̇ with s = +1 if the position lies above q(0), −1 below.
double terminal_value(const Objective& objective, const model::JointModel& model,
                      const model::Vector& x, model::Vector* gradient = nullptr);

/// The flight of a ball released in state x (throw_distance).
Release release_of(const ThrowGeometry& ball, const model::JointModel& model,
                   const model::Vector& x);

/// The direction s of travel to a hitting target from the joint's start: +1 or −1.
double approach_sign(const Objective& objective, const model::JointModel& model);

/// Whether the motion ends where the link first reaches a position (hitting), not at t_f.
inline bool ends_at_hit(const Objective& objective) {
  return objective.kind == ObjectiveKind::link_velocity_at;
}

/// How far past the hitting position the link is: a(x) = s (q − position), negative until the
/// hit, zero at it. Its gradient is s e_q.
double hit_margin(const Objective& objective, const model::JointModel& model,
                  const model::ConstVectorRef& x);

/// |position − q(0)| [rad]: how far the link travels to a hit, the scale of the hit margin.
double hit_reach(const Objective& objective, const model::JointModel& model);

/// ∂J/∂x at the end of the motion, with ẋ = `x_dot` there: ∇J for an end at a fixed instant;
/// for a hit, whose instant moves with the state (a(x(t_h)) = 0, so dt_h = −∇aᵀdx / ∇aᵀẋ),
/// ∇J − (∇Jᵀẋ / ∇aᵀẋ) ∇a = s (e_q̇ − (q̈/q̇) e_q). It is both the gradient of J through the hit
/// (∂J/∂τ_j = λᵀ S_j(t_h) for the sensitivities S_j of a switch time) and the costate λ(t_h) of
/// the maximum principle with the terminal constraint a = 0 at a free instant, whose multiplier
/// ν = −q̈/q̇ makes H(t_h) = λᵀẋ = 0 (docs/theory.md §12).
model::Vector end_gradient(const Objective& objective, const model::JointModel& model,
                           const model::Vector& x, const model::Vector& x_dot);

}  // namespace vsaopt::ocp
