#include "vsaopt/pmp/linear_costates.hpp"

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

namespace vsaopt::pmp {

LinearCostates::LinearCostates(Matrix a, Matrix b, Vector c, double t_f)
    : a_(std::move(a)), b_(std::move(b)), c_(std::move(c)), t_f_(t_f) {
  modal_ = ModalSwitching::build(a_, b_.col(0), c_);
  if (modal_) {
    radius_ = modal_->spectral_radius();
  } else {
    const Eigen::VectorXcd eig = a_.eigenvalues();
    radius_ = eig.size() ? eig.cwiseAbs().maxCoeff() : 0.0;
  }
}

Vector LinearCostates::lambda(double t) const { return (a_.transpose() * (t_f_ - t)).exp() * c_; }

double LinearCostates::switching(double t) const {
  return modal_ ? modal_->at(t_f_ - t) : switching_by_exponential(t);
}

double LinearCostates::switching_by_exponential(double t) const { return b_.col(0).dot(lambda(t)); }

Vector LinearCostates::integral_from_final(double tau) const {
  const Eigen::Index n = a_.rows();
  Matrix aug = Matrix::Zero(n + 1, n + 1);
  aug.topLeftCorner(n, n) = a_.transpose() * tau;
  aug.block(0, n, n, 1) = c_ * tau;
  return aug.exp().block(0, n, n, 1);
}

double LinearCostates::switching_integral(double t0, double t1) const {
  if (modal_) return modal_->integral(t_f_ - t1, t_f_ - t0);
  // τ = t_f − t runs backwards: ∫_{t0}^{t1} s dt = b ᵀ (G(t_f − t0) − G(t_f − t1)).
  return b_.col(0).dot(integral_from_final(t_f_ - t0) - integral_from_final(t_f_ - t1));
}

Matrix LinearCostates::sample_costates(int cells) const {
  Matrix out(cells + 1, c_.size());
  const Matrix step = (a_.transpose() * (t_f_ / cells)).exp();
  Vector lam = c_;
  for (int k = cells; k >= 0; --k) {
    out.row(k) = lam.transpose();
    lam = step * lam;
  }
  return out;
}

std::vector<double> LinearCostates::sample_switching(int cells) const {
  const Vector s = sample_costates(cells) * b_.col(0);
  return {s.data(), s.data() + s.size()};
}

}  // namespace vsaopt::pmp
