#include "progress_line.hpp"

#include <cmath>
#include <cstdio>

#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/units.hpp"

namespace vsaopt::cli {

ProgressLine::ProgressLine(std::string command, double interval_s)
    : command_(std::move(command)), interval_s_(interval_s), start_(Clock::now()), last_(start_) {}

void ProgressLine::report(const ocp::Progress& p) {
  const Clock::time_point now = Clock::now();
  if (std::chrono::duration<double>(now - last_).count() < interval_s_) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::string best = "nothing evaluated yet";
  if (std::isfinite(p.best)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "best %.6g %s (%s)", p.best, p.unit.c_str(),
                  p.best_feasible ? "keeps the limit" : "not yet within the limit");
    best = buf;
  }
  char left[48] = "";
  if (std::isfinite(p.remaining_s))
    std::snprintf(left, sizeof left, "; %.0f s of the budget left", p.remaining_s);
  std::fprintf(stderr, "%s: %.0f s: %s: %d starts, %d evaluations, %s%s\n", command_.c_str(),
               elapsed, p.stage.empty() ? "solving" : p.stage.c_str(), p.starts_done, p.evaluations,
               best.c_str(), left);
}

double parse_max_time(const std::string& text, const char* flag) {
  const auto t = io::parse_quantity(text, io::Dimension::time);
  if (!t || !(*t > 0.0) || *t > ocp::SolverSettings::kLongestMaxTime)
    throw io::InputError(flag, 0, "",
                         "expected a positive time up to 1e6 s (units " +
                             io::accepted_units(io::Dimension::time) + "), got '" + text + "'");
  return *t;
}

}  // namespace vsaopt::cli
