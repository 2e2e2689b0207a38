#pragma once
// `vsaopt check`, `vsaopt simulate` and `vsaopt solve` of a multi-joint arm (issue 16).

#include <string>
#include <utility>
#include <vector>

namespace vsaopt::cli {

/// Prints the arm of the problem text `text` (read from `file`). Returns the exit status.
int run_check_arm(const std::string& text, const std::string& file);

/// Simulates one bang-bang command per joint: `switch_times` "NAME=T1,T2;NAME=T3" (a joint
/// left out does not switch), `first_level` "upper", "lower" or "NAME=upper;NAME=lower"
/// (default upper) — or, with `command_file` (not with either of them), the command of a
/// summary.json (its `joints`' switch_times and first_level; a sampled collocation command, a
/// failed answer and another t_f are bad input). Prints the report (or the JSON with `json`),
/// writes summary.json and trajectory.csv into `out_dir` if given. Returns the exit status.
int run_simulate_arm(const std::string& text, const std::string& file,
                     const std::string& switch_times, const std::string& first_level,
                     const std::string& command_file, bool json, const std::string& out_dir,
                     const std::string& max_time);

/// Solves the arm by solve::solve_arm (auto, switching_time or collocation) with a progress
/// line on stderr; prints the report (or the JSON with `json`), writes summary.json and
/// trajectory.csv into `out_dir` if given. `max_time` (empty: the file's solver.max_time)
/// bounds the solve. `settings` (--set, --method) are checked after the file: solver.method
/// against the method names, every other key set in the file's text and read by the loader
/// (sweep::with_settings_text), so a bad key or value is bad input as in the file. Returns the
/// exit status.
int run_solve_arm(const std::string& text, const std::string& file,
                  const std::vector<std::pair<std::string, std::string>>& settings, bool json,
                  const std::string& out_dir, const std::string& max_time);

}  // namespace vsaopt::cli
