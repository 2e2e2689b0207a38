#pragma once
// Dense views of an NLP's sparse derivatives, and the reference they are checked against:
// central differences of the constraints and of the Lagrangian's gradient (derivative_check.hpp).

#include <Eigen/Core>
#include <vector>

#include "support/derivative_check.hpp"
#include "vsaopt/collocation/nlp.hpp"

namespace vsaopt::testing {

/// The constraint Jacobian at z, dense.
inline Eigen::MatrixXd dense_jacobian(const collocation::Nlp& nlp, const Eigen::VectorXd& z) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nlp.constraint_count(), nlp.variable_count());
  std::vector<double> values(nlp.jacobian_structure().size());
  nlp.jacobian_values(z, values.data());
  for (std::size_t k = 0; k < values.size(); ++k)
    J(nlp.jacobian_structure()[k].row, nlp.jacobian_structure()[k].col) += values[k];
  return J;
}

/// ∇F + Jᵀμ at z.
inline Eigen::VectorXd lagrangian_gradient(const collocation::Nlp& nlp, const Eigen::VectorXd& z,
                                           const Eigen::VectorXd& mu) {
  Eigen::VectorXd grad;
  nlp.objective_gradient(z, grad);
  return grad + dense_jacobian(nlp, z).transpose() * mu;
}

/// The Lagrangian's Hessian at (z, μ) from the NLP's lower triangle, dense and symmetric; entries
/// outside the structure stay zero, so a comparison with central differences also checks that
/// the structure misses nothing.
inline Eigen::MatrixXd dense_hessian(const collocation::Nlp& nlp, const Eigen::VectorXd& z,
                                     const Eigen::VectorXd& mu) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nlp.variable_count(), nlp.variable_count());
  std::vector<double> h(nlp.hessian_structure().size());
  nlp.hessian_values(z, 1.0, mu, h.data());
  for (std::size_t k = 0; k < h.size(); ++k) {
    const auto e = nlp.hessian_structure()[k];
    H(e.row, e.col) += h[k];
    if (e.row != e.col) H(e.col, e.row) += h[k];
  }
  return H;
}

/// Whether every structural entry of the Hessian lies in its lower triangle.
inline bool hessian_is_lower(const collocation::Nlp& nlp) {
  for (const auto& e : nlp.hessian_structure())
    if (e.row < e.col) return false;
  return true;
}

/// The errors of the constraint Jacobian and of the Hessian at (z, μ) against central
/// differences, relative to their sizes (jacobian_error).
struct NlpDerivativeErrors {
  double jacobian = 0.0;
  double hessian = 0.0;
};
inline NlpDerivativeErrors nlp_derivative_errors(const collocation::Nlp& nlp,
                                                 const Eigen::VectorXd& z,
                                                 const Eigen::VectorXd& mu) {
  auto g_of = [&](const Eigen::VectorXd& zz) {
    Eigen::VectorXd g;
    nlp.constraints(zz, g);
    return g;
  };
  auto grad_of = [&](const Eigen::VectorXd& zz) { return lagrangian_gradient(nlp, zz, mu); };
  return {jacobian_error(dense_jacobian(nlp, z), central_difference(g_of, z)),
          jacobian_error(dense_hessian(nlp, z, mu), central_difference(grad_of, z))};
}

}  // namespace vsaopt::testing
