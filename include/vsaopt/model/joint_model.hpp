#pragma once
/// @file
/// The 1-DoF elastic / variable-stiffness joint of the paper's Table 1 as one composable model.

#include <vector>

#include "vsaopt/model/dynamics.hpp"
#include "vsaopt/model/joint_params.hpp"
#include "vsaopt/model/spring.hpp"

namespace vsaopt::model {

/// Stored energy of the joint [J].
struct JointEnergy {
  double link_kinetic = 0.0;   ///< ½ M q̇²
  double motor_kinetic = 0.0;  ///< ½ B θ̇² (PD motors; 0 for the velocity source)
  double potential = 0.0;      ///< V(φ, s)
  double gravity = 0.0;        ///< m g l (1 − cos q), zero hanging down
  double total() const { return link_kinetic + motor_kinetic + potential + gravity; }
};

/// Power flows [W]; dE/dt = input − dissipated + stiffness (see docs/theory.md).
struct JointPower {
  double input = 0.0;       ///< delivered by the motor (and, for cases B and C, by the neglected
                            ///< reaction of the spring on the position-controlled motor)
  double dissipated = 0.0;  ///< τ_f φ̇ lost in friction, and d_l q̇² in the link's damping
  double stiffness = 0.0;   ///< ∂V/∂s · ṡ injected by the stiffness actuator
};

/// States in the order of the paper's Table 2 (row 2):
///   velocity_source: [theta, q, q_dot]; pt1: [theta, theta_dot, q, q_dot];
///   pt2, pt2_jtf: [theta_d, theta, theta_dot, q, q_dot].
/// Inputs: u = [θ̇_d] or, with an adjustable spring, u = [θ̇_d, s] (s = K_J or σ).
///
/// Branches (Mode::branch): [0] motor torque saturation (+1, 0, −1), eq. (38);
/// [1] sign of the Coulomb friction term (+1, 0, −1).
class JointModel final : public Dynamics {
 public:
  /// Throws std::invalid_argument on parameters no joint can have (the loader reports them to
  /// users first, with file and key).
  explicit JointModel(JointParams params);

  const JointParams& params() const { return params_; }

  const StateLayout& layout() const override { return layout_; }
  int input_dim() const override { return params_.spring.adjustable ? 2 : 1; }
  bool is_linear() const override;
  bool is_linear_per_mode() const override;

  /// Table 2, row 3 (cases A–D), and eq. (37)–(38) (case H); with a link load (issue 15) the
  /// link's row is M q̈ = τ_J − m g l sin q − d_l q̇.
  void f(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
         VectorRef xdot) const override;
  void jacobians(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode, MatrixRef fx,
                 MatrixRef fu) const override;
  void f_and_jacobians(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                       VectorRef xdot, MatrixRef fx, MatrixRef fu) const override;
  /// ẋ = f and (∂f/∂x)·S for the columns of `directions` (n×k) into `rates` (n×k), applying
  /// ∂f/∂x without forming it: a few multiplications per column instead of an n×n Jacobian and
  /// a product (the switch-time sensitivities' right-hand side).
  void f_and_state_derivatives(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                               const ConstMatrixRef& directions, VectorRef xdot,
                               MatrixRef rates) const;

