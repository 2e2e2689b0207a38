#include "vsaopt/collocation/arm_collocation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "vsaopt/collocation/arm_transcription.hpp"
#include "vsaopt/collocation/refinement_loop.hpp"
#include "vsaopt/ocp/run_control.hpp"

namespace vsaopt::collocation {
namespace {

/// The simulated command may fall short of the NLP's value by this much (relative) before the
/// answer counts as unresolved: the mesh ran out (refinements, max_intervals) before the
/// motion between its points was what the NLP assumed.
constexpr double kResolved = 1e-4;

/// Each joint's motor command read as bang-bang: its mid-range crossings and first level.
ocp::ArmCommand bang_bang_reading(const sim::Trajectory& tr, const chain::ArmModel& arm,
                                  const std::vector<model::Range>& bounds) {
  ocp::ArmCommand command;
  for (int i = 0; i < arm.dof(); ++i) {
    const int column = arm.input_offset(i);
    const model::Range& r = bounds[static_cast<std::size_t>(column)];
    command.switch_times.push_back(command_switches(tr, column, r));
    // The first interval's midpoint: the command at t = 0 itself has almost no influence.
    command.first.push_back(tr.u(1, column) >= 0.5 * (r.min + r.max) ? sim::Level::upper
                                                                     : sim::Level::lower);
  }
  return command;
}

/// The first guess: of the 2^dof commands that hold every motor command at one of its bounds
/// (no switches), the simulation of the best. The rest start would not do: at rest the tip
/// speed's norm has no gradient, and a deflection-limited arm's rest point is a stationary
/// point of the NLP it cannot leave (seen on random arms: status converged at 0 m/s).
ocp::ArmSolution best_constant_command(const ocp::ArmProblem& problem, const chain::ArmModel& arm,
                                       double t_f) {
  ocp::ArmSolution best;
  const int dof = arm.dof();
  for (int levels = 0; levels < (1 << dof); ++levels) {
    ocp::ArmCommand command;
    for (int i = 0; i < dof; ++i) {
      command.switch_times.emplace_back();
      command.first.push_back((levels >> i) & 1 ? sim::Level::lower : sim::Level::upper);
    }
    ocp::ArmSolution run =
        ocp::evaluate_arm(problem, arm, ocp::arm_bang_bang(problem, arm, command, t_f));
    if (run.status == ocp::Status::converged &&
        (best.status != ocp::Status::converged || run.objective > best.objective))
      best = std::move(run);
  }
  return best;
}

std::string with_number(const char* format, double v, const char* unit) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, v, unit);
  return buf;
}

}  // namespace

CollocationOptions arm_collocation_defaults() {
  CollocationOptions o;
  o.error_tolerance = 1e-5;
  o.refinements = 5;
  // Halves, not quarters: on the two-link example quarters grew the mesh 100 → 400 → 1207
  // intervals (~2 s per IPOPT iteration there) and ended at 13.9 m/s within 120 s; halves
  // reached 383 intervals and 17.0 m/s.
  o.refine_pieces = 2;
  o.max_intervals = 1000;
  return o;
}

std::string arm_collocation_unsupported_reason(const ocp::ArmProblem& problem) {
  if (problem.final_time_range && problem.final_time_range->min <= 0.0)
    return "collocation needs a positive lower end of horizon.final_time";
  const chain::ArmModel arm = problem.model();
  for (int i = 0; i < arm.dof(); ++i)
    if (arm.joint(i).has_state_bounds())
      return "joint '" + problem.arm.chain.bodies[static_cast<std::size_t>(i)].joint +
             "': joint ranges and motor velocity limits are not yet constraints of the arm's "
             "collocation (issue 16)";
  return "";
}

