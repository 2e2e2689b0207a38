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
  return "";
}

namespace {

/// The margin that keeps a deflection row's points inside its limit by 1.5 times the overshoot
/// of the motion between them, seen in the simulated command of an NLP built with `margin`: the
/// overshoot is the simulated `excess` plus that margin. Where that is negative the limit is not
/// active and needs none (−∞: no limit).
double backed_off(double margin, double excess) {
  return std::isfinite(excess) ? std::max(0.0, 1.5 * (excess + margin)) : 0.0;
}

/// Rounds of back-off after the refinement: where the simulated command still exceeds a joint's
/// deflection limit between points, the NLP is solved again from its last solution and mesh with
/// the margins backed off once more. Within the refinement every new mesh gets them anyway
/// (theory.md §13); one or two rounds after it suffice.
constexpr int kBackOffs = 4;

/// The margins an NLP was built with: its deflection rows' and its joints' state bounds'.
struct Margins {
  std::vector<double> rows;
  std::vector<StateBoundMargin> bounds;
};

/// `nlp`'s margins, where `arm`'s state-bound margins have not changed since nlp was built
/// (nlp keeps its rows' margins itself, not its bounds').
Margins margins_of(const HermiteSimpson& nlp, const ArmTranscription& arm) {
  Margins m;
  for (const DeflectionRow& row : nlp.deflection_rows()) m.rows.push_back(row.margin);
  m.bounds = arm.state_bound_margins();
  return m;
}

/// Backs the margins of `arm` off for the next NLP from `check`, a simulation of the command of
/// an NLP built with the margins `used`: each deflection row by its joint's excess, each joint's
/// range and motor velocity bounds by theirs.
void back_off(const Margins& used, ArmTranscription& arm, const ocp::ArmSolution& check) {
  std::vector<double> margins;
  const std::vector<DeflectionRow>& rows = arm.deflection_rows();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    // At most half the limit (at the preset stiffness): a margin that grew past it because the
    // overshoot did not shrink would leave the NLP no room.
    const double cap = 0.5 * rows[r].limit.at(rows[r].stiffness);
    const auto joint = static_cast<std::size_t>(arm.deflection_row_joints()[r]);
    margins.push_back(
        std::min(cap, backed_off(used.rows.at(r), check.deflection_excess.at(joint))));
  }
  arm.set_deflection_margins(margins);
  std::vector<StateBoundMargin> bounds = used.bounds;
  for (int i = 0; i < arm.arm().dof(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const model::JointParams& joint = arm.arm().joint(i).params();
    StateBoundMargin& m = bounds.at(k);
    // At most a quarter of the range and half the velocity limit, for the same reason.
    if (const auto& r = joint.link.range)
      m.range = std::min(0.25 * (r->max - r->min), backed_off(m.range, check.range_excess.at(k)));
    if (const auto& v = joint.motor.velocity_limit)
      m.motor_velocity =
          std::min(0.5 * *v, backed_off(m.motor_velocity, check.motor_velocity_excess.at(k)));
  }
  arm.set_state_bound_margins(bounds);
}

/// Whether the arm has a bound that the motion between collocation points can exceed.
bool has_limits(const ArmTranscription& arm) {
  if (!arm.deflection_rows().empty()) return true;
  for (int i = 0; i < arm.arm().dof(); ++i)
    if (arm.arm().joint(i).has_state_bounds()) return true;
  return false;
}

/// The joints whose points the NLP kept inside their limits, and by how much.
std::string margins_note(const Margins& used, const ArmTranscription& arm,
                         const ocp::ArmProblem& problem) {
  std::string note;
  auto name = [&](int i) { return problem.arm.chain.bodies[static_cast<std::size_t>(i)].joint; };
  auto add = [&note](const std::string& what) { note += (note.empty() ? "" : ", ") + what; };
  for (std::size_t r = 0; r < used.rows.size(); ++r)
    if (used.rows[r] > 0.0)
      add(name(arm.deflection_row_joints()[r]) + "'s phi" +
          with_number(" by %.3g %s", used.rows[r], "rad"));
  for (int i = 0; i < arm.arm().dof(); ++i) {
    const StateBoundMargin& m = used.bounds[static_cast<std::size_t>(i)];
    if (m.range > 0.0) add(name(i) + "'s q" + with_number(" by %.3g %s", m.range, "rad"));
    if (m.motor_velocity > 0.0)
      add(name(i) + "'s theta_dot" + with_number(" by %.3g %s", m.motor_velocity, "rad/s"));
  }
  return note.empty() ? note
                      : "; the points kept inside the limits (" + note +
                            ") so that the motion between them keeps them";
}

/// What of the limits the simulated command of `sol` still exceeds beyond the tolerances of
/// an answer (ArmSolution::limit_violation with kDirectDeflectionTolerance): "" if nothing.
std::string still_outside(const ocp::ArmSolution& sol, const chain::ArmModel& arm) {
  std::string note;
  if (sol.largest_deflection_excess() > ocp::kDirectDeflectionTolerance)
    note += with_number("; the simulated command still exceeds a deflection limit by %.3g %s",
                        sol.largest_deflection_excess(), "rad");
  if (const double e = sol.largest_range_excess(); e > ocp::kRangeTolerance)
    note += with_number("; the simulated command still leaves a joint range by %.3g %s", e, "rad");
  for (std::size_t i = 0; i < sol.motor_velocity_excess.size(); ++i)
    if (const auto& v = arm.joint(static_cast<int>(i)).params().motor.velocity_limit;
        v && sol.motor_velocity_excess[i] > ocp::kMotorVelocityTolerance * *v) {
      note += with_number("; the simulated command still exceeds a motor velocity limit by %.3g %s",
                          sol.motor_velocity_excess[i], "rad/s");
      break;
    }
  return note.empty() ? note : note + " after the back-off";
}

/// Whether some margin in `used` (an answer's own) is worth relaxing: at least 1e-4 of its
/// bound's scale (the deflection limit at the preset stiffness, the range's width, the velocity
/// limit) — the speed at stake is of that order (seen: a velocity margin of 3.5e-4 of the limit
/// cost 1.1e-4 of the speed); below it a re-solve does not pay — and the margin `arm` now holds
/// (backed off from the answer's command) half of it or less: the limit keeps a wider berth than
/// the motion needs.
bool margins_shrink(const Margins& used, const ArmTranscription& arm) {
  auto relaxes = [](double before, double after, double scale) {
    return before >= 1e-4 * scale && after <= 0.5 * before;
  };
  const std::vector<DeflectionRow>& rows = arm.deflection_rows();
  for (std::size_t r = 0; r < rows.size() && r < used.rows.size(); ++r)
    if (relaxes(used.rows[r], rows[r].margin, rows[r].limit.at(rows[r].stiffness))) return true;
  for (std::size_t i = 0; i < used.bounds.size(); ++i) {
    const model::JointParams& joint = arm.arm().joint(static_cast<int>(i)).params();
    const StateBoundMargin& now = arm.state_bound_margins()[i];
    if (const auto& r = joint.link.range;
        r && relaxes(used.bounds[i].range, now.range, r->max - r->min))
      return true;
    if (const auto& v = joint.motor.velocity_limit;
        v && relaxes(used.bounds[i].motor_velocity, now.motor_velocity, *v))
      return true;
  }
  return false;
}

/// One run of the refinement loop on `transcription` (its margins as they stand, updated before
/// every refinement from the simulated command), until `deadline`, from `guess` on `mesh`
/// (replaced by the mesh it ended on): the answer as solve_arm_collocation describes it. The
/// margins of the answer's NLP go to `used`; the transcription's are then backed off from its
/// simulated command, for a next round.
ocp::ArmSolution solve_once(const ocp::ArmProblem& problem, const CollocationOptions& options,
                            const sim::Deadline& deadline,
                            const std::shared_ptr<ArmTranscription>& transcription,
                            const sim::Trajectory* guess, Mesh& mesh, Margins& used) {
  ocp::ArmSolution sol;
  sol.method = "collocation";
  sol.final_time = problem.final_time;
  try {
    const chain::ArmModel& arm = transcription->arm();
    const std::vector<model::Range>& bounds = transcription->input_bounds();
    // What the NLP's command does, by the accurate integrator.
    auto simulate = [&](const HermiteSimpson& nlp, const Vector& z, const sim::Deadline& until) {
      ocp::ArmProblem at_final_time = problem;
      at_final_time.final_time = nlp.final_time(z);
      at_final_time.simulation.deadline = until;
      ++sol.evaluations;
      return ocp::evaluate_arm(at_final_time, arm, command_of(nlp.trajectory(z), bounds));
    };
    CollocationOptions reporting = options;  // progress in the objective's unit
    if (options.run.progress)
      reporting.run.progress = [&options, &problem](const ocp::Progress& p) {
        ocp::Progress q = p;
        q.unit = ocp::arm_objective_unit(problem.objective);
        options.run.progress(q);
      };
    RefiningStart start{guess, &mesh, {}};
    // Each NLP is built with the transcription's margins of the moment. The loop can return the
    // NLP refined last rather than a newer one (a refined re-solve failed), so that NLP's
    // margins are kept beside its address.
    const HermiteSimpson* refined = nullptr;
    Margins refined_margins;
    if (options.resimulate && has_limits(*transcription))
      start.before_refining = [&](const HermiteSimpson& nlp, const Vector& z) {
        const ocp::ArmSolution check = simulate(nlp, z, deadline);
        refined = &nlp;
        refined_margins = margins_of(nlp, *transcription);
        if (check.status == ocp::Status::converged)
          back_off(refined_margins, *transcription, check);
      };
    const RefinedSolve run = solve_refining(transcription, reporting, deadline, start);
    const HermiteSimpson& nlp = *run.nlp;
    used = &nlp == refined ? refined_margins : margins_of(nlp, *transcription);
    mesh = nlp.mesh();
    const NlpResult& result = run.result;
    sol.iterations = run.iterations;
    sol.status = run.timed_out ? ocp::Status::time_limit : result.status;
    if (result.point.z.size() != nlp.variable_count()) {
      sol.message =
          result.message.empty() ? "collocation: the NLP solver returned no point" : result.message;
      return sol;
    }
    const Vector& z = result.point.z;
    sol.final_time = nlp.final_time(z);
    sol.objective = nlp.final_objective(z);
    sol.trajectory = nlp.trajectory(z);
    sol.command = bang_bang_reading(sol.trajectory, arm, bounds);
    const char* unit = ocp::arm_objective_unit(problem.objective);
    std::string message = run.describe() + margins_note(used, *transcription, problem);
    if (options.resimulate) {
      const ocp::ArmSolution check =
          simulate(nlp, z, run.timed_out ? ocp::report_deadline(deadline) : deadline);
      if (check.status == ocp::Status::converged) {
        sol.objective_simulated = check.objective;
        sol.max_abs_deflection = check.max_abs_deflection;
        sol.deflection_excess = check.deflection_excess;
        sol.range_excess = check.range_excess;
        sol.motor_velocity_excess = check.motor_velocity_excess;
        sol.tip_position = check.tip_position;
        sol.tip_velocity = check.tip_velocity;
        message += with_number("; the command simulated: %.8g %s", check.objective, unit);
        if (!check.message.empty()) message += "; " + check.message;
        back_off(used, *transcription, check);  // the next round's margins, should there be one
      } else {
        message += "; simulating the command failed: " + check.message;
        // Neither its value nor its limits between the points are checked: not an answer that
        // met its tolerances. The check's own status says why (its deadline, or the simulator).
        if (sol.status == ocp::Status::converged) sol.status = check.status;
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
      message +=
          "; stopped at the time limit after " + std::to_string(run.iterations) + " NLP iterations";
    }
    sol.message = message;
  } catch (const std::exception& e) {
    sol.status = ocp::Status::failed;
    sol.message = std::string("collocation: ") + e.what();
  }
  return sol;
}

}  // namespace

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
    const sim::Deadline deadline = problem.simulation.deadline.earlier(options.run.deadline);
    int evaluations = 0;
    ocp::ArmSolution constant;
    if (!guess) {
      ocp::ArmProblem guessing = problem;
      guessing.simulation.deadline = deadline;
      constant = best_constant_command(guessing, transcription->arm(), problem.final_time);
      evaluations = 1 << transcription->arm().dof();
      if (constant.status == ocp::Status::converged) guess = &constant.trajectory;
    }
    Mesh mesh = uniform_mesh(options.intervals);
    Margins used;
    sol = solve_once(problem, options, deadline, transcription, guess, mesh, used);
    int iterations = sol.iterations;
    evaluations += sol.evaluations;
    const chain::ArmModel& arm = transcription->arm();
    auto outside = [&arm](const ocp::ArmSolution& s) {
      return s.limit_violation(arm, ocp::kDeflectionTolerance);
    };
    for (int round = 0;
         round < kBackOffs && options.resimulate && std::isfinite(sol.objective_simulated) &&
         outside(sol) > 1.0 && !deadline.passed();
         ++round) {
      const sim::Trajectory last = sol.trajectory;  // on `mesh`; the margins are backed off
      ocp::ArmSolution next =
          solve_once(problem, options, deadline, transcription, &last, mesh, used);
      iterations += next.iterations;
      evaluations += next.evaluations;
      // A round whose first NLP failed or ran out of time returns an unfinished point: it
      // replaces the answer only if it keeps the limits better. Otherwise the answer stands.
      if (!std::isfinite(next.objective_simulated) ||
          !(ocp::answered(next.status) || outside(next) < outside(sol)))
        break;
      sol = std::move(next);
    }
    // Relaxing: the margins follow the overshoot down only as the mesh is refined, so the last
    // NLP's can be those of a coarser mesh, far wider than its own motion needs (seen: a PD
    // motor's velocity limit kept 0.016 rad/s inside, 2 % of the speed lost). Where the answer
    // keeps its limits and a margin of at least 1e-4 of its bound would shrink to half or less,
    // one more solve with them; kept if it still keeps the limits and is faster.
    if (options.resimulate && std::isfinite(sol.objective_simulated) && outside(sol) <= 1.0 &&
        margins_shrink(used, *transcription) && !deadline.passed()) {
      const sim::Trajectory last = sol.trajectory;
      Mesh on = mesh;
      Margins relaxed;
      ocp::ArmSolution next =
          solve_once(problem, options, deadline, transcription, &last, on, relaxed);
      iterations += next.iterations;
      evaluations += next.evaluations;
      if (std::isfinite(next.objective_simulated) && outside(next) <= 1.0 &&
          (ocp::answered(next.status) || !ocp::answered(sol.status)) &&
          next.objective_simulated > sol.objective_simulated)
        sol = std::move(next);
    }
    if (std::isfinite(sol.objective_simulated))
      if (const std::string note = still_outside(sol, arm); !note.empty()) {
        sol.message += note;
        // Not an answer that keeps the problem's limits (its command is still a start for
        // others); an unfinished one (time_limit, max_iterations) says so by its status already.
        if (ocp::answered(sol.status)) sol.status = ocp::Status::infeasible;
      }
    sol.iterations = iterations;
    sol.evaluations = evaluations;
  } catch (const std::exception& e) {
    sol.status = ocp::Status::failed;
    sol.message = std::string("collocation: ") + e.what();
  }
  sol.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return sol;
}

}  // namespace vsaopt::collocation
