#include "vsaopt/pmp/resonant_law.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vsaopt::pmp {

double case_a_lambda1(double omega, double t, double t_f) {
  return omega * std::sin(omega * (t_f - t));
}

BangBangLaw resonant_switching(double omega, double t_f) {
  if (!(omega > 0.0 && t_f > 0.0 && std::isfinite(omega) && std::isfinite(t_f)))
    throw std::invalid_argument("resonant switching needs omega > 0 and t_f > 0");
  BangBangLaw law;
  const double half_period = std::numbers::pi / omega;
  // λ₁ changes sign where ω(t_f − t) = kπ. Guard against t_f/half_period landing a hair below an
  // integer, which would put a spurious switch at t ≈ 1e-16 s.
  const double arcs = t_f / half_period;
  const long k_max = static_cast<long>(std::ceil(arcs - 1e-12)) - 1;
  for (long k = k_max; k >= 1; --k) law.switch_times.push_back(t_f - k * half_period);
  // Sign of λ₁ at t = 0⁺: sin(ω t_f), or, where that is zero, the sign it takes just after 0.
  const double s0 = std::sin(omega * t_f);
  const double nearest = std::round(arcs);
  const bool on_zero = std::abs(arcs - nearest) < 1e-12;
  const bool upper = on_zero ? (static_cast<long>(nearest) % 2 == 1) : s0 > 0.0;
  law.first_level = upper ? sim::Level::upper : sim::Level::lower;
  return law;
}

}  // namespace vsaopt::pmp
