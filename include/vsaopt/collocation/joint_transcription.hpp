#pragma once
/// @file
/// A single joint's link-velocity problem (ocp::Problem) as a collocation transcription: its
/// joint model, input bounds, one deflection row, the joint range and motor velocity limit as
/// state bounds (moved inward by a back-off margin), a hit's position, and the terminal
/// objective of ocp/objective.hpp.

#include "vsaopt/collocation/transcription.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/ocp/problem.hpp"

namespace vsaopt::collocation {

/// How far inside the joint range and the motor velocity limit the NLP keeps its points: the
/// back-off that makes the simulated command keep them between points too (collocation.cpp).
struct StateBoundMargin {
  double range = 0.0;           ///< [rad]
  double motor_velocity = 0.0;  ///< [rad/s]
  double hit = 0.0;             ///< short of a hitting position before t_f [rad]
};

/// Narrows [lo, hi] to `joint`'s range (q) and PD motor velocity limit (θ̇), each moved inward
/// by `margin` but never past the start (q = initial_position, θ̇ = 0); the joint's state starts
/// at index `offset` of lo and hi (0 for a single joint, its slice of an arm's state). Entries
/// of a joint without those bounds are left alone.
void narrow_to_joint_bounds(const model::JointModel& joint, const StateBoundMargin& margin,
                            int offset, model::VectorRef lo, model::VectorRef hi);

class JointTranscription final : public Transcription {
 public:
  /// Keeps references to `problem` and `model`: both must outlive it.
  JointTranscription(const ocp::Problem& problem, const model::JointModel& model,
                     StateBoundMargin margin = {});

  const model::Dynamics& dynamics() const override { return model_; }
  const model::Vector& initial_state() const override { return model_.initial_state(); }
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

  const model::JointModel& model() const { return model_; }

 private:
  const ocp::Problem& problem_;
  const model::JointModel& model_;
  StateBoundMargin margin_;
  std::vector<model::Range> input_bounds_;
  std::vector<DeflectionRow> deflection_rows_;
};

}  // namespace vsaopt::collocation
