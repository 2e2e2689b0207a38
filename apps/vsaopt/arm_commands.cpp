#include "arm_commands.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "progress_line.hpp"
#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/io/arm_outputs.hpp"
#include "vsaopt/io/atomic_files.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/outputs.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/io/units.hpp"
#include "vsaopt/solve/arm_solve.hpp"
#include "vsaopt/sto/arm_switching_time.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::cli {
namespace {

constexpr int kExitFailed = 1;

/// The arm in `set.text`, read from `file` (its URDF relative to the file's folder); messages
/// name the file, and the settings applied to the text if any.
ocp::ArmProblem parse_arm(const sweep::SetText& set, const std::string& file) {
  const std::string folder =
      file == "-" ? std::string(".") : std::filesystem::path(file).parent_path().string();
  const std::string source = io::source_name(file);
  ocp::ArmProblem p =
      io::parse_arm_problem(set.text, set.labelled(source), folder.empty() ? "." : folder);
  p.source = source;
  return p;
}

ocp::ArmProblem parse_arm(const std::string& text, const std::string& file) {
  return parse_arm(sweep::SetText{text, {}}, file);
}

/// "NAME=VALUE;NAME=VALUE" into a map, every NAME a joint of the arm.
std::map<std::string, std::string> per_joint(const std::string& text, const char* flag,
                                             const chain::RigidChain& chain) {
  std::map<std::string, std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ';')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string name = item.substr(0, eq);
    const std::vector<std::string> names = chain.joint_names();
    if (eq == std::string::npos || std::find(names.begin(), names.end(), name) == names.end())
      throw io::InputError(
          flag, 0, "",
          "expected NAME=VALUE;NAME=VALUE with NAME a joint of the arm, got " + io::quoted(item));
    out[name] = item.substr(eq + 1);
  }
  return out;
}

/// Where part of a command came from, for its messages: the flag or file, and the entry in it.
struct Origin {
  std::string source, key;
};

/// A time in a message, to the digits that tell it from a neighbouring one [s].
std::string seconds(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g s", t);
  return buf;
}

/// Joint `joint`'s part of a command: switch times that increase inside (0, t_f) and the first
/// level "upper" or "lower" (empty: upper), each checked against where it came from.
void add_joint_command(ocp::ArmCommand& c, const ocp::ArmProblem& p, const std::string& joint,
                       const std::vector<double>& tau, const std::string& level,
                       const Origin& times, const Origin& first) {
  for (std::size_t k = 0; k < tau.size(); ++k)
    if (!(tau[k] > 0.0 && tau[k] < p.final_time) || (k > 0 && !(tau[k] > tau[k - 1])))
      throw io::InputError(
          times.source, 0, times.key.empty() ? "" : times.key + "[" + std::to_string(k) + "]",
          "joint " + io::quoted(joint) + ": expected increasing times inside (0, t_f = " +
              seconds(p.final_time) + "), got " + seconds(tau[k]));
  if (!level.empty() && level != "upper" && level != "lower")
    throw io::InputError(
        first.source, 0, first.key,
        "joint " + io::quoted(joint) + ": expected upper or lower, got " + io::quoted(level));
  c.switch_times.push_back(tau);
  c.first.push_back(level == "lower" ? sim::Level::lower : sim::Level::upper);
}

ocp::ArmCommand command_of(const ocp::ArmProblem& p, const std::string& switch_times,
                           const std::string& first_level) {
  const chain::RigidChain& chain = p.arm.chain;
  const auto times = per_joint(switch_times, "--switch-times", chain);
  const bool one_level = first_level.empty() || first_level == "upper" || first_level == "lower";
  const auto levels = one_level ? std::map<std::string, std::string>{}
                                : per_joint(first_level, "--first-level", chain);
  ocp::ArmCommand c;
  for (const chain::Body& b : chain.bodies) {
    std::vector<double> tau;
    if (const auto it = times.find(b.joint); it != times.end()) {
      std::stringstream in(it->second);
      std::string item;
      while (std::getline(in, item, ',')) {
        const auto t = io::parse_quantity(item, io::Dimension::time);
        if (!t)
          throw io::InputError("--switch-times", 0, "",
                               "joint '" + b.joint + "': expected a time, got " + io::quoted(item));
        tau.push_back(*t);
      }
    }
    std::string level = one_level ? first_level : "";
    if (const auto it = levels.find(b.joint); it != levels.end()) level = it->second;
    add_joint_command(c, p, b.joint, tau, level, {"--switch-times", ""}, {"--first-level", ""});
  }
  return c;
}

