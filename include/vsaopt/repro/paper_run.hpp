#pragma once
/// @file
/// Every experiment of the paper on the built-in presets, in one run: the figures' data and
/// the table of cases A–H and claims, with our numbers beside the paper's statements.

#include <functional>
#include <string>
#include <vector>

#include "vsaopt/repro/figures.hpp"

namespace vsaopt::repro {

/// One line of the comparison: what was computed, how, our number, the paper's statement (quoted
/// with its figure or equation), and whether they agree.
struct ClaimRow {
  std::string item;     ///< "A", "B", …, or the claim's name
  std::string model;    ///< the joint and problem
  std::string method;   ///< the solver(s) used
  std::string ours;     ///< our result, with units
  std::string paper;    ///< the paper's statement, quoted, with its equation or figure
  std::string verdict;  ///< "agrees", "differs", "agrees, with a correction", …
  std::string why;      ///< the reason, where not obvious
};

struct ParameterRow {
  std::string name, value;
  bool reconstructed = false;  ///< not given by the paper
};

struct TimedStep {
  std::string name;
  double seconds = 0.0;
};

struct PaperRun {
  std::vector<FigureData> figures;
  std::vector<ClaimRow> cases;   ///< one per case A–H
  std::vector<ClaimRow> claims;  ///< the further claims (Sec. 3, 6.2, Appendix A)
  std::vector<ParameterRow> parameters;
  std::vector<TimedStep> steps;
};

/// Runs everything; `progress` receives one line per step ("[3/12] Fig. 7 and 8 ...").
/// Throws std::runtime_error if an experiment fails (a solver status other than success).
PaperRun run_paper(const std::function<void(const std::string&)>& progress);

}  // namespace vsaopt::repro
