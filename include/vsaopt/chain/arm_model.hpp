#pragma once
/// \file
/// A serial arm of elastic and variable-stiffness joints (issue 16): each joint's motor and
/// spring as in the single-joint family (Table 1, eq. (37)–(38)), the links one rigid chain,
///   M(q) q̈ + C(q, q̇) q̇ + g(q) + D q̇ = τ_J(φ, s),
/// with every motor seeing its own spring torque. Built by composition: joint i's actuation is a
/// model::JointModel of unit link inertia and no gravity, whose q̈ row is then exactly
/// τ_J − d q̇, the torque it puts on the chain (and whose Jacobian row is that torque's
/// derivative); the arm keeps each joint's motor rows and replaces the link rows by the chain's
/// forward dynamics. No copy of the elastic-joint equations.

#include <vector>

#include "vsaopt/chain/rigid_chain.hpp"
#include "vsaopt/model/dynamics.hpp"
#include "vsaopt/model/joint_model.hpp"

namespace vsaopt::chain {

/// The actuation of one joint of the arm: the single-joint keys (motor, spring, deflection
/// limit, link.range, link.damping, initial position). Its link_inertia and gravity_torque are
/// not used: the chain is the link.
using ArmJoint = model::JointParams;

struct ArmParams {
  RigidChain chain;
  std::vector<ArmJoint> joints;  ///< one per body of the chain, in its order
};

class ArmModel final : public model::Dynamics {
 public:
  /// Throws std::invalid_argument if the joints do not match the chain's bodies, if there are
  /// more than kModeBranches / kJointBranches of them, or if the start cannot be held at rest.
  explicit ArmModel(ArmParams params);

  const model::StateLayout& layout() const override { return layout_; }
  int input_dim() const override { return input_dim_; }
  bool is_linear() const override { return false; }  // M(q) and g(q) depend on q
  bool is_linear_per_mode() const override { return false; }

  void f(const model::ConstVectorRef& x, const model::ConstVectorRef& u, const model::Mode& mode,
         model::VectorRef xdot) const override;
  void jacobians(const model::ConstVectorRef& x, const model::ConstVectorRef& u,
                 const model::Mode& mode, model::MatrixRef fx, model::MatrixRef fu) const override;
  void f_and_jacobians(const model::ConstVectorRef& x, const model::ConstVectorRef& u,
                       const model::Mode& mode, model::VectorRef xdot, model::MatrixRef fx,
                       model::MatrixRef fu) const override;

  int event_count() const override { return event_count_; }
  void events(const model::ConstVectorRef& x, const model::ConstVectorRef& u,
              const model::Mode& mode, model::VectorRef g) const override;
  void event_jacobians(const model::ConstVectorRef& x, const model::ConstVectorRef& u,
                       const model::Mode& mode, model::MatrixRef gx,
                       model::MatrixRef gu) const override;
  int event_sign(int i, const model::Mode& mode) const override;
  model::Mode mode_at(const model::ConstVectorRef& x,
                      const model::ConstVectorRef& u) const override;
  void on_event(int i, int direction, model::Mode& mode) const override;

  const ArmParams& params() const { return params_; }
  int dof() const { return params_.chain.dof(); }
  /// Joint i's actuation (unit link inertia, no link load): its state is the slice of the arm's
  /// state from state_offset(i), its inputs from input_offset(i).
  const model::JointModel& joint(int i) const { return joints_[static_cast<std::size_t>(i)]; }
  int state_offset(int i) const { return state_offset_[static_cast<std::size_t>(i)]; }
  int input_offset(int i) const { return input_offset_[static_cast<std::size_t>(i)]; }
  /// Indices of q_i and q̇_i in the arm's state.
  int q_index(int i) const { return state_offset(i) + joint(i).q_index(); }
  int q_dot_index(int i) const { return state_offset(i) + joint(i).q_dot_index(); }
  model::Vector link_angles(const model::ConstVectorRef& x) const;
  model::Vector link_velocities(const model::ConstVectorRef& x) const;
  /// τ_J of every joint [N m].
  model::Vector joint_torques(const model::ConstVectorRef& x, const model::ConstVectorRef& u,
                              const model::Mode& mode) const;
  /// x(0): every joint at rest at its initial position, each spring holding the chain's gravity
  /// torque g_i(q0) there (and each motor holding its spring). Computed once.
  const model::Vector& initial_state() const { return initial_state_; }

  /// Energy [J]: the chain's kinetic and gravity energy, each motor's kinetic energy and each
  /// spring's potential, for the stiffness variables `s` (one per joint).
  double energy(const model::ConstVectorRef& x, const model::Vector& s) const;
  /// dE/dt's sources [W]: what the motors deliver minus friction and link damping, plus the
  /// power of changing stiffness (JointModel::power per joint, with the arm's damping).
  double net_power(const model::ConstVectorRef& x, const model::ConstVectorRef& u,
                   const model::ConstVectorRef& u_rate, const model::Mode& mode) const;

 private:
  model::Mode joint_mode(const model::Mode& mode, int i) const;
  /// Per joint: its f on its slice (motor rows exact; its q̇ row τ_J) and, if asked, its
  /// Jacobians; then the link rows from the chain.
  void evaluate(const model::ConstVectorRef& x, const model::ConstVectorRef& u,
                const model::Mode& mode, model::VectorRef xdot, model::MatrixRef* fx,
                model::MatrixRef* fu) const;

  ArmParams params_;
  std::vector<model::JointModel> joints_;
  std::vector<int> state_offset_, input_offset_, event_offset_;
  model::StateLayout layout_;
  int input_dim_ = 0, event_count_ = 0;
  model::Vector initial_state_;
};

}  // namespace vsaopt::chain
