#pragma once
/// @file
/// The QA-joint with its stiffness set by the adjustment law of Sec. 6.2 instead of an input.

#include "vsaopt/model/joint_model.hpp"

namespace vsaopt::model {

/// Eq. (47): during release the stiffness variable follows the deflection,
/// @f[ \sigma^*(t) = \min(\sigma_{\max}, \max(\sigma_{\min}, \varphi(t))), @f]
/// so the limit φ ≤ σ (44) stays active and the spring keeps pushing at the highest torque the
/// limit allows. With `time_constant` T > 0 the stiffness actuator lags,
/// σ̇ = (σ* − σ)/T, and σ becomes a state (the paper's remark that its stiffness motor was too
/// slow, footnote 10); with T = 0 it is ideal, σ = σ*.
///
/// States: the base joint's, then `sigma`. Input: the motor command only. Branch [2] holds the
/// clamp of σ* (−1 at σ_min, 0 following φ, +1 at σ_max); its kinks are events.
class StiffnessLawJoint final : public Dynamics {
 public:
  /// `base` must have an adjustable QA spring (its range gives σ_min, σ_max).
  StiffnessLawJoint(const JointModel& base, double time_constant);

  const StateLayout& layout() const override { return layout_; }
  int input_dim() const override { return 1; }
  bool is_linear() const override { return false; }
  void f(const ConstVectorRef& z, const ConstVectorRef& u, const Mode& mode,
         VectorRef zdot) const override;
  void jacobians(const ConstVectorRef& z, const ConstVectorRef& u, const Mode& mode, MatrixRef fz,
                 MatrixRef fu) const override;
  int event_count() const override { return base_.event_count() + 2; }
  void events(const ConstVectorRef& z, const ConstVectorRef& u, const Mode& mode,
              VectorRef g) const override;
  Mode mode_at(const ConstVectorRef& z, const ConstVectorRef& u) const override;
  void on_event(int i, int direction, Mode& mode) const override;

  const JointModel& base() const { return base_; }
  /// σ* of eq. (47) on branch `mode`.
  double law(const ConstVectorRef& z, const Mode& mode) const;
  /// The stiffness variable in force: σ* (ideal) or the lagging state.
  double stiffness(const ConstVectorRef& z, const Mode& mode) const;
  /// The base model's input [u, σ] for state z.
  Vector base_input(const ConstVectorRef& z, const ConstVectorRef& u, const Mode& mode) const;

 private:
  const JointModel& base_;
  double time_constant_;
  double sigma_min_, sigma_max_;
  StateLayout layout_;
  int n_;
};

}  // namespace vsaopt::model
