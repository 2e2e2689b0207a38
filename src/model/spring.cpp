#include "vsaopt/model/spring.hpp"

#include <cmath>

namespace vsaopt::model {

SpringTorque spring_torque(const SpringParams& spring, double phi, double s) {
  if (spring.kind == SpringKind::linear) return {s * phi, s, phi};
  // Eq. (36) written as 2a e^{-cσ} sinh(cφ): one exponential pair, no cancellation at φ ≈ 0.
  const double scale = 2.0 * spring.a * std::exp(-spring.c * s);
  const double tau = scale * std::sinh(spring.c * phi);
  return {tau, scale * spring.c * std::cosh(spring.c * phi), -spring.c * tau};
}

double spring_potential(const SpringParams& spring, double phi, double s) {
  if (spring.kind == SpringKind::linear) return 0.5 * s * phi * phi;
  // cosh(x) - 1 = 2 sinh²(x/2), exact near x = 0.
  const double half = std::sinh(0.5 * spring.c * phi);
  return 4.0 * spring.a / spring.c * std::exp(-spring.c * s) * half * half;
}

double stiffness_at_rest(const SpringParams& spring, double s) {
  return spring_torque(spring, 0.0, s).d_phi;
}

}  // namespace vsaopt::model
