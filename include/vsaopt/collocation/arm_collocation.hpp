#pragma once
/// @file
/// Direct collocation of a multi-joint arm (issue 16): the single joint's Hermite–Simpson
/// transcription and refinement loop (refinement_loop.hpp) on the arm's dynamics
/// (arm_transcription.hpp). Every input is free within its bounds — each joint's motor
/// command and, where its spring is adjustable, its stiffness — with each joint's deflection
/// limit at every point: the general method beside switching-time optimization, which assumes
/// bang-bang commands and springs held at their presets (docs/theory.md §13).

#include <string>

#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/ocp/arm_evaluate.hpp"

namespace vsaopt::collocation {

/// The arm's defaults: the mesh is refined by the local error as well (error_tolerance 1e-5,
/// 5 rounds of halving, at most 1000 intervals), since fast whipping motions outrun a 100-interval
/// mesh and the NLP then exploits the error between its points (seen on random arms: NLP
/// values 1.4–2.5× what their commands do when simulated).
CollocationOptions arm_collocation_defaults();

/// Why the arm's collocation cannot take this problem (empty if it can): a horizon range
/// starting at 0.
std::string arm_collocation_unsupported_reason(const ocp::ArmProblem& problem);

/// Solves the arm's problem by collocation within `options` (and the problem's own deadline).
/// The answer's objective is the NLP's; objective_simulated, the deflection peaks and the tip's
/// motion come from the command simulated by the accurate integrator; the command's bang-bang
/// reading (mid-range crossings) is the answer's `command`. Where the simulated value falls
/// short of the NLP's by more than 1e-4 relative, the mesh did not resolve the motion: the
/// simulated value is the answer, with status max_iterations (the refinement ran out), and the
/// message says so. Where the simulated command exceeds a joint's deflection limit, range or PD
/// motor velocity limit between the points, that joint's points are kept inside it by 1.5 times
/// the overshoot (at most half the deflection or velocity limit, a quarter of the range): before
/// every refinement, and after it by solving again from the last solution (up to 4 rounds, the
/// message says by how much); an answer still outside by more than its tolerance
/// (ocp::kDirectDeflectionTolerance, kRangeTolerance, kMotorVelocityTolerance) says so, and gets
/// status infeasible if it had converged (an unfinished one keeps time_limit or max_iterations).
/// An answer that keeps its limits with margins twice what its own command needs is solved once
/// more with the smaller ones (theory.md §13, "relaxing"). The first NLP starts from `guess` (a
/// simulation over [0, t_f], e.g. another method's answer) or, without one, from the best command
/// that holds every motor at one of its bounds. Never throws.
ocp::ArmSolution solve_arm_collocation(
    const ocp::ArmProblem& problem, const CollocationOptions& options = arm_collocation_defaults(),
    const sim::Trajectory* guess = nullptr);

}  // namespace vsaopt::collocation
