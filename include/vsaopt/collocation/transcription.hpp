#pragma once
/// @file
/// The problem side of a collocation transcription: everything Hermite–Simpson
/// (hermite_simpson.hpp) needs besides the mesh and the branches — the dynamics, the start, the
/// input bounds, the deflection rows, the state bounds and the terminal objective. A single
/// joint (joint_transcription.hpp) and a multi-joint arm (arm_transcription.hpp) each describe
/// themselves through it, so one transcription and one refinement loop serve both (issue 16).

#include <optional>
#include <vector>

#include "vsaopt/model/dynamics.hpp"
#include "vsaopt/model/joint_params.hpp"

namespace vsaopt::collocation {

/// One deflection path constraint at every point (eq. 14, 44): |x[theta] − x[q]| ≤ φ_max(s) −
/// margin, with s the input `stiffness_input`, or the fixed `stiffness` where that is −1. The
/// margin is a back-off: the points stay that far inside the limit so that the motion between
/// them keeps it too (arm_collocation.cpp).
struct DeflectionRow {
  int theta = 0;  ///< index of θ in the state
  int q = 0;      ///< index of q in the state
  int stiffness_input = -1;
  double stiffness = 0.0;
  model::DeflectionLimit limit;
  double margin = 0.0;  ///< [rad], ≥ 0
};

class Transcription {
 public:
  virtual ~Transcription() = default;

  virtual const model::Dynamics& dynamics() const = 0;
  /// x(0), fixed: the system at rest.
  virtual const model::Vector& initial_state() const = 0;
  /// Per input: its bounds (constant in time).
  virtual const std::vector<model::Range>& input_bounds() const = 0;
  /// The input of the all-at-rest first guess, inside the bounds.
  virtual model::Vector rest_input() const = 0;
  /// t_f [s] where it is fixed; with a range, the range (t_f becomes a variable).
  virtual double final_time() const = 0;
  virtual std::optional<model::Range> final_time_range() const = 0;
  virtual const std::vector<DeflectionRow>& deflection_rows() const = 0;
  /// Narrows the bounds [lo, hi] (±1e20 where none) of the state at point p of `points`
  /// (1 ≤ p < points; x(0) is fixed): joint ranges, motor velocity limits, a hit's position.
  virtual void state_bounds(int /*p*/, int /*points*/, model::VectorRef /*lo*/,
                            model::VectorRef /*hi*/) const {}
  /// J(x(t_f)), the value maximized, and ∂J/∂x into `gradient` (resized) if given.
  virtual double terminal(const model::Vector& x, model::Vector* gradient = nullptr) const = 0;
  /// The state entries J is not linear in, ascending: its Hessian block (empty: J is linear).
  virtual std::vector<int> terminal_curvature_states() const = 0;
};

}  // namespace vsaopt::collocation
