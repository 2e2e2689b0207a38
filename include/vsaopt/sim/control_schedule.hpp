#pragma once
/// @file
/// Open-loop control signals: piecewise-constant (switch times + levels) or sampled.

#include <optional>
#include <vector>

#include "vsaopt/model/dynamics.hpp"

namespace vsaopt::sim {

using model::Vector;

/// How a sampled control is held between samples.
enum class Hold { zero_order, linear };

/// Which bound the first arc of a bang-bang command sits on.
enum class Level { lower, upper };

/// A piecewise-affine control on [t_0, t_N] = [0, t_f]: on segment k, t ∈ [t_k, t_{k+1}),
/// u(t) = value(k) + (t − t_k) rate(k). Piecewise-constant controls have zero rates; at a
/// breakpoint the control takes the value of the segment that starts there.
class ControlSchedule {
 public:
  /// `breakpoints` = [0, τ_1, …, t_f] strictly increasing; one level per segment.
  /// Throws std::invalid_argument for unordered or non-finite times or mismatched sizes.
  static ControlSchedule piecewise_constant(std::vector<double> breakpoints,
                                            std::vector<Vector> levels);
  /// Samples (t_i, u_i) with t_0 = 0 held between samples; the last sample time is t_f.
  static ControlSchedule sampled(const std::vector<double>& times,
                                 const std::vector<Vector>& values, Hold hold);

  int segment_count() const { return static_cast<int>(values_.size()); }
  int input_dim() const { return static_cast<int>(values_.front().size()); }
  double start(int k) const { return breakpoints_[static_cast<std::size_t>(k)]; }
  double end(int k) const { return breakpoints_[static_cast<std::size_t>(k) + 1]; }
  double final_time() const { return breakpoints_.back(); }
  const Vector& value(int k) const { return values_[static_cast<std::size_t>(k)]; }
  const Vector& rate(int k) const { return rates_[static_cast<std::size_t>(k)]; }
  const std::vector<double>& breakpoints() const { return breakpoints_; }

  /// The segment containing t (right-continuous; t_f belongs to the last segment).
  int segment_at(double t) const;
  /// u(t), right-continuous.
  Vector at(double t) const;

 private:
  ControlSchedule() = default;
  void check() const;

  std::vector<double> breakpoints_;
  std::vector<Vector> values_;
  std::vector<Vector> rates_;
};

/// A bang-bang motor command between `u_min` and `u_max` that starts on `first` and switches to
/// the other bound at each of `switch_times` (strictly inside (rest_until, t_f)). If the model has
/// a stiffness input, `stiffness` is held as its constant second component. With `rest_until`
/// > 0 the command is u = 0 on [0, rest_until) first (0 must lie in [u_min, u_max]): a joint at
/// rest stays there, so a fixed-t_f problem can use any shorter throw.
ControlSchedule bang_bang(const std::vector<double>& switch_times, Level first, double u_min,
                          double u_max, double t_f, std::optional<double> stiffness = std::nullopt,
                          double rest_until = 0.0);

}  // namespace vsaopt::sim
