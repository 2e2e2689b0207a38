#include "vsaopt/sim/trajectory.hpp"

#include <stdexcept>

namespace vsaopt::sim {

std::vector<double> uniform_grid(double t_f, int n) {
  if (n < 2) throw std::invalid_argument("an output grid needs at least 2 samples");
  std::vector<double> t(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) t[static_cast<std::size_t>(j)] = t_f * j / (n - 1);
  t.back() = t_f;
  return t;
}

}  // namespace vsaopt::sim
