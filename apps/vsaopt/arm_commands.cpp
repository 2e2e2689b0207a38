#include "arm_commands.hpp"

#include <iostream>
#include <optional>

#include "progress_line.hpp"
#include "vsaopt/io/arm_command.hpp"
#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/io/arm_outputs.hpp"
#include "vsaopt/io/atomic_files.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/solve/arm_solve.hpp"
#include "vsaopt/solve/simulate_command.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::cli {
namespace {

constexpr int kExitFailed = 1;

/// The arm in `set.text`, read from `file` (its URDF relative to the file's folder); messages
/// name the file, and the settings applied to the text if any.
ocp::ArmProblem parse_arm(const sweep::SetText& set, const std::string& file) {
  const std::string source = io::source_name(file);
  ocp::ArmProblem p =
      io::parse_arm_problem(set.text, set.labelled(source), io::problem_folder(file));
  p.source = source;
  return p;
}

ocp::ArmProblem parse_arm(const std::string& text, const std::string& file) {
  return parse_arm(sweep::SetText{text, {}}, file);
}

/// The answer as summary.json and trajectory.csv in `out_dir` (if given, atomically) and on
/// stdout: the report, or the JSON with `json`. The exit status: 1 for a failed answer.
int emit(const ocp::ArmProblem& problem, const chain::ArmModel& arm, const ocp::ArmSolution& sol,
         bool json, const std::string& out_dir) {
  const std::string summary = io::arm_summary_json(problem, sol);
  if (!out_dir.empty())
    io::write_files_atomically(
        out_dir,
        {{"summary.json", summary}, {"trajectory.csv", io::arm_trajectory_csv(problem, arm, sol)}});
  if (json) {
    std::cout << summary;
  } else {
    std::cout << io::arm_solution_report(problem, sol);
    if (!out_dir.empty())
      std::cout << "  wrote          " << out_dir << "/summary.json, trajectory.csv\n";
  }
  return sol.status == ocp::Status::failed ? kExitFailed : 0;
}

}  // namespace

int run_check_arm(const std::string& text, const std::string& file) {
  std::cout << io::arm_problem_report(parse_arm(text, file));
  return 0;
}

int run_simulate_arm(const std::string& text, const std::string& file,
                     const std::string& switch_times, const std::string& first_level,
                     const std::string& command_file, bool json, const std::string& out_dir,
                     const std::string& max_time) {
  ocp::ArmProblem problem = parse_arm(text, file);
  if (!max_time.empty())
    problem.simulation.deadline = sim::Deadline::after(parse_max_time(max_time));
  if (!command_file.empty() && !(switch_times.empty() && first_level.empty()))
    throw io::InputError("--command", 0, "",
                         "takes the whole command: not with --switch-times or --first-level");
  const ocp::ArmCommand command =
      command_file.empty() ? io::arm_command_from_text(problem, switch_times, first_level)
                           : io::arm_command_from_file(problem, command_file);
  if (!out_dir.empty()) io::check_output_folder(out_dir);
  return emit(problem, problem.model(), solve::simulate_arm_command(problem, command), json,
              out_dir);
}

int run_solve_arm(const std::string& text, const std::string& file,
                  const std::vector<std::pair<std::string, std::string>>& settings, bool json,
                  const std::string& out_dir, const std::string& max_time) {
  // Bad input first (the file, a misspelt method: exit 2), then what arms cannot do yet (3).
  ocp::ArmProblem problem = parse_arm(text, file);  // the file itself must be valid
  // --set KEY=VALUE through the loader, as for a joint (sweep::with_settings): every value is
  // checked by the file's own rules.
  std::vector<std::pair<std::string, std::string>> keys;
  std::optional<ocp::SolverMethod> method;
  for (const auto& [key, value] : settings) {
    if (key != "solver.method") {
      keys.emplace_back(key, value);
      continue;
    }
    method = solve::arm_method_named(value, "--method");
  }
  if (!keys.empty()) {
    const sweep::SetText set = sweep::with_settings_text(text, io::source_name(file), keys);
    problem = parse_arm(set, file);
  }
  if (method) problem.solver.method = *method;
  if (!out_dir.empty()) io::check_output_folder(out_dir);
  solve::require_arm_method(problem);
  const double budget = max_time.empty() ? problem.solver.max_time : parse_max_time(max_time);
  problem.solver.max_time = budget;  // --max-time replaces the file's
  ocp::RunControl run;
  const std::string shooting = problem.solver.shooting_intervals > 0
                                   ? "direct shooting on " +
                                         std::to_string(problem.solver.shooting_intervals) +
                                         " intervals, then "
                                   : std::string();
  const std::string counts = problem.solver.switches.empty()
                                 ? "one switch per joint and more while the best grows"
                                 : "the file's switch counts";
  std::string plan;
  switch (problem.solver.method) {
    case ocp::SolverMethod::collocation:
      plan = "collocation (Hermite-Simpson, refined by the local error)";
      break;
    case ocp::SolverMethod::switching_time:
      plan = "switching-time optimization (" + shooting + counts + ")";
      break;
    default:
      plan = "auto: collocation, then switching-time optimization from its reading (" + shooting +
             counts + ")";
  }
  std::cerr << "vsaopt solve: arm " << plan << ", budget " << budget << " s ...\n";
  ProgressLine line("vsaopt solve");
  run.progress = line.callback();
  const ocp::ArmSolution sol = solve::solve_arm(problem, run);
  return emit(problem, problem.model(), sol, json, out_dir);
}

}  // namespace vsaopt::cli
