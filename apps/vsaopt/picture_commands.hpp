#pragma once
// `vsaopt reproduce` and `vsaopt plot`: the commands that draw pictures.

#include <string>

namespace vsaopt::cli {

/// Runs every experiment of the paper and writes figures (CSV, PNG, SVG) and report.md into
/// `out_dir`, all or nothing. Returns the exit status.
int run_reproduce(const std::string& out_dir);

/// Draws the standard figures of a solve/simulate/sweep output folder (trajectory.csv,
/// sweep.csv) beside the data. Returns the exit status.
int run_plot(const std::string& dir);

}  // namespace vsaopt::cli
