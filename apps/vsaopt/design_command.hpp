#pragma once
// `vsaopt design` (issue 18): which actuator to build — the problem file's keys that make the
// best throws over a band of operating points.

#include <string>
#include <vector>

namespace vsaopt::cli {

struct DesignFlags {
  std::vector<std::string> vary;  ///< --vary KEY=LOW:HIGH
  std::string over;               ///< --over KEY=VALUES (a sweep axis)
  std::string metric = "mean:speed_gain";
  std::vector<std::string> constraints;  ///< --constraint AGG:OUTPUT<=BOUND
  int max_evaluations = 60;
  int samples = -1;
  std::string max_time;        ///< each band point's budget ("" the file's)
  std::string max_total_time;  ///< the study's ("" none)
  std::string out_dir = "out/design";
};

/// Runs the study, prints the best design beside the start, writes design.json, design.csv,
/// band.csv and their plots into out_dir. Exit 0 with a feasible best design, 1 without one,
/// 130/143 when SIGINT/SIGTERM stopped it (the files then hold the evaluations so far).
int run_design(const std::string& file, const DesignFlags& flags);

}  // namespace vsaopt::cli
