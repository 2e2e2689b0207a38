#pragma once
// A solver's progress as a line on stderr every few seconds: what a user watching a long solve
// needs to know (the stage, starts and evaluations done, the best value so far, the budget left).

#include <chrono>
#include <string>

#include "vsaopt/ocp/run_control.hpp"

namespace vsaopt::cli {

class ProgressLine {
 public:
  /// `command` prefixes each line ("vsaopt solve"); nothing is printed before `interval_s`.
  explicit ProgressLine(std::string command, double interval_s = 2.0);

  /// Prints `p` if `interval_s` has passed since the start or the last line.
  void report(const ocp::Progress& p);
  /// For RunControl::progress; the ProgressLine must outlive the solve.
  ocp::ProgressFn callback() {
    return [this](const ocp::Progress& p) { report(p); };
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string command_;
  double interval_s_;
  Clock::time_point start_, last_;
};

/// The budget a `--max-time` (or `flag`) asks for [s]: a positive time (units s, ms, min) up to
/// ocp::SolverSettings::kLongestMaxTime. Throws io::InputError naming the flag otherwise.
double parse_max_time(const std::string& text, const char* flag = "--max-time");

}  // namespace vsaopt::cli
