#pragma once
/// @file
/// An `Nlp` in the form the interior-point iteration works on (docs/theory.md §11):
///
///   minimize f(x)  subject to  c(x) = 0,  l ≤ x ≤ u,
///
/// with x = (the NLP's variables that are not fixed by equal bounds, one slack s_r per row
/// with g_lo < g_hi), c_r = g_r(z) − g_lo,r on equality rows and c_r = g_r(z) − s_r on the
/// others. Fixed variables keep their value and leave the problem (IPOPT's
/// `fixed_variable_treatment make_parameter`). Also the Newton matrix's pattern in this
/// numbering: the Hessian's lower triangle, then J and the slacks' −1 below it.
///
/// As IPOPT does by default (its `nlp_scaling_method gradient-based` and `bound_relax_factor`),
/// f and each row of c are scaled so that their gradients at the start are at most 100 in
/// magnitude, and every bound is relaxed by 1e-8 max(1, |bound|): the iteration works on the
/// scaled problem; multipliers go in and out in the NLP's own scale.

#include <vector>

#include "vsaopt/collocation/nlp.hpp"

namespace vsaopt::nlp {

using collocation::Nlp;
using collocation::SparseEntry;
using collocation::Vector;

class SlackForm {
 public:
  explicit SlackForm(const Nlp& nlp);

  /// Scales from the gradients at z, scaled and relaxed bounds. Call once, before the others.
  void scale_at(const Vector& z);
  double objective_scale() const { return objective_scale_; }
  /// The scale of the row of the NLP's Jacobian entry k.
  double jacobian_scale(std::size_t k) const {
    return row_scale_[nlp_.jacobian_structure()[k].row];
  }
  /// The multipliers the NLP's Hessian takes (of its own g, for objective factor d_f) from
  /// those of the scaled rows, and back and forth between the scaled and the NLP's multipliers.
  Vector hessian_multipliers(const Vector& y) const { return row_scale_.cwiseProduct(y); }
  Vector unscaled_multipliers(const Vector& y) const {
    return row_scale_.cwiseProduct(y) / objective_scale_;
  }
  Vector scaled_multipliers(const Vector& y) const {
    return objective_scale_ * y.cwiseQuotient(row_scale_);
  }
  /// max |c_r| in the NLP's own units.
  double unscaled_violation(const Vector& c) const {
    return c.size() ? c.cwiseQuotient(row_scale_).lpNorm<Eigen::Infinity>() : 0.0;
  }

  const Nlp& nlp() const { return nlp_; }
  int primal() const { return n_; }  ///< unknowns x (free variables and slacks)
  int free_variables() const { return free_; }
  /// The NLP's variable j in x's numbering (−1 if it is fixed).
  int primal_of_variable(int j) const { return primal_of_z_[static_cast<std::size_t>(j)]; }
  /// The row of slack s (x's entry free_variables() + s).
  int row_of_slack(int s) const { return slack_row_[static_cast<std::size_t>(s)]; }
  int rows() const { return m_; }              ///< constraints c
  const Vector& lower() const { return lo_; }  ///< l (−∞ where none)
  const Vector& upper() const { return hi_; }  ///< u (+∞ where none)

  /// The NLP's variables at x (fixed ones at their value).
  void variables(const Vector& x, Vector& z) const;
  /// x from the NLP's variables and row values: slacks = g (not yet pushed into their bounds).
  Vector primal_of(const Vector& z, const Vector& g) const;
  /// c(x), from g(z) already evaluated.
  void residuals(const Vector& x, const Vector& g, Vector& c) const;
  /// ∇f in x's numbering, from the NLP's gradient.
  void gradient(const Vector& grad_z, Vector& gx) const;
  /// Jᵀ y in x's numbering, from the NLP's Jacobian values.
  void transpose_times(const std::vector<double>& jacobian, const Vector& y, Vector& out) const;
  /// Bound multipliers of the NLP's variables (IPOPT's sign, both ≥ 0, the NLP's scale) from
  /// those of x; a fixed variable's from the dual residual ∇f + Jᵀy at it.
  void bound_multipliers(const Vector& zl, const Vector& zu, const Vector& grad_z,
                         const std::vector<double>& jacobian, const Vector& y, Vector& lower_z,
                         Vector& upper_z) const;

  /// The Newton matrix's entries (lower triangle) in the KktSystem's numbering: Hessian
  /// entries first (`hessian_entry(k)` for the NLP's k-th, −1 when it touches a fixed
  /// variable), then the Jacobian's (`jacobian_entry(k)`), then one −1 per slack.
  const std::vector<SparseEntry>& kkt_entries() const { return entries_; }
  int hessian_entry(std::size_t k) const { return hessian_entry_[k]; }
  int jacobian_entry(std::size_t k) const { return jacobian_entry_[k]; }
  int slack_entry(int s) const { return slack_entry0_ + s; }
  int slacks() const { return n_ - free_; }

 private:
  const Nlp& nlp_;
  int nz_, m_, free_, n_;
  Vector z_fixed_, lo_, hi_, g_lo_, raw_lo_, raw_hi_, row_scale_;
  double objective_scale_ = 1.0;
  std::vector<int> primal_of_z_, z_of_primal_, slack_row_;
  std::vector<int> hessian_entry_, jacobian_entry_;
  int slack_entry0_ = 0;
  std::vector<SparseEntry> entries_;
};

}  // namespace vsaopt::nlp
