#pragma once
/// @file
/// A bang-bang motor command simulated together with the sensitivities of its state to the
/// switch times, and what a switching-time optimizer needs from it: q̇(t_f), the peak |φ| of
/// every arc, and their exact gradients.

#include <optional>
#include <string>
#include <vector>

#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/ocp/objective.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace vsaopt::sto {

using model::Vector;

/// The largest |φ| on one arc (over its interior extrema, where φ̇ = 0, and its two ends).
struct ArcPeak {
  double t = 0.0;
  double abs_phi = 0.0;
  Vector gradient;            ///< ∂|φ(t)|/∂τ_j for every switch time τ_j
  double d_final_time = 0.0;  ///< ∂|φ(t)|/∂t_f (non-zero only when the peak is at t_f)
};

/// The largest (or smallest) value of a function of the state on one arc, where it is reached,
/// and its gradient in the switch times: the link angle's extremes (a joint range, a hit).
struct ArcExtreme {
  double t = 0.0;
  double value = 0.0;
  Vector gradient;            ///< ∂value/∂τ_j
  double d_final_time = 0.0;  ///< ∂value/∂t_f: the component's rate where the extreme is t_f
};

struct SwitchingEvaluation {
  bool ok = false;
  bool timed_out = false;  ///< a simulation stopped at SimOptions::deadline
  std::string message;
  /// The objective J(x(t_f)): q̇(t_f) [rad/s] by default, the throw's distance [m] (issue 15).
  double q_dot = 0.0;
  Vector gradient;             ///< ∂J/∂τ_j
  double d_final_time = 0.0;   ///< ∂J/∂t_f = ∇Jᵀ f(x(t_f)) (q̈(t_f) for J = q̇(t_f))
  std::vector<ArcPeak> peaks;  ///< one per arc, in order
  /// Hitting (ocp::ends_at_hit): the motion ends at the first instant t_h the link reaches the
  /// position, J = s q̇(t_h) and ∂J/∂τ_j = ocp::end_gradient(t_h)ᵀ S_j(t_h); arcs after the hit
  /// have peaks of 0 and their switches gradients of 0. A miss (no hit by t_f) continues J and
  /// t_h so that both are continuous where a hit moves past t_f: J = s q̇(t_f) − ω d and
  /// t_h = t_f + d / (ω |position − q(0)|), d the shortfall at t_f and ω the joint's natural
  /// frequency, so that a search can come back from there.
  bool hit = false;
  double hit_time = 0.0;     ///< t_h [s] (the continuation for a miss)
  Vector hit_time_gradient;  ///< ∂t_h/∂τ_j = −S_j,q(t_h) / q̇(t_h) [s/s]
  double shortfall = 0.0;    ///< a miss: d = s (position − q(t_f)) > 0 [rad]; 0 for a hit
  /// One per arc where the link angle is tracked (a hit, or a joint range): the largest and the
  /// smallest q over the arc's start, its interior extrema (q̇ = 0) and its end — for the arc of
  /// the hit, up to the hit and not at it. An arc after the hit has the hit's q, gradient 0.
  std::vector<ArcExtreme> q_high, q_low;
  /// The same for the motor velocity θ̇ where a PD motor's velocity limit bounds it (its rate θ̈
  /// watched): the hit's own θ̇ counts on the arc of the hit.
  std::vector<ArcExtreme> theta_dot_high, theta_dot_low;
  /// Hitting, one per arc: how close the link comes to the position before the hit, as the
  /// margin a = s (q − position) of q_high (s = +1) or q_low (s = −1); −|position − q(0)| for an
  /// arc after the hit. A motion that reaches the position early hits there, so the search keeps
  /// every arc's approach a hair short of it.
  std::vector<ArcExtreme> approach;
};

