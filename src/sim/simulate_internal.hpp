#pragma once
// Private to src/sim: the simulation back ends behind sim::simulate.

#include "vsaopt/sim/simulate.hpp"

namespace vsaopt::sim::detail {

/// Allocates the trajectory for `grid` with state dimension n, input dimension m and q
/// quadratures, and records sample j.
struct SampleRecorder {
  SampleRecorder(Trajectory& traj, std::vector<double> grid, int n, int m, int q);
  /// Records x, u (and quadratures) as sample j.
  void record(int j, const Vector& x, const Vector& u, const Vector* quad = nullptr);
  Trajectory& traj;
};

/// How often (in steps, right-hand sides or arcs) a back end looks at the clock: a clock read
/// costs ~25 ns, a step of the cheapest model ~1 µs.
inline constexpr long kDeadlineCheckEvery = 256;

/// The message of a run stopped by its deadline at time t.
std::string out_of_time(const Deadline& deadline, double t);

SimResult simulate_exact(const model::Dynamics& model, const Vector& x0,
                         const ControlSchedule& control, const SimOptions& options);
SimResult simulate_adaptive(const model::Dynamics& model, const Vector& x0,
                            const ControlSchedule& control, const SimOptions& options);
SimResult simulate_runge_kutta(const model::Dynamics& model, const Vector& x0,
                               const ControlSchedule& control, const SimOptions& options);

}  // namespace vsaopt::sim::detail
