#pragma once
/// @file
/// Parameter sweeps: a problem file, some keys set to lists or ranges of values, every grid point
/// solved (in parallel) and recorded — failed points too, as rows with their status.

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/solution.hpp"
#include "vsaopt/sim/deadline.hpp"

namespace vsaopt::sweep {

/// One swept key: a problem-file key path ("control.motor_velocity") and its values as text,
/// units kept ("65 deg/s"), so that the loader checks them like any file value.
struct Axis {
  std::string key;
  std::vector<std::string> values;
};

/// Parses "KEY=VALUES". VALUES is a list "3,6,9deg" or a range "20deg/s:140deg/s:5deg/s"
/// (start:stop:step, stop included when it falls on the grid); a unit written only on the last
/// list item applies to every item. A list with a word in it ("auto,collocation") is kept as
/// written, for the loader to check. "[a, b]" is one value, a list (a range such as a free
/// t_f). A list's numbers keep every digit written (the shortest text that reads back as the
/// same double); a range's values are written to 12 digits (its grid, not its rounding noise).
/// Throws io::InputError naming `flag` for anything else.
Axis parse_axis(const std::string& spec, const std::string& flag = "--set");

/// A problem text with settings applied: the YAML with each (key path, value) set, and the
/// settings as the label "KEY=VALUE, …" that messages about it carry.
struct SetText {
  std::string text;
  std::string label;

  /// "SOURCE [KEY=VALUE, …]", or `source` alone without settings: what messages about the text
  /// name as its file.
  std::string labelled(const std::string& source) const {
    return label.empty() ? source : source + " [" + label + "]";
  }
};

/// Sets each (key path, value) in the problem text (a joint's or an arm's): a value "[a, b]" as
/// a YAML list, any other as one scalar. Throws io::InputError naming `source` and the key for
/// a path through a value that is not a map, or a bracketed value that is not a list of scalars.
SetText with_settings_text(const std::string& problem_text, const std::string& source,
                           const std::vector<std::pair<std::string, std::string>>& settings);

/// The problem text with each (key path, value) set, parsed and validated by the loader: one
/// sweep point, or `vsaopt solve --set`. Messages name `source` and the settings.
ocp::Problem with_settings(const std::string& problem_text, const std::string& source,
                           const std::vector<std::pair<std::string, std::string>>& settings);

struct Point {
  std::vector<std::string> values;  ///< one per axis
  ocp::Problem problem;
  /// Its place in the whole grid (0-based, last axis fastest): the name by which a journal, a
  /// shard and a merge know it, whichever subset of the grid a run solves.
  std::size_t index = 0;
  /// The (key, value) settings that make it from the text it was expanded from: what another
  /// process needs to rebuild the point (an MPI worker, with the same text).
  std::vector<std::pair<std::string, std::string>> settings;
};

/// Most points one sweep may have: each is parsed and kept in memory before any solve.
inline constexpr double kMaxPoints = 1e6;

/// Every combination of the axes' values applied to the problem text; each point is parsed and
/// validated here, so a bad value stops the sweep before any solve (io::InputError), as do more
/// than kMaxPoints points.
std::vector<Point> expand(const std::string& problem_text, const std::string& source,
                          const std::vector<Axis>& axes);

struct Row {
  std::size_t index = 0;  ///< the point's Point::index
  std::vector<std::string> values;
  ocp::Solution solution;
  double speed_gain = 0.0;
  /// The total deadline's cancel flag was set before the point's solve ended (or began): not an
  /// answer of the point, only of the interrupted sweep.
  bool cancelled = false;
  /// Finished after the sweep's total budget passed or its cancel flag was set
  /// (interrupted_by): a row that a journal does not keep.
  bool interrupted = false;
  /// Peak |value| of the trajectory columns run() was asked for, by name (peak_of): what a
  /// design's constraints read, since a row keeps no trajectory.
  std::map<std::string, double> peaks;
};

/// Whether a row that finished now is the point's own answer: not when the sweep's total budget
/// has passed or its cancel flag is set (the solve may have been cut short by either, whatever
/// status it returned), so that a resumed sweep solves such a point again.
bool interrupted_by(const sim::Deadline& total);

/// The row of a point the sweep's total budget left unsolved: status time_limit, "not started".
Row not_started(const Point& point, const sim::Deadline& total);

/// Called once per finished point, from worker threads under the sweep's lock (in no particular
/// order), before the progress call for it: where a journal records the point.
using RowFn = std::function<void(const Row&)>;

/// Solves every point in parallel (TBB); `progress(done, total)` is called from worker threads
/// under a lock. Never throws for a failing point: its row carries the status and message.
/// Each point has its own budget (`solver.max_time` from its start); `total` bounds the sweep:
/// points still running then stop with `time_limit`, points not started are rows with status
/// `time_limit` and "not started". `threads` bounds the points solved at once (0: one per core).
/// `finished(row)` sees each row as it is done (see RowFn). Rows carry no trajectory (nor
/// costates): at ~140 KB a point they would hold 140 GB for a 10⁶-point grid; `peaks` names the
/// trajectory columns whose peak |value| each row keeps in Row::peaks instead.
std::vector<Row> run(const std::vector<Point>& points,
                     const std::function<void(int, int)>& progress = {},
                     const sim::Deadline& total = {}, int threads = 0, const RowFn& finished = {},
                     const std::vector<std::string>& peaks = {});

/// The peak |value| of trajectory.csv's column `column` over a solution's trajectory (NaN when
/// it has no such column or no samples).
double peak_of(const ocp::Problem& problem, const ocp::Solution& solution,
               const std::string& column);

/// The rows as CSV: the swept keys, then status, method, objective [rad/s], objective_deg_s,
/// speed_gain, final_time [s], switches, switch_times [s, space-separated],
/// max_abs_deflection [rad], deflection_excess [rad], solve_time_s, iterations, message.
std::string to_csv(const std::vector<Axis>& axes, const std::vector<Row>& rows);

/// The swept keys of `axes`, for to_csv when only the keys are known (a journal's, a merge's).
std::vector<Axis> axes_named(const std::vector<std::string>& keys);

}  // namespace vsaopt::sweep
