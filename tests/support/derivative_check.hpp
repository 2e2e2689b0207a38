#pragma once
// The one derivative checker of the test suite (DESIGN.md, "Tests"): central differences
// against an analytic Jacobian.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>

namespace vsaopt::testing {

/// Central-difference Jacobian of fun at x with relative step h (scaled by max(1, |x_i|)).
/// Truncation error O(h²)·|f'''| and rounding error O(ε/h)·|f|; h = 1e-6 balances the two near
/// 1e-10 relative for the smooth functions here.
inline Eigen::MatrixXd central_difference(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& fun, const Eigen::VectorXd& x,
    double h = 1e-6) {
  const Eigen::VectorXd f0 = fun(x);
  Eigen::MatrixXd jac(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double step = h * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += step;
    xm[i] -= step;
    jac.col(i) = (fun(xp) - fun(xm)) / (2.0 * step);
  }
  return jac;
}

/// max |analytic − numeric| / max(1, max |numeric|): the error relative to the Jacobian's size.
inline double jacobian_error(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric) {
  const double scale = std::max(1.0, numeric.cwiseAbs().maxCoeff());
  return (analytic - numeric).cwiseAbs().maxCoeff() / scale;
}

}  // namespace vsaopt::testing
