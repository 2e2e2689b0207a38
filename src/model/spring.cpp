#include "vsaopt/model/spring.hpp"

#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vsaopt::model {

namespace {

/// MACCEPA's spring length L(φ) = √(B² + C² − 2 B C cos φ), written as √((C − B)² + 4 B C
/// sin²(φ/2)) so that L − (C − B) keeps its digits near φ = 0.
double maccepa_length(const MaccepaParams& m, double phi) {
  const double half = std::sin(0.5 * phi);
  const double rest = m.pin_distance - m.lever;
  return std::sqrt(rest * rest + 4.0 * m.lever * m.pin_distance * half * half);
}

/// τ_J = κ B C sin φ (1 + (r p − (C − B)) / L) = dV/dφ with V = ½ κ (L − (C − B) + r p)² −
/// ½ κ (r p)² (the spring's elongation is L − (C − B) + r p; V = 0 at φ = 0 for every p).
SpringTorque maccepa_torque(const MaccepaParams& m, double phi, double p) {
  const double k = m.spring_constant, B = m.lever, C = m.pin_distance, r = m.drum_radius;
  const double L = maccepa_length(m, phi);
  const double offset = r * p - (C - B);
  const double sin = std::sin(phi), cos = std::cos(phi);
  const double dL = B * C * sin / L;  // dL/dφ
  SpringTorque out;
  out.tau = k * B * C * sin * (1.0 + offset / L);
  out.d_phi = k * B * C * (cos * (1.0 + offset / L) - sin * offset * dL / (L * L));
  out.d_s = k * B * C * sin * r / L;
  return out;
}

double maccepa_potential(const MaccepaParams& m, double phi, double p) {
  const double stretch = 4.0 * m.lever * m.pin_distance * std::pow(std::sin(0.5 * phi), 2);
  const double rest = m.pin_distance - m.lever;
  const double L = maccepa_length(m, phi);
  const double elongation = stretch / (L + rest);  // L − (C − B) without cancellation
  const double rp = m.drum_radius * p;
  return 0.5 * m.spring_constant * elongation * (elongation + 2.0 * rp);
}

}  // namespace

double spring_scale(const SpringParams& spring, double s) {
  return spring.kind == SpringKind::qa_exponential ? 2.0 * spring.a * std::exp(-spring.c * s) : 1.0;
}

SpringTorque spring_torque(const SpringParams& spring, double phi, double s) {
  return spring_torque(spring, phi, s, spring_scale(spring, s));
}

SpringTorque spring_torque(const SpringParams& spring, double phi, double s, double scale) {
  switch (spring.kind) {
    case SpringKind::linear:
      return {s * phi, s, phi};
    case SpringKind::table: {
      const TableSample t = spring.table->at(phi, s);
      return {t.tau, t.d_phi, t.d_s};
    }
    case SpringKind::maccepa:
      return maccepa_torque(spring.maccepa, phi, s);
    case SpringKind::qa_exponential:
      break;
  }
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
  switch (spring.kind) {
    case SpringKind::linear:
      return 0.5 * s * phi * phi;
    case SpringKind::table:
      return spring.table->potential(phi, s);
    case SpringKind::maccepa:
      return maccepa_potential(spring.maccepa, phi, s);
    case SpringKind::qa_exponential:
      break;
  }
  // cosh(x) - 1 = 2 sinh²(x/2), exact near x = 0.
  const double half = std::sinh(0.5 * spring.c * phi);
  return 4.0 * spring.a / spring.c * std::exp(-spring.c * s) * half * half;
}

double spring_potential_rate(const SpringParams& spring, double phi, double s) {
  switch (spring.kind) {
    case SpringKind::linear:
      return 0.5 * phi * phi;
    case SpringKind::qa_exponential:
      return -spring.c * spring_potential(spring, phi, s);
    case SpringKind::maccepa: {  // ∂V/∂p = κ r (L − (C − B))
      const MaccepaParams& m = spring.maccepa;
      const double stretch = 4.0 * m.lever * m.pin_distance * std::pow(std::sin(0.5 * phi), 2);
      const double elongation = stretch / (maccepa_length(m, phi) + m.pin_distance - m.lever);
      return m.spring_constant * m.drum_radius * elongation;
    }
    case SpringKind::table:
      return spring.table->potential_rate(phi, s);
  }
  return 0.0;
}

double spring_deflection_for(const SpringParams& spring, double torque, double s) {
  if (spring.kind == SpringKind::linear) return torque / s;
  const auto residual = [&](double phi) { return spring_torque(spring, phi, s).tau - torque; };
  const double r0 = residual(0.0);
  if (r0 == 0.0) return 0.0;
  // Walk away from φ = 0 downhill of the residual, doubling the step, until it changes sign.
  // MACCEPA turns back beyond φ = ±π/2 … ±π (sin φ), so the walk stops at π.
  const double dir = r0 < 0.0 ? 1.0 : -1.0;
  const double reach = spring.kind == SpringKind::maccepa ? std::numbers::pi : 1e3;
  double a = 0.0, ra = r0, step = 1e-3;
  for (;;) {
    const double b = std::min(std::abs(a) + step, reach) * dir;
    const double rb = residual(b);
    if ((rb > 0.0) != (ra > 0.0) || rb == 0.0) {
      if (rb == 0.0) return b;
      std::uintmax_t iterations = 200;
      const auto tol = boost::math::tools::eps_tolerance<double>(52);
      const auto [lo, hi] =
          dir > 0 ? boost::math::tools::toms748_solve(residual, a, b, ra, rb, tol, iterations)
                  : boost::math::tools::toms748_solve(residual, b, a, rb, ra, tol, iterations);
      return 0.5 * (lo + hi);
    }
    if (std::abs(b) >= reach)
      throw std::invalid_argument("the spring cannot deliver " + std::to_string(torque) +
                                  " N m at any deflection");
    a = b;
    ra = rb;
    step *= 2.0;
  }
}

double stiffness_at_rest(const SpringParams& spring, double s) {
  return spring_torque(spring, 0.0, s).d_phi;
}

}  // namespace vsaopt::model
