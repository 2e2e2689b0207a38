#pragma once
/// @file
/// Which solver a problem gets, and running it: what `vsaopt solve` and sweeps share.

#include <optional>
#include <string>

#include "vsaopt/ocp/problem.hpp"
#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::solve {

/// The method `solver.method` resolves to: `auto` is `pmp` for linear joints without a
/// deflection limit, `switching_time` for other one-input joints, `collocation` for two inputs
/// (the stiffness as a control); nullopt, with the reason in `why`, where the requested method
/// cannot take the problem.
std::optional<ocp::SolverMethod> resolve_method(const ocp::Problem& problem, std::string& why);

/// Solves with the resolved method; a problem no solver covers yet gets status `failed` with the
/// reason (callers that want to tell the user first use resolve_method).
ocp::Solution solve(const ocp::Problem& problem);

}  // namespace vsaopt::solve
