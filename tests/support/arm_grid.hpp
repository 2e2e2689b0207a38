#pragma once
// A brute-force lower bound for the arm's optimizers (issue 16): every command of one switch per
// joint of a two-link arm on a grid, so that an answer can be checked against the best of them.

#include <algorithm>
#include <cmath>
#include <limits>

#include "vsaopt/ocp/arm_evaluate.hpp"
#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::testing {

/// The best of `value(command)` over the commands of one switch per joint of a two-link arm
/// (every combination of first levels, switch times at t_f/12 steps); `value` returns NaN for a
/// command that does not count (it leaves a limit). −∞ if none counts.
template <class Value>
double best_one_switch_grid(const ocp::ArmProblem& p, Value value) {
  double best = -std::numeric_limits<double>::infinity();
  const double step = p.final_time / 12.0;
  for (int levels = 0; levels < 4; ++levels)
    for (int a = 1; a < 12; ++a)
      for (int b = 1; b < 12; ++b) {
        const ocp::ArmCommand c{{{a * step}, {b * step}},
                                {levels & 1 ? sim::Level::upper : sim::Level::lower,
                                 levels & 2 ? sim::Level::upper : sim::Level::lower}};
        const double v = value(c);
        if (!std::isnan(v)) best = std::max(best, v);
      }
  return best;
}

/// The best command of one switch per joint on the grid that keeps every bound of the arm —
/// deflection limits, joint ranges, motor velocity limits — to its tolerance, by ocp::evaluate_arm
/// (an independent simulation, its extremes located by watches); −∞ if none does.
inline double best_grid_command_within_limits(const ocp::ArmProblem& p) {
  const chain::ArmModel arm = p.model();
  return best_one_switch_grid(p, [&](const ocp::ArmCommand& c) {
    const ocp::ArmSolution e =
        ocp::evaluate_arm(p, arm, ocp::arm_bang_bang(p, arm, c, p.final_time));
    const bool keeps = e.status == ocp::Status::converged &&
                       e.limit_violation(arm, ocp::kDeflectionTolerance) <= 1.0;
    return keeps ? e.objective : std::numeric_limits<double>::quiet_NaN();
  });
}

}  // namespace vsaopt::testing
