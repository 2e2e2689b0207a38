#pragma once
/// @file
/// States and inputs sampled on a time grid.

#include <vector>

#include "vsaopt/model/dynamics.hpp"

namespace vsaopt::sim {

/// Row j holds the sample at t[j]: x.row(j) is the state, u.row(j) the input in force,
/// quadrature.row(j) the accumulated quadratures (if any).
struct Trajectory {
  std::vector<double> t;
  model::Matrix x;
  model::Matrix u;
  model::Matrix quadrature;

  int size() const { return static_cast<int>(t.size()); }
};

/// The uniform grid t_j = j t_f / (n − 1), j = 0 … n − 1, with t_{n−1} = t_f exactly.
std::vector<double> uniform_grid(double t_f, int n);

}  // namespace vsaopt::sim
