#include "vsaopt/solve/solve.hpp"

#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt::solve {

std::optional<ocp::SolverMethod> resolve_method(const ocp::Problem& problem, std::string& why) {
  using ocp::SolverMethod;
  const SolverMethod asked = problem.solver.method;
  const std::string pmp_why = pmp::pmp_unsupported_reason(problem);
  switch (asked) {
    case SolverMethod::pmp:
      why = pmp_why;
      if (pmp_why.empty()) return asked;
      return std::nullopt;
    case SolverMethod::switching_time:
    case SolverMethod::nelder_mead:
      return asked;  // with an adjustable spring, the stiffness is held at its preset
    case SolverMethod::automatic:
      if (pmp_why.empty()) return SolverMethod::pmp;
      if (problem.model().input_dim() == 1) return SolverMethod::switching_time;
      return SolverMethod::collocation;  // two inputs: no specialized solver covers them
    case SolverMethod::collocation:
      why = collocation::collocation_unsupported_reason(problem);
      if (why.empty()) return asked;
      return std::nullopt;
  }
  return std::nullopt;
}

ocp::Solution solve(const ocp::Problem& problem) {
  std::string why;
  const auto method = resolve_method(problem, why);
  if (!method) {
    ocp::Solution sol;
    sol.method = std::string(ocp::to_string(problem.solver.method));
    sol.final_time = problem.final_time;
    sol.message = why;
    return sol;
  }
  if (*method == ocp::SolverMethod::pmp) return pmp::solve_pmp(problem);
  if (*method == ocp::SolverMethod::collocation) {
    collocation::CollocationOptions c;
    if (problem.solver.intervals) c.intervals = *problem.solver.intervals;
    if (problem.solver.refinements) c.refinements = *problem.solver.refinements;
    if (problem.solver.verbose) c.ipopt.print_level = 5;
    return collocation::solve_collocation(problem, c);
  }
  sto::StoOptions o;
  o.algorithm = *method == ocp::SolverMethod::nelder_mead ? sto::Algorithm::nelder_mead
                                                          : sto::Algorithm::slsqp;
  o.switches = problem.solver.switches;
  return sto::solve_switching_time(problem, o);
}

}  // namespace vsaopt::solve
