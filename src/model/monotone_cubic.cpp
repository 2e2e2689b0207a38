#include "vsaopt/model/monotone_cubic.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsaopt::model {
namespace {

int sign(double v) { return (v > 0.0) - (v < 0.0); }

/// The end slope of Fritsch–Butland/SciPy: a one-sided three-point estimate, then limited so
/// the end interval stays monotone (zero against the secant, at most three secants).
double end_slope(double h0, double h1, double m0, double m1) {
  double d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
  if (sign(d) != sign(m0)) return 0.0;
  if (sign(m0) != sign(m1) && std::abs(d) > 3.0 * std::abs(m0)) return 3.0 * m0;
  return d;
}

}  // namespace

MonotoneCubic::MonotoneCubic(std::vector<double> x, std::vector<double> y)
    : x_(std::move(x)), y_(std::move(y)) {
  const std::size_t n = x_.size();
  if (n < 2 || y_.size() != n) throw std::invalid_argument("a table needs >= 2 points of (x, y)");
  for (std::size_t k = 0; k + 1 < n; ++k)
    if (!(x_[k + 1] > x_[k])) throw std::invalid_argument("table x must increase strictly");
  std::vector<double> h(n - 1), m(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    h[k] = x_[k + 1] - x_[k];
    m[k] = (y_[k + 1] - y_[k]) / h[k];
  }
  d_.assign(n, m[0]);
  if (n > 2) {
    for (std::size_t k = 1; k + 1 < n; ++k) {
      if (sign(m[k - 1]) * sign(m[k]) <= 0) {
        d_[k] = 0.0;  // a local extremum of the data stays one
        continue;
      }
      // The weighted harmonic mean of the neighbouring secants (Fritsch & Butland 1984).
      const double w1 = 2.0 * h[k] + h[k - 1], w2 = h[k] + 2.0 * h[k - 1];
      d_[k] = (w1 + w2) / (w1 / m[k - 1] + w2 / m[k]);
    }
    d_[0] = end_slope(h[0], h[1], m[0], m[1]);
    d_[n - 1] = end_slope(h[n - 2], h[n - 3], m[n - 2], m[n - 3]);
  }
  cumulative_.assign(n, 0.0);
  for (std::size_t k = 0; k + 1 < n; ++k)  // Simpson is exact for a cubic
    cumulative_[k + 1] = cumulative_[k] + h[k] * (y_[k] + y_[k + 1]) / 2.0 +
                         h[k] * h[k] * (d_[k] - d_[k + 1]) / 12.0;
}

std::size_t MonotoneCubic::interval(double x) const {
  const auto it = std::upper_bound(x_.begin(), x_.end(), x);
  const std::size_t k = it == x_.begin() ? 0 : static_cast<std::size_t>(it - x_.begin()) - 1;
  return std::min(k, x_.size() - 2);
}

CubicSample MonotoneCubic::at(double x) const {
  if (x < x_.front()) return {y_.front() + d_.front() * (x - x_.front()), d_.front()};
  if (x > x_.back()) return {y_.back() + d_.back() * (x - x_.back()), d_.back()};
  const std::size_t k = interval(x);
  const double h = x_[k + 1] - x_[k], t = (x - x_[k]) / h;
  const double y0 = y_[k], y1 = y_[k + 1], d0 = h * d_[k], d1 = h * d_[k + 1];
  // Cubic Hermite basis h00 = 2t³ − 3t² + 1, h10 = t³ − 2t² + t, h01 = 3t² − 2t³, h11 = t³ − t².
  const double t2 = t * t, t3 = t2 * t;
  const double value =
      (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * d0 + (3 * t2 - 2 * t3) * y1 + (t3 - t2) * d1;
  const double slope =
      ((6 * t2 - 6 * t) * (y0 - y1) + (3 * t2 - 4 * t + 1) * d0 + (3 * t2 - 2 * t) * d1) / h;
  return {value, slope};
}

double MonotoneCubic::integral_from_first(double x) const {
  if (x < x_.front()) {
    const double dx = x - x_.front();
    return y_.front() * dx + 0.5 * d_.front() * dx * dx;
  }
  if (x > x_.back()) {
    const double dx = x - x_.back();
    return cumulative_.back() + y_.back() * dx + 0.5 * d_.back() * dx * dx;
  }
  const std::size_t k = interval(x);
  const double h = x_[k + 1] - x_[k], t = (x - x_[k]) / h;
  const double y0 = y_[k], y1 = y_[k + 1], d0 = h * d_[k], d1 = h * d_[k + 1];
  // Integrals of the basis over [0, t].
  const double t2 = t * t, t3 = t2 * t, t4 = t3 * t;
  const double part = (0.5 * t4 - t3 + t) * y0 + (0.25 * t4 - 2.0 * t3 / 3.0 + 0.5 * t2) * d0 +
                      (t3 - 0.5 * t4) * y1 + (0.25 * t4 - t3 / 3.0) * d1;
  return cumulative_[k] + h * part;
}

double MonotoneCubic::integral(double x_ref, double x) const {
  return integral_from_first(x) - integral_from_first(x_ref);
}

}  // namespace vsaopt::model
