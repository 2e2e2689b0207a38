#include "vsaopt/pmp/modal_switching.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <complex>

namespace vsaopt::pmp {
namespace {

using Complex = std::complex<double>;

/// (e^z − 1)/z, accurate for small |z| (a zero eigenvalue is the rigid-body mode of every joint).
Complex phi1(Complex z) {
  if (std::abs(z) < 1e-5) return 1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0));
  return (std::exp(z) - 1.0) / z;
}

}  // namespace

std::optional<ModalSwitching> ModalSwitching::build(const model::Matrix& a, const model::Vector& b,
                                                    const model::Vector& c, double max_condition) {
  Eigen::EigenSolver<model::Matrix> es(a);
  if (es.info() != Eigen::Success) return std::nullopt;
  const Eigen::MatrixXcd v = es.eigenvectors();
  const Eigen::FullPivLU<Eigen::MatrixXcd> lu(v);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::MatrixXcd v_inv = lu.inverse();
  ModalSwitching m;
  m.condition_ =
      v.cwiseAbs().colwise().sum().maxCoeff() * v_inv.cwiseAbs().colwise().sum().maxCoeff();
  if (!(m.condition_ <= max_condition)) return std::nullopt;
  m.d_ = es.eigenvalues();
  m.beta_ = v_inv * b.cast<Complex>();
  m.gamma_ = v.transpose() * c.cast<Complex>();
  return m;
}

double ModalSwitching::at(double tau) const {
  Complex sum = 0.0;
  for (Eigen::Index i = 0; i < d_.size(); ++i) sum += gamma_[i] * beta_[i] * std::exp(d_[i] * tau);
  return sum.real();
}

std::pair<double, double> ModalSwitching::value_and_slope(double tau) const {
  Complex value = 0.0, slope = 0.0;
  for (Eigen::Index i = 0; i < d_.size(); ++i) {
    const Complex term = gamma_[i] * beta_[i] * std::exp(d_[i] * tau);
    value += term;
    slope += d_[i] * term;
  }
  return {value.real(), slope.real()};
}

double ModalSwitching::integral(double tau0, double tau1) const {
  // ∫_{τ0}^{τ1} e^{dτ} dτ = e^{dτ0} (τ1 − τ0) φ1(d (τ1 − τ0)).
  const double h = tau1 - tau0;
  Complex sum = 0.0;
  for (Eigen::Index i = 0; i < d_.size(); ++i)
    sum += gamma_[i] * beta_[i] * std::exp(d_[i] * tau0) * h * phi1(d_[i] * h);
  return sum.real();
}

double ModalSwitching::terminal_response(const sim::ControlSchedule& control) const {
  Eigen::VectorXcd z = Eigen::VectorXcd::Zero(d_.size());
  for (int k = 0; k < control.segment_count(); ++k) {
    const double h = control.end(k) - control.start(k);
    const double u = control.value(k)[0];
    for (Eigen::Index i = 0; i < d_.size(); ++i)
      z[i] = std::exp(d_[i] * h) * z[i] + h * phi1(d_[i] * h) * beta_[i] * u;
  }
  return (gamma_.transpose() * z).value().real();
}

double ModalSwitching::weight_sum() const { return gamma_.cwiseProduct(beta_).cwiseAbs().sum(); }

double ModalSwitching::spectral_radius() const {
  return d_.size() ? d_.cwiseAbs().maxCoeff() : 0.0;
}

std::vector<double> ModalSwitching::bracketing_grid(double t_f, double phase_per_cell,
                                                    int min_cells,
                                                    std::vector<double>& values) const {
  const Eigen::Index n = d_.size();
  Eigen::VectorXcd w(n);  // the modal terms γ_i β_i e^{d_i τ} at the current τ
  double total = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    w[i] = gamma_[i] * beta_[i];
    total += std::abs(w[i]);
  }
  // A mode below 1e-13 of the initial total cannot move a zero by more than the rounding band
  // in which analyze_switching already ignores sign changes.
  const double negligible_sq = 1e-26 * total * total;  // compared with |w_i|², no hypot per step
  Eigen::VectorXd rate_of(n);
  for (Eigen::Index i = 0; i < n; ++i) rate_of[i] = std::abs(d_[i]);
  const double max_step = t_f / min_cells;
  std::vector<double> grid{0.0};
  values.assign(1, w.sum().real());
  double tau = 0.0;
  double step = -1.0;
  Eigen::VectorXcd factor(n);
  while (tau < t_f) {
    double rate = 0.0;
    for (Eigen::Index i = 0; i < n; ++i)
      if (std::norm(w[i]) > negligible_sq) rate = std::max(rate, rate_of[i]);
    double h = rate > 0.0 ? std::min(max_step, phase_per_cell / rate) : max_step;
    if (tau + h > t_f || t_f - (tau + h) < 1e-3 * h) h = t_f - tau;
    if (h != step) {  // a new spacing: one exponential per mode, then products only
      for (Eigen::Index i = 0; i < n; ++i) factor[i] = std::exp(d_[i] * h);
      step = h;
    }
    w = w.cwiseProduct(factor);
    tau = (t_f - (tau + h) <= 0.0) ? t_f : tau + h;
    grid.push_back(tau);
    values.push_back(w.sum().real());
  }
  return grid;
}

}  // namespace vsaopt::pmp
