#include "vsaopt/model/time_scale.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vsaopt/model/spring.hpp"

namespace vsaopt::model {

double stiffest_natural_frequency(const JointParams& joint) {
  double k = stiffness_at_rest(joint.spring, joint.spring.preset());
  if (joint.spring.adjustable) {
    k = std::max({k, stiffness_at_rest(joint.spring, joint.spring.adjustable->min),
                  stiffness_at_rest(joint.spring, joint.spring.adjustable->max)});
  }
  return std::sqrt(std::max(k + joint.link.gravity_torque, 0.0) / joint.link_inertia);
}

double natural_periods(const JointParams& joint, double t_f) {
  return t_f * stiffest_natural_frequency(joint) / (2.0 * std::numbers::pi);
}

}  // namespace vsaopt::model
