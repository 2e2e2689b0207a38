#pragma once
/// @file
/// The closed-form optimum of case A (velocity source + linear spring), Sec. 3, eq. (9)–(10),
/// with the paper's sign corrected (docs/errata.md, E1).

#include <vector>

#include "vsaopt/sim/control_schedule.hpp"

namespace vsaopt::pmp {

/// Costate λ₁ of case A. The paper prints λ₁ = ω sin(ω(t − t_f)) (eq. 9); integrating
/// λ̇₃ = −λ₂, λ̇₂ = λ₃ω², λ̇₁ = −λ₃ω² back from λ(t_f) = [0, 0, 1] gives λ₃ = cos(ω(t − t_f)) and
/// @f[ \lambda_1(t) = \omega \sin(\omega (t_f - t)) @f]
/// (the opposite sign; with the printed one, (10) would minimize q̇(t_f)).
double case_a_lambda1(double omega, double t, double t_f);

struct BangBangLaw {
  std::vector<double> switch_times;  ///< in (0, t_f), ascending [s]
  sim::Level first_level = sim::Level::upper;
};

/// The switching law (10), corrected: u* = θ̇_max sgn(sin(ω(t_f − t))). Switches at
/// t_f − kπ/ω for k = 1, 2, … while positive; the first level is the sign of λ₁ just after t = 0.
BangBangLaw resonant_switching(double omega, double t_f);

}  // namespace vsaopt::pmp
