#pragma once
/// @file
/// Exact propagation of a linear model ẋ = A x + B u over one arc by the matrix exponential —
/// no time stepping, so the only error is the exponential's rounding.

#include "vsaopt/model/dynamics.hpp"

namespace vsaopt::sim {

using model::ConstVectorRef;
using model::Matrix;
using model::Vector;
using model::VectorRef;

class ExactPropagator {
 public:
  /// Reads A = ∂f/∂x and B = ∂f/∂u from the model. Throws std::invalid_argument if the model is
  /// not linear.
  explicit ExactPropagator(const model::Dynamics& model);

  const Matrix& A() const { return a_; }
  const Matrix& B() const { return b_; }

  /// x(h) from x(0) = x under u(t) = u0 + t·rate, via the exponential of the augmented matrix
  /// @f[ \begin{bmatrix} A & Bu_0 & B\,\mathrm{rate} \\ 0 & 0 & 0 \\ 0 & 1 & 0 \end{bmatrix} h,
  ///     \quad z = [x;\,1;\,t] @f]
  /// so the forced response ∫ e^{A(h−s)} B u(s) ds comes out of the same exponential.
  void propagate(const ConstVectorRef& x, const ConstVectorRef& u0, const ConstVectorRef& rate,
                 double h, VectorRef out);

  /// The augmented exponential E(h) of `propagate` for one arc's control. Because the augmented
  /// system is autonomous, E(h) also advances z(τ) to z(τ + h) anywhere on the arc, so a uniform
  /// grid on an arc costs one exponential and one product per point.
  Matrix step_matrix(const ConstVectorRef& u0, const ConstVectorRef& rate, double h);
  /// x(τ + h) from x(τ), where `step` = step_matrix(u0, rate, h) and τ is the time since the arc
  /// started.
  void advance(const Matrix& step, const ConstVectorRef& x, double tau, VectorRef out) const;

  /// The state transition matrix Φ(h) = e^{A h}.
  Matrix transition(double h) const;

 private:
  Matrix a_, b_;
  Matrix augmented_, exponential_;  // workspace, sized once
};

}  // namespace vsaopt::sim
