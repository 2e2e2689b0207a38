#pragma once
/// @file
/// Constant parameters of the 1-DoF elastic joint family of the paper's Table 1 (cases A–H).
/// SI units throughout: rad, s, kg m², N m.

#include <limits>
#include <memory>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "vsaopt/model/spring_table.hpp"

namespace vsaopt::model {

/// Motor models of Table 2 (row 1).
enum class MotorKind {
  velocity_source,  ///< case A: θ̇ = u
  pt1,              ///< case B: B θ̈ = K_P (u − θ̇)
  pt2,              ///< case C: B θ̈ = K_D (u − θ̇) + K_P (θ_d − θ)
  pt2_jtf,          ///< case D/H: B θ̈ = K_D (u − θ̇) + K_P (θ_d − θ) − τ_J
};

/// Elastic characteristics τ_J(φ, s) of the spring; s is the stiffness variable.
enum class SpringKind {
  linear,          ///< τ_J = K_J φ, s = K_J [N m/rad]
  qa_exponential,  ///< eq. (36): τ_J = a (e^{c(φ−σ)} − e^{c(−φ−σ)}), s = σ [rad]
  table,           ///< a measured τ_J(φ), monotone cubic interpolation; no stiffness variable
  maccepa,         ///< MACCEPA (Van Ham et al. 2007), s = the pretension angle p [rad]
};

/// MACCEPA geometry: a lever of length B on the link side, a spring of constant κ from its tip to
/// a pin at distance C from the axis, pretensioned by a drum of radius r turned to angle p:
/// τ_J = κ B C sin φ (1 + (r p − (C − B)) / L(φ)), L(φ) = √(B² + C² − 2 B C cos φ).
struct MaccepaParams {
  double spring_constant = 0.0;  ///< κ [N/m]
  double lever = 0.0;            ///< B [m]
  double pin_distance = 0.0;     ///< C [m], C > B
  double drum_radius = 0.0;      ///< r [m]
};

struct Range {
  double min = 0.0;
  double max = 0.0;
};

struct MotorParams {
  MotorKind kind = MotorKind::velocity_source;
  double inertia = 0.0;                ///< B [kg m²] (PD motors)
  double kp = 0.0;                     ///< K_P [N m/rad] (pt2, pt2_jtf); [N m s/rad] for pt1
  double kd = 0.0;                     ///< K_D [N m s/rad] (pt2, pt2_jtf)
  std::optional<double> torque_limit;  ///< τ_m,max [N m], symmetric clip of eq. (38)
  /// |θ̇| ≤ value [rad/s]: a path constraint on the real motor velocity (issue 15). For the
  /// velocity source θ̇ = u, so the loader folds it into the command bounds.
  std::optional<double> velocity_limit;
};

/// Friction inside the elastic mechanism, added to τ_J (the paper's footnote 9):
/// τ_f = d φ̇ + τ_c sgn(φ̇). Off (all zero) by default. Stiction is not modelled: at φ̇ = 0 the
/// Coulomb term takes the sign of the direction the deflection is about to move in.
struct FrictionParams {
  double viscous = 0.0;  ///< d [N m s/rad]
  double coulomb = 0.0;  ///< τ_c [N m]
  bool active() const { return viscous != 0.0 || coulomb != 0.0; }
};

struct SpringParams {
  SpringKind kind = SpringKind::linear;
  double stiffness = 0.0;  ///< K_J [N m/rad] (linear): preset, or the initial command if adjustable
  double a = 0.0;          ///< [N m] (qa_exponential)
  double c = 0.0;          ///< [1/rad] (qa_exponential)
  double sigma = 0.0;      ///< σ [rad] (qa_exponential): preset, or the initial command
  MaccepaParams maccepa;   ///< (maccepa)
  double pretension = 0.0;  ///< p [rad] (maccepa): preset, or the initial command
  double setting = 0.0;     ///< (table with settings) the stiffness variable's preset
  /// (table) shared, immutable: copies of a problem do not copy the measured curve.
  std::shared_ptr<const SpringTable> table;
  FrictionParams friction;
  /// If set, the stiffness variable (K_J or σ) is a second control input within these bounds
  /// (cases F, G, H with adjustment).
  std::optional<Range> adjustable;

  /// The preset value of the stiffness variable s (K_J or σ).
  double preset() const {
    switch (kind) {
      case SpringKind::linear:
        return stiffness;
      case SpringKind::qa_exponential:
        return sigma;
      case SpringKind::maccepa:
        return pretension;
      case SpringKind::table:
        return setting;
    }
    return 0.0;
  }
};

/// Bound on the elastic deflection |φ| ≤ φ_max (Sec. 4, eq. 14; eq. 44 for the QA-joint).
struct DeflectionLimit {
  enum class Kind { none, constant, equals_sigma, table };
  Kind kind = Kind::none;
  double value = 0.0;  ///< φ_max [rad] for Kind::constant
  /// (stiffness variable, φ_max) pairs, ascending in the first entry, linearly interpolated and
  /// held constant outside the table (Fig. 6, right).
  std::vector<std::pair<double, double>> table;
  /// An upper bound on φ_max from the mechanism rather than the user: a measured spring's range
  /// with `extrapolation: error` (set by JointModel). +∞ for none.
  double cap = std::numeric_limits<double>::infinity();

  /// min(φ_max(s), cap) for stiffness variable s; +∞ for Kind::none without a cap.
  double at(double s) const;
  /// dφ_max/ds: 0, 1 (= σ), or the table's slope (right-hand at a table point); 0 for none and
  /// where the cap holds.
  double slope(double s) const;
  /// Whether |φ| is bounded at all.
  bool limited() const {
    return kind != Kind::none || cap < std::numeric_limits<double>::infinity();
  }
};

/// Loads on the link besides the spring (issue 15): M q̈ = τ_J − m g l sin q − d_l q̇.
struct LinkLoad {
  double gravity_torque = 0.0;  ///< m g l [N m]; q = 0 hangs down
  double damping = 0.0;         ///< d_l [N m s/rad], viscous, to the ground
  /// The joint range q ∈ [min, max] [rad]: a path constraint (issue 15).
  std::optional<Range> range;
  bool active() const { return gravity_torque != 0.0 || damping != 0.0; }
};

struct JointParams {
  double link_inertia = 0.0;  ///< M [kg m²]
  MotorParams motor;
  SpringParams spring;
  DeflectionLimit deflection_limit;
  LinkLoad link;
  /// q(0) [rad]: the motion starts at rest in static equilibrium there (`initial_state: {q: …}`;
  /// 0 = hanging down, the paper's x(0) = 0). Part of the joint's parameters so that every
  /// simulation of the joint starts from JointModel::initial_state without a vector threaded
  /// through every solver.
  double initial_position = 0.0;
};

std::string_view to_string(MotorKind kind);
std::string_view to_string(SpringKind kind);

}  // namespace vsaopt::model
