#include "vsaopt/chain/arm_model.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>

#include "vsaopt/chain/rigid_body_dynamics.hpp"

namespace vsaopt::chain {
namespace {

using model::ConstVectorRef;
using model::Matrix;
using model::MatrixRef;
using model::Mode;
using model::Vector;
using model::VectorRef;

/// Joint i's actuation seen from its link: unit inertia and no gravity, so that its q̇ row is
/// τ_J − d q̇, the torque joint i puts on the chain (its damping to the ground stays with it).
model::JointParams actuation_of(const ArmJoint& joint) {
  model::JointParams p = joint;
  p.link_inertia = 1.0;
  p.link.gravity_torque = 0.0;
  return p;  // (its initial position stays: the joint checks it against its range)
}

}  // namespace

ArmModel::ArmModel(ArmParams params) : params_(std::move(params)) {
  const int n = params_.chain.dof();
  if (static_cast<int>(params_.joints.size()) != n)
    throw std::invalid_argument("the arm has " + std::to_string(n) + " joints in its chain but " +
                                std::to_string(params_.joints.size()) + " actuations");
  if (n * model::kJointBranches > model::kModeBranches)
    throw std::invalid_argument("an arm of more than " +
                                std::to_string(model::kModeBranches / model::kJointBranches) +
                                " elastic joints is not supported");
  std::vector<std::string> names;
  int states = 0;
  for (int i = 0; i < n; ++i) {
    joints_.emplace_back(actuation_of(params_.joints[static_cast<std::size_t>(i)]));
    const model::JointModel& j = joints_.back();
    state_offset_.push_back(states);
    input_offset_.push_back(input_dim_);
    event_offset_.push_back(event_count_);
    states += j.state_dim();
    input_dim_ += j.input_dim();
    event_count_ += j.event_count();
    for (const std::string& s : j.layout().names())
      names.push_back(params_.chain.bodies[static_cast<std::size_t>(i)].joint + "." + s);
  }
  layout_ = model::StateLayout(std::move(names));
  for (const Body& b : params_.chain.bodies)
    if (!(std::abs(b.axis.norm() - 1.0) < 1e-12))
      throw std::invalid_argument("joint '" + b.joint + "': the axis is not a unit vector");
  // At rest at q0 the springs hold gravity: τ_J,i = g_i(q0) (C q̇ vanishes at rest).
  Vector q0(n);
  for (int i = 0; i < n; ++i) q0[i] = params_.joints[static_cast<std::size_t>(i)].initial_position;
  // Every joint must move some inertia, or q̈ is undetermined.
  if (Eigen::LLT<Matrix> m(mass_matrix(params_.chain, q0)); m.info() != Eigen::Success)
    throw std::invalid_argument(
        "the chain's mass matrix at the start is singular: a joint moves "
        "no mass or inertia");
  const Vector hold = bias_torque(params_.chain, q0, Vector::Zero(n));
  initial_state_ = Vector::Zero(states);
  for (int i = 0; i < n; ++i) {
    const model::JointModel& j = joint(i);
    const double s = j.params().spring.preset();
    try {
      initial_state_.segment(state_offset(i), j.state_dim()) =
          j.rest_state_holding(q0[i], hold[i], s);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(
          "joint '" + params_.chain.bodies[static_cast<std::size_t>(i)].joint + "': " + e.what());
    }
  }
}

Mode ArmModel::joint_mode(const Mode& mode, int i) const {
  Mode m;
  for (int b = 0; b < model::kJointBranches; ++b)
    m.branch[static_cast<std::size_t>(b)] =
        mode.branch[static_cast<std::size_t>(i * model::kJointBranches + b)];
  return m;
}

Vector ArmModel::link_angles(const ConstVectorRef& x) const {
  Vector q(dof());
  for (int i = 0; i < dof(); ++i) q[i] = x[q_index(i)];
  return q;
}

Vector ArmModel::link_velocities(const ConstVectorRef& x) const {
  Vector v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = x[q_dot_index(i)];
  return v;
}

Vector ArmModel::joint_torques(const ConstVectorRef& x, const ConstVectorRef& u,
                               const Mode& mode) const {
  Vector tau(dof());
  for (int i = 0; i < dof(); ++i) {
    const model::JointModel& j = joint(i);
    tau[i] = j.joint_torque(x.segment(state_offset(i), j.state_dim()),
                            u.segment(input_offset(i), j.input_dim()), joint_mode(mode, i));
  }
  return tau;
}

void ArmModel::evaluate(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                        VectorRef xdot, MatrixRef* fx, MatrixRef* fu) const {
  const int n = dof();
  const bool derivatives = fx != nullptr;
  if (derivatives) {
    fx->setZero();
    fu->setZero();
  }
  // Per joint: its motor rows, and in its q̇ row the torque it puts on the chain.
  Vector tau(n);
  for (int i = 0; i < n; ++i) {
    const model::JointModel& j = joint(i);
    const int xs = state_offset(i), us = input_offset(i), nx = j.state_dim(), nu = j.input_dim();
    const Mode mi = joint_mode(mode, i);
    if (derivatives)
      j.f_and_jacobians(x.segment(xs, nx), u.segment(us, nu), mi, xdot.segment(xs, nx),
                        fx->block(xs, xs, nx, nx), fu->block(xs, us, nx, nu));
    else
      j.f(x.segment(xs, nx), u.segment(us, nu), mi, xdot.segment(xs, nx));
    tau[i] = xdot[q_dot_index(i)];
  }
  const Vector q = link_angles(x), v = link_velocities(x);
  const ForwardDynamics fd = forward_dynamics(params_.chain, q, v, tau, derivatives);
  if (derivatives) {
    // ∂q̈/∂x = M⁻¹ ∂τ/∂x + ∂q̈/∂q E_q + ∂q̈/∂q̇ E_q̇, ∂q̈/∂u = M⁻¹ ∂τ/∂u; ∂τ/∂x, ∂τ/∂u are the
    // joints' q̇ rows just computed.
    Matrix d_tau_x(n, fx->cols()), d_tau_u(n, fu->cols());
    for (int i = 0; i < n; ++i) {
      d_tau_x.row(i) = fx->row(q_dot_index(i));
      d_tau_u.row(i) = fu->row(q_dot_index(i));
    }
    Matrix rows_x = fd.d_tau * d_tau_x;
    const Matrix rows_u = fd.d_tau * d_tau_u;
    for (int k = 0; k < n; ++k) {
      rows_x.col(q_index(k)) += fd.d_q.col(k);
      rows_x.col(q_dot_index(k)) += fd.d_q_dot.col(k);
    }
    for (int i = 0; i < n; ++i) {
      fx->row(q_dot_index(i)) = rows_x.row(i);
      fu->row(q_dot_index(i)) = rows_u.row(i);
    }
  }
  for (int i = 0; i < n; ++i) xdot[q_dot_index(i)] = fd.q_ddot[i];
}

void ArmModel::f(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                 VectorRef xdot) const {
  evaluate(x, u, mode, xdot, nullptr, nullptr);
}

void ArmModel::jacobians(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                         MatrixRef fx, MatrixRef fu) const {
  Vector xdot(state_dim());
  evaluate(x, u, mode, xdot, &fx, &fu);
}

void ArmModel::f_and_jacobians(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                               VectorRef xdot, MatrixRef fx, MatrixRef fu) const {
  evaluate(x, u, mode, xdot, &fx, &fu);
}

void ArmModel::events(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                      VectorRef g) const {
  for (int i = 0; i < dof(); ++i) {
    const model::JointModel& j = joint(i);
    if (j.event_count() == 0) continue;
    j.events(x.segment(state_offset(i), j.state_dim()), u.segment(input_offset(i), j.input_dim()),
             joint_mode(mode, i),
             g.segment(event_offset_[static_cast<std::size_t>(i)], j.event_count()));
  }
}

void ArmModel::event_jacobians(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                               MatrixRef gx, MatrixRef gu) const {
  gx.setZero();
  gu.setZero();
  for (int i = 0; i < dof(); ++i) {
    const model::JointModel& j = joint(i);
    if (j.event_count() == 0) continue;
    const int e = event_offset_[static_cast<std::size_t>(i)];
    j.event_jacobians(x.segment(state_offset(i), j.state_dim()),
                      u.segment(input_offset(i), j.input_dim()), joint_mode(mode, i),
                      gx.block(e, state_offset(i), j.event_count(), j.state_dim()),
                      gu.block(e, input_offset(i), j.event_count(), j.input_dim()));
  }
}

int ArmModel::event_sign(int event, const Mode& mode) const {
  for (int i = dof() - 1; i >= 0; --i)
    if (event >= event_offset_[static_cast<std::size_t>(i)])
      return joint(i).event_sign(event - event_offset_[static_cast<std::size_t>(i)],
                                 joint_mode(mode, i));
  return 0;
}

Mode ArmModel::mode_at(const ConstVectorRef& x, const ConstVectorRef& u) const {
  Mode mode;
  std::vector<int> standing;  // joints with Coulomb friction whose deflection does not move
  for (int i = 0; i < dof(); ++i) {
    const model::JointModel& j = joint(i);
    const auto xi = x.segment(state_offset(i), j.state_dim());
    const auto ui = u.segment(input_offset(i), j.input_dim());
    const Mode mi = j.mode_at(xi, ui);
    for (int b = 0; b < model::kJointBranches; ++b)
      mode.branch[static_cast<std::size_t>(i * model::kJointBranches + b)] =
          mi.branch[static_cast<std::size_t>(b)];
    if (j.params().spring.friction.coulomb != 0.0 && j.deflection_rate(xi, ui) == 0.0)
      standing.push_back(i);
  }
  if (standing.empty()) return mode;
  // At a standstill the joint's own mode_at judges the way the deflection starts from its unit
  // link, not the arm's: judge it from the arm's accelerations without those joints' Coulomb
  // torque, and let the friction hold where they are (near) zero, as at a start at rest.
  constexpr double kStill = 1e-9;  // rad/s²: rounding of an acceleration that balances
  for (int i : standing) mode.branch[static_cast<std::size_t>(i * model::kJointBranches + 1)] = 0;
  Vector xdot(state_dim());
  f(x, u, mode, xdot);
  for (int i : standing) {
    const model::JointModel& j = joint(i);
    const double q_ddot = xdot[q_dot_index(i)];
    const double accel =
        j.theta_dot_index() >= 0 ? xdot[state_offset(i) + j.theta_dot_index()] - q_ddot : -q_ddot;
    mode.branch[static_cast<std::size_t>(i * model::kJointBranches + 1)] =
        static_cast<std::int8_t>(accel > kStill ? 1 : (accel < -kStill ? -1 : 0));
  }
  return mode;
}

void ArmModel::on_event(int event, int direction, Mode& mode) const {
  for (int i = dof() - 1; i >= 0; --i) {
    if (event < event_offset_[static_cast<std::size_t>(i)]) continue;
    Mode mi = joint_mode(mode, i);
    joint(i).on_event(event - event_offset_[static_cast<std::size_t>(i)], direction, mi);
    for (int b = 0; b < model::kJointBranches; ++b)
      mode.branch[static_cast<std::size_t>(i * model::kJointBranches + b)] =
          mi.branch[static_cast<std::size_t>(b)];
    return;
  }
}

double ArmModel::energy(const ConstVectorRef& x, const Vector& s) const {
  const Vector q = link_angles(x), v = link_velocities(x);
  double e = kinetic_energy(params_.chain, q, v) + gravity_potential(params_.chain, q);
  for (int i = 0; i < dof(); ++i) {
    const model::JointModel& j = joint(i);
    const model::JointEnergy je = j.energy(x.segment(state_offset(i), j.state_dim()), s[i]);
    e += je.motor_kinetic + je.potential;  // its link terms are the unit link's, not the arm's
  }
  return e;
}

double ArmModel::net_power(const ConstVectorRef& x, const ConstVectorRef& u,
                           const ConstVectorRef& u_rate, const Mode& mode) const {
  double p = 0.0;
  for (int i = 0; i < dof(); ++i) {
    const model::JointModel& j = joint(i);
    const int us = input_offset(i), nu = j.input_dim();
    const model::JointPower jp =
        j.power(x.segment(state_offset(i), j.state_dim()), u.segment(us, nu),
                u_rate.segment(us, nu), joint_mode(mode, i));
    p += jp.input - jp.dissipated + jp.stiffness;
  }
  return p;
}

}  // namespace vsaopt::chain
