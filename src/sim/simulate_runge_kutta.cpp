// Explicit back end of sim::simulate: Dormand–Prince 5(4) from Boost.Odeint with error control,
// its continuous extension for samples and for locating the model's kinks and the watch
// function's zeros, and a restart on the new branch after every kink.
//
// Why a second adaptive back end: on the QA-joint (4–10 states, a cheap right-hand side, mildly
// stiff motor loop) CVODES spends ~98 % of its time in its own vector and Newton machinery
// (perf, docs/performance.md); an explicit one-step method has no such overhead and no
// order-1 restart after each kink. It is not meant for stiff models: its step is bounded by
// stability (|hλ| ≲ 3.3), so a stiff joint costs many steps — correct, only slow.

#include <algorithm>
#include <boost/math/tools/toms748_solve.hpp>
#include <boost/numeric/odeint/stepper/controlled_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "simulate_internal.hpp"

namespace vsaopt::sim::detail {
namespace {

namespace odeint = boost::numeric::odeint;
using State = std::vector<double>;
using Stepper = odeint::runge_kutta_dopri5<State>;

/// The step's error test: max_i |err_i| / (abs_tol + rel_tol·|x_i|) ≤ 1, like CVODES' tolerances
/// but in the max norm (Odeint's default would also scale with dt·|ẋ|, a looser test), over the
/// leading `controlled` components only (SimOptions::error_controlled_states).
class ErrorChecker {
 public:
  using value_type = double;
  using algebra_type = odeint::range_algebra;
  using operations_type = odeint::default_operations;

  ErrorChecker(double abs_tol, double rel_tol, std::size_t controlled)
      : abs_(abs_tol), rel_(rel_tol), controlled_(controlled) {}

  template <class StateT, class Deriv, class Err, class Time>
  double error(algebra_type& /*algebra*/, const StateT& x_old, const Deriv& /*dxdt_old*/,
               Err& x_err, Time /*dt*/) const {
    const std::size_t k = controlled_ > 0 ? std::min(controlled_, x_err.size()) : x_err.size();
    double worst = 0.0;
    for (std::size_t i = 0; i < k; ++i)
      worst = std::max(worst, std::abs(x_err[i]) / (abs_ + rel_ * std::abs(x_old[i])));
    // A trial step that overflowed (the QA spring's exponential, after a rest at u = 0 let the
    // proposal grow unchecked: zero error) is rejected and shrunk, not accepted as error-free
    // (std::max ignores NaN).
    for (std::size_t i = 0; i < x_err.size(); ++i)
      if (!std::isfinite(x_err[i])) return std::numeric_limits<double>::infinity();
    return worst;
  }

 private:
  double abs_, rel_;
  std::size_t controlled_;
};
using Controlled = odeint::controlled_runge_kutta<Stepper, ErrorChecker>;

using ConstMap = Eigen::Map<const Vector>;

/// The right-hand side on one control segment and one branch, in Odeint's calling convention.
struct Segment {
  const model::Dynamics& model;
  double t0 = 0.0;
  Vector u0, rate, u;
  model::Mode mode;

  const Vector& input_at(double t) {
    u = u0 + (t - t0) * rate;
    return u;
  }
  void operator()(const State& x, State& dxdt, double t) {
    input_at(t);
    Eigen::Map<Vector> out(dxdt.data(), static_cast<Eigen::Index>(dxdt.size()));
    model.f(ConstMap(x.data(), static_cast<Eigen::Index>(x.size())), u, mode, out);
  }
};

/// Odeint takes the system by value at every step; this handle keeps that copy free.
struct SegmentRef {
  Segment* segment;
  void operator()(const State& x, State& dxdt, double t) const { (*segment)(x, dxdt, t); }
};

/// Signs of the model's event functions and of the watch function, as CVODES' root finder sees
/// them: a crossing is a change of sign between two accepted steps.
struct Switches {
  const model::Dynamics& model;
  const SimOptions& options;
  int n_events;
  Vector values, x;

