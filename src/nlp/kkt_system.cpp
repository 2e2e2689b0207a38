#include "vsaopt/nlp/kkt_system.hpp"

#include <algorithm>
#include <cmath>

namespace vsaopt::nlp {
namespace {

/// Position of (row, col) in a compressed column-major matrix's value array.
int slot_of(const Eigen::SparseMatrix<double, Eigen::ColMajor, int>& a, int row, int col) {
  const int* begin = a.innerIndexPtr() + a.outerIndexPtr()[col];
  const int* end = a.innerIndexPtr() + a.outerIndexPtr()[col + 1];
  const int* it = std::lower_bound(begin, end, row);
  return static_cast<int>(it - a.innerIndexPtr());
}

}  // namespace

KktSystem::KktSystem(int primal, int dual, const std::vector<SparseEntry>& entries)
    : primal_(primal), dual_(dual) {
  const int size = primal + dual;
  std::vector<Eigen::Triplet<double, int>> triplets;
  triplets.reserve(entries.size() + static_cast<std::size_t>(size));
  for (const SparseEntry& e : entries) triplets.emplace_back(e.row, e.col, 0.0);
  for (int i = 0; i < size; ++i) triplets.emplace_back(i, i, 0.0);
  matrix_.resize(size, size);
  matrix_.setFromTriplets(triplets.begin(), triplets.end());
  matrix_.makeCompressed();
  values_ = matrix_.valuePtr();
  slot_.reserve(entries.size());
  for (const SparseEntry& e : entries) slot_.push_back(slot_of(matrix_, e.row, e.col));
  diagonal_slot_.resize(static_cast<std::size_t>(size));
  for (int i = 0; i < size; ++i)
    diagonal_slot_[static_cast<std::size_t>(i)] = slot_of(matrix_, i, i);
  factored_ = matrix_;
  ldlt_.analyzePattern(factored_);  // the ordering and the factor's pattern, once per NLP
}

void KktSystem::clear() { std::fill_n(values_, matrix_.nonZeros(), 0.0); }

bool KktSystem::factorize(double delta_w, double delta_c) {
  delta_w_ = delta_w;
  delta_c_ = delta_c;
  std::copy_n(values_, matrix_.nonZeros(), factored_.valuePtr());
  double* f = factored_.valuePtr();
  for (int i = 0; i < primal_; ++i)
    f[diagonal_slot_[static_cast<std::size_t>(i)]] += delta_w + kStaticRegularization;
  for (int i = primal_; i < primal_ + dual_; ++i)
    f[diagonal_slot_[static_cast<std::size_t>(i)]] -= delta_c + kStaticRegularization;
  ldlt_.factorize(factored_);
  inertia_ = {};
  if (ldlt_.info() != Eigen::Success) {
    inertia_.zero = 1;
    return false;
  }
  const Eigen::VectorXd& d = ldlt_.vectorD();
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d[i])) {
      inertia_.zero = 1;
      return false;
    }
    if (d[i] > 0)
      ++inertia_.positive;
    else if (d[i] < 0)
      ++inertia_.negative;
    else
      ++inertia_.zero;
  }
  return inertia_.zero == 0;
}

void KktSystem::multiply(const Vector& v, Vector& out) const {
  out.noalias() = matrix_.selfadjointView<Eigen::Lower>() * v;
  out.head(primal_) += delta_w_ * v.head(primal_);
  out.tail(dual_) -= delta_c_ * v.tail(dual_);
}

double KktSystem::refine(const Vector& rhs, Vector& d, double static_shift) const {
  const double norm = rhs.lpNorm<Eigen::Infinity>();
  const double scale = norm > 0.0 ? norm : 1.0;
  // Scratch kept between calls: the solve runs several times per iteration.
  Vector& residual = residual_;
  Vector& trial = trial_;
  residual.resize(rhs.size());
  auto residual_of = [&](const Vector& x) {
    multiply(x, residual);
    if (static_shift != 0.0) {
      residual.head(primal_) += static_shift * x.head(primal_);
      residual.tail(dual_) -= static_shift * x.tail(dual_);
    }
    residual = rhs - residual;
    return residual.lpNorm<Eigen::Infinity>() / scale;
  };
  d = ldlt_.solve(rhs);
  double r = residual_of(d);
  for (int step = 0; step < kMaxRefinements && r > kRefined; ++step) {
    correction_ = ldlt_.solve(residual);
    trial = d + correction_;
    const double r_trial = residual_of(trial);
    if (!(r_trial < r)) break;  // no longer helping (rounding level, or K nearly singular)
    d.swap(trial);
    r = r_trial;
  }
  return r;
}

double KktSystem::solve(const Vector& rhs, Vector& d) const {
  regularized_ = false;
  const double r = refine(rhs, d, 0.0);
  unregularized_residual_ = r;
  if (r <= kAccurate) return r;
  // K is too close to singular for the factor of K + ε to converge on it: the step of the
  // regularized system K + diag(ε, −ε) instead, a proximal step of size ε.
  regularized_ = true;
  const double r_regularized = refine(rhs, d, kStaticRegularization);
  multiply(d, trial_);
  const double norm = rhs.lpNorm<Eigen::Infinity>();
  unregularized_residual_ = (trial_ - rhs).lpNorm<Eigen::Infinity>() / (norm > 0.0 ? norm : 1.0);
  return r_regularized;
}

}  // namespace vsaopt::nlp
