#pragma once
/// @file
/// `vsaopt reproduce` as a library call (the CLI and the Python bindings share it): every
/// experiment of the paper, its figures drawn and report.md written into one folder.

#include <functional>
#include <string>
#include <vector>

#include "vsaopt/repro/paper_run.hpp"

namespace vsaopt::repro {

struct Reproduction {
  PaperRun run;
  std::vector<std::string> files;  ///< written into the folder, by name
  double seconds = 0.0;            ///< wall time of the whole reproduction [s]
};

/// Runs every experiment (run_paper; `progress` hears one line per step, and "drawing N
/// figures" before the plots) and writes each figure's CSV, PNG and SVG and report.md into
/// `out_dir`, all or nothing. Throws std::runtime_error for a folder that cannot be written
/// (io::check_output_folder, before any work) and if an experiment fails; whatever `progress`
/// throws ends the run before anything is written.
Reproduction reproduce(const std::string& out_dir,
                       const std::function<void(const std::string&)>& progress = {});

}  // namespace vsaopt::repro
