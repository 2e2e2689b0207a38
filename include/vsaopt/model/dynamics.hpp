#pragma once
/// @file
/// The small interface through which simulators and solvers see a model (DESIGN.md, "Models"):
/// dimensions, f(x,u), its Jacobians, and the kinks of a piecewise-smooth model.
///
/// Nothing here assumes a particular number of states or joints.

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "vsaopt/model/state_layout.hpp"

namespace vsaopt::model {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using VectorRef = Eigen::Ref<Vector>;
using ConstVectorRef = Eigen::Ref<const Vector>;
using MatrixRef = Eigen::Ref<Matrix>;
using ConstMatrixRef = Eigen::Ref<const Matrix>;

/// Which smooth piece of a piecewise-smooth model applies (for example: motor torque saturated
/// at +limit, 0 = unsaturated, -1 = at -limit). Each model gives its branches their meaning.
/// Within one branch f is smooth, so an adaptive integrator keeps the branch fixed and switches
/// it only at a located event. A joint uses the first kJointBranches; an arm of several joints
/// gives each its own kJointBranches in turn (chain::ArmModel), up to kModeBranches in all.
inline constexpr int kJointBranches = 4;
inline constexpr int kModeBranches = 16;
struct Mode {
  std::array<std::int8_t, kModeBranches> branch{};
  friend bool operator==(const Mode&, const Mode&) = default;
};

/// ẋ = f(x, u) (eq. 1), piecewise smooth in x, affine or smooth in u.
class Dynamics {
 public:
  virtual ~Dynamics() = default;

  virtual const StateLayout& layout() const = 0;
  int state_dim() const { return layout().size(); }
  virtual int input_dim() const = 0;
  /// True if f(x, u) = A x + B u exactly (no kinks, no products of states and inputs).
  virtual bool is_linear() const = 0;
  /// True if f is affine on each branch (the torque clip and Coulomb friction switch between
  /// affine pieces): with the branch of every point fixed, a transcription is a QP.
  virtual bool is_linear_per_mode() const { return is_linear(); }

  /// ẋ = f(x, u) on branch `mode`.
  virtual void f(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                 VectorRef xdot) const = 0;
  /// ∂f/∂x (n×n) and ∂f/∂u (n×m) on branch `mode`.
  virtual void jacobians(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                         MatrixRef fx, MatrixRef fu) const = 0;
  /// f and both Jacobians at one point; models whose f and Jacobians share expensive terms
  /// override it (forward sensitivities need all three at every step).
  virtual void f_and_jacobians(const ConstVectorRef& x, const ConstVectorRef& u, const Mode& mode,
                               VectorRef xdot, MatrixRef fx, MatrixRef fu) const {
    f(x, u, mode, xdot);
    jacobians(x, u, mode, fx, fu);
  }

  /// Number of event functions g_i(x, u) whose zeros are the model's kinks.
  virtual int event_count() const { return 0; }
  /// g_i(x, u) for every event; a zero crossing means the branch changes.
  virtual void events(const ConstVectorRef& /*x*/, const ConstVectorRef& /*u*/,
                      const Mode& /*mode*/, VectorRef /*g*/) const {}
  /// ∂g/∂x (events × n) and ∂g/∂u (events × m) of the event functions on branch `mode`.
  virtual void event_jacobians(const ConstVectorRef& /*x*/, const ConstVectorRef& /*u*/,
                               const Mode& /*mode*/, MatrixRef /*gx*/, MatrixRef /*gu*/) const {}
  /// The sign event function `i` keeps while branch `mode` holds: +1 (g ≥ 0), −1 (g ≤ 0) or 0
  /// (no restriction). A direct method that fixes the branch at a point imposes these, so the
  /// point is a true state of the piecewise model.
  virtual int event_sign(int /*i*/, const Mode& /*mode*/) const { return 0; }
  /// The branch that holds at (x, u); where an event function is exactly zero, the branch the
  /// trajectory is about to enter.
  virtual Mode mode_at(const ConstVectorRef& /*x*/, const ConstVectorRef& /*u*/) const {
    return {};
  }
  /// Update `mode` after event `i` crossed zero in `direction` (+1 rising, -1 falling).
  virtual void on_event(int /*i*/, int /*direction*/, Mode& /*mode*/) const {}
};

}  // namespace vsaopt::model
