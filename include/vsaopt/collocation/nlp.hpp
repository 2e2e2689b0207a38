#pragma once
/// @file
/// A plain nonlinear program, the form a transcription hands to a solver:
///
///   minimize F(z)  subject to  z_lo ≤ z ≤ z_hi,  g_lo ≤ g(z) ≤ g_hi,
///
/// with a sparse constraint Jacobian and, optionally, the Hessian of the Lagrangian
/// σ ∇²F + Σ μ_i ∇²g_i. Nothing here knows about IPOPT (ipopt_adapter.hpp does).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/ocp/status.hpp"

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
  /// True if F is quadratic and g affine (the Hessian is constant): a QP.
  virtual bool is_quadratic() const { return false; }
};

/// A primal–dual point: what a solve returns and what a warm start begins from.
struct NlpPoint {
  Vector z;            ///< variables
  Vector multipliers;  ///< of the constraints g (IPOPT's sign: L = F + μᵀ g)
  Vector bound_lower;  ///< multipliers of z ≥ z_lo
  Vector bound_upper;  ///< multipliers of z ≤ z_hi
};

/// Settings shared by the NLP solvers (the project's interior-point solver, nlp/, and IPOPT).
struct NlpSettings {
  double tolerance = 1e-9;  ///< the scaled KKT error at which a solve has converged (IPOPT's `tol`)
  int max_iterations = 3000;  ///< IPOPT's `max_iter`
  double max_cpu_time_s = 120.0;
  int print_level = 0;      ///< 0 = silent; 5 = an iteration log on stdout
  bool warm_start = false;  ///< start from the multipliers in `start` too
  /// Checked after every iteration: past the deadline the solver stops with its current
  /// iterate; progress hears of every iteration (q̇ = −F, feasible when the primal
  /// infeasibility is below `tolerance`).
  ocp::RunControl run;
};

struct NlpResult {
  ocp::Status status = ocp::Status::failed;
  std::string message;  ///< the solver's return code in words, when it is not plain success
  NlpPoint point;
  double objective = 0.0;
  int iterations = 0;
  const char* solver = "";  ///< which solver produced the point: "internal" or "IPOPT"
};

}  // namespace vsaopt::collocation
