#include "vsaopt/sto/velocity_window.hpp"

#include <cmath>

namespace vsaopt::sto {
namespace {

constexpr double kActive = 1e-6;  // |φ| within 1 µrad of the limit counts as reaching it [rad]

ocp::Solution throw_at(const ocp::Problem& base, double v, const StoOptions& options, int& solves) {
  ocp::Problem p = base;
  p.motor_velocity = {-v, v};
  p.simulation.samples = 51;  // the peaks are located exactly; the grid only feeds the output
  StoOptions o = options;
  o.switches = 1;
  o.first_level = sim::Level::lower;  // one back-swing (Sec. 6.1)
  ++solves;
  return solve_switching_time(p, o);
}

/// The best throw touches the limit — or cannot even keep it, which reaches it too.
bool reaches_limit(const ocp::Solution& s) {
  return (ocp::answered(s.status) && s.deflection_excess > -kActive) ||
         s.status == ocp::Status::infeasible;
}

bool keeps_limit(const ocp::Solution& s, double v) {
  return ocp::answered(s.status) && s.objective >= v;
}

}  // namespace

VelocityWindow velocity_window(const ocp::Problem& problem, double v_low, double v_high,
                               double resolution, const StoOptions& options) {
  VelocityWindow w;
  if (!std::isfinite(problem.model().deflection_limit(
          Eigen::VectorXd::Constant(problem.model().input_dim(), problem.joint.spring.preset())))) {
    w.message = "the joint has no deflection limit: every velocity reaches no limit";
    return w;
  }
  // v_min: the first velocity whose best throw touches the limit.
  if (reaches_limit(throw_at(problem, v_low, options, w.solves))) {
    w.message = "already at the lowest velocity tried the limit is reached; lower v_low";
    return w;
  }
  if (!reaches_limit(throw_at(problem, v_high, options, w.solves))) {
    w.message = "even at the highest velocity tried the limit is not reached";
    return w;
  }
  double lo = v_low, hi = v_high;
  while (hi - lo > resolution) {
    const double mid = 0.5 * (lo + hi);
    (reaches_limit(throw_at(problem, mid, options, w.solves)) ? hi : lo) = mid;
  }
  w.v_min = hi;
  // v_max: the last velocity at which a feasible, useful throw exists.
  if (keeps_limit(throw_at(problem, v_high, options, w.solves), v_high)) {
    w.message = "at the highest velocity tried the limit can still be kept; raise v_high";
    return w;
  }
  lo = w.v_min;
  hi = v_high;
  while (hi - lo > resolution) {
    const double mid = 0.5 * (lo + hi);
    (keeps_limit(throw_at(problem, mid, options, w.solves), mid) ? lo : hi) = mid;
  }
  w.v_max = lo;
  w.ok = true;
  return w;
}

}  // namespace vsaopt::sto
