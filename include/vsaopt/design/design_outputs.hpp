#pragma once
/// @file
/// A design study's files (issue 18): design.json (the best design, its status and every
/// evaluation), design.csv (one row per evaluation) and band.csv (the start and best designs'
/// outputs over the band), all in SI.

#include <string>

#include "vsaopt/design/design.hpp"

namespace vsaopt::design {

std::string design_json(const Study& study, const Options& options, const Result& result);

/// evaluation, phase, each variable, metric, feasible, unanswered, each constraint's aggregate,
/// time_s, message.
std::string design_csv(const Study& study, const Result& result);

/// The band key's SI value, then the metric's output and status of the start design and of the
/// best one (the start's again when no design was feasible).
std::string band_csv(const Study& study, const Result& result);

/// The unit of an output (for labels and design.json): "rad/s" for objective, "" for a ratio.
std::string output_unit(const std::string& output);

}  // namespace vsaopt::design
