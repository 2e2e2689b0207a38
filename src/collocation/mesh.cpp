#include "vsaopt/collocation/mesh.hpp"

namespace vsaopt::collocation {

std::vector<double> Mesh::point_fractions() const {
  std::vector<double> tau{0.0};
  double t = 0.0;
  for (double h : fractions) {
    tau.push_back(t + 0.5 * h);
    t += h;
    tau.push_back(t);
  }
  tau.back() = 1.0;  // no drift from summing the fractions
  return tau;
}

Mesh uniform_mesh(int intervals) {
  return Mesh{std::vector<double>(static_cast<std::size_t>(intervals), 1.0 / intervals)};
}

Mesh refine(const Mesh& mesh, const std::vector<bool>& split, int pieces) {
  Mesh out;
  for (std::size_t k = 0; k < mesh.fractions.size(); ++k) {
    const int n = split[k] ? pieces : 1;
    for (int i = 0; i < n; ++i) out.fractions.push_back(mesh.fractions[k] / n);
  }
  return out;
}

}  // namespace vsaopt::collocation
