#pragma once
/// @file
/// The reproduction report (`report.md` of `vsaopt reproduce`).

#include <string>

#include "vsaopt/repro/paper_run.hpp"

namespace vsaopt::io {

/// Markdown: the table of cases A–H and the further claims (ours beside the paper's, with a
/// verdict), the figures, every parameter (reconstructed ones marked), the time of each step,
/// the errata list of docs/errata.md, the commit and the date. `date` is e.g. "2026-12-12 15:04
/// UTC".
std::string paper_report(const repro::PaperRun& run, const std::string& date);

}  // namespace vsaopt::io
