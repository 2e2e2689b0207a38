#pragma once
/// @file
/// A multi-joint arm's problem (ocp::ArmProblem, issue 16) as a collocation transcription: the
/// arm's dynamics, every joint's motor command (and stiffness, where its spring is adjustable)
/// as inputs, one deflection row per limited joint, each joint's range and PD motor velocity
/// limit as state bounds, and the arm's terminal objective (a tip speed, nonlinear in every q
/// and q̇, or one joint's velocity). Every limit's points can be kept a margin inside it (the
/// back-off of arm_collocation.cpp).

#include "vsaopt/chain/arm_model.hpp"
#include "vsaopt/collocation/joint_transcription.hpp"
#include "vsaopt/collocation/transcription.hpp"
#include "vsaopt/ocp/arm_problem.hpp"

namespace vsaopt::collocation {

class ArmTranscription final : public Transcription {
 public:
  /// Keeps a reference to `problem` (it must outlive this) and builds its own ArmModel.
  explicit ArmTranscription(const ocp::ArmProblem& problem);

  const model::Dynamics& dynamics() const override { return arm_; }
  const model::Vector& initial_state() const override { return arm_.initial_state(); }
  const std::vector<model::Range>& input_bounds() const override { return input_bounds_; }
  model::Vector rest_input() const override;
  double final_time() const override { return problem_.final_time; }
  std::optional<model::Range> final_time_range() const override {
    return problem_.final_time_range;
  }
  const std::vector<DeflectionRow>& deflection_rows() const override { return deflection_rows_; }
  void state_bounds(int p, int points, model::VectorRef lo, model::VectorRef hi) const override;
  double terminal(const model::Vector& x, model::Vector* gradient) const override;
  std::vector<int> terminal_curvature_states() const override;

  const chain::ArmModel& arm() const { return arm_; }

  /// The joint (chain index) of each deflection row.
  const std::vector<int>& deflection_row_joints() const { return row_joint_; }
  /// Keeps the points of deflection row r `margins[r]` [rad] inside its limit
  /// (DeflectionRow::margin). NLPs built after the call see the new rows; those built before
  /// keep theirs.
  void set_deflection_margins(const std::vector<double>& margins);
  /// Keeps the points of joint i `margins[i]` inside its range and motor velocity limit (as
  /// set_deflection_margins: NLPs built after the call see them).
  void set_state_bound_margins(const std::vector<StateBoundMargin>& margins);
  const std::vector<StateBoundMargin>& state_bound_margins() const { return bound_margins_; }

 private:
  const ocp::ArmProblem& problem_;
  chain::ArmModel arm_;
  std::vector<model::Range> input_bounds_;
  std::vector<DeflectionRow> deflection_rows_;
  std::vector<int> row_joint_;                   ///< the joint of each deflection row
  std::vector<StateBoundMargin> bound_margins_;  ///< per joint
};

}  // namespace vsaopt::collocation
