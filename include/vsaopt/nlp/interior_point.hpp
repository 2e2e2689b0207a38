#pragma once
/// @file
/// The project's own primal–dual interior-point solver for an `Nlp` (docs/theory.md §11): the
/// barrier method of Wächter & Biegler (IPOPT's algorithm, Math. Program. 106, 2006) — slacks
/// for inequality rows, a monotone barrier parameter, fraction-to-the-boundary steps, a filter
/// line search with second-order corrections, inertia correction by regularizing the Hessian —
/// with the Newton system solved by `KktSystem`'s sparse LDLᵀ. Unlike IPOPT under Debian's
/// MUMPS it keeps no global state, so solves can run in parallel.

#include "vsaopt/collocation/nlp.hpp"

namespace vsaopt::nlp {

using collocation::Nlp;
using collocation::NlpPoint;
using collocation::NlpResult;
using collocation::NlpSettings;

/// Solves `nlp` from `start` (its z, pushed into the bounds; with `warm_start` its multipliers
/// too). Statuses: converged (scaled KKT error ≤ tolerance, or ≤ 1e-6 for 15 iterations in a
/// row: "acceptable", said in the message); infeasible (the line search failed where the
/// violation, above max(1e-4, 1e3 tolerance), is at a stationary point of its own);
/// max_iterations; time_limit (the deadline, or max_cpu_time_s of wall-clock time, with the
/// iterate reached); failed (the line search or the inertia correction gave up, the iterates
/// diverged or a ray of unboundedness was found — "unbounded" —, or an evaluation was not
/// finite).
/// Never throws.
NlpResult solve_interior_point(const Nlp& nlp, const NlpPoint& start, const NlpSettings& settings);

}  // namespace vsaopt::nlp
