#pragma once
/// @file
/// A monotone piecewise-cubic Hermite interpolant (PCHIP) of a measured curve y(x), with exact
/// first derivatives and integrals: the measured spring's τ_J(φ) (issue 15, docs/theory.md §12).

#include <vector>

namespace vsaopt::model {

/// Value, slope and integral of the interpolant at one point.
struct CubicSample {
  double value = 0.0;
  double slope = 0.0;  ///< dy/dx
};

/// Fritsch–Carlson monotone cubic Hermite interpolation with the Fritsch–Butland (harmonic-mean)
/// slopes SciPy's `PchipInterpolator` uses: C¹, monotone wherever the data are, and exact on
/// straight-line data. Outside [x_first, x_last] it continues along the end tangents (linear,
/// so still C¹). Immutable after construction; evaluation allocates nothing.
class MonotoneCubic {
 public:
  MonotoneCubic() = default;
  /// `x` strictly increasing, `y` of the same length ≥ 2. Throws std::invalid_argument otherwise.
  MonotoneCubic(std::vector<double> x, std::vector<double> y);

  CubicSample at(double x) const;
  /// ∫_{x_ref}^{x} y dx, exact for the piecewise cubic (and its linear continuations).
  double integral(double x_ref, double x) const;

  double first() const { return x_.front(); }
  double last() const { return x_.back(); }
  const std::vector<double>& knots() const { return x_; }
  const std::vector<double>& values() const { return y_; }
  const std::vector<double>& slopes() const { return d_; }

 private:
  /// The interval k with x_k ≤ x < x_{k+1}, clamped to [0, n − 2].
  std::size_t interval(double x) const;
  /// ∫_{x_first}^{x} y dx.
  double integral_from_first(double x) const;

  std::vector<double> x_, y_, d_;
  std::vector<double> cumulative_;  ///< ∫_{x_first}^{x_k} y dx at every knot
};

}  // namespace vsaopt::model
