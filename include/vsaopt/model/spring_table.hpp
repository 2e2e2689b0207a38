#pragma once
/// @file
/// A measured spring: torque over deflection, one curve, or one curve per setting of the
/// stiffness variable (an adjustable measured spring). docs/theory.md §12.

#include <vector>

#include "vsaopt/model/monotone_cubic.hpp"

namespace vsaopt::model {

/// τ_J(φ, s), ∂τ_J/∂φ, ∂τ_J/∂s, V(φ, s) and ∂V/∂s of a table spring.
struct TableSample {
  double tau = 0.0, d_phi = 0.0, d_s = 0.0;
};

/// Along φ each curve is a monotone cubic (MonotoneCubic). Across settings the curves are
/// blended by cubic Hermite interpolation in s whose slopes are the three-point derivatives of
/// the curves (weights linear in the curves, fixed functions of s): τ_J = Σ_j a_j(s) τ_j(φ),
/// C¹ in s with an informative ∂τ_J/∂s at the settings, exact ∂/∂φ, ∂/∂s and potential
/// V = Σ_j a_j(s) V_j(φ). Two settings blend linearly. The weights can be negative between
/// settings, so monotonicity in φ is checked (check_monotone), not guaranteed.
class SpringTable {
 public:
  SpringTable() = default;
  /// One curve (no stiffness variable).
  explicit SpringTable(MonotoneCubic curve, bool extrapolate = false);
  /// One curve per setting, all on the same deflection grid; `settings` strictly increasing.
  /// Throws std::invalid_argument on sizes that do not match.
  SpringTable(std::vector<double> settings, std::vector<MonotoneCubic> curves, bool extrapolate);

  TableSample at(double phi, double s) const;
  /// V(φ, s) = ∫₀^φ τ_J dφ.
  double potential(double phi, double s) const;
  /// ∂V/∂s.
  double potential_rate(double phi, double s) const;

  bool adjustable() const { return settings_.size() > 1; }
  const std::vector<double>& settings() const { return settings_; }
  const std::vector<MonotoneCubic>& curves() const { return curves_; }
  double first() const { return curves_.front().first(); }
  double last() const { return curves_.front().last(); }
  std::size_t points() const { return curves_.front().knots().size(); }
  /// Beyond the table's ends: false (`extrapolation: error`) makes the table's range a deflection
  /// limit every method keeps (DeflectionLimit::cap); true continues along the end tangents.
  bool extrapolate() const { return extrapolate_; }

  /// The smallest ∂τ_J/∂φ over the table's range on a fine grid in (φ, s) between the settings,
  /// with where it is: a negative value means the blend is not increasing in φ there.
  struct Dip {
    double slope = 0.0, phi = 0.0, s = 0.0;
  };
  Dip least_stiffness() const;

 private:
  /// The blend's weights a_j(s) and their derivatives, for the curves first..first+count−1.
  struct Weights {
    int first = 0, count = 0;
    double a[4] = {0, 0, 0, 0}, da[4] = {0, 0, 0, 0};
  };
  Weights weights(double s) const;
  /// Σ_j weights[j] V_j(φ) over the curves first..first+count−1 (V with a or ∂V/∂s with a').
  double blended_potential(const double (&weights)[4], int first, int count, double phi) const;

  std::vector<double> settings_;
  std::vector<MonotoneCubic> curves_;
  bool extrapolate_ = false;
};

}  // namespace vsaopt::model