  Switches(const model::Dynamics& m, const SimOptions& o)
      : model(m),
        options(o),
        n_events(m.event_count()),
        values(n_events + o.watch_count()),
        x(m.state_dim()) {}
  int count() const { return static_cast<int>(values.size()); }
  double value(int i, const State& xs, const Vector& u, const model::Mode& mode) {
    x = ConstMap(xs.data(), static_cast<Eigen::Index>(xs.size()));
    if (i < n_events) {
      model.events(x, u, mode, values.head(n_events));
      return values[i];
    }
    return options.watch_value(i - n_events, x, u);
  }
  void evaluate(const State& xs, const Vector& u, const model::Mode& mode) {
    x = ConstMap(xs.data(), static_cast<Eigen::Index>(xs.size()));
    if (n_events > 0) model.events(x, u, mode, values.head(n_events));
    for (int w = 0; w < options.watch_count(); ++w)
      values[n_events + w] = options.watch_value(w, x, u);
  }
};

/// A zero between two steps. A function that starts a step at exactly 0 (a restart on a kink)
/// has no side yet; its next change of sign counts.
bool crossed(double before, double after) {
  return (before < 0.0 && after >= 0.0) || (before > 0.0 && after <= 0.0);
}

Vector as_vector(const State& x) { return ConstMap(x.data(), static_cast<Eigen::Index>(x.size())); }

}  // namespace

SimResult simulate_runge_kutta(const model::Dynamics& model, const Vector& x0,
                               const ControlSchedule& control, const SimOptions& options) {
  SimResult result;
  const int n = model.state_dim();
  const int m = model.input_dim();
  auto fail = [&](const std::string& why) {
    result.ok = false;
    result.message = why;
    return result;
  };

  Controlled stepper(ErrorChecker(options.abs_tol, options.rel_tol,
                                  static_cast<std::size_t>(options.error_controlled_states)));
  Switches watch(model, options);
  const int n_switch = watch.count();
  Vector before(n_switch), after(n_switch);  // sized once: no allocation per step

  const double t_f = control.final_time();
  std::vector<double> grid = uniform_grid(t_f, options.samples);
  SampleRecorder rec(result.trajectory, grid, n, m, 0);
  const int last = options.samples - 1;
  int j = 0;

  State x(x0.data(), x0.data() + n), dxdt(static_cast<std::size_t>(n));
  State x_new(x), dxdt_new(dxdt), x_at(x);
  result.breakpoint_states.push_back(x0);
  double dt = 0.0;  // the controller's proposal, carried across segments
  int event_total = 0;

  for (int k = 0; k < control.segment_count(); ++k) {
    const double t0 = control.start(k), t1 = control.end(k);
    Segment seg{model, t0, control.value(k), control.rate(k), control.value(k), {}};
    seg.mode = model.mode_at(as_vector(x), seg.u);  // inputs jump at breakpoints, so may the branch
    for (; j < last && grid[static_cast<std::size_t>(j)] <= t0; ++j)
      rec.record(j, as_vector(x), seg.input_at(grid[static_cast<std::size_t>(j)]));

    double t = t0;
    auto restart = [&] {
      seg(x, dxdt, t);
      watch.evaluate(x, seg.input_at(t), seg.mode);
      before = watch.values;
    };
    restart();
    if (dt <= 0.0) dt = 1e-3 * (t1 - t0);  // the controller grows it within a few steps
    dt = std::min(dt, t1 - t0);            // a proposal grown on an arc at rest is no guide here
    long steps = 0;

    while (t < t1) {
      const double remaining = t1 - t;
      // Land exactly on t1; never leave a sliver shorter than rounding behind.
      const bool to_end =
          dt >= remaining || remaining - dt <= 64.0 * std::numeric_limits<double>::epsilon() * t1;
      double h = to_end ? remaining : dt;
      const double t_old = t;
      if (stepper.try_step(SegmentRef{&seg}, x, dxdt, t, x_new, dxdt_new, h) == odeint::fail) {
        dt = h;
        if (!(dt > 16.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, t)))
          return fail("integration failed at t = " + std::to_string(t) +
                      " s: the step size fell below rounding");
        continue;
      }
      if (steps % kDeadlineCheckEvery == 0 && options.deadline.passed()) {
        result.timed_out = true;
        result.message = out_of_time(options.deadline, t);
        return result;
      }
      if (++steps > options.max_steps)
        return fail("integration failed at t = " + std::to_string(t) + " s: more than " +
                    std::to_string(options.max_steps) + " steps on one segment");
      if (!std::all_of(x_new.begin(), x_new.end(), [](double v) { return std::isfinite(v); }))
        return fail("state became non-finite at t = " + std::to_string(t) + " s");
      double t_new = to_end ? t1 : t;
      // After a step shortened to land on t1, keep the longer proposal for the next segment.
      dt = to_end ? std::max(h, dt) : h;

      auto interpolate = [&](double s, State& out) {
        if (s >= t_new) {
          out = x_new;
          return;
        }
        stepper.stepper().calc_state(s, out, x, dxdt, t_old, x_new, dxdt_new, t_new);
      };
      // The earliest kink of the model inside the step, if any.
      watch.evaluate(x_new, seg.input_at(t_new), seg.mode);
      after = watch.values;
      double t_kink = t_new;
      int kink = -1;
      auto locate = [&](int i) {
        auto g = [&](double s) {
          interpolate(s, x_at);
          return watch.value(i, x_at, seg.input_at(s), seg.mode);
        };
        boost::uintmax_t iterations = 100;
        const auto [lo, hi] = boost::math::tools::toms748_solve(
            g, t_old, t_new, before[i], after[i], boost::math::tools::eps_tolerance<double>(52),
            iterations);
        (void)lo;
        return hi;  // the side past the zero, so the new branch starts with its own sign
      };
      for (int i = 0; i < watch.n_events; ++i) {
        if (!crossed(before[i], after[i])) continue;
        const double s = after[i] == 0.0 ? t_new : locate(i);
        if (s < t_kink || kink < 0) {
          t_kink = s;
          kink = i;
        }
      }
      // The watch functions' zeros up to the kink, in the order of time (several can fall in
      // one step).
      const std::size_t first_new = result.watch_crossings.size();
      for (int w = 0; w < options.watch_count(); ++w) {
        const int i = watch.n_events + w;
        if (!crossed(before[i], after[i])) continue;
        const double s = after[i] == 0.0 ? t_new : locate(i);
        if (s <= t_kink) {
          interpolate(s, x_at);
          result.watch_crossings.push_back({s, w, after[i] > before[i] ? 1 : -1, as_vector(x_at)});
        }
      }
      std::sort(result.watch_crossings.begin() + static_cast<std::ptrdiff_t>(first_new),
                result.watch_crossings.end(),
                [](const Crossing& a, const Crossing& b) { return a.t < b.t; });
      // Samples up to the kink; one exactly on t1 belongs to the next segment, as in CVODES'.
      for (; j < last && grid[static_cast<std::size_t>(j)] <= t_kink &&
             grid[static_cast<std::size_t>(j)] < t1;
           ++j) {
        const double s = grid[static_cast<std::size_t>(j)];
        interpolate(s, x_at);
        rec.record(j, as_vector(x_at), seg.input_at(s));
      }
      if (kink >= 0) {
        interpolate(t_kink, x_at);
        x = x_at;
        t = t_kink;
        const int direction = after[kink] > before[kink] ? 1 : -1;
        model.on_event(kink, direction, seg.mode);
        result.events.push_back({t, kink, direction, as_vector(x)});
        if (++event_total > options.max_events)
          return fail("more than " + std::to_string(options.max_events) +
                      " model events: the branches chatter near t = " + std::to_string(t) + " s");
        restart();  // the new branch is a new smooth problem
        continue;
      }
      x.swap(x_new);
      dxdt.swap(dxdt_new);
      t = t_new;
      before = after;
    }
    result.steps += steps;
    result.breakpoint_states.push_back(as_vector(x));
  }
  const int k_last = control.segment_count() - 1;
  rec.record(last, as_vector(x),
             control.value(k_last) + (t_f - control.start(k_last)) * control.rate(k_last));
  result.x_final = as_vector(x);
  result.ok = true;
  return result;
}

}  // namespace vsaopt::sim::detail
