#pragma once
/// @file
/// Direct collocation (Hermite–Simpson + an interior-point NLP solver) for any link-velocity
/// problem: one or two inputs, deflection limits, the torque clip, fixed or free t_f (paper Sec.
/// 4–5; docs/theory.md §9).

#include <string>

#include "vsaopt/collocation/ipopt_adapter.hpp"
#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::collocation {

struct CollocationOptions {
  int intervals = 100;  ///< of the first, uniform mesh
  /// Rounds of refinement: each splits the intervals where the command leaves its bounds, a
  /// switching function changes sign or the branch changes, into `refine_pieces`.
  int refinements = 2;
  int refine_pieces = 4;
  /// Also split the intervals whose local error estimate (HermiteSimpson::interval_errors,
  /// relative) exceeds this; 0: off. The arm's collocation sets it: fast whipping motions
  /// outrun a 100-interval mesh, and the NLP then exploits the error between points.
  double error_tolerance = 0.0;
  int max_intervals = 2000;   ///< refinement stops before the mesh grows past this
  int max_mode_updates = 12;  ///< re-solves after branch changes of the piecewise model
  /// ρ of the smoothing term ρ Σ |Δu/range|² (hermite_simpson.hpp): a full-range jump costs
  /// ρ/2, so a bang-bang optimum moves by ~ρ per switch, far below the discretization error.
  double smoothing = 1e-5;
  /// Which solver takes each NLP. The internal one hands an NLP it fails on to IPOPT (never
  /// one it stopped at the deadline), and says so in the message.
  ocp::NlpSolver nlp_solver = ocp::NlpSolver::automatic;
  /// Off: the internal solver's failures stand (tests of the internal solver use it).
  bool ipopt_fallback = true;
  NlpSettings nlp;
  /// Also simulate the returned command with the accurate integrator (objective_simulated,
  /// exact max |φ| and deflection excess).
  bool resimulate = true;
  /// A deadline shared with other work (the problem's `solver.max_time` applies as well) and
  /// progress reports (every IPOPT iteration). Past the deadline the last converged NLP, or else
  /// IPOPT's current iterate, is returned with status `time_limit`.
  ocp::RunControl run;
};

/// The command as Hermite–Simpson sees it, from a collocation solution's trajectory: on each
/// interval the quadratic through its node, midpoint and node values (clamped to the bounds),
/// sampled 8 times and held linearly between samples, so a simulation integrates the control
/// the NLP optimized.
sim::ControlSchedule command_of(const sim::Trajectory& trajectory, const ocp::Problem& problem);
/// The same for any transcription's trajectory, with its input bounds.
sim::ControlSchedule command_of(const sim::Trajectory& trajectory,
                                const std::vector<model::Range>& bounds);

/// The times where input `column` of a collocation trajectory crosses the middle of its range
/// `r` (linear interpolation between points; the last point, whose command has no influence
/// on the terminal state, left out): a bang-bang reading of the command [s].
std::vector<double> command_switches(const sim::Trajectory& trajectory, int column,
                                     const model::Range& r);

/// Why collocation cannot take this problem (empty if it can).
std::string collocation_unsupported_reason(const ocp::Problem& problem);

/// Solves the problem by collocation. Costates (from the defect multipliers) and the switching
/// function of the motor command come with the trajectory; the stiffness input is the trajectory's
/// second input column. Never throws.
ocp::Solution solve_collocation(const ocp::Problem& problem,
                                const CollocationOptions& options = {});

}  // namespace vsaopt::collocation
