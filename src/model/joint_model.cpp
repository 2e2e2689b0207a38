#include "vsaopt/model/joint_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "vsaopt/model/spring.hpp"

namespace vsaopt::model {
namespace {

StateLayout layout_for(MotorKind kind) {
  switch (kind) {
    case MotorKind::velocity_source:
      return StateLayout({"theta", "q", "q_dot"});
    case MotorKind::pt1:
      return StateLayout({"theta", "theta_dot", "q", "q_dot"});
    case MotorKind::pt2:
    case MotorKind::pt2_jtf:
      return StateLayout({"theta_d", "theta", "theta_dot", "q", "q_dot"});
  }
  throw std::invalid_argument("unknown motor model");
}

bool positive_finite(double v) { return std::isfinite(v) && v > 0.0; }

void validate(const JointParams& p) {
  if (!positive_finite(p.link_inertia)) throw std::invalid_argument("link inertia must be > 0");
  if (p.motor.kind != MotorKind::velocity_source) {
    if (!positive_finite(p.motor.inertia)) throw std::invalid_argument("motor inertia must be > 0");
    if (!positive_finite(p.motor.kp)) throw std::invalid_argument("motor kp must be > 0");
    const bool needs_kd = p.motor.kind != MotorKind::pt1;
    if (needs_kd && !positive_finite(p.motor.kd))
      throw std::invalid_argument("motor kd must be > 0");
  }
  if (p.motor.torque_limit && !positive_finite(*p.motor.torque_limit))
    throw std::invalid_argument("motor torque limit must be > 0");
  const SpringParams& s = p.spring;
  if (s.kind == SpringKind::table && !s.table)
    throw std::invalid_argument("table spring needs its table");
  if (s.kind == SpringKind::table && s.adjustable.has_value() != s.table->adjustable())
    throw std::invalid_argument(
        "a table spring is adjustable exactly when it has one curve per setting");
  if (s.kind == SpringKind::table && s.adjustable &&
      !(s.adjustable->min >= s.table->settings().front() &&
        s.adjustable->max <= s.table->settings().back()))
    throw std::invalid_argument("the adjustable range must lie within the table's settings");
  if (s.kind == SpringKind::maccepa) {
    const MaccepaParams& m = s.maccepa;
    if (!(positive_finite(m.spring_constant) && positive_finite(m.lever) &&
          positive_finite(m.pin_distance) && positive_finite(m.drum_radius)))
      throw std::invalid_argument(
          "MACCEPA needs spring_constant, lever, pin_distance, drum_radius > 0");
    if (!(m.pin_distance > m.lever))
      throw std::invalid_argument("MACCEPA needs pin_distance > lever");
    if (!std::isfinite(s.pretension))
      throw std::invalid_argument("MACCEPA pretension must be finite");
  }
  if (p.link.range && !(p.link.range->min < p.link.range->max))
    throw std::invalid_argument("joint range must have min < max");
  if (p.motor.velocity_limit && !positive_finite(*p.motor.velocity_limit))
    throw std::invalid_argument("motor velocity limit must be > 0");
  if (!(std::isfinite(p.link.gravity_torque) && p.link.gravity_torque >= 0.0 &&
        std::isfinite(p.link.damping) && p.link.damping >= 0.0))
    throw std::invalid_argument("link gravity torque and damping must be finite and >= 0");
  if (s.kind == SpringKind::qa_exponential && !(positive_finite(s.a) && positive_finite(s.c)))
    throw std::invalid_argument("QA spring needs a > 0 and c > 0");
  if (s.kind == SpringKind::linear && !positive_finite(s.stiffness))
    throw std::invalid_argument("linear spring stiffness must be > 0");
  if (s.kind == SpringKind::qa_exponential && !std::isfinite(s.sigma))
    throw std::invalid_argument("QA spring sigma must be finite");
  if (s.adjustable && !(s.adjustable->min < s.adjustable->max))
    throw std::invalid_argument("adjustable stiffness range must have min < max");
  if (!(std::isfinite(s.friction.viscous) && s.friction.viscous >= 0.0 &&
        std::isfinite(s.friction.coulomb) && s.friction.coulomb >= 0.0))
    throw std::invalid_argument("friction coefficients must be finite and >= 0");
}

int sign(double v) { return (v > 0.0) - (v < 0.0); }

}  // namespace

JointModel::JointModel(JointParams params)
    : params_(std::move(params)), layout_(layout_for(params_.motor.kind)) {
  validate(params_);
  if (const auto& t = params_.spring.table;
      params_.spring.kind == SpringKind::table && !t->extrapolate())
    params_.deflection_limit.cap = std::min(-t->first(), t->last());
  i_theta_d_ = layout_.find("theta_d");
  i_theta_ = layout_.index("theta");
  i_theta_dot_ = layout_.find("theta_dot");
  i_q_ = layout_.index("q");
  i_q_dot_ = layout_.index("q_dot");
  if (pd_motor() && params_.motor.torque_limit) {
    events_.push_back(EventKind::torque_upper);
    events_.push_back(EventKind::torque_lower);
  }
  if (params_.spring.friction.coulomb != 0.0) events_.push_back(EventKind::friction);
  spring_scale_ = spring_scale(params_.spring, params_.spring.preset());
  if (!std::isfinite(params_.initial_position))
    throw std::invalid_argument("initial position must be finite");
  if (const auto& r = params_.link.range;
      r && !(params_.initial_position > r->min && params_.initial_position < r->max))
    throw std::invalid_argument("the initial position must lie inside the joint range");
  initial_state_ = rest_state(params_.initial_position, params_.spring.preset());
}

SpringTorque JointModel::spring_at(const ConstVectorRef& x, const ConstVectorRef& u) const {
  const double s = stiffness_variable(u);
  const double scale = params_.spring.adjustable ? spring_scale(params_.spring, s) : spring_scale_;
  return spring_torque(params_.spring, deflection(x), s, scale);
}

bool JointModel::is_linear() const {
  return params_.spring.kind == SpringKind::linear && !params_.spring.adjustable &&
         params_.link.gravity_torque == 0.0 && !(pd_motor() && params_.motor.torque_limit) &&
         params_.spring.friction.coulomb == 0.0;
}

bool JointModel::is_linear_per_mode() const {
  // The clip saturates the PD torque to ±τ_max (38) and friction adds ±τ_c: constants per branch.
  return params_.spring.kind == SpringKind::linear && !params_.spring.adjustable &&
         params_.link.gravity_torque == 0.0;
}

double JointModel::deflection_rate(const ConstVectorRef& x, const ConstVectorRef& u) const {
  const double theta_dot = pd_motor() ? x[i_theta_dot_] : u[0];
  return theta_dot - x[i_q_dot_];
}

double JointModel::joint_torque(const ConstVectorRef& x, const ConstVectorRef& u,
                                const Mode& mode) const {
  return joint_torque_with(spring_at(x, u).tau, x, u, mode);
}

double JointModel::joint_torque_with(double spring_tau, const ConstVectorRef& x,
                                     const ConstVectorRef& u, const Mode& mode) const {
  const FrictionParams& fr = params_.spring.friction;
  return spring_tau + fr.viscous * deflection_rate(x, u) + fr.coulomb * mode.branch[1];
}

double JointModel::desired_motor_torque(const ConstVectorRef& x, const ConstVectorRef& u) const {
  const MotorParams& m = params_.motor;
  switch (m.kind) {
    case MotorKind::velocity_source:
      return 0.0;
    case MotorKind::pt1:
      return m.kp * (u[0] - x[i_theta_dot_]);
    case MotorKind::pt2:
    case MotorKind::pt2_jtf:
      return m.kd * (u[0] - x[i_theta_dot_]) + m.kp * (x[i_theta_d_] - x[i_theta_]);
  }
  return 0.0;
}

double JointModel::clip(double tau_d, const Mode& mode) const {
  if (!params_.motor.torque_limit) return tau_d;
  return mode.branch[0] == 0 ? tau_d : mode.branch[0] * *params_.motor.torque_limit;
}

double JointModel::motor_torque(const ConstVectorRef& x, const ConstVectorRef& u,
                                const Mode& mode) const {
  return clip(desired_motor_torque(x, u), mode);
}

void JointModel::f(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                   VectorRef xdot) const {
  f_with(spring_at(x, u), x, u, mode, xdot);
}

void JointModel::jacobians(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                           MatrixRef fx, MatrixRef fu) const {
  jacobians_with(spring_at(x, u), gravity_stiffness(x), mode, fx, fu);
}

void JointModel::f_and_jacobians(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                                 VectorRef xdot, MatrixRef fx, MatrixRef fu) const {
  const SpringTorque sp = spring_at(x, u);
  f_with(sp, x, u, mode, xdot);
  jacobians_with(sp, gravity_stiffness(x), mode, fx, fu);
}

void JointModel::f_with(const SpringTorque& sp, const ConstVectorRef& x, const ConstVectorRef& u,
                        const Mode& mode, VectorRef xdot) const {
  const double M = params_.link_inertia;
  const double tau_j = joint_torque_with(sp.tau, x, u, mode);
  xdot[i_q_] = x[i_q_dot_];
  xdot[i_q_dot_] = (tau_j - link_load_torque(x)) / M;
  if (!pd_motor()) {
    xdot[i_theta_] = u[0];
    return;
  }
  const double B = params_.motor.inertia;
  if (i_theta_d_ >= 0) xdot[i_theta_d_] = u[0];
  xdot[i_theta_] = x[i_theta_dot_];
  const double feedback = params_.motor.kind == MotorKind::pt2_jtf ? tau_j : 0.0;
  xdot[i_theta_dot_] = (motor_torque(x, u, mode) - feedback) / B;
}

void JointModel::f_and_state_derivatives(const ConstVectorRef& x, const ConstVectorRef& u,
                                         const Mode& mode, const ConstMatrixRef& directions,
                                         VectorRef xdot, MatrixRef rates) const {
  const SpringTorque sp = spring_at(x, u);
  f_with(sp, x, u, mode, xdot);
  for (Eigen::Index j = 0; j < directions.cols(); ++j)
    derivative_with(sp, gravity_stiffness(x), mode, directions.col(j), Vector(), rates.col(j));
}

void JointModel::jacobians_with(const SpringTorque& sp, double k_gravity, const Mode& mode,
                                MatrixRef fx, MatrixRef fu) const {
  const Eigen::Index n = state_dim(), m = input_dim();
  Vector dx = Vector::Zero(n), du = Vector::Zero(m);
  for (Eigen::Index j = 0; j < n; ++j) {
    dx[j] = 1.0;
    derivative_with(sp, k_gravity, mode, dx, du, fx.col(j));
    dx[j] = 0.0;
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    du[j] = 1.0;
    derivative_with(sp, k_gravity, mode, dx, du, fu.col(j));
    du[j] = 0.0;
  }
}

void JointModel::derivative_with(const SpringTorque& sp, double k_gravity, const Mode& mode,
                                 const ConstVectorRef& dx, const ConstVectorRef& du,
                                 VectorRef out) const {
  const MotorParams& m = params_.motor;
  const double du0 = du.size() > 0 ? du[0] : 0.0;
  // d τ_J: the spring through φ = θ − q (and s), viscous friction through φ̇ = θ̇ − q̇.
  const double d_phi_dot = (pd_motor() ? dx[i_theta_dot_] : du0) - dx[i_q_dot_];
  double d_tau = sp.d_phi * (dx[i_theta_] - dx[i_q_]) + params_.spring.friction.viscous * d_phi_dot;
  if (params_.spring.adjustable && du.size() > 1) d_tau += sp.d_s * du[1];
  out[i_q_] = dx[i_q_dot_];
  const LinkLoad& load = params_.link;
  const double d_load = k_gravity * dx[i_q_] + load.damping * dx[i_q_dot_];
  out[i_q_dot_] = (d_tau - d_load) / params_.link_inertia;
  if (!pd_motor()) {
    out[i_theta_] = du0;
    return;
  }
  const double B = m.inertia;
  if (i_theta_d_ >= 0) out[i_theta_d_] = du0;
  out[i_theta_] = dx[i_theta_dot_];
  double d_motor = 0.0;  // the clip (38) is constant while saturated
  if (!m.torque_limit || mode.branch[0] == 0)
    d_motor = m.kind == MotorKind::pt1
                  ? m.kp * (du0 - dx[i_theta_dot_])
                  : m.kd * (du0 - dx[i_theta_dot_]) + m.kp * (dx[i_theta_d_] - dx[i_theta_]);
  const double d_feedback = m.kind == MotorKind::pt2_jtf ? d_tau : 0.0;
  out[i_theta_dot_] = (d_motor - d_feedback) / B;
}

void JointModel::events(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& /*mode*/,
                        VectorRef g) const {
  for (std::size_t i = 0; i < events_.size(); ++i) {
    switch (events_[i]) {
      case EventKind::torque_upper:
        g[static_cast<Eigen::Index>(i)] = desired_motor_torque(x, u) - *params_.motor.torque_limit;
        break;
      case EventKind::torque_lower:
        g[static_cast<Eigen::Index>(i)] = desired_motor_torque(x, u) + *params_.motor.torque_limit;
        break;
      case EventKind::friction:
        g[static_cast<Eigen::Index>(i)] = deflection_rate(x, u);
        break;
    }
  }
}

void JointModel::event_jacobians(const ConstVectorRef& /*x*/, const ConstVectorRef& /*u*/,
                                 const Mode& /*mode*/, MatrixRef gx, MatrixRef gu) const {
  gx.setZero();
  gu.setZero();
  const MotorParams& m = params_.motor;
  for (std::size_t k = 0; k < events_.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    if (events_[k] == EventKind::friction) {  // g = φ̇ = θ̇ − q̇
      if (pd_motor())
        gx(i, i_theta_dot_) = 1.0;
      else
        gu(i, 0) = 1.0;
      gx(i, i_q_dot_) = -1.0;
      continue;
    }
    // Both torque events are τ_m,d ∓ limit.
    if (m.kind == MotorKind::pt1) {
      gx(i, i_theta_dot_) = -m.kp;
      gu(i, 0) = m.kp;
    } else {
      gx(i, i_theta_dot_) = -m.kd;
      gx(i, i_theta_d_) = m.kp;
      gx(i, i_theta_) = -m.kp;
      gu(i, 0) = m.kd;
    }
  }
}

int JointModel::event_sign(int i, const Mode& mode) const {
  switch (events_.at(static_cast<std::size_t>(i))) {
    case EventKind::torque_upper:  // τ_m,d − limit ≥ 0 exactly when saturated at +limit
      return mode.branch[0] == 1 ? 1 : -1;
    case EventKind::torque_lower:
      return mode.branch[0] == -1 ? -1 : 1;
    case EventKind::friction:
      return mode.branch[1];
  }
  return 0;
}

Mode JointModel::mode_at(const ConstVectorRef& x, const ConstVectorRef& u) const {
  Mode mode;
  if (pd_motor() && params_.motor.torque_limit) {
    const double tau_d = desired_motor_torque(x, u);
    const double limit = *params_.motor.torque_limit;
    mode.branch[0] = tau_d >= limit ? 1 : (tau_d <= -limit ? -1 : 0);  // eq. (38)
  }
  if (params_.spring.friction.coulomb != 0.0) {
    const double rate = deflection_rate(x, u);
    if (rate != 0.0) {
      mode.branch[1] = static_cast<std::int8_t>(sign(rate));
    } else {
      // At rest the deflection moves the way the Coulomb-free acceleration points.
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 5, 1> xdot(state_dim());
      f(x, u, mode, xdot);
      const double accel = pd_motor() ? xdot[i_theta_dot_] - xdot[i_q_dot_] : -xdot[i_q_dot_];
      mode.branch[1] = static_cast<std::int8_t>(sign(accel));
    }
  }
  return mode;
}

void JointModel::on_event(int i, int direction, Mode& mode) const {
  switch (events_.at(static_cast<std::size_t>(i))) {
    case EventKind::torque_upper:
      mode.branch[0] = direction > 0 ? 1 : 0;
      break;
    case EventKind::torque_lower:
      mode.branch[0] = direction < 0 ? -1 : 0;
      break;
    case EventKind::friction:
      mode.branch[1] = static_cast<std::int8_t>(direction > 0 ? 1 : -1);
      break;
  }
}

JointEnergy JointModel::energy(const ConstVectorRef& x, double s) const {
  JointEnergy e;
  e.link_kinetic = 0.5 * params_.link_inertia * x[i_q_dot_] * x[i_q_dot_];
  if (pd_motor()) e.motor_kinetic = 0.5 * params_.motor.inertia * x[i_theta_dot_] * x[i_theta_dot_];
  e.potential = spring_potential(params_.spring, deflection(x), s);
  const double half = std::sin(0.5 * x[i_q_]);
  e.gravity = 2.0 * params_.link.gravity_torque * half * half;  // m g l (1 − cos q)
  return e;
}

JointPower JointModel::power(const ConstVectorRef& x, const ConstVectorRef& u,
                             const ConstVectorRef& u_rate, const Mode& mode) const {
  const FrictionParams& fr = params_.spring.friction;
  const double phi_dot = deflection_rate(x, u);
  const double tau_j = joint_torque(x, u, mode);
  JointPower p;
  p.dissipated = (fr.viscous * phi_dot + fr.coulomb * mode.branch[1]) * phi_dot +
                 params_.link.damping * x[i_q_dot_] * x[i_q_dot_];
  if (!pd_motor()) {
    p.input = tau_j * u[0];  // the source moves the spring's motor end at θ̇ = u
  } else {
    const double theta_dot = x[i_theta_dot_];
    p.input = motor_torque(x, u, mode) * theta_dot;
    // Cases B and C neglect the spring's reaction on the motor: the position controller then
    // supplies τ_J θ̇ as well, or energy would not balance.
    if (params_.motor.kind != MotorKind::pt2_jtf) p.input += tau_j * theta_dot;
  }
  if (params_.spring.adjustable) {
    const double s = u[1];
    const double phi = deflection(x);
    p.stiffness = spring_potential_rate(params_.spring, phi, s) * u_rate[1];
  }
  return p;
}

double JointModel::range_excess(const ConstVectorRef& x) const {
  const auto& r = params_.link.range;
  if (!r) return -std::numeric_limits<double>::infinity();
  return std::max(x[i_q_] - r->max, r->min - x[i_q_]);
}

double JointModel::motor_velocity_excess(const ConstVectorRef& x) const {
  if (!bounds_motor_velocity()) return -std::numeric_limits<double>::infinity();
  return std::abs(x[i_theta_dot_]) - *params_.motor.velocity_limit;
}

double JointModel::motor_acceleration(const ConstVectorRef& x, const ConstVectorRef& u) const {
  if (!pd_motor()) return 0.0;
  // A watch function calls this at every integrator stage: the rates go to the stack when the
  // state is as small as the joint's (it is; the heap serves any larger one).
  constexpr int kOnStack = 8;
  const int n = state_dim();
  std::array<double, kOnStack> on_stack{};
  Vector on_heap(n > kOnStack ? n : 0);
  Eigen::Map<Vector> xdot(n > kOnStack ? on_heap.data() : on_stack.data(), n);
  f(x, u, mode_at(x, u), xdot);
  return xdot[i_theta_dot_];
}

double JointModel::link_load_torque(const ConstVectorRef& x) const {
  return params_.link.gravity_torque * std::sin(x[i_q_]) + params_.link.damping * x[i_q_dot_];
}

double JointModel::gravity_stiffness(const ConstVectorRef& x) const {
  return params_.link.gravity_torque == 0.0 ? 0.0 : params_.link.gravity_torque * std::cos(x[i_q_]);
}

double JointModel::natural_frequency(double s) const {
  return std::sqrt(
      std::max(0.0, stiffness_at_rest(params_.spring, s) + params_.link.gravity_torque) /
      params_.link_inertia);
}

Vector JointModel::rest_state(double q, double s) const {
  return rest_state_holding(q, params_.link.gravity_torque * std::sin(q), s);  // m g l sin q
}

Vector JointModel::rest_state_holding(double q, double hold, double s) const {
  const double phi = spring_deflection_for(params_.spring, hold, s);
  if (phi != 0.0 && std::abs(phi) > params_.deflection_limit.at(s))
    throw std::invalid_argument("holding the link there needs a deflection of " +
                                std::to_string(phi) + " rad, beyond the deflection limit");
  if (params_.motor.kind == MotorKind::pt2_jtf && params_.motor.torque_limit &&
      std::abs(hold) > *params_.motor.torque_limit)
    throw std::invalid_argument("holding the link there needs a motor torque of " +
                                std::to_string(hold) + " N m, beyond the torque limit");
  Vector x = Vector::Zero(state_dim());
  x[i_q_] = q;
  x[i_theta_] = q + phi;
  // pt2_jtf: K_P (θ_d − θ) = τ_J holds the motor against the spring; pt2 neglects the spring's
  // reaction (θ_d = θ); pt1 and the velocity source need no offset.
  if (i_theta_d_ >= 0)
    x[i_theta_d_] =
        x[i_theta_] + (params_.motor.kind == MotorKind::pt2_jtf ? hold / params_.motor.kp : 0.0);
  return x;
}

}  // namespace vsaopt::model
