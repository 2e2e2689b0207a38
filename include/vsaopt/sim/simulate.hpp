#pragma once
/// @file
/// Forward simulation of a model under an open-loop control: exact per-arc propagation for
/// linear models, adaptive integration (SUNDIALS CVODE) with event location for the others, and
/// an explicit Runge–Kutta integrator for non-stiff models where speed matters.

#include <functional>
#include <string>
#include <vector>

#include "vsaopt/model/dynamics.hpp"
#include "vsaopt/sim/control_schedule.hpp"
#include "vsaopt/sim/deadline.hpp"
#include "vsaopt/sim/trajectory.hpp"

namespace vsaopt::sim {

enum class Method {
  automatic,  ///< exact for linear models, runge_kutta for non-stiff nonlinear ones, adaptive
              ///< for stiff ones and wherever quadratures are asked for
  exact,      ///< matrix exponential per arc (linear models only)
  adaptive,   ///< CVODE with error control and event location
  /// Dormand–Prince 5(4) (Boost.Odeint) with error control and the same event location, for
  /// non-stiff models (no quadratures): 3× faster than CVODES on the QA throw at rtol 1e-9, and
  /// more accurate (docs/theory.md §4).
  runge_kutta,
};

enum class Multistep { adams, bdf };

/// A scalar function of the state and input whose zeros are reported (not a kink of the model):
/// for example φ̇, whose zeros are the deflection extrema.
using WatchFunction = std::function<double(const Vector& x, const Vector& u)>;

/// Integrands accumulated alongside the state by CVODE's quadrature (adaptive method only):
/// out = q̇(x, u, du/dt, mode). Used for work and energy balances.
struct Quadrature {
  int size = 0;
  std::function<void(const Vector& x, const Vector& u, const Vector& u_rate,
                     const model::Mode& mode, model::VectorRef out)>
      integrand;
};

struct SimOptions {
  Method method = Method::automatic;
  Multistep multistep = Multistep::adams;
  double rel_tol = 1e-11;   ///< relative error tolerance per step (adaptive methods)
  double abs_tol = 1e-12;   ///< absolute error tolerance per step (same units as the state)
  int samples = 1001;       ///< uniform output grid on [0, t_f], both ends included (≥ 2)
  long max_steps = 200000;  ///< integrator steps per segment before giving up
  int max_events = 10000;   ///< model events (kinks) before the run is declared chattering
  /// The leading states under error control; 0 = all. Forward sensitivities appended to a state
  /// ride on the state's steps without steering them (CVODES' partial error control).
  int error_controlled_states = 0;
  WatchFunction watch;  ///< optional; its zeros are reported with Crossing::index 0
  /// More watch functions (with `watch` set), reported with index 1, 2, …: kept apart where a
  /// product of them would hide two zeros that fall in one step (both signs change, the
  /// product's does not).
  std::vector<WatchFunction> more_watches;
  Quadrature quadrature;  ///< optional
  /// How many watch functions there are.
  int watch_count() const { return watch ? 1 + static_cast<int>(more_watches.size()) : 0; }
  /// Watch function i (0 = `watch`) at (x, u).
  double watch_value(int i, const Vector& x, const Vector& u) const {
    return i == 0 ? watch(x, u) : more_watches[static_cast<std::size_t>(i) - 1](x, u);
  }
  /// The run stops (ok = false, timed_out) once this passes: the solve's budget (issue 20).
  Deadline deadline;
};

/// A located zero of an event or watch function.
struct Crossing {
  double t = 0.0;
  int index = 0;      ///< event index (model events) or watch index (SimOptions::watch_value)
  int direction = 0;  ///< +1 rising, −1 falling
  Vector x;
};

struct SimResult {
  bool ok = false;
  bool timed_out = false;  ///< stopped by SimOptions::deadline (then ok = false)
  std::string message;     ///< why it failed; empty when ok
  Method method_used = Method::automatic;
  Trajectory trajectory;         ///< on the uniform grid
  Vector x_final;                ///< x(t_f), exactly at t_f (not interpolated)
  Vector quadrature_final;       ///< ∫₀^{t_f} of the quadrature integrands (if any)
  std::vector<Crossing> events;  ///< model kinks located on the way
  std::vector<Crossing> watch_crossings;
  std::vector<Vector> breakpoint_states;  ///< x at every control breakpoint 0, τ_1, …, t_f
  long steps = 0;                         ///< integrator steps (0 for exact propagation)
};

/// The faster adaptive back end for `model` over a horizon t_f: runge_kutta unless the model is
/// stiff on that horizon (an explicit step is bounded by ~3.3/|λ|max of the Jacobian at rest, so
/// more than ~10⁴ steps for stability alone go to CVODES' BDF/Adams instead), adaptive otherwise.
Method fastest_adaptive_method(const model::Dynamics& model, double t_f);

/// Simulates ẋ = f(x, u(t)) from x(0) = x0 over [0, t_f] of `control`. Never throws for a
/// failed integration: the result says why (NaN state, too many steps, chattering events, the
/// deadline passed).
/// Throws std::invalid_argument for inconsistent arguments (dimensions, exact on a nonlinear
/// model, a quadrature with exact propagation).
SimResult simulate(const model::Dynamics& model, const Vector& x0, const ControlSchedule& control,
                   const SimOptions& options = {});

}  // namespace vsaopt::sim
