#include "vsaopt/model/spring.hpp"

#include <cmath>

namespace vsaopt::model {

double spring_scale(const SpringParams& spring, double s) {
  return spring.kind == SpringKind::linear ? 1.0 : 2.0 * spring.a * std::exp(-spring.c * s);
}

SpringTorque spring_torque(const SpringParams& spring, double phi, double s) {
  return spring_torque(spring, phi, s, spring_scale(spring, s));
}

SpringTorque spring_torque(const SpringParams& spring, double phi, double s, double scale) {
  if (spring.kind == SpringKind::linear) return {s * phi, s, phi};
  // Eq. (36) written as 2a e^{-cσ} sinh(cφ), no cancellation at φ ≈ 0. sinh and cosh of
  // x = c|φ| from one expm1, E = e^x − 1 ≥ 0: sinh x = (E + E/(E + 1))/2 (exact to rounding near
  // 0, no overflow before sinh's own), cosh x = (E + 1 + 1/(E + 1))/2. The QA-joint's right-hand
  // side is mostly this function: one transcendental call instead of three.
  const double e = std::expm1(spring.c * std::abs(phi));
  const double r = 1.0 / (e + 1.0);  // e^{−x}
  const double sinh = std::copysign(0.5 * (e + e * r), phi);
  const double cosh = 0.5 * (e + 1.0 + r);
  const double tau = scale * sinh;
  return {tau, scale * spring.c * cosh, -spring.c * tau};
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
