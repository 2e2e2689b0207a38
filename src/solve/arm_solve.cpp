#include "vsaopt/solve/arm_solve.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "vsaopt/collocation/arm_collocation.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sto/arm_switching_time.hpp"

namespace vsaopt::solve {
namespace {

/// The share of an `auto` budget collocation gets; switching-time optimization, whose global
/// phase is the longer search (docs/performance.md), gets the rest.
constexpr double kCollocationShare = 0.4;

sto::ArmStoOptions sto_options(const ocp::ArmProblem& problem, const ocp::RunControl& run) {
  sto::ArmStoOptions o;
  o.switches = problem.solver.switches;
  o.shooting_intervals = problem.solver.shooting_intervals;
  o.run = run;
  return o;
}

collocation::CollocationOptions collocation_options(const ocp::RunControl& run) {
  collocation::CollocationOptions o = collocation::arm_collocation_defaults();
  o.run = run;
  return o;
}

/// Whether an answer has a command worth comparing: a local optimum, or the best point of a
/// search cut short by its budget or an iteration cap (not: infeasible, failed).
bool has_command(const ocp::ArmSolution& s) {
  return ocp::answered(s.status) || s.status == ocp::Status::max_iterations ||
         s.status == ocp::Status::time_limit;
}

/// A bang-bang answer keeps its deflection limits within the arm switching-time solver's own
/// rule (ten constraint tolerances, theory.md §13), its ranges and motor velocities within an
/// answer's tolerances (ocp::limit_violation: 1e-6 rad, 1e-4 of the limit — looser than the
/// solver's 1e-8): a search cut short by the deadline may end on a point outside them, with
/// status time_limit rather than infeasible.
constexpr double kBangBangDeflectionTolerance = 1e-8;

std::string value_of(const ocp::ArmProblem& problem, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.8g %s", v, ocp::arm_objective_unit(problem.objective));
  return buf;
}

/// Collocation, then switching-time optimization from its reading; the better answer.
ocp::ArmSolution solve_auto(const ocp::ArmProblem& problem, const ocp::RunControl& run) {
  const sim::Deadline deadline = problem.simulation.deadline.earlier(run.deadline);
  ocp::RunControl first = run;
  first.deadline = deadline.never()
                       ? deadline
                       : sim::Deadline::after(kCollocationShare * deadline.remaining_s())
                             .cancelled_with(deadline);
  ocp::ArmSolution c = collocation::solve_arm_collocation(problem, collocation_options(first));
  // An answer marked infeasible (its command still exceeds a limit after the back-off) is not
  // compared, but its reading is still a good start for the bang-bang search.
  const bool c_usable = (has_command(c) || c.status == ocp::Status::infeasible) &&
                        std::isfinite(c.objective_simulated);
  sto::ArmStoOptions so = sto_options(problem, run);
  so.run.deadline = deadline;
  if (c_usable) so.starts.push_back(c.command);
  ocp::ArmSolution t = sto::solve_arm_switching_time(problem, so);

  std::string summary = "auto: collocation " +
                        (c_usable ? value_of(problem, c.objective_simulated) + " simulated"
                                  : std::string("no answer")) +
                        " (" + std::string(ocp::to_string(c.status)) + ")";
  const chain::ArmModel arm = problem.model();
  const bool c_keeps = has_command(c) && std::isfinite(c.objective_simulated) &&
                       c.limit_violation(arm, ocp::kDirectDeflectionTolerance) <= 1.0;
  if (c_usable && !c_keeps) summary += ", not compared: its command exceeds a limit between points";
  summary += "; switching-time optimization " + value_of(problem, t.objective) + " (" +
             std::string(ocp::to_string(t.status)) + ")";
  const bool t_keeps =
      has_command(t) && t.limit_violation(arm, kBangBangDeflectionTolerance) <= 1.0;
  const bool collocation_wins = c_keeps && (!t_keeps || c.objective_simulated > t.objective);
  const double time = c.solve_time_s + t.solve_time_s;
  ocp::ArmSolution out = collocation_wins ? std::move(c) : std::move(t);
  const ocp::ArmSolution& other = collocation_wins ? t : c;
  if (collocation_wins) {
    out.objective = out.objective_simulated;            // what its command does
    out.shooting_objective = other.shooting_objective;  // a lower bound, whoever found it
    // The switching-time search ran to the end of the budget without beating it.
    if (other.status == ocp::Status::time_limit && ocp::answered(out.status))
      out.status = ocp::Status::time_limit;
  } else {
    out.iterations = other.iterations;  // the NLP work spent on the way
  }
  out.evaluations += other.evaluations;
  out.solve_time_s = time;
  out.message = summary + "; returned: " + out.method + "'s answer; " + out.message;
  return out;
}

}  // namespace

std::string arm_unsupported_reason(const ocp::ArmProblem& problem, ocp::SolverMethod method) {
  switch (method) {
    case ocp::SolverMethod::switching_time:
      return sto::arm_solver_unsupported_reason(problem);
    case ocp::SolverMethod::collocation:
      return collocation::arm_collocation_unsupported_reason(problem);
    case ocp::SolverMethod::automatic: {
      std::string why = collocation::arm_collocation_unsupported_reason(problem);
      return why.empty() ? sto::arm_solver_unsupported_reason(problem) : why;
    }
    default:
      return "a multi-joint arm is solved by auto, switching_time or collocation, not " +
             std::string(ocp::to_string(method));
  }
}

ocp::SolverMethod arm_method_named(const std::string& text, const std::string& name) {
  const std::optional<ocp::SolverMethod> method = ocp::solver_method_from_string(text);
  if (!method)
    throw io::InputError(
        name, 0, "",
        "expected auto, pmp, switching_time, nelder_mead or collocation, got " + io::quoted(text));
  return *method;
}

void require_arm_method(const ocp::ArmProblem& problem) {
  if (const std::string why = arm_unsupported_reason(problem, problem.solver.method); !why.empty())
    throw io::UnsupportedProblem(problem.source + ": " + why);
}

ocp::ArmSolution solve_arm(const ocp::ArmProblem& problem, const ocp::RunControl& call) {
  const ocp::SolverMethod method = problem.solver.method;
  ocp::RunControl run = call;  // the file's budget, or the call's if earlier
  run.deadline = sim::Deadline::after(problem.solver.max_time).earlier(call.deadline);
  try {
    if (std::string why = arm_unsupported_reason(problem, method); !why.empty()) {
      ocp::ArmSolution refused;
      refused.method = std::string(ocp::to_string(method));
      refused.message = std::move(why);
      return refused;  // status failed
    }
    if (method == ocp::SolverMethod::switching_time)
      return sto::solve_arm_switching_time(problem, sto_options(problem, run));
    if (method == ocp::SolverMethod::collocation)
      return collocation::solve_arm_collocation(problem, collocation_options(run));
    return solve_auto(problem, run);
  } catch (const std::exception& e) {
    ocp::ArmSolution failed;
    failed.method = std::string(ocp::to_string(method));
    failed.message = e.what();
    return failed;
  }
}

}  // namespace vsaopt::solve
