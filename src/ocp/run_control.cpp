#include "vsaopt/ocp/run_control.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::ocp {

sim::Deadline solve_deadline(const Problem& problem, const sim::Deadline& outer) {
  return outer.earlier(sim::Deadline::after(problem.solver.max_time));
}

sim::Deadline report_deadline(const sim::Deadline& deadline) {
  if (deadline.never()) return deadline;
  return sim::Deadline::after(std::clamp(0.1 * deadline.budget_s(), 0.25, 10.0))
      .cancelled_with(deadline);
}

void mark_time_limit(Solution& solution, const sim::Deadline& deadline, const std::string& done) {
  solution.status = Status::time_limit;
  char budget[64];
  std::snprintf(budget, sizeof budget, "the time budget (%.3g s) ran out", deadline.budget_s());
  std::string what;
  if (!std::isfinite(solution.objective)) {
    what = "no command was evaluated in time";
  } else if (!std::isfinite(solution.deflection_excess)) {
    what = "the best point found so far is returned";
  } else if (solution.deflection_excess <= kDeflectionTolerance) {
    what = "the best point found so far keeps the deflection limit";
  } else {
    char buf[128];
    std::snprintf(buf, sizeof buf,
                  "the best point found so far exceeds the deflection limit by %.3g rad",
                  solution.deflection_excess);
    what = buf;
  }
  std::string message = std::string(budget) + (done.empty() ? "" : " after " + done) + "; " + what;
  if (!solution.message.empty()) message += "; " + solution.message;
  solution.message = std::move(message);
}

}  // namespace vsaopt::ocp