/// The bang-bang command in a summary.json of an earlier solve or simulate of this arm (or a
/// file of the same form): `joints`, each with `name` and its `switch_times` [s] and
/// `first_level` (either may be left out: no switches, upper). A joint the file leaves out does
/// not switch and starts on its upper level, as with the flags. Refused: a failed answer (no
/// command), a sampled (collocation) command, whose switch times are only a reading, and a
/// command for another horizon.
ocp::ArmCommand command_from_file(const ocp::ArmProblem& p, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw io::InputError(path, 0, "", "cannot read the command file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // not JSON, or a number beyond a double
    throw io::InputError(path, 0, "",
                         "expected JSON (a summary.json), got: " + std::string(e.what()));
  }
  if (!j.is_object() || !j.contains("joints") || !j["joints"].is_array() || j["joints"].empty())
    throw io::InputError(path, 0, "joints",
                         "expected a list of joints with switch_times and first_level (the "
                         "summary.json of an arm)");
  if (j.contains("status") && j["status"] == "failed")
    throw io::InputError(path, 0, "status", "a failed answer holds no command");
  if (j.contains("command") && j["command"] == "sampled")
    throw io::InputError(path, 0, "command",
                         "a collocation answer's command is sampled (trajectory.csv's u "
                         "columns) and its switch_times only a reading; pass them with "
                         "--switch-times to simulate that reading");
  if (j.contains("final_time")) {
    if (!j["final_time"].is_number())
      throw io::InputError(path, 0, "final_time", "expected the command's horizon in s");
    const double t_f = j["final_time"].get<double>();
    if (std::abs(t_f - p.final_time) > 1e-12 * std::max(1.0, p.final_time))
      throw io::InputError(path, 0, "final_time",
                           "the command is for t_f = " + seconds(t_f) + ", the problem's is " +
                               seconds(p.final_time));
  }
  const std::vector<std::string> names = p.arm.chain.joint_names();
  struct Given {
    std::vector<double> tau;
    std::string level, key;
  };
  std::map<std::string, Given> given;
  for (std::size_t k = 0; k < j["joints"].size(); ++k) {
    const nlohmann::json& joint = j["joints"][k];
    const std::string key = "joints[" + std::to_string(k) + "]";
    if (!joint.is_object() || !joint.contains("name") || !joint["name"].is_string())
      throw io::InputError(path, 0, key + ".name", "expected the joint's name");
    const std::string name = joint["name"].get<std::string>();
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw io::InputError(path, 0, key + ".name", io::quoted(name) + " is not a joint of the arm");
    if (given.count(name))
      throw io::InputError(path, 0, key + ".name", "joint '" + name + "' is listed twice");
    if (!joint.contains("switch_times") && !joint.contains("first_level"))
      throw io::InputError(path, 0, key,
                           "joint '" + name + "' holds no command (switch_times, first_level)");
    std::vector<double> tau;
    if (joint.contains("switch_times")) {
      const nlohmann::json& times = joint["switch_times"];
      if (!times.is_array() ||
          !std::all_of(times.begin(), times.end(), [](const auto& t) { return t.is_number(); }))
        throw io::InputError(path, 0, key + ".switch_times", "expected a list of times in s");
      for (const auto& t : times) tau.push_back(t.get<double>());
    }
    std::string level;
    if (joint.contains("first_level")) {
      if (!joint["first_level"].is_string())
        throw io::InputError(path, 0, key + ".first_level", "expected upper or lower");
      level = joint["first_level"].get<std::string>();
    }
    given[name] = {tau, level, key};
  }
  ocp::ArmCommand c;
  for (const std::string& name : names) {
    const Given& g = given[name];  // a joint left out: no switches, upper first
    add_joint_command(c, p, name, g.tau, g.level,
                      {path, g.key.empty() ? "" : g.key + ".switch_times"},
                      {path, g.key.empty() ? "" : g.key + ".first_level"});
  }
  return c;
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
  const ocp::ArmCommand command = command_file.empty()
                                      ? command_of(problem, switch_times, first_level)
                                      : command_from_file(problem, command_file);
  if (!out_dir.empty()) io::check_output_folder(out_dir);
  const chain::ArmModel arm = problem.model();
  const auto start = std::chrono::steady_clock::now();
  ocp::ArmSolution sol = ocp::evaluate_arm(
      problem, arm, ocp::arm_bang_bang(problem, arm, command, problem.final_time));
  sol.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  sol.command = command;
  return emit(problem, arm, sol, json, out_dir);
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
    method = ocp::solver_method_from_string(value);
    if (!method)
      throw io::InputError(
          "--method", 0, "",
          "expected auto, pmp, switching_time, nelder_mead or collocation, got '" + value + "'");
  }
  if (!keys.empty()) {
    const sweep::SetText set = sweep::with_settings_text(text, io::source_name(file), keys);
    problem = parse_arm(set, file);
  }
  if (method) problem.solver.method = *method;
  if (!out_dir.empty()) io::check_output_folder(out_dir);
  if (const std::string why = solve::arm_unsupported_reason(problem, problem.solver.method);
      !why.empty())
    throw io::UnsupportedProblem(io::source_name(file) + ": " + why);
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