/// The first arc of every command with the same first level starts at rest and differs only in
/// its length. Stored on a uniform grid as far as evaluations have asked for it (extended in
/// steps of at least an eighth of the horizon), it lets each evaluation continue from the grid
/// point before its first switch (a few steps) instead of simulating the arc again. Valid for
/// the model, level, bounds, options and objective it was started with; its options refer to
/// the model, which must outlive it.
struct FirstArc {
  sim::Level level = sim::Level::upper;
  Vector u;                            ///< the level's input
  double horizon = 0.0;                ///< the latest a switch can be [s]
  double spacing = 0.0;                ///< of the grid [s]
  sim::SimOptions options;             ///< what the arc is simulated with
  sim::Trajectory grid;                ///< states on the grid, from the integrator's interpolant
  std::vector<sim::Crossing> extrema;  ///< the watch function's (φ̇) zeros on the way
};

/// The first arc's start (the state at rest, nothing simulated yet); nullopt for a horizon ≤ 0.
std::optional<FirstArc> start_first_arc(const model::JointModel& model, sim::Level first,
                                        double u_min, double u_max, double horizon,
                                        const sim::SimOptions& options,
                                        const ocp::Objective& objective = {});
/// Simulates the stored arc on to at least `until` (at most its horizon); false if that
/// simulation fails (the arc is then left as it was).
bool extend_first_arc(const model::JointModel& model, FirstArc& arc, double until);

/// ω of the joint at its preset stiffness, or 1/horizon where it has none at rest (MACCEPA at
/// p = 0) [rad/s]: the rate that turns a hit's shortfall (rad) into speed and time.
double hit_frequency(const model::JointModel& model, double horizon);

/// Simulates the bang-bang command with switch times `tau` (ascending in [0, t_f]; equal times
/// cancel) starting on `first`, and the forward sensitivities S_j = ∂x/∂τ_j:
/// Ṡ_j = (∂f/∂x) S_j for t > τ_j with S_j(τ_j⁺) = f(x(τ_j), u_j⁻) − f(x(τ_j), u_j⁺), so that
/// ∂q̇(t_f)/∂τ_j = e_q̇ᵀ S_j(t_f) — the same number as the costate form
/// λ(τ_j)ᵀ(f(u_j⁻) − f(u_j⁺)) of Pontryagin's principle, computed forwards. At an interior
/// extremum φ̇ = 0, so ∂φ(t_peak)/∂τ_j = (e_θ − e_q)ᵀ S_j(t_peak); at an arc's end the end's own
/// motion adds φ̇ there. For a hitting objective the motion ends at the hit (see
/// SwitchingEvaluation), found by a watch on a(x) = ocp::hit_margin beside the watches on φ̇ (the
/// deflection extrema) and q̇ (the extrema of q, also watched for a joint range); θ̈ is watched
/// for a PD motor's velocity limit. Models with
/// Coulomb friction are refused (their state jumps in f would need saltation matrices). Without
/// `with_gradients` only the values are computed (no sensitivity states): what a derivative-free
/// method such as Nelder–Mead needs. `first_arc`, if given, must come from start_first_arc with the
/// same model, level, bounds, options and objective; it is extended as needed.
SwitchingEvaluation evaluate_switching(const model::JointModel& model,
                                       const std::vector<double>& tau, sim::Level first,
                                       double u_min, double u_max, double t_f,
                                       const sim::SimOptions& options, bool with_gradients = true,
                                       FirstArc* first_arc = nullptr,
                                       const ocp::Objective& objective = {});

/// The costate form of the same gradient, as Pontryagin's principle writes it:
/// ∂q̇(t_f)/∂τ_j = λ(τ_j)ᵀ (f(x(τ_j), u_j⁻) − f(x(τ_j), u_j⁺)), with λ integrated backwards from
/// λ(t_f) = e_q̇ along the stored trajectory with the model's own Jacobian
/// (pmp::costates_along, `samples_per_arc` Magnus steps per arc). Slower and only second-order
/// accurate in the step; kept as the independent check of the sensitivities (of q̇(t_f) only:
/// the objective of the paper, which the tests check it on).
Vector costate_gradient(const model::JointModel& model, const std::vector<double>& tau,
                        sim::Level first, double u_min, double u_max, double t_f,
                        const sim::SimOptions& options, int samples_per_arc = 2000);

}  // namespace vsaopt::sto
