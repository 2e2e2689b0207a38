#include "vsaopt/model/spring_table.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace vsaopt::model {

SpringTable::SpringTable(MonotoneCubic curve, bool extrapolate)
    : curves_{std::move(curve)}, extrapolate_(extrapolate) {}

SpringTable::SpringTable(std::vector<double> settings, std::vector<MonotoneCubic> curves,
                         bool extrapolate)
    : settings_(std::move(settings)), curves_(std::move(curves)), extrapolate_(extrapolate) {
  if (curves_.empty() || (settings_.size() > 1 && settings_.size() != curves_.size()))
    throw std::invalid_argument("a spring table needs one curve per setting");
  for (std::size_t k = 0; k + 1 < settings_.size(); ++k)
    if (!(settings_[k + 1] > settings_[k]))
      throw std::invalid_argument("table settings must increase strictly");
  for (const MonotoneCubic& c : curves_)
    if (c.knots() != curves_.front().knots())
      throw std::invalid_argument("every curve of a table shares one deflection grid");
}

SpringTable::Weights SpringTable::weights(double s) const {
  Weights w;
  const int n = static_cast<int>(settings_.size());
  if (n < 2) {
    w.count = 1;
    w.a[0] = 1.0;
    return w;
  }
  // The interval k with s_k ≤ s ≤ s_{k+1} (clamped: beyond the ends the end interval's cubic
  // continues; the loader keeps s within the settings).
  const auto it = std::upper_bound(settings_.begin(), settings_.end(), s);
  const int k = std::clamp(static_cast<int>(it - settings_.begin()) - 1, 0, n - 2);
  const double h = settings_[k + 1] - settings_[k], t = (s - settings_[k]) / h;
  // Hermite basis on [s_k, s_{k+1}] and its derivative in s.
  const double t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = 3 * t2 - 2 * t3,
               h11 = t3 - t2;
  const double d00 = (6 * t2 - 6 * t) / h, d10 = (3 * t2 - 4 * t + 1) / h,
               d01 = (6 * t - 6 * t2) / h, d11 = (3 * t2 - 2 * t) / h;
  // The slope at setting i as weights on curves: the derivative there of the parabola through
  // three neighbouring settings (centred inside, one-sided at an end; the secant for two
  // settings), so m_i = Σ_j c_ij τ_j and the blend is third order in the settings' spacing.
  auto slope_weights = [&](int i, double out[3], int& lo) {
    if (n == 2) {
      lo = 0;
      const double hh = settings_[1] - settings_[0];
      out[0] = -1.0 / hh;
      out[1] = 1.0 / hh;
      out[2] = 0.0;
      return;
    }
    if (i == 0) {
      lo = 0;
      const double h0 = settings_[1] - settings_[0], h1 = settings_[2] - settings_[1];
      out[0] = -(2.0 * h0 + h1) / (h0 * (h0 + h1));
      out[1] = (h0 + h1) / (h0 * h1);
      out[2] = -h0 / (h1 * (h0 + h1));
      return;
    }
    if (i == n - 1) {
      lo = n - 3;
      const double hp = settings_[n - 2] - settings_[n - 3],
                   hl = settings_[n - 1] - settings_[n - 2];
      out[0] = hl / (hp * (hp + hl));
      out[1] = -(hp + hl) / (hp * hl);
      out[2] = (2.0 * hl + hp) / (hl * (hp + hl));
      return;
    }
    lo = i - 1;
    const double hl = settings_[i] - settings_[i - 1], hr = settings_[i + 1] - settings_[i];
    out[0] = -hr / (hl * (hl + hr));
    out[1] = (hr - hl) / (hl * hr);
    out[2] = hl / (hr * (hl + hr));
  };
  w.first = std::max(0, k - 1);
  const int last = std::min(n - 1, k + 2);
  w.count = last - w.first + 1;
  auto add = [&](int curve, double a, double da) {
    w.a[curve - w.first] += a;
    w.da[curve - w.first] += da;
  };
  add(k, h00, d00);
  add(k + 1, h01, d01);
  for (int end = 0; end < 2; ++end) {
    const int i = k + end;
    double c[3];
    int lo = 0;
    slope_weights(i, c, lo);
    const double basis = h * (end == 0 ? h10 : h11), dbasis = h * (end == 0 ? d10 : d11);
    for (int j = 0; j < (n == 2 ? 2 : 3); ++j) add(lo + j, c[j] * basis, c[j] * dbasis);
  }
  return w;
}

TableSample SpringTable::at(double phi, double s) const {
  const Weights w = weights(s);
  TableSample out;
  for (int j = 0; j < w.count; ++j) {
    if (w.a[j] == 0.0 && w.da[j] == 0.0) continue;
    const CubicSample c = curves_[static_cast<std::size_t>(w.first + j)].at(phi);
    out.tau += w.a[j] * c.value;
    out.d_phi += w.a[j] * c.slope;
    out.d_s += w.da[j] * c.value;
  }
  return out;
}

double SpringTable::blended_potential(const double (&weights)[4], int first, int count,
                                      double phi) const {
  double v = 0.0;
  for (int j = 0; j < count; ++j)
    if (weights[j] != 0.0)
      v += weights[j] * curves_[static_cast<std::size_t>(first + j)].integral(0.0, phi);
  return v;
}

double SpringTable::potential(double phi, double s) const {
  const Weights w = weights(s);
  return blended_potential(w.a, w.first, w.count, phi);
}

double SpringTable::potential_rate(double phi, double s) const {
  const Weights w = weights(s);
  return blended_potential(w.da, w.first, w.count, phi);
}

SpringTable::Dip SpringTable::least_stiffness() const {
  Dip dip{std::numeric_limits<double>::infinity(), 0.0, 0.0};
  const std::vector<double> s_grid = settings_.size() > 1 ? settings_ : std::vector<double>{0.0};
  const std::vector<double>& knots = curves_.front().knots();
  constexpr int kPerInterval = 16;  // samples per knot or setting interval, ends included
  for (std::size_t a = 0; a + 1 < std::max<std::size_t>(s_grid.size(), 2); ++a) {
    for (int i = 0; i <= (s_grid.size() > 1 ? kPerInterval : 0); ++i) {
      const double s =
          s_grid.size() > 1 ? s_grid[a] + (s_grid[a + 1] - s_grid[a]) * i / kPerInterval : 0.0;
      for (std::size_t k = 0; k + 1 < knots.size(); ++k)
        for (int j = 0; j <= kPerInterval; ++j) {
          const double phi = knots[k] + (knots[k + 1] - knots[k]) * j / kPerInterval;
          const double slope = at(phi, s).d_phi;
          if (slope < dip.slope) dip = {slope, phi, s};
        }
    }
  }
  return dip;
}

}  // namespace vsaopt::model
