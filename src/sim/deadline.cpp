#include "vsaopt/sim/deadline.hpp"

#include <algorithm>
#include <cmath>

namespace vsaopt::sim {

Deadline Deadline::after(double seconds) {
  Deadline d;
  constexpr double kCentury = 100.0 * 365.25 * 86400.0;  // beyond it, time_point arithmetic
  if (!(seconds < kCentury)) return d;                   // could overflow: never
  d.budget_s_ = std::max(seconds, 0.0);
  d.at_ = Clock::now() +
          std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(d.budget_s_));
  return d;
}

double Deadline::remaining_s() const {
  if (cancelled()) return 0.0;
  if (at_ == Clock::time_point::max()) return std::numeric_limits<double>::infinity();
  const double left = std::chrono::duration<double>(at_ - Clock::now()).count();
  return std::max(left, 0.0);
}

}  // namespace vsaopt::sim
