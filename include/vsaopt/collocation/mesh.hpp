#pragma once
/// @file
/// A collocation mesh on [0, t_f]: interval lengths as fractions of t_f, so the same mesh serves a
/// free final time.

#include <vector>

namespace vsaopt::collocation {

struct Mesh {
  std::vector<double> fractions;  ///< h_k / t_f, positive, summing to 1

  int intervals() const { return static_cast<int>(fractions.size()); }
  /// τ_j = t_j / t_f of the 2N + 1 collocation points (nodes at even j, midpoints at odd j).
  std::vector<double> point_fractions() const;
};

/// N equal intervals.
Mesh uniform_mesh(int intervals);

/// Splits every interval flagged in `split` into `pieces` equal ones.
Mesh refine(const Mesh& mesh, const std::vector<bool>& split, int pieces);

}  // namespace vsaopt::collocation
