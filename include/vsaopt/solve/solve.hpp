#pragma once
/// @file
/// Which solver a problem gets, and running it: what `vsaopt solve` and sweeps share.

#include <optional>
#include <string>

#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::solve {

/// The method `solver.method` resolves to: `auto` is `pmp` for linear joints without a
/// deflection limit, `switching_time` for other one-input joints, `collocation` for two inputs
/// (the stiffness as a control); nullopt, with the reason in `why`, where the requested method
/// cannot take the problem.
std::optional<ocp::SolverMethod> resolve_method(const ocp::Problem& problem, std::string& why);

/// Solves with the resolved method; a problem no solver covers yet gets status `failed` with the
/// reason (callers that want to tell the user first use resolve_method). Every answer carries
/// its optimality certificate. `auto` on a one-input joint that PMP cannot prove runs the
/// switching-time global phase, and collocation too where no bang-bang command keeps the limit
/// or the certificate finds the maximum principle violated; it returns the better command
/// (a collocation answer with q̇(t_f) its simulated value) and says so in the message.
/// Everything shares one budget: `solver.max_time` from the call, or `run.deadline` if earlier
/// (status `time_limit` with the best point so far); `run.progress` hears how it goes.
ocp::Solution solve(const ocp::Problem& problem, const ocp::RunControl& run = {});

}  // namespace vsaopt::solve
