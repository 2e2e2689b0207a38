#pragma once
// `vsaopt sweep` (journaled, resumable, sharded; issue 18) and `vsaopt merge`.

#include <string>
#include <vector>

namespace vsaopt::cli {

struct SweepFlags {
  std::vector<std::string> sets;  ///< --set KEY=VALUES, one axis each
  std::string out_dir = "out/sweep";
  std::string max_time;        ///< --max-time: each point's budget ("" the file's)
  std::string max_total_time;  ///< --max-total-time: the whole run's ("" none)
  bool resume = false;         ///< --resume: skip the points in out_dir's journal
  std::string shard;           ///< --shard K/N ("" the whole grid)
  std::string progress = "auto";
};

/// Solves the grid (or its shard) of `file` in parallel, journaling each finished point in
/// out_dir/sweep.journal and writing out_dir/sweep.csv when every point has a row. SIGINT or
/// SIGTERM stops it within about a second with what is done kept (exit 130 or 143, no
/// sweep.csv); `--resume` continues it. Returns the exit status.
int run_sweep(const std::string& file, const SweepFlags& flags);

/// Joins the journals of `dirs` (shards of one grid) into out_dir/sweep.csv in grid order and
/// reports points held twice or by none. Exit 0 when every point is there, 1 otherwise (the CSV
/// holds the points found).
int run_merge(const std::vector<std::string>& dirs, const std::string& out_dir);

}  // namespace vsaopt::cli
