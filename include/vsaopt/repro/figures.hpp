#pragma once
/// @file
/// The data behind the paper's figures, computed on the built-in presets.

#include <string>
#include <utility>
#include <vector>

#include "vsaopt/sto/stiffness_adjustment.hpp"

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

/// Fig. 5: case E (PT2 + τ_J feedback, |φ| ≤ 0.15 rad, v = 1 rad/s, t_f = 1.2 s) solved by
/// collocation: command, states, deflection against its limit, λ_q̇ and the switching function.
FigureData figure_5();

/// Fig. 6's two deflection-limit designs for the velocity-source joint with K_J as an input
/// (K_J ∈ [25, 400] N m/rad, v = 1 rad/s, t_f = 1.2 s): φ_max = 0.15 rad constant (Fig. 6 left),
/// or φ_max falling linearly from 0.3 rad at K_min to 0.05 rad at K_max (right: a stiffer setting
/// allows less deflection). Per constant K_J: its limit and best q̇(t_f) (switching-time
/// optimization); and the optimum with K_J as an input (collocation, simulated) — the gap is what
/// adjusting the stiffness pays.
FigureData figure_6();
/// Design 2's φ_max [rad] at K_min and K_max (repro/paper_setups.hpp has the rest).
inline constexpr double kFig6SoftLimit = 0.3, kFig6StiffLimit = 0.05;

/// Fig. 7 and 8: final link velocity (7) and speed gain (8) over the motor velocity for
/// σ = 3, 6, 9, 12, 15°: the best one-back-swing throw with t_f free in [0.15, 0.8] s and φ ≤ σ,
/// at motor velocities from 20°/s to 140°/s in steps of `step_deg_s`. NaN where no feasible
/// throw releases the link faster than the motor (outside the velocity window).
FigureData figure_7(double step_deg_s = 5.0);
FigureData figure_8(double step_deg_s = 5.0);
/// Both from one run of the grid.
std::pair<FigureData, FigureData> figures_7_and_8(double step_deg_s = 5.0);

/// Fig. 9: the QA-joint's one-back-swing throw (t_f free in [0.15, 0.8] s, φ ≤ σ) at
/// θ̇_d = 60°/s, σ = 3° (columns *_a) and 100°/s, σ = 11° (*_b): link velocity, deflection,
/// joint torque over time.
FigureData figure_9();

/// Fig. 10: link velocity at σ = 9° (preset), 100°/s, with and without the stiffness law (47)
/// (ideal stiffness actuator), each released at its best instant.
FigureData figure_10();

/// Fig. 11: deflection, joint torque and σ for the same two throws.
FigureData figure_11();

/// Fig. A.1: λ* = λ_q̇/M − λ_θ̇/B and ∂H/∂σ over [t_b, t_release] of the adjusted throw.
FigureData figure_a1();

/// Fig. 10, 11 and A.1 from one run of the adjustment experiment, with its numbers, and the
/// release velocity through slower stiffness actuators (footnote 10).
struct AdjustmentFigures {
  sto::AdjustmentResult result;
  FigureData fig10, fig11, fig_a1;
  struct Lagged {
    double time_constant = 0.0;  ///< of the first-order stiffness actuator [s]
    double q_dot = 0.0;          ///< q̇ at the adjusted throw's release [rad/s]
  };
  std::vector<Lagged> lagged;  ///< 5, 10, 20, 50 ms
};
AdjustmentFigures adjustment_figures();

/// The figures `vsaopt figure N` knows: "3", "4", "5", "6", "7", "8", "9", "10", "11", "A1".
std::vector<std::string> figure_names();
/// Throws std::invalid_argument for an unknown name.
FigureData figure(const std::string& name);

}  // namespace vsaopt::repro
