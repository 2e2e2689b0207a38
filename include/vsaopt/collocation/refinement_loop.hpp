#pragma once
/// @file
/// The loop every collocation solve runs, whatever it transcribes (a joint or an arm): solve the
/// NLP on a uniform mesh from rest; while branches of the piecewise model change, solve again on
/// the new branches (warm); then split the intervals that limit the answer and solve again,
/// keeping the last converged NLP when a re-solve fails or runs out of time.

#include <functional>
#include <memory>
#include <string>

#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/collocation/hermite_simpson.hpp"
#include "vsaopt/collocation/transcription.hpp"
#include "vsaopt/sim/deadline.hpp"
#include "vsaopt/sim/trajectory.hpp"

namespace vsaopt::collocation {

/// Where the loop ended: the NLP (its mesh and branches) and its result.
struct RefinedSolve {
  std::unique_ptr<HermiteSimpson> nlp;
  NlpResult result;  ///< a point of nlp's size unless the very first solve returned none
  int refinements = 0;
  int mode_updates = 0;
  int iterations = 0;  ///< NLP iterations over every solve
  std::string notes;   ///< "; …" remarks: a re-solve that failed, refinement stopped early
  bool timed_out = false;

  /// "Hermite-Simpson (IPOPT NLP solver), N intervals after r refinement(s), b branch
  /// update(s)", the notes and the NLP solver's message: the start of an answer's message.
  std::string describe() const;
};

/// Where the loop starts, and what it may change between meshes.
struct RefiningStart {
  /// States and inputs over [0, t_f] read at the first mesh's points: a simulation or an
  /// earlier solution. Null: the system at rest.
  const sim::Trajectory* guess = nullptr;
  /// The first mesh (an earlier solve's, to continue from it). Null: options.intervals uniform
  /// intervals.
  const Mesh* mesh = nullptr;
  /// Called with each converged NLP and its point before its mesh is refined; it may change the
  /// transcription, which the next NLP is built from (the arm's deflection back-off).
  std::function<void(const HermiteSimpson&, const Vector&)> before_refining;
};

/// Runs the loop with `options` (mesh, refinement, smoothing, NLP solver and settings, progress)
/// until `deadline`, from `start`. Throws only what HermiteSimpson's constructor throws.
RefinedSolve solve_refining(const std::shared_ptr<const Transcription>& problem,
                            const CollocationOptions& options, const sim::Deadline& deadline,
                            const RefiningStart& start = {});

}  // namespace vsaopt::collocation