  int event_count() const override { return static_cast<int>(events_.size()); }
  void events(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
              VectorRef g) const override;
  void event_jacobians(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                       MatrixRef gx, MatrixRef gu) const override;
  int event_sign(int i, const Mode& mode) const override;
  Mode mode_at(const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void on_event(int i, int direction, Mode& mode) const override;

  // --- joint quantities, for outputs, constraints and checks ---
  /// φ = θ − q.
  double deflection(const ConstVectorRef& x) const { return x[i_theta_] - x[i_q_]; }
  /// φ̇ = θ̇ − q̇ (θ̇ = u for the velocity source).
  double deflection_rate(const ConstVectorRef& x, const ConstVectorRef& u) const;
  /// The stiffness variable s in force: the second input, or the spring's preset.
  double stiffness_variable(const ConstVectorRef& u) const {
    return params_.spring.adjustable ? u[1] : params_.spring.preset();
  }
  /// τ_J: the spring torque plus friction, acting on the link (and the motor for pt2_jtf).
  double joint_torque(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode) const;
  /// τ_m,d = K_D (u − θ̇) + K_P (θ_d − θ) (pt2), K_P (u − θ̇) (pt1); 0 for the velocity source.
  double desired_motor_torque(const ConstVectorRef& x, const ConstVectorRef& u) const;
  /// τ̃_m after the clip (38) on branch `mode`.
  double motor_torque(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode) const;
  /// φ_max for the stiffness in force; +∞ without a deflection limit.
  double deflection_limit(const ConstVectorRef& u) const {
    return params_.deflection_limit.at(stiffness_variable(u));
  }
  JointEnergy energy(const ConstVectorRef& x, double s) const;
  /// `u_rate` is du/dt (non-zero only for ramped sampled controls).
  JointPower power(const ConstVectorRef& x, const ConstVectorRef& u, const ConstVectorRef& u_rate,
                   const Mode& mode) const;
  /// ω = √((K + m g l)/M) of the joint linearized at φ = 0, q = 0 (the link hanging, the motor
  /// held) for stiffness variable s [rad/s]; 0 where the spring has no stiffness at rest.
  double natural_frequency(double s) const;
  /// How far q lies outside the joint range [rad] (≤ 0 inside; −∞ without a range).
  double range_excess(const ConstVectorRef& x) const;
  /// |θ̇| − the motor velocity limit [rad/s] (≤ 0 within; −∞ without a limit or where θ̇ is the
  /// command itself, the velocity source, whose bounds the loader narrowed instead).
  double motor_velocity_excess(const ConstVectorRef& x) const;
  /// Whether the motor velocity limit bounds the state θ̇ (a PD motor's `velocity_limit`; the
  /// velocity source's θ̇ is the command, whose bounds the loader narrowed instead).
  bool bounds_motor_velocity() const {
    return pd_motor() && params_.motor.velocity_limit.has_value();
  }
  /// Whether q or θ̇ is bounded along the motion (link.range, bounds_motor_velocity): state
  /// constraints, kept by collocation at its points and by the switching-time methods per arc.
  bool has_state_bounds() const { return params_.link.range || bounds_motor_velocity(); }
  /// θ̈ = f(x, u)_θ̇ on the branch in force at (x, u) [rad/s²]: the rate whose zeros are θ̇'s
  /// extrema (a PD motor only). Exact at a torque clip's kinks, without a heap allocation.
  double motor_acceleration(const ConstVectorRef& x, const ConstVectorRef& u) const;
  /// m g l sin q + d_l q̇: the link load's torque against the spring.
  double link_load_torque(const ConstVectorRef& x) const;
  /// The state at rest in static equilibrium with the link at angle q: the spring deflected to
  /// hold gravity, τ_J(φ, s) = m g l sin q, and the motor (and its set point) to hold the spring.
  /// Throws std::invalid_argument if the spring cannot hold the link there.
  Vector rest_state(double q, double s) const;
  /// The state at rest with the link at angle q and the spring holding the torque `hold` on it
  /// [N m] (rest_state's, with the link load of an arm instead of this joint's own). Throws
  /// std::invalid_argument as rest_state does.
  Vector rest_state_holding(double q, double hold, double s) const;
  /// x(0): rest_state at the joint's initial position and the preset stiffness (zero for a link
  /// hanging at q = 0 with an unloaded spring, the paper's x(0) = 0). Computed once.
  const Vector& initial_state() const { return initial_state_; }

  int theta_index() const { return i_theta_; }
  int q_index() const { return i_q_; }
  int q_dot_index() const { return i_q_dot_; }
  int theta_dot_index() const { return i_theta_dot_; }  ///< -1 for the velocity source
  int theta_d_index() const { return i_theta_d_; }      ///< -1 unless pt2 / pt2_jtf

 private:
  enum class EventKind { torque_upper, torque_lower, friction };

  bool pd_motor() const { return params_.motor.kind != MotorKind::velocity_source; }
  double clip(double tau_d, const Mode& mode) const;
  /// τ_J and its derivatives at (x, u); the factor of eq. (36) is computed once for a fixed
  /// preset (spring_scale_).
  SpringTorque spring_at(const ConstVectorRef& x, const ConstVectorRef& u) const;
  /// f, Jacobians and τ_J (spring plus friction) from one spring evaluation.
  void f_with(const SpringTorque& sp, const ConstVectorRef& x, const ConstVectorRef& u,
              const Mode& mode, VectorRef xdot) const;
  /// ∂(m g l sin q)/∂q at x.
  double gravity_stiffness(const ConstVectorRef& x) const;
  void jacobians_with(const SpringTorque& sp, double k_gravity, const Mode& mode, MatrixRef fx,
                      MatrixRef fu) const;
  /// (∂f/∂x)·dx + (∂f/∂u)·du on branch `mode`, `du` empty for none: the one place the
  /// derivative of f is written out; the Jacobians are its values on unit directions.
  void derivative_with(const SpringTorque& sp, double k_gravity, const Mode& mode,
                       const ConstVectorRef& dx, const ConstVectorRef& du, VectorRef out) const;
  double joint_torque_with(double spring_tau, const ConstVectorRef& x, const ConstVectorRef& u,
                           const Mode& mode) const;

  JointParams params_;
  StateLayout layout_;
  std::vector<EventKind> events_;
  int i_theta_d_ = -1, i_theta_ = -1, i_theta_dot_ = -1, i_q_ = -1, i_q_dot_ = -1;
  Vector initial_state_;
  double spring_scale_ = 0.0;  ///< spring_scale at the preset; used only without adjustment
};

}  // namespace vsaopt::model
