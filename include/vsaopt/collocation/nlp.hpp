#pragma once
/// @file
/// A plain nonlinear program, the form a transcription hands to a solver:
///
///   minimize F(z)  subject to  z_lo ≤ z ≤ z_hi,  g_lo ≤ g(z) ≤ g_hi,
///
/// with a sparse constraint Jacobian and, optionally, the Hessian of the Lagrangian
/// σ ∇²F + Σ μ_i ∇²g_i. Nothing here knows about IPOPT (ipopt_adapter.hpp does).

#include <Eigen/Core>
#include <vector>

namespace vsaopt::collocation {

using Vector = Eigen::VectorXd;

/// Position (row, column) of one structurally non-zero entry of a sparse matrix.
struct SparseEntry {
  int row = 0;
  int col = 0;
};

class Nlp {
 public:
  virtual ~Nlp() = default;

  virtual int variable_count() const = 0;
  virtual int constraint_count() const = 0;

  virtual void variable_bounds(Vector& lo, Vector& hi) const = 0;
  virtual void constraint_bounds(Vector& lo, Vector& hi) const = 0;

  virtual double objective(const Vector& z) const = 0;
  virtual void objective_gradient(const Vector& z, Vector& gradient) const = 0;
  virtual void constraints(const Vector& z, Vector& g) const = 0;

  /// The Jacobian's non-zeros, fixed for the life of the NLP; values come in the same order.
  virtual const std::vector<SparseEntry>& jacobian_structure() const = 0;
  virtual void jacobian_values(const Vector& z, double* values) const = 0;

  /// False if the solver must approximate second derivatives itself (quasi-Newton).
  virtual bool has_hessian() const { return false; }
  /// Lower triangle (row ≥ col) of the Lagrangian's Hessian.
  virtual const std::vector<SparseEntry>& hessian_structure() const {
    static const std::vector<SparseEntry> none;
    return none;
  }
  virtual void hessian_values(const Vector& /*z*/, double /*objective_factor*/,
                              const Vector& /*multipliers*/, double* /*values*/) const {}
};

/// A primal–dual point: what a solve returns and what a warm start begins from.
struct NlpPoint {
  Vector z;            ///< variables
  Vector multipliers;  ///< of the constraints g (IPOPT's sign: L = F + μᵀ g)
  Vector bound_lower;  ///< multipliers of z ≥ z_lo
  Vector bound_upper;  ///< multipliers of z ≤ z_hi
};

}  // namespace vsaopt::collocation
