#include "vsaopt/collocation/arm_transcription.hpp"

#include <algorithm>
#include <stdexcept>

#include "vsaopt/ocp/arm_evaluate.hpp"

namespace vsaopt::collocation {

ArmTranscription::ArmTranscription(const ocp::ArmProblem& problem)
    : problem_(problem),
      arm_(problem.model()),
      bound_margins_(static_cast<std::size_t>(arm_.dof())) {
  for (int i = 0; i < arm_.dof(); ++i) {
    const model::JointModel& joint = arm_.joint(i);
    const model::JointParams& params = joint.params();
    input_bounds_.push_back(problem.motor_velocity[static_cast<std::size_t>(i)]);
    if (params.spring.adjustable) input_bounds_.push_back(*params.spring.adjustable);
    if (params.deflection_limit.limited()) {
      deflection_rows_.push_back({arm_.state_offset(i) + joint.theta_index(), arm_.q_index(i),
                                  params.spring.adjustable ? arm_.input_offset(i) + 1 : -1,
                                  params.spring.preset(), params.deflection_limit});
      row_joint_.push_back(i);
    }
  }
}

void ArmTranscription::set_deflection_margins(const std::vector<double>& margins) {
  for (std::size_t r = 0; r < deflection_rows_.size(); ++r)
    deflection_rows_[r].margin = margins.at(r);
}

void ArmTranscription::set_state_bound_margins(const std::vector<StateBoundMargin>& margins) {
  if (margins.size() != bound_margins_.size())
    throw std::invalid_argument("a state-bound margin per joint expected");
  bound_margins_ = margins;
}

void ArmTranscription::state_bounds(int /*p*/, int /*points*/, model::VectorRef lo,
                                    model::VectorRef hi) const {
  for (int i = 0; i < arm_.dof(); ++i)
    narrow_to_joint_bounds(arm_.joint(i), bound_margins_[static_cast<std::size_t>(i)],
                           arm_.state_offset(i), lo, hi);
}

model::Vector ArmTranscription::rest_input() const {
  model::Vector u(arm_.input_dim());
  for (int i = 0; i < arm_.dof(); ++i) {
    const int at = arm_.input_offset(i);
    const auto& bound = [&](int j) { return input_bounds_[static_cast<std::size_t>(j)]; };
    u[at] = std::clamp(0.0, bound(at).min, bound(at).max);  // the motor at rest
    if (arm_.joint(i).input_dim() > 1)                      // the stiffness at its preset
      u[at + 1] =
          std::clamp(arm_.joint(i).params().spring.preset(), bound(at + 1).min, bound(at + 1).max);
  }
  return u;
}

double ArmTranscription::terminal(const model::Vector& x, model::Vector* gradient) const {
  if (gradient) *gradient = ocp::arm_objective_gradient(problem_, arm_, x);
  return ocp::arm_objective(problem_, arm_, x);
}

std::vector<int> ArmTranscription::terminal_curvature_states() const {
  if (problem_.objective.kind == ocp::ArmObjectiveKind::joint_velocity) return {};
  std::vector<int> states;
  for (int i = 0; i < arm_.dof(); ++i) {
    states.push_back(arm_.q_index(i));
    states.push_back(arm_.q_dot_index(i));
  }
  std::sort(states.begin(), states.end());
  return states;
}

}  // namespace vsaopt::collocation