ocp::ArmSolution solve_arm_collocation(const ocp::ArmProblem& problem,
                                       const CollocationOptions& options,
                                       const sim::Trajectory* guess) {
  const auto started = std::chrono::steady_clock::now();
  ocp::ArmSolution sol;
  sol.method = "collocation";
  sol.final_time = problem.final_time;
  try {
    if (std::string why = arm_collocation_unsupported_reason(problem); !why.empty()) {
      sol.message = std::move(why);
      return sol;  // status failed
    }
    const auto transcription = std::make_shared<ArmTranscription>(problem);
    const chain::ArmModel& arm = transcription->arm();
    const std::vector<model::Range>& bounds = transcription->input_bounds();
    const sim::Deadline deadline = problem.simulation.deadline.earlier(options.run.deadline);
    ocp::ArmSolution constant;
    if (!guess) {
      ocp::ArmProblem guessing = problem;
      guessing.simulation.deadline = deadline;
      constant = best_constant_command(guessing, arm, problem.final_time);
      sol.evaluations = 1 << arm.dof();
      if (constant.status == ocp::Status::converged) guess = &constant.trajectory;
    }
    CollocationOptions reporting = options;  // progress in the objective's unit
    if (options.run.progress)
      reporting.run.progress = [&options, &problem](const ocp::Progress& p) {
        ocp::Progress q = p;
        q.unit = ocp::arm_objective_unit(problem.objective);
        options.run.progress(q);
      };
    const RefinedSolve run = solve_refining(transcription, reporting, deadline, guess);
    const HermiteSimpson& nlp = *run.nlp;
    const NlpResult& result = run.result;
    sol.iterations = run.iterations;
    sol.status = run.timed_out ? ocp::Status::time_limit : result.status;
    if (result.point.z.size() != nlp.variable_count()) {
      sol.message =
          result.message.empty() ? "collocation: the NLP solver returned no point" : result.message;
    } else {
      const Vector& z = result.point.z;
      sol.final_time = nlp.final_time(z);
      sol.objective = nlp.final_objective(z);
      sol.trajectory = nlp.trajectory(z);
      sol.command = bang_bang_reading(sol.trajectory, arm, bounds);
      const char* unit = ocp::arm_objective_unit(problem.objective);
      std::string message = run.describe();
      if (options.resimulate) {
        ocp::ArmProblem at_final_time = problem;
        at_final_time.final_time = sol.final_time;
        at_final_time.simulation.deadline =
            run.timed_out ? ocp::report_deadline(deadline) : deadline;
        const ocp::ArmSolution check =
            ocp::evaluate_arm(at_final_time, arm, command_of(sol.trajectory, bounds));
        sol.evaluations += 1;
        if (check.status == ocp::Status::converged) {
          sol.objective_simulated = check.objective;
          sol.max_abs_deflection = check.max_abs_deflection;
          sol.deflection_excess = check.deflection_excess;
          sol.tip_position = check.tip_position;
          sol.tip_velocity = check.tip_velocity;
          message += with_number("; the command simulated: %.8g %s", check.objective, unit);
          if (!check.message.empty()) message += "; " + check.message;
        } else {
          message += "; simulating the command failed: " + check.message;
        }
      }
      if (std::isfinite(sol.objective_simulated) && !run.timed_out &&
          sol.objective - sol.objective_simulated > kResolved * std::abs(sol.objective) + 1e-12) {
        // The NLP's value is not what its command does: report what the command does.
        message += with_number("; the mesh did not resolve the motion: the NLP's %.8g %s",
                               sol.objective, unit) +
                   " is not reached, the simulated value is the answer";
        sol.objective = sol.objective_simulated;
        if (sol.status == ocp::Status::converged) sol.status = ocp::Status::max_iterations;
      }
      if (run.timed_out) {
        // The iterate need not satisfy its defects: the simulated command is what it is worth.
        if (std::isfinite(sol.objective_simulated)) sol.objective = sol.objective_simulated;
        message += "; stopped at the time limit after " + std::to_string(run.iterations) +
                   " NLP iterations";
      }
      sol.message = message;
    }
  } catch (const std::exception& e) {
    sol.status = ocp::Status::failed;
    sol.message = std::string("collocation: ") + e.what();
  }
  sol.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return sol;
}

}  // namespace vsaopt::collocation
