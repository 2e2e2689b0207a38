#pragma once
/// @file
/// The outer design loop (issue 18): which spring, stiffness range or motor makes the best
/// throws over a band of operating points. Each design is judged by solving every band point
/// (a sweep, in parallel, by the file's method — `auto` with its global phase by default); the
/// designs are chosen by a deterministic space-filling sample and then NLopt's COBYLA from the
/// best ones (derivative-free, with constraints; docs/theory.md §14 says why COBYLA).

#include <functional>
#include <string>
#include <vector>

#include "vsaopt/design/design_spec.hpp"
#include "vsaopt/sim/deadline.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::design {

struct Study {
  std::string problem_text;  ///< the problem file's YAML
  std::string source;        ///< its name, for messages
  std::vector<Variable> variables;
  sweep::Axis over;  ///< the band: one key and its values
  Metric metric;
  std::vector<Constraint> constraints;
  double point_max_time = 0.0;  ///< each band point's budget [s] (0: the file's solver.max_time)
};

struct Options {
  int max_evaluations = 60;  ///< designs evaluated at most (each one band of solves)
  /// Space-filling designs (Halton) evaluated after the start and before the local searches;
  /// -1: 2 d + 2 for d variables, at most a third of max_evaluations.
  int samples = -1;
  /// A local search stops when a step changes no variable by more than this fraction of its
  /// range (NLopt's xtol_abs on the [0, 1]-scaled variables).
  double x_tolerance = 1e-3;
  int local_searches = 3;  ///< COBYLA runs at most, from the best designs so far in turn
  int threads = 0;         ///< band points solved at once (0: one per core)
  sim::Deadline deadline;  ///< the whole study's budget (and a cancel flag)
  /// Solves a design's band (default: sweep::run here, `threads` at once). Each point's
  /// Point::settings rebuild it from Study::problem_text, and Row::peaks must hold the named
  /// trajectory outputs when the rows carry no trajectory: `mpirun` passes its pool of ranks.
  std::function<std::vector<sweep::Row>(const std::vector<sweep::Point>&, const sim::Deadline&,
                                        const std::vector<std::string>& peaks)>
      solve_band;
};

/// One band point of one design.
struct BandPoint {
  std::string value;  ///< the --over value as applied
  double value_si = 0.0;
  ocp::Status status = ocp::Status::failed;
  double metric_output = 0.0;              ///< the metric's output at this point
  std::vector<double> constraint_outputs;  ///< one per constraint
  std::string message;
};

struct Evaluation {
  int number = 0;         ///< 1-based, in the order evaluated
  std::string phase;      ///< "start", "sample" or "local"
  std::vector<double> x;  ///< one per variable, SI
  double metric = 0.0;    ///< over the answered band points (NaN if none)
  int unanswered = 0;     ///< band points without an answer: > 0 makes the design infeasible
  std::vector<double> constraint_values;  ///< the aggregate of each constraint's output
  bool feasible = false;                  ///< every band point answered and every constraint kept
  std::vector<BandPoint> band;
  double time_s = 0.0;
  std::string message;  ///< why a design could not be evaluated at all (a value the loader refuses)
  /// Some band point finished after the study's budget passed or it was stopped: not the
  /// design's value, so the loop does not record it.
  bool interrupted = false;
};

struct Result {
  /// converged (a local search met x_tolerance), max_evaluations, time_limit, cancelled,
  /// infeasible (no design kept every constraint with every band point answered), or stopped
  /// (COBYLA gave up; the message says why).
  std::string status;
  std::string message;
  std::vector<Evaluation> evaluations;
  int best = -1;              ///< index into evaluations of the best feasible design (-1: none)
  std::vector<double> start;  ///< the start design, SI
  std::vector<std::string> start_notes;  ///< where a start value came from when not the file
};

/// The start design: each variable's value in the problem file (with its unit, in SI) when the
/// file sets it within the bounds, else the middle of its range (a note says so).
std::vector<double> start_design(const Study& study, std::vector<std::string>& notes);

/// The band points of design `x` (SI, one per variable): the study's text with the variables
/// set (as bare SI numbers, every digit) and each band value, read by the loader, with
/// Point::settings relative to Study::problem_text. Throws io::InputError for a value the
/// loader refuses (a misspelt key: checked on the start design before any solve).
std::vector<sweep::Point> band_points(const Study& study, const std::vector<double>& x);

/// The trajectory columns among the outputs the metric and constraints read.
std::vector<std::string> peak_outputs(const Study& study);

/// The design `x` (SI, one per variable) with its band solved, as the loop evaluates it.
/// Throws io::InputError for a design the loader refuses only when `throw_bad_input` (the start
/// design: a bad key is the user's); otherwise that design is an Evaluation with every band point
/// unanswered and the loader's message.
Evaluation evaluate(const Study& study, const std::vector<double>& x, const Options& options,
                    bool throw_bad_input = false);

/// Called after each evaluation with it and the result so far.
using ProgressFn = std::function<void(const Evaluation&, const Result&)>;

/// Runs the study: the start design, the samples, then up to `local_searches` COBYLA runs.
/// Never throws for a design that fails (it is infeasible); throws io::InputError when the
/// start design itself is not a valid problem.
Result optimize(const Study& study, const Options& options, const ProgressFn& progress = {});

}  // namespace vsaopt::design
