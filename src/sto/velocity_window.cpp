#include "vsaopt/sto/velocity_window.hpp"

#include <cmath>
#include <cstdio>

namespace vsaopt::sto {
namespace {

constexpr double kActive = 1e-6;  // |φ| within 1 µrad of the limit counts as reaching it [rad]

ocp::Solution throw_at(const ocp::Problem& base, double v, const StoOptions& options, int& solves,
                       bool& out_of_time) {
  ocp::Problem p = base;
  p.motor_velocity = {-v, v};
  p.simulation.samples = 51;  // the peaks are located exactly; the grid only feeds the output
  StoOptions o = options;
  o.switches = 1;
  o.first_level = sim::Level::lower;  // one back-swing (Sec. 6.1)
  ++solves;
  ocp::Solution s = solve_switching_time(p, o);
  out_of_time = out_of_time || s.status == ocp::Status::time_limit;
  return s;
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
  // One budget for the whole bisection (solver.max_time from now): a throw cut short by it
  // cannot say which side of the window its velocity is on, so the bisection stops there.
  StoOptions o = options;
  o.run.deadline = ocp::solve_deadline(problem, options.run.deadline);
  bool out_of_time = false;
  auto at = [&](double v) { return throw_at(problem, v, o, w.solves, out_of_time); };
  auto stopped = [&](const char* where, double lo, double hi) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the time budget (%.3g s) ran out after %d throws, %s (bracket %.6g to %.6g "
                  "rad/s)",
                  o.run.deadline.budget_s(), w.solves, where, lo, hi);
    w.message = buf;
    w.timed_out = true;
    return w;
  };
  // v_min: the first velocity whose best throw touches the limit.
  const bool low_reaches = reaches_limit(at(v_low));
  if (out_of_time) return stopped("bracketing v_min", v_low, v_high);
  if (low_reaches) {
    w.message = "already at the lowest velocity tried the limit is reached; lower v_low";
    return w;
  }
  const bool high_reaches = reaches_limit(at(v_high));
  if (out_of_time) return stopped("bracketing v_min", v_low, v_high);
  if (!high_reaches) {
    w.message = "even at the highest velocity tried the limit is not reached";
    return w;
  }
  double lo = v_low, hi = v_high;
  while (hi - lo > resolution) {
    const double mid = 0.5 * (lo + hi);
    const bool reaches = reaches_limit(at(mid));
    if (out_of_time) return stopped("bisecting v_min", lo, hi);
    (reaches ? hi : lo) = mid;
  }
  w.v_min = hi;
  // v_max: the last velocity at which a feasible, useful throw exists.
  const bool high_keeps = keeps_limit(at(v_high), v_high);
  if (out_of_time) return stopped("bracketing v_max", w.v_min, v_high);
  if (high_keeps) {
    w.message = "at the highest velocity tried the limit can still be kept; raise v_high";
    return w;
  }
  lo = w.v_min;
  hi = v_high;
  while (hi - lo > resolution) {
    const double mid = 0.5 * (lo + hi);
    const bool keeps = keeps_limit(at(mid), mid);
    if (out_of_time) return stopped("bisecting v_max", lo, hi);
    (keeps ? lo : hi) = mid;
  }
  w.v_max = lo;
  if (!(w.v_max > w.v_min)) {  // every throw that reaches the limit fails to keep it usefully
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "no window: the limit is first reached at %.6g rad/s, and no faster throw keeps "
                  "it with q_dot(t_f) >= v (to %.3g rad/s)",
                  w.v_min, resolution);
    w.message = buf;
    return w;
  }
  w.ok = true;
  return w;
}

}  // namespace vsaopt::sto
