#pragma once
/// @file
/// The data behind the paper's figures, computed on the built-in presets.

#include <string>
#include <vector>

namespace vsaopt::repro {

/// A figure's data: named columns (with units in docs/file-format.md), one row per sample.
struct FigureData {
  std::string file_name;  ///< e.g. "fig03.csv"
  std::string caption;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;

  std::string to_csv() const;
};

/// Fig. 3: case A (preset case_a, v = 1 rad/s, t_f = 1.2 s) solved by PMP: the command, states,
/// costates λ_θ, λ_q, λ_q̇ and the switching function over time.
FigureData figure_3();

/// Fig. 4: the motor velocity θ̇ of the PT1, PT2 and PT2+τ_J motor models (presets case_b,
/// case_c, case_d) after a step of the velocity command θ̇_d from 0 to 1 rad/s at t = 0, link
/// free, over 0.1 s. (The paper says "θ_d being the step function"; a step in θ̇_d is what
/// compares the three models' switching lag, and what its conclusions discuss.)
FigureData figure_4();

/// The figures `vsaopt figure N` knows, by number.
std::vector<int> figure_numbers();
/// Throws std::invalid_argument for an unknown number.
FigureData figure(int number);

}  // namespace vsaopt::repro
