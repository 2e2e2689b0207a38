#include "vsaopt/pmp/costates_along.hpp"

#include <unsupported/Eigen/MatrixFunctions>

namespace vsaopt::pmp {

model::Matrix costates_along(const model::Dynamics& model, const sim::Trajectory& tr, int first,
                             int last, const model::Vector& terminal) {
  const int n = model.state_dim();
  model::Matrix lambda(last - first + 1, n);
  model::Vector l = terminal;
  lambda.row(last - first) = l.transpose();
  model::Matrix fx(n, n), fu(n, model.input_dim());
  for (int k = last - 1; k >= first; --k) {
    const model::Vector x = 0.5 * (tr.x.row(k) + tr.x.row(k + 1)).transpose();
    const model::Vector u = 0.5 * (tr.u.row(k) + tr.u.row(k + 1)).transpose();
    model.jacobians(x, u, model.mode_at(x, u), fx, fu);
    const double h = tr.t[static_cast<std::size_t>(k) + 1] - tr.t[static_cast<std::size_t>(k)];
    l = (fx.transpose() * h).exp() * l;
    lambda.row(k - first) = l.transpose();
  }
  return lambda;
}

}  // namespace vsaopt::pmp
