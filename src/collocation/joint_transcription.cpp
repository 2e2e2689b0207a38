#include "vsaopt/collocation/joint_transcription.hpp"

#include <algorithm>

#include "vsaopt/ocp/objective.hpp"

namespace vsaopt::collocation {

JointTranscription::JointTranscription(const ocp::Problem& problem, const model::JointModel& model,
                                       StateBoundMargin margin)
    : problem_(problem), model_(model), margin_(margin), input_bounds_(problem.input_bounds()) {
  const model::JointParams& joint = model.params();
  if (joint.deflection_limit.limited())
    deflection_rows_.push_back({model.theta_index(), model.q_index(),
                                joint.spring.adjustable ? 1 : -1, joint.spring.preset(),
                                joint.deflection_limit});
}

model::Vector JointTranscription::rest_input() const {
  model::Vector u(model_.input_dim());
  for (Eigen::Index j = 0; j < u.size(); ++j) {
    const model::Range& r = input_bounds_[static_cast<std::size_t>(j)];
    // The motor at rest; the stiffness at its preset.
    u[j] = std::clamp(j == 0 ? 0.0 : model_.params().spring.preset(), r.min, r.max);
  }
  return u;
}

void narrow_to_joint_bounds(const model::JointModel& joint, const StateBoundMargin& margin,
                            int offset, model::VectorRef lo, model::VectorRef hi) {
  // Joint range and motor velocity limit (issue 15).
  const model::JointParams& params = joint.params();
  if (const auto& r = params.link.range) {
    // Never past the start, which may lie at an end of the range: the joint leaves it from
    // rest, so the first points cannot be a margin away from it.
    const double q0 = params.initial_position;
    lo[offset + joint.q_index()] = std::min(r->min + margin.range, q0);
    hi[offset + joint.q_index()] = std::max(r->max - margin.range, q0);
  }
  if (const auto& v = params.motor.velocity_limit; v && joint.bounds_motor_velocity()) {
    lo[offset + joint.theta_dot_index()] = -(*v - margin.motor_velocity);
    hi[offset + joint.theta_dot_index()] = *v - margin.motor_velocity;
  }
}

void JointTranscription::state_bounds(int p, int points, model::VectorRef lo,
                                      model::VectorRef hi) const {
  narrow_to_joint_bounds(model_, margin_, 0, lo, hi);
  if (problem_.objective.kind != ocp::ObjectiveKind::link_velocity_at) return;
  // Hitting: q stays short of the position until t_f, where it reaches it.
  const double target = problem_.objective.position;
  const int iq = model_.q_index();
  if (p + 1 == points) {
    lo[iq] = hi[iq] = target;
  } else if (ocp::approach_sign(problem_.objective, model_) > 0.0) {
    hi[iq] = std::min(hi[iq], target - margin_.hit);
  } else {
    lo[iq] = std::max(lo[iq], target + margin_.hit);
  }
}

double JointTranscription::terminal(const model::Vector& x, model::Vector* gradient) const {
  return ocp::terminal_value(problem_.objective, model_, x, gradient);
}

std::vector<int> JointTranscription::terminal_curvature_states() const {
  if (problem_.objective.kind != ocp::ObjectiveKind::throw_distance) return {};
  return {std::min(model_.q_index(), model_.q_dot_index()),
          std::max(model_.q_index(), model_.q_dot_index())};
}

}  // namespace vsaopt::collocation
