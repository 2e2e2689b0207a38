#include "vsaopt/solve/solve.hpp"

#include <cmath>
#include <cstdio>

#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/pmp/certificate.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt::solve {
namespace {

std::string fmt(const char* format, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

ocp::Solution by_collocation(const ocp::Problem& problem, const ocp::RunControl& run) {
  collocation::CollocationOptions c;
  c.run = run;
  if (problem.solver.intervals) c.intervals = *problem.solver.intervals;
  if (problem.solver.refinements) c.refinements = *problem.solver.refinements;
  if (problem.solver.verbose) c.nlp.print_level = 5;
  if (problem.solver.nlp) c.nlp_solver = *problem.solver.nlp;
  ocp::Solution sol = collocation::solve_collocation(problem, c);
  if (ocp::answered(sol.status) && !sol.trajectory.t.empty()) {
    const model::JointModel m = problem.model();
    ocp::Problem bounded = problem;  // the certificate's simulations share the budget
    bounded.simulation.deadline = run.deadline;
    pmp::certify(bounded, m, collocation::command_of(sol.trajectory, problem), {}, sol);
    if (sol.status == ocp::Status::converged &&
        sol.optimality.verdict == ocp::Verdict::inconsistent) {
      sol.status = ocp::Status::suboptimal;
      sol.message += "; " + sol.optimality.note;
    }
  }
  return sol;
}

/// A collocation answer the joint can use: its command, simulated, keeps the limit.
bool usable_direct(const ocp::Solution& s) {
  return ocp::answered(s.status) && std::isfinite(s.objective_simulated) &&
         s.deflection_excess <= ocp::kDirectDeflectionTolerance;
}

/// `auto` on a one-input joint: the switching-time global phase, and collocation where a
/// bang-bang command may not be the answer — none keeps the limit, or the certificate finds the
/// maximum principle violated (a boundary arc riding the limit, an interior command of a
/// torque-limited PD motor), or cannot check a hit or a state bound's contacts. The better
/// command, simulated, is returned, and says so.
ocp::Solution automatic_one_input(const ocp::Problem& problem, const sto::StoOptions& o) {
  const std::string unit = " " + std::string(ocp::objective_unit(problem.objective.kind));
  ocp::Solution bang = sto::solve_switching_time(problem, o);
  // The certificate does not check a hit, nor a motion along a joint range or a motor velocity
  // limit up to its last contact: collocation, the independent method, is asked too.
  const bool unchecked =
      (ocp::ends_at_hit(problem.objective) || problem.model().has_state_bounds()) &&
      bang.optimality.verdict != ocp::Verdict::pmp_consistent;
  const bool doubtful = !ocp::answered(bang.status) ||
                        bang.optimality.verdict == ocp::Verdict::inconsistent || unchecked;
  if (!doubtful || !collocation::collocation_unsupported_reason(problem).empty()) return bang;
  if (bang.status == ocp::Status::time_limit || o.run.deadline.passed()) return bang;
  ocp::Solution direct = by_collocation(problem, o.run);
  if (direct.status == ocp::Status::time_limit && !ocp::answered(bang.status)) {
    // The budget ran out in collocation: its point, unless the bang-bang one is closer to usable.
    const bool direct_has_point = std::isfinite(direct.objective) && direct.trajectory.size() > 0;
    const bool bang_closer =
        !direct_has_point ||
        (std::isfinite(bang.objective) && !(direct.deflection_excess < bang.deflection_excess));
    if (!bang_closer) {
      direct.message = "auto: switching-time answered " + std::string(ocp::to_string(bang.status)) +
                       "; " + direct.message;
      direct.solve_time_s += bang.solve_time_s;
      direct.iterations += bang.iterations;
      return direct;
    }
  }
  if (usable_direct(direct) &&
      (!ocp::answered(bang.status) || direct.objective_simulated > bang.objective)) {
    const std::string why =
        ocp::answered(bang.status)
            ? fmt("collocation's command beats the best bang-bang command (%.9g", bang.objective) +
                  unit + ")"
            : "no bang-bang command keeps the limit (" + bang.message + "); collocation's does";
    direct.message = "auto: " + why + "; the objective is its simulated value" +
                     fmt(" (the NLP's own %.9g", direct.objective) + unit + "); " + direct.message;
    direct.objective = direct.objective_simulated;
    direct.optimality.collocation_value = direct.objective_simulated;
    direct.optimality.collocation_excess = direct.deflection_excess;
    direct.optimality.starts += bang.optimality.starts;
    direct.optimality.winning_start = "collocation";
    direct.optimality.runner_up = bang.objective;
    direct.optimality.runner_up_gap = direct.objective - bang.objective;
    direct.solve_time_s += bang.solve_time_s;
    direct.iterations += bang.iterations;
    return direct;
  }
  const std::string tried =
      usable_direct(direct)
          ? fmt("collocation reached %.9g", direct.objective_simulated) + unit + " (simulated)"
          : "collocation found no usable command (" + std::string(ocp::to_string(direct.status)) +
                (std::isfinite(direct.deflection_excess)
                     ? fmt(", deflection excess %.3g rad", direct.deflection_excess)
                     : std::string()) +
                ")";
  bang.message = (bang.message.empty() ? "" : bang.message + "; ") + "auto: " + tried;
  bang.optimality.collocation_value = direct.objective_simulated;
  bang.optimality.collocation_excess = direct.deflection_excess;
  bang.solve_time_s += direct.solve_time_s;
  return bang;
}

}  // namespace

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

ocp::Solution solve(const ocp::Problem& problem, const ocp::RunControl& control) {
  ocp::RunControl run = control;
  run.deadline = ocp::solve_deadline(problem, control.deadline);
  std::string why;
  const auto method = resolve_method(problem, why);
  if (!method) {
    ocp::Solution sol;
    sol.method = std::string(ocp::to_string(problem.solver.method));
    sol.final_time = problem.final_time;
    sol.message = why;
    return sol;
  }
  if (*method == ocp::SolverMethod::pmp) {
    ocp::Problem bounded = problem;
    bounded.simulation.deadline = run.deadline;
    ocp::Solution sol = pmp::solve_pmp(bounded);
    if (sol.status == ocp::Status::optimal) {
      ocp::Optimality& o = sol.optimality;
      o.verdict = ocp::Verdict::pmp_consistent;
      o.checked_share = 1.0;
      o.sign_gain = 0.0;
      o.starts = 1;
      o.winning_start = "pmp";
      o.note =
          "the maximum principle is sufficient here (linear joint, linear objective, box "
          "bounds): the switch times are the sign changes of the exact switching function";
    }
    return sol;
  }
  if (*method == ocp::SolverMethod::collocation) return by_collocation(problem, run);
  sto::StoOptions o;
  o.algorithm = *method == ocp::SolverMethod::nelder_mead ? sto::Algorithm::nelder_mead
                                                          : sto::Algorithm::slsqp;
  o.switches = problem.solver.switches;
  o.first_level = problem.solver.first_level;
  o.run = run;
  if (problem.solver.method == ocp::SolverMethod::automatic) return automatic_one_input(problem, o);
  return sto::solve_switching_time(problem, o);
}

}  // namespace vsaopt::solve
