#pragma once
/// @file
/// The primal–dual Newton system of an interior-point iteration (docs/theory.md §11),
///
///   K = [ W + Σ + δ_w I      Jᵀ   ]
///       [      J          −δ_c I  ],
///
/// factorized as L D Lᵀ in a fill-reducing (AMD) order without pivoting. On a collocation NLP
/// the rows of one stage touch only their neighbours', so AMD finds the stage order and the
/// factor is block-banded; a free t_f, one column coupling every stage, is ordered last (the
/// bordered system). Without pivoting a zero pivot can appear wherever a constraint row is
/// eliminated before its variables, so the factor is of K plus a tiny static regularization
/// (+ε on the primal, −ε on the dual diagonal: a quasi-definite matrix factorizes in any
/// order), and each solve is refined iteratively against K itself.

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <vector>

#include "vsaopt/collocation/nlp.hpp"

namespace vsaopt::nlp {

using collocation::SparseEntry;
using collocation::Vector;

/// Counts of positive, negative and zero pivots: the inertia of the factored matrix (Sylvester).
struct Inertia {
  int positive = 0;
  int negative = 0;
  int zero = 0;
};

class KktSystem {
 public:
  /// `primal` unknowns first, then `dual` ones; `entries` are the off-diagonal and diagonal
  /// positions that values will be added to, in the lower triangle (row ≥ col). Every diagonal
  /// is present whether listed or not.
  KktSystem(int primal, int dual, const std::vector<SparseEntry>& entries);

  int primal() const { return primal_; }
  int dual() const { return dual_; }

  /// Sets every value to zero, before the `add`s of an iteration.
  void clear();
  /// Adds `v` to entry `k` of the constructor's list.
  void add(int k, double v) { values_[slot_[static_cast<std::size_t>(k)]] += v; }
  void add_diagonal(int i, double v) { values_[diagonal_slot_[static_cast<std::size_t>(i)]] += v; }

  /// Factorizes K with these regularizations; false if a pivot was exactly zero or not
  /// finite. The inertia is then that of K (the static ε is far below any pivot that matters).
  bool factorize(double delta_w, double delta_c);
  Inertia inertia() const { return inertia_; }

  /// Solves K d = rhs with the last factorization, refined against K until the residual is
  /// at rounding level (at most `kMaxRefinements` steps). Returns the final relative residual
  /// ‖K d − rhs‖∞ / ‖rhs‖∞.
  /// Where K is so close to singular that refinement cannot reach `kAccurate` (a problem
  /// that is flat in some direction, as a command during a torque clip), the solve is of the
  /// factored matrix K + diag(ε I, −ε I) itself instead; `regularized()` says so.
  double solve(const Vector& rhs, Vector& d) const;
  bool regularized() const { return regularized_; }
  /// ‖K d − rhs‖∞ / ‖rhs‖∞ of the last solve's d against K itself (≈ 1: K is singular along d).
  double unregularized_residual() const { return unregularized_residual_; }
  static constexpr double kAccurate = 1e-10;

  /// K (with the last δ_w, δ_c) times v.
  void multiply(const Vector& v, Vector& out) const;

  /// ε of the static regularization. Each refinement step shrinks the error by about
  /// ε ‖K⁻¹‖; measured on collocation NLPs (docs/performance.md): 1e-8 needs 4–8 steps to
  /// rounding level and gave the fewest iterations; 1e-9 and 1e-10 let rounding in the
  /// factor (pivots as small as ε) flip the inertia test, 1e-6 made refinement stall.
  static constexpr double kStaticRegularization = 1e-8;
  static constexpr int kMaxRefinements = 10;
  /// Refinement stops at this relative residual.
  static constexpr double kRefined = 1e-15;

 private:
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  int primal_, dual_;
  SparseMatrix matrix_;       // lower triangle of K without any δ
  SparseMatrix factored_;     // the same plus δ and ε, the matrix handed to the factorization
  double* values_ = nullptr;  // matrix_'s value array
  std::vector<int> slot_, diagonal_slot_;
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
  double refine(const Vector& rhs, Vector& d, double static_shift) const;
  double delta_w_ = 0.0, delta_c_ = 0.0;
  mutable bool regularized_ = false;
  mutable Vector residual_, trial_, correction_;  // solve()'s scratch
  mutable double unregularized_residual_ = 0.0;
  Inertia inertia_;
};

}  // namespace vsaopt::nlp
