#pragma once
/// @file
/// Where the switching-time search starts (docs/theory.md §7, "The global phase"): a local
/// method finds the optimum its start leads to, so the global phase polishes starts from
/// independent sources and keeps the best. Each source here is cheap next to a polish.

#include <optional>
#include <string>
#include <vector>

#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/run_control.hpp"

namespace vsaopt::sto {

/// A bang-bang command to polish: first level, switch times, and the instant it ends (t_f; an
/// earlier end is a release instant when t_f is free, or a rest of `horizon − end` at u = 0
/// first when t_f is fixed and 0 is an admissible motor velocity).
struct Start {
  sim::Level first = sim::Level::upper;
  std::vector<double> switch_times;  ///< ascending, inside (0, end) [s]
  double end = 0.0;                  ///< [s]
  std::string source;                ///< "scan", "linearized_pmp", "half_periods", ...
  double value = 0.0;                ///< q̇(end) where the source computed it (the scan) [rad/s]
};

/// The scan only ranks starts for the polish: on the QA throw rtol 1e-4 finds the same best grid
/// commands as 1e-6 (to 1e-4 rad/s) in 60 % of the time; 48 cells (8 ms at t_f = 0.38 s) resolve
/// the back-swing's basin, 32 already lose 3 % of the one-switch value (performance.md).
struct ScanOptions {
  int cells = 48;         ///< of the one-switch scan over [0, horizon] (switch and end instants)
  int coarse_cells = 16;  ///< of the two-switch scan (both switches on this coarser grid; a
                          ///< hit scans every cell, starts.cpp)
  double rel_tol = 1e-4;  ///< of its simulations
  /// With t_f fixed and 0 an admissible motor velocity, scan commands that rest at u = 0 first
  /// (end before t_f) too.
  bool rest = true;
};

/// The latest instant a command of `problem` can end: t_f, or the upper end of its range [s].
double horizon_of(const ocp::Problem& problem);

/// The earliest end the search may use: the range's lower end when t_f is free, a grid cell when
/// t_f is fixed and the joint may (`rest`) and can (0 within the motor-velocity bounds) rest at
/// u = 0 first, else t_f itself [s].
double earliest_end(const ocp::Problem& problem, double cell, bool rest);

/// A brute-force scan on the simulator: every command with 0, 1 (switch on the fine grid) or 2
/// (both on the coarse grid) switches from each first level in `levels`, every end instant on
/// the fine grid that earliest_end allows, judged on the grid's samples (deflection limit
/// included, up to what lies between samples). Returns, per switch count and first level, the
/// best grid command that keeps the limit (or, if none does, the least violating one), ranked
/// best first. Simulations that fail are skipped; once problem.simulation.deadline passes the
/// scan returns what it has. `progress`, if given, hears of every row of the grid.
std::vector<Start> scan_starts(const ocp::Problem& problem, const model::JointModel& model,
                               const std::vector<sim::Level>& levels, const ScanOptions& options,
                               const ocp::ProgressFn& progress = {});

/// The exact optimum (Pontryagin) of the joint linearized at rest at its preset stiffness, for
/// a command ending at `end`: its switch times and first level. nullopt if the switching
/// function vanishes identically.
std::optional<Start> linearized_pmp_start(const ocp::Problem& problem,
                                          const model::JointModel& model, double end);

/// `switches` half periods of the linearized joint back from `end` (case A's resonant law), or
/// an even spread where they do not fit.
Start half_period_start(const ocp::Problem& problem, const model::JointModel& model, int switches,
                        sim::Level first, double end);

/// Switch times spread evenly over [0, end].
Start even_spread_start(int switches, sim::Level first, double end);

/// `start` with the last `switches` of its switch times (its first level flipped once per switch
/// dropped), or with a short pulse of the other level put before its first arc for each switch
/// added: a start for the next switch count from the best answer of the last.
Start with_switch_count(const Start& start, int switches);

/// `start` with one more switch a twentieth of the horizon (or half its last arc) before its
/// end: the last arc split, a short final arc at the other level.
Start with_switch_appended(const Start& start);

sim::Level other(sim::Level level);

}  // namespace vsaopt::sto
