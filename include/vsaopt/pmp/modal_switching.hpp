#pragma once
/// @file
/// The switching function of a linear model as a sum of exponentials, for fast exact evaluation.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "vsaopt/model/dynamics.hpp"
#include "vsaopt/sim/control_schedule.hpp"

namespace vsaopt::pmp {

/// With A = V D V⁻¹ diagonalizable, β = V⁻¹ b and γ = Vᵀ c, the switching function at
/// τ = t_f − t is
/// @f[ s(\tau) = b^T e^{A^T \tau} c = \sum_i \gamma_i \beta_i e^{d_i \tau}, @f]
/// so s, its integrals and the forward response to a piecewise-constant input each cost O(n) per
/// evaluation instead of a matrix exponential. Only built when V is well conditioned.
class ModalSwitching {
 public:
  /// nullopt if A is defective or its eigenvectors are worse conditioned than `max_condition`
  /// (then rounding would be amplified by up to that factor).
  static std::optional<ModalSwitching> build(const model::Matrix& a, const model::Vector& b,
                                             const model::Vector& c, double max_condition = 1e6);

  /// s at τ = t_f − t.
  double at(double tau) const;
  /// s and ds/dτ at τ, sharing one exponential per mode (for Newton refinement).
  std::pair<double, double> value_and_slope(double tau) const;
  /// ∫_{τ0}^{τ1} s(τ) dτ.
  double integral(double tau0, double tau1) const;
  /// cᵀx(t_f) for x(0) = 0 and a piecewise-constant input, propagated forward in modal
  /// coordinates z = V⁻¹x (ż = D z + β u): the state-side value, computed without s.
  double terminal_response(const sim::ControlSchedule& control) const;
  /// Grid points τ_k (ascending from 0 to t_f) fine enough that a zero of s cannot hide between
  /// two of them: spacing a quarter radian of the fastest mode still significant at τ, so the
  /// fast, quickly decaying motor modes are resolved only where they matter. Values of s are
  /// returned in `values`.
  std::vector<double> bracketing_grid(double t_f, double phase_per_cell, int min_cells,
                                      std::vector<double>& values) const;
  double spectral_radius() const;
  /// Σ |γ_i β_i|: the size s can have; s ≡ 0 exactly when every term vanishes.
  double weight_sum() const;
  double condition() const { return condition_; }

 private:
  Eigen::VectorXcd d_, beta_, gamma_;
  double condition_ = 1.0;
};

}  // namespace vsaopt::pmp
