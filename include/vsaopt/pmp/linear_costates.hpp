#pragma once
/// @file
/// Costates of a linear model with a linear terminal objective, in closed form.

#include <optional>

#include "vsaopt/model/dynamics.hpp"
#include "vsaopt/pmp/modal_switching.hpp"

namespace vsaopt::pmp {

using model::Matrix;
using model::Vector;

/// For ẋ = A x + B u and J = cᵀ x(t_f), the adjoint system λ̇ = −∂H/∂x = −Aᵀλ (eq. 8) with
/// λ(t_f) = ∂h/∂x = c (eq. 6) is solved by
/// @f[ \lambda(t) = e^{A^T (t_f - t)} c, @f]
/// and the switching function of input j is s_j(t) = ∂H/∂u_j = b_jᵀ λ(t).
/// A and B come from the model's own Jacobian, never from the paper's tables.
class LinearCostates {
 public:
  LinearCostates(Matrix a, Matrix b, Vector c, double t_f);

  double final_time() const { return t_f_; }
  const Matrix& A() const { return a_; }
  const Matrix& B() const { return b_; }

  /// The modal form of s, if A is diagonalizable with well-conditioned eigenvectors; then
  /// `switching` and `switching_integral` use it (O(n) instead of a matrix exponential).
  const std::optional<ModalSwitching>& modal() const { return modal_; }

  /// λ(t), exact up to the matrix exponential's rounding.
  Vector lambda(double t) const;
  /// s(t) = b₀ᵀ λ(t) for the first input.
  double switching(double t) const;
  /// ∫_{t0}^{t1} s(t) dt, exactly, from one augmented exponential:
  /// exp([[Aᵀ, c], [0, 0]] τ) holds ∫₀^τ e^{Aᵀσ} c dσ in its last column.
  double switching_integral(double t0, double t1) const;
  /// s at t_k = k t_f / cells, k = 0 … cells, by the recurrence λ(t − Δ) = e^{AᵀΔ} λ(t) from
  /// λ(t_f) = c (one exponential for the whole grid).
  std::vector<double> sample_switching(int cells) const;
  /// λ at the same grid, row k = λ(t_k)ᵀ.
  Matrix sample_costates(int cells) const;
  /// Largest |λ| of A: the fastest rate at which s can change.
  double spectral_radius() const { return radius_; }

 private:
  Vector integral_from_final(double tau) const;  // ∫₀^τ e^{Aᵀσ} c dσ

  double switching_by_exponential(double t) const;

  Matrix a_, b_;
  Vector c_;
  std::optional<ModalSwitching> modal_;
  double t_f_;
  double radius_;
};

}  // namespace vsaopt::pmp
