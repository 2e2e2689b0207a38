#pragma once
/// @file
/// What a caller hands a solver besides the problem: the deadline it shares with other work,
/// and where to report progress (issue 20; docs/reliability.md, "Budgets"). Solvers never print;
/// the CLI turns progress into a line on stderr every few seconds.

#include <functional>
#include <limits>
#include <string>

#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/sim/deadline.hpp"

namespace vsaopt::ocp {

struct Solution;

/// A snapshot of a running solve.
struct Progress {
  std::string stage;    ///< "switching-time global phase, 3 switches", "collocation", …
  int starts_done = 0;  ///< local searches finished (global phase)
  int evaluations = 0;  ///< model evaluations, or NLP iterations, so far
  double best = std::numeric_limits<double>::quiet_NaN();  ///< best objective so far [unit]
  std::string unit = "rad/s";  ///< of `best`: an arm's tip speed is in m/s
  bool best_feasible = false;  ///< whether that best keeps the deflection limit
  double remaining_s = std::numeric_limits<double>::infinity();  ///< of the budget [s]
};

using ProgressFn = std::function<void(const Progress&)>;

struct RunControl {
  /// Work stops once this passes, whatever the problem's own budget; default: never (the
  /// problem's `solver.max_time` alone).
  sim::Deadline deadline;
  ProgressFn progress;  ///< optional; called from the solving thread
};

/// The deadline of a solve that starts now: `solver.max_time` from now, or `outer` if that
/// passes first.
sim::Deadline solve_deadline(const Problem& problem, const sim::Deadline& outer);

/// The time a `time_limit` answer gets beyond its deadline to be simulated once more at the
/// problem's tolerance and reported: 10 % of the budget, at least 0.25 s, at most 10 s.
sim::Deadline report_deadline(const sim::Deadline& deadline);

/// Turns a solution found when `deadline` passed into a `time_limit` answer: the status, and a
/// message saying what was done and whether the point keeps the deflection limit.
void mark_time_limit(Solution& solution, const sim::Deadline& deadline, const std::string& done);

}  // namespace vsaopt::ocp
