#include "vsaopt/ocp/objective.hpp"

#include <cmath>

namespace vsaopt::ocp {
namespace {

/// The landing distance X(q, q̇) and its partial derivatives. With p = (r sin q, h − r cos q),
/// v = r q̇ (cos q, sin q), the flight time is T = (v_y + D)/g, D = √(v_y² + 2 g p_y), and
/// X = p_x + v_x T.
struct Flight {
  double distance = 0.0, d_q = 0.0, d_q_dot = 0.0;
};

Flight flight(const ThrowGeometry& b, double q, double q_dot) {
  const double r = b.radius, g = b.gravity, s = std::sin(q), c = std::cos(q);
  const double px = r * s, py = b.height - r * c;
  const double vx = r * q_dot * c, vy = r * q_dot * s;
  const double D = std::sqrt(vy * vy + 2.0 * g * py);
  const double T = (vy + D) / g;
  Flight f;
  f.distance = px + vx * T;
  // d/dq and d/dq̇ of (p_x, p_y, v_x, v_y), then the chain through T.
  const double dpx[2] = {r * c, 0.0}, dpy[2] = {r * s, 0.0};
  const double dvx[2] = {-r * q_dot * s, r * c}, dvy[2] = {r * q_dot * c, r * s};
  double d[2];
  for (int i = 0; i < 2; ++i) {
    const double dT = (dvy[i] + (vy * dvy[i] + g * dpy[i]) / D) / g;
    d[i] = dpx[i] + dvx[i] * T + vx * dT;
  }
  f.d_q = d[0];
  f.d_q_dot = d[1];
  return f;
}

}  // namespace

std::string_view to_string(ObjectiveKind kind) {
  switch (kind) {
    case ObjectiveKind::link_velocity:
      return "link_velocity";
    case ObjectiveKind::link_velocity_at:
      return "link_velocity_at";
    case ObjectiveKind::throw_distance:
      return "throw_distance";
  }
  return "?";
}

std::string_view objective_unit(ObjectiveKind kind) {
  return kind == ObjectiveKind::throw_distance ? "m" : "rad/s";
}

double approach_sign(const Objective& objective, const model::JointModel& model) {
  return objective.position >= model.initial_state()[model.q_index()] ? 1.0 : -1.0;
}

double hit_margin(const Objective& objective, const model::JointModel& model,
                  const model::ConstVectorRef& x) {
  return approach_sign(objective, model) * (x[model.q_index()] - objective.position);
}

double hit_reach(const Objective& objective, const model::JointModel& model) {
  return std::abs(objective.position - model.initial_state()[model.q_index()]);
}

model::Vector end_gradient(const Objective& objective, const model::JointModel& model,
                           const model::Vector& x, const model::Vector& x_dot) {
  model::Vector g;
  terminal_value(objective, model, x, &g);
  if (!ends_at_hit(objective)) return g;
  // ∇J = s e_q̇, ∇a = s e_q: ∇Jᵀẋ / ∇aᵀẋ = q̈ / q̇ (the hit is a crossing, q̇ ≠ 0 toward it).
  const int iq = model.q_index(), iv = model.q_dot_index();
  g[iq] = -approach_sign(objective, model) * x_dot[iv] / x_dot[iq];
  return g;
}

double terminal_value(const Objective& objective, const model::JointModel& model,
                      const model::Vector& x, model::Vector* gradient) {
  const int iq = model.q_index(), iv = model.q_dot_index();
  if (gradient) gradient->setZero(model.state_dim());
  switch (objective.kind) {
    case ObjectiveKind::link_velocity:
      if (gradient) (*gradient)[iv] = 1.0;
      return x[iv];
    case ObjectiveKind::link_velocity_at: {
      const double s = approach_sign(objective, model);
      if (gradient) (*gradient)[iv] = s;
      return s * x[iv];
    }
    case ObjectiveKind::throw_distance: {
      const Flight f = flight(objective.ball, x[iq], x[iv]);
      if (gradient) {
        (*gradient)[iq] = f.d_q;
        (*gradient)[iv] = f.d_q_dot;
      }
      return f.distance;
    }
  }
  return 0.0;
}

Release release_of(const ThrowGeometry& ball, const model::JointModel& model,
                   const model::Vector& x) {
  const double q = x[model.q_index()], q_dot = x[model.q_dot_index()];
  return {q, ball.radius * q_dot, flight(ball, q, q_dot).distance};
}

}  // namespace vsaopt::ocp
