// Exact back end of sim::simulate: one matrix exponential per arc and per output sample.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <numbers>

#include "simulate_internal.hpp"
#include "vsaopt/sim/exact_propagator.hpp"

namespace vsaopt::sim::detail {
namespace {

/// Largest |λ| of A: the fastest time scale a watch function can vary on.
double spectral_radius(const Matrix& a) {
  const Eigen::VectorXcd eig = a.eigenvalues();
  return eig.size() ? eig.cwiseAbs().maxCoeff() : 0.0;
}

/// Finds the zeros of the watch functions on one arc: bracket on a grid that resolves the
/// fastest mode (a quarter radian of its phase per cell, stepped with one exponential for the
/// whole arc), then refine each sign change with TOMS 748 to full double precision in time.
/// Zeros in one cell are reported in the order of time.
void locate_watch_zeros(ExactPropagator& prop, const SimOptions& options, double radius, double t0,
                        double h, const Vector& x_start, const Vector& u0, const Vector& rate,
                        std::vector<Crossing>& out) {
  const int cells = std::clamp(static_cast<int>(std::ceil(h * radius / 0.25)), 8, 20000);
  const int count = options.watch_count();
  const double dt = h / cells;
  const Matrix step = prop.step_matrix(u0, rate, dt);
  Vector x(x_start.size());
  Vector xa = x_start, xb(x_start.size());
  Vector wa(count), wb(count);
  for (int w = 0; w < count; ++w) wa[w] = options.watch_value(w, xa, u0);
  for (int i = 1; i <= cells; ++i) {
    const double a = dt * (i - 1), b = i == cells ? h : dt * i;
    prop.advance(step, xa, a, xb);
    const std::size_t first_new = out.size();
    for (int w = 0; w < count; ++w) {
      wb[w] = options.watch_value(w, xb, u0 + b * rate);
      if (!((wa[w] < 0.0 && wb[w] > 0.0) || (wa[w] > 0.0 && wb[w] < 0.0))) continue;
      auto w_exact = [&](double tau) {
        prop.propagate(x_start, u0, rate, tau, x);
        return options.watch_value(w, x, u0 + tau * rate);
      };
      boost::uintmax_t iterations = 100;
      const auto [lo, hi] = boost::math::tools::toms748_solve(
          w_exact, a, b, wa[w], wb[w], boost::math::tools::eps_tolerance<double>(52), iterations);
      const double tau = 0.5 * (lo + hi);
      Crossing c;
      c.t = t0 + tau;
      c.index = w;
      c.direction = wb[w] > 0.0 ? 1 : -1;
      c.x.resize(x_start.size());
      prop.propagate(x_start, u0, rate, tau, c.x);
      out.push_back(std::move(c));
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first_new), out.end(),
              [](const Crossing& l, const Crossing& r) { return l.t < r.t; });
    xa = xb;
    wa = wb;
  }
}

}  // namespace

SimResult simulate_exact(const model::Dynamics& model, const Vector& x0,
                         const ControlSchedule& control, const SimOptions& options) {
  SimResult result;
  ExactPropagator prop(model);
  const double radius = options.watch ? spectral_radius(prop.A()) : 0.0;
  const double t_f = control.final_time();
  std::vector<double> grid = uniform_grid(t_f, options.samples);
  SampleRecorder rec(result.trajectory, grid, model.state_dim(), model.input_dim(), 0);
  const int last = options.samples - 1;
  const double grid_dt = t_f / last;

  Vector x = x0;
  Vector xs(x0.size());
  Vector next(x0.size());
  int j = 0;
  result.breakpoint_states.push_back(x);
  for (int k = 0; k < control.segment_count(); ++k) {
    const double t0 = control.start(k);
    if (k % kDeadlineCheckEvery == kDeadlineCheckEvery - 1 && options.deadline.passed()) {
      result.timed_out = true;
      result.message = out_of_time(options.deadline, t0);
      return result;
    }
    const double h = control.end(k) - t0;
    const Vector& u0 = control.value(k);
    const Vector& rate = control.rate(k);
    // Samples on this arc: the first by its own exponential, the rest by one grid step each.
    if (j < last && grid[static_cast<std::size_t>(j)] < control.end(k)) {
      double tau = grid[static_cast<std::size_t>(j)] - t0;
      prop.propagate(x, u0, rate, tau, xs);
      const Matrix grid_step = prop.step_matrix(u0, rate, grid_dt);
      for (;;) {
        rec.record(j, xs, u0 + tau * rate);
        ++j;
        if (!(j < last && grid[static_cast<std::size_t>(j)] < control.end(k))) break;
        prop.advance(grid_step, xs, tau, next);
        xs = next;
        tau += grid_dt;
      }
    }
    if (options.watch)
      locate_watch_zeros(prop, options, radius, t0, h, x, u0, rate, result.watch_crossings);
    prop.propagate(x, u0, rate, h, next);
    if (!next.allFinite()) {
      result.message =
          "state became non-finite on the arc starting at t = " + std::to_string(t0) + " s";
      return result;
    }
    x = next;
    result.breakpoint_states.push_back(x);
  }
  const int k_last = control.segment_count() - 1;
  rec.record(last, x, control.value(k_last) + (t_f - control.start(k_last)) * control.rate(k_last));
  result.x_final = x;
  result.ok = true;
  return result;
}

}  // namespace vsaopt::sim::detail
