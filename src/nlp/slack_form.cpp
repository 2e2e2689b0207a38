#include "vsaopt/nlp/slack_form.hpp"

#include <algorithm>
#include <cmath>

namespace vsaopt::nlp {

SlackForm::SlackForm(const Nlp& nlp)
    : nlp_(nlp), nz_(nlp.variable_count()), m_(nlp.constraint_count()) {
  Vector zlo, zhi, ghi;
  nlp.variable_bounds(zlo, zhi);
  nlp.constraint_bounds(g_lo_, ghi);
  z_fixed_ = zlo;
  primal_of_z_.assign(static_cast<std::size_t>(nz_), -1);
  for (int j = 0; j < nz_; ++j) {
    if (zlo[j] == zhi[j]) continue;
    primal_of_z_[static_cast<std::size_t>(j)] = static_cast<int>(z_of_primal_.size());
    z_of_primal_.push_back(j);
  }
  free_ = static_cast<int>(z_of_primal_.size());
  for (int r = 0; r < m_; ++r)
    if (g_lo_[r] != ghi[r]) slack_row_.push_back(r);
  n_ = free_ + static_cast<int>(slack_row_.size());
  lo_.resize(n_);
  hi_.resize(n_);
  for (int p = 0; p < free_; ++p) {
    lo_[p] = zlo[z_of_primal_[static_cast<std::size_t>(p)]];
    hi_[p] = zhi[z_of_primal_[static_cast<std::size_t>(p)]];
  }
  for (std::size_t s = 0; s < slack_row_.size(); ++s) {
    lo_[free_ + static_cast<int>(s)] = g_lo_[slack_row_[s]];
    hi_[free_ + static_cast<int>(s)] = ghi[slack_row_[s]];
  }
  // Bounds the NLP writes as ±1e19 or beyond mean none (IPOPT's nlp_lower_bound_inf).
  for (int p = 0; p < n_; ++p) {
    if (lo_[p] <= -1e19) lo_[p] = -std::numeric_limits<double>::infinity();
    if (hi_[p] >= 1e19) hi_[p] = std::numeric_limits<double>::infinity();
  }
  raw_lo_ = lo_;
  raw_hi_ = hi_;
  row_scale_ = Vector::Ones(m_);

  for (const SparseEntry& e : nlp.hessian_structure()) {
    const int a = primal_of_z_[static_cast<std::size_t>(e.row)];
    const int b = primal_of_z_[static_cast<std::size_t>(e.col)];
    if (a < 0 || b < 0) {
      hessian_entry_.push_back(-1);
      continue;
    }
    hessian_entry_.push_back(static_cast<int>(entries_.size()));
    entries_.push_back({std::max(a, b), std::min(a, b)});
  }
  for (const SparseEntry& e : nlp.jacobian_structure()) {
    const int col = primal_of_z_[static_cast<std::size_t>(e.col)];
    if (col < 0) {
      jacobian_entry_.push_back(-1);
      continue;
    }
    jacobian_entry_.push_back(static_cast<int>(entries_.size()));
    entries_.push_back({n_ + e.row, col});
  }
  slack_entry0_ = static_cast<int>(entries_.size());
  for (std::size_t s = 0; s < slack_row_.size(); ++s)
    entries_.push_back({n_ + slack_row_[s], free_ + static_cast<int>(s)});
}

namespace {
constexpr double kMaxGradient = 100.0;     // IPOPT's nlp_scaling_max_gradient
constexpr double kMinScale = 1e-8;         // IPOPT's nlp_scaling_min_value
constexpr double kBoundRelaxation = 1e-8;  // IPOPT's bound_relax_factor
}  // namespace

void SlackForm::scale_at(const Vector& z) {
  Vector grad;
  nlp_.objective_gradient(z, grad);
  double gmax = 0.0;  // over the free variables: fixed ones leave the problem (IPOPT too)
  for (int p = 0; p < free_; ++p)
    gmax = std::max(gmax, std::abs(grad[z_of_primal_[static_cast<std::size_t>(p)]]));
  objective_scale_ =
      std::isfinite(gmax) && gmax > kMaxGradient ? std::max(kMinScale, kMaxGradient / gmax) : 1.0;
  std::vector<double> jac(nlp_.jacobian_structure().size());
  nlp_.jacobian_values(z, jac.data());
  Vector row_max = Vector::Zero(m_);
  const auto& s = nlp_.jacobian_structure();
  for (std::size_t k = 0; k < s.size(); ++k)
    if (std::isfinite(jac[k]) && primal_of_z_[static_cast<std::size_t>(s[k].col)] >= 0)
      row_max[s[k].row] = std::max(row_max[s[k].row], std::abs(jac[k]));
  for (int r = 0; r < m_; ++r)
    row_scale_[r] =
        row_max[r] > kMaxGradient ? std::max(kMinScale, kMaxGradient / row_max[r]) : 1.0;
  // Relaxed in the NLP's own units, then scaled (IPOPT's order): a row keeps its bound to
  // 1e-8 max(1, |bound|) whatever its scale.
  lo_ = raw_lo_;
  hi_ = raw_hi_;
  for (int p = 0; p < n_; ++p) {
    lo_[p] -= kBoundRelaxation * std::max(1.0, std::abs(lo_[p]));
    hi_[p] += kBoundRelaxation * std::max(1.0, std::abs(hi_[p]));
  }
  for (std::size_t i = 0; i < slack_row_.size(); ++i) {
    const int p = free_ + static_cast<int>(i);
    lo_[p] *= row_scale_[slack_row_[i]];
    hi_[p] *= row_scale_[slack_row_[i]];
  }
}

void SlackForm::variables(const Vector& x, Vector& z) const {
  z = z_fixed_;
  for (int p = 0; p < free_; ++p) z[z_of_primal_[static_cast<std::size_t>(p)]] = x[p];
}

Vector SlackForm::primal_of(const Vector& z, const Vector& g) const {
  Vector x(n_);
  for (int p = 0; p < free_; ++p) x[p] = z[z_of_primal_[static_cast<std::size_t>(p)]];
  for (std::size_t s = 0; s < slack_row_.size(); ++s)
    x[free_ + static_cast<int>(s)] = row_scale_[slack_row_[s]] * g[slack_row_[s]];
  return x;
}

void SlackForm::residuals(const Vector& x, const Vector& g, Vector& c) const {
  c = row_scale_.cwiseProduct(g - g_lo_);
  for (std::size_t s = 0; s < slack_row_.size(); ++s) {
    const int r = slack_row_[s];
    c[r] = row_scale_[r] * g[r] - x[free_ + static_cast<int>(s)];
  }
}

void SlackForm::gradient(const Vector& grad_z, Vector& gx) const {
  gx.setZero(n_);
  for (int p = 0; p < free_; ++p)
    gx[p] = objective_scale_ * grad_z[z_of_primal_[static_cast<std::size_t>(p)]];
}

void SlackForm::transpose_times(const std::vector<double>& jacobian, const Vector& y,
                                Vector& out) const {
  out.setZero(n_);
  const auto& s = nlp_.jacobian_structure();
  for (std::size_t k = 0; k < s.size(); ++k) {
    const int col = primal_of_z_[static_cast<std::size_t>(s[k].col)];
    if (col >= 0) out[col] += row_scale_[s[k].row] * jacobian[k] * y[s[k].row];
  }
  for (std::size_t i = 0; i < slack_row_.size(); ++i)
    out[free_ + static_cast<int>(i)] -= y[slack_row_[i]];
}

void SlackForm::bound_multipliers(const Vector& zl, const Vector& zu, const Vector& grad_z,
                                  const std::vector<double>& jacobian, const Vector& y,
                                  Vector& lower_z, Vector& upper_z) const {
  const Vector y_nlp = unscaled_multipliers(y);
  Vector dual = grad_z;  // ∇f + Jᵀy over all the NLP's variables, in its own scale
  const auto& s = nlp_.jacobian_structure();
  for (std::size_t k = 0; k < s.size(); ++k) dual[s[k].col] += jacobian[k] * y_nlp[s[k].row];
  lower_z = dual.cwiseMax(0.0);
  upper_z = (-dual).cwiseMax(0.0);
  for (int p = 0; p < free_; ++p) {
    const int j = z_of_primal_[static_cast<std::size_t>(p)];
    lower_z[j] = zl[p] / objective_scale_;
    upper_z[j] = zu[p] / objective_scale_;
  }
}

}  // namespace vsaopt::nlp
