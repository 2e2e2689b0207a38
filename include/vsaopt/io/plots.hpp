#pragma once
/// @file
/// Figures drawn by gnuplot (pngcairo and svg) from the CSV data vsaopt writes: the paper's
/// figures, and the standard views of any solve or sweep output.

#include <string>
#include <utility>
#include <vector>

#include "vsaopt/repro/figures.hpp"

namespace vsaopt::io {

/// One curve: column `y` over column `x` of the CSV, each multiplied by its scale (for
/// degrees), with a legend entry.
struct Series {
  std::string x, y, label;
  double x_scale = 1.0, y_scale = 1.0;
  bool points = false;  ///< points instead of lines (sweeps)
  /// Arrows from (x, y) by (dx, dy) (columns, unscaled) instead of lines, where both are set.
  std::string dx, dy;
};

/// One panel of a figure (panels are stacked vertically and share nothing but the width).
struct Panel {
  std::string x_label, y_label;  ///< with units, e.g. "t [s]"
  std::vector<Series> series;
  bool equal_axes = false;  ///< one metre is as long on both axes (a stick figure)
};

struct PlotSpec {
  std::string title;
  std::vector<Panel> panels;
  bool enhanced = true;  ///< gnuplot's enhanced text: "φ_{max}" is a subscript
};

/// The paper's layout of a figure's data (by its file name: fig03.csv …): symbols, units and
/// degrees where the paper uses them. Throws std::invalid_argument for an unknown figure.
PlotSpec paper_plot(const repro::FigureData& figure);

/// Renders `spec` over the CSV text `csv` with gnuplot and returns the files
/// {stem.png, stem.svg} as (name, bytes). Throws std::runtime_error (with gnuplot's message)
/// if gnuplot is missing or fails.
std::vector<std::pair<std::string, std::string>> render_plot(const PlotSpec& spec,
                                                             const std::string& csv,
                                                             const std::string& stem);

/// The header (column names) of a CSV text.
std::vector<std::string> csv_columns(const std::string& csv);

/// A plot and the CSV it draws from.
struct PlotJob {
  PlotSpec spec;
  std::string csv;
};

/// Standard views of vsaopt's own outputs: `trajectory.csv` of solve/simulate (command, link
/// velocity, deflection and its limit, costates and switching function when present), and
/// `sweep.csv` (objective and speed gain over the first swept key, one curve per value of the
/// second; the swept values are read with their units). `kind` is the file's name. Throws
/// std::invalid_argument for a file it does not know or cannot read. `summary` is the folder's
/// summary.json text, if any: with it the trajectory view adds q with its joint range or
/// hitting position and, for a throw, the ball's flight from its release (issue 15). An arm's
/// trajectory (columns origin_x_NAME, …; issue 16) shows each joint's command, link velocity
/// and deflection, and a stroboscopic stick figure in the base frame's x-y plane (ten instants,
/// joint origins to the objective's point) with the tip's velocity as arrows.
PlotJob output_plot(const std::string& kind, const std::string& csv,
                    const std::string& summary = "");

}  // namespace vsaopt::io
