// vsaopt — the command line: parse flags, call the library, print a brief report, write files.
//
// Exit status: 0 done; 1 the run failed (see the status); 2 bad input (file or flags), nothing
// written; 3 the requested method cannot take the problem (the message says why).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "arm_commands.hpp"
#include "design_command.hpp"
#include "mpi_pool.hpp"
#include "picture_commands.hpp"
#include "progress_line.hpp"
#include "sweep_commands.hpp"
#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/io/atomic_files.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/outputs.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/io/units.hpp"
#include "vsaopt/ocp/solution.hpp"
#include "vsaopt/repro/figures.hpp"
#include "vsaopt/solve/simulate_command.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sto/switching_time.hpp"
#include "vsaopt/sto/velocity_window.hpp"
#include "vsaopt/sweep/sweep.hpp"
#include "vsaopt/version.hpp"

namespace {

using namespace vsaopt;

constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitUnsupported = 3;

struct OutputFlags {
  bool json = false;
  std::string out_dir;
};

/// `--max-time T`: the budget of each solve, over the file's `solver.max_time`.
void add_max_time_flag(CLI::App* cmd, std::string& max_time, const char* what) {
  cmd->add_option("--max-time", max_time, what)->type_name("T");
}

/// The problem in `file` (`-`: standard input) with `--set KEY=VALUE` settings (validated by the
/// loader like the file) and `--max-time` applied.
/// The problem of `file` whose text is `text` (read once: `-` is standard input).
ocp::Problem parse_with_flags(
    const std::string& text, const std::string& file, const std::string& max_time,
    const std::vector<std::pair<std::string, std::string>>& settings = {}) {
  const std::string source = io::source_name(file);
  ocp::Problem problem = io::parse_problem(text, source);  // the file itself must be valid
  if (!settings.empty()) problem = sweep::with_settings(text, source, settings);
  if (!max_time.empty()) problem.solver.max_time = cli::parse_max_time(max_time);
  return problem;
}

ocp::Problem load_with_flags(
    const std::string& file, const std::string& max_time,
    const std::vector<std::pair<std::string, std::string>>& settings = {}) {
  return parse_with_flags(io::read_problem_text(file), file, max_time, settings);
}

/// `--set KEY=VALUE` (one value each) and `--method NAME` as settings for load_with_flags.
std::vector<std::pair<std::string, std::string>> solve_settings(
    const std::vector<std::string>& sets, const std::string& method) {
  std::vector<std::pair<std::string, std::string>> settings;
  for (const std::string& spec : sets) {
    const sweep::Axis a = sweep::parse_axis(spec);
    if (a.values.size() != 1)
      throw io::InputError("--set", 0, "",
                           "'" + spec + "': solve takes one value per key (sweep takes lists)");
    settings.emplace_back(a.key, a.values.front());
  }
  if (!method.empty()) settings.emplace_back("solver.method", method);
  return settings;
}

/// An unwritable --out is found before the work, not after it.
void check_out(const std::string& dir) {
  if (!dir.empty()) io::check_output_folder(dir);
}

void add_output_flags(CLI::App* cmd, OutputFlags& flags) {
  cmd->add_flag("--json", flags.json, "Print one JSON object on stdout instead of the table");
  cmd->add_option("--out", flags.out_dir, "Write summary.json and trajectory.csv into DIR")
      ->type_name("DIR");
}

/// Prints and writes a solution; returns the exit status.
int emit(const ocp::Problem& problem, const model::JointModel& model, const ocp::Solution& sol,
         const OutputFlags& flags) {
  const std::string summary = io::summary_json(problem, sol);
  if (!flags.out_dir.empty()) {
    io::write_files_atomically(flags.out_dir, {{"summary.json", summary},
                                               {"trajectory.csv", io::trajectory_csv(model, sol)}});
  }
  if (flags.json) {
    std::cout << summary;
  } else {
    std::cout << io::solution_report(problem, sol);
    if (!flags.out_dir.empty())
      std::cout << "  wrote          " << flags.out_dir << "/summary.json, trajectory.csv\n";
  }
  return sol.status == ocp::Status::failed ? kExitFailed : 0;
}

int run_check(const std::string& file) {
  // A multi-joint arm (robot:) or a single joint (joint:); standard input is read once.
  const std::string text = io::read_problem_text(file);
  if (io::describes_arm(text)) return cli::run_check_arm(text, file);
  std::cout << io::problem_report(io::parse_problem(text, io::source_name(file)));
  return 0;
}

struct SimulateFlags {
  std::string switch_times;
  std::string first_level;
  std::string command_file;
  std::string stiffness;
  std::string rest_until;
};

int run_simulate(const std::string& file, const SimulateFlags& f, const OutputFlags& out,
                 const std::string& max_time) {
  // A multi-joint arm (robot:) or a single joint; standard input is read once.
  const std::string text = io::read_problem_text(file);
  if (io::describes_arm(text)) {
    if (!f.stiffness.empty() || !f.rest_until.empty())
      throw io::InputError(f.stiffness.empty() ? "--rest-until" : "--stiffness", 0, "",
                           "not for a multi-joint arm (its command: --switch-times "
                           "NAME=T1,T2;NAME=T3 and --first-level)");
    return cli::run_simulate_arm(text, file, f.switch_times, f.first_level, f.command_file,
                                 out.json, out.out_dir, max_time);
  }
  if (!f.command_file.empty())
    throw io::InputError("--command", 0, "",
                         "for a multi-joint arm so far; a single joint's command: --switch-times "
                         "T1,T2 --first-level upper|lower");
  const ocp::Problem problem = parse_with_flags(text, file, max_time);
  check_out(out.out_dir);
  const ocp::Solution sol =
      solve::simulate_command(problem, {f.switch_times, f.first_level, f.stiffness, f.rest_until});
  return emit(problem, problem.model(), sol, out);
}

int run_solve(const std::string& file, const OutputFlags& out, const std::string& max_time,
              const std::vector<std::pair<std::string, std::string>>& settings) {
  // A multi-joint arm (robot:) or a single joint; standard input is read once.
  const std::string text = io::read_problem_text(file);
  if (io::describes_arm(text))
    return cli::run_solve_arm(text, file, settings, out.json, out.out_dir, max_time);
  const ocp::Problem problem = parse_with_flags(text, file, max_time, settings);
  check_out(out.out_dir);
  std::string why;
  const std::optional<ocp::SolverMethod> method = solve::resolve_method(problem, why);
  if (!method) {
    std::cerr << "vsaopt solve: " << file << ": " << why << '\n';
    return kExitUnsupported;
  }
  // Only the switching-time methods search over switch counts (collocation needs none).
  const bool switching_time =
      *method == ocp::SolverMethod::switching_time || *method == ocp::SolverMethod::nelder_mead;
  if (switching_time && !problem.solver.switches)
    std::cerr << "vsaopt solve: global phase over 0 to " << sto::StoOptions{}.max_switches
              << " switches (stopping once the value stops growing), budget "
              << problem.solver.max_time << " s ...\n";
  cli::ProgressLine line("vsaopt solve");
  return emit(problem, problem.model(), solve::solve(problem, {{}, line.callback()}), out);
}

int run_window(const std::string& file, const std::string& from, const std::string& to,
               const std::string& resolution, bool json, const std::string& max_time) {
  const ocp::Problem problem = load_with_flags(file, max_time);
  auto velocity = [](const std::string& flag, const std::string& text) {
    const auto v = io::parse_quantity(text, io::Dimension::angular_velocity);
    if (!v || !(*v > 0.0))
      throw io::InputError(flag, 0, "", "expected a positive angular velocity, got '" + text + "'");
    return *v;
  };
  const double lo = velocity("--from", from), hi = velocity("--to", to);
  const double res = velocity("--resolution", resolution);
  if (!(lo < hi)) throw io::InputError("--from", 0, "", "expected --from below --to");
  std::cerr << "vsaopt window: bisecting one-back-swing throws between " << from << " and " << to
            << " ...\n";
  const auto start = std::chrono::steady_clock::now();
  const sto::VelocityWindow w = sto::velocity_window(problem, lo, hi, res);
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
  if (json) {
    const nlohmann::json j = {{"problem", problem.source},
                              {"ok", w.ok},
                              {"v_min", w.v_min},
                              {"v_max", w.v_max},
                              {"v_min_deg_s", w.v_min * kDegPerRad},
                              {"v_max_deg_s", w.v_max * kDegPerRad},
                              {"solves", w.solves},
                              {"time_s", secs},
                              {"message", w.message},
                              {"timed_out", w.timed_out},
                              {"units", {{"v_min", "rad/s"}, {"v_max", "rad/s"}}}};
    std::cout << j.dump(2) << '\n';
  } else if (w.ok) {
    std::printf("  velocity window  %.4g to %.4g deg/s  (%.6g to %.6g rad/s)\n",
                w.v_min * kDegPerRad, w.v_max * kDegPerRad, w.v_min, w.v_max);
    std::printf(
        "  meaning          below: one back-swing does not reach the deflection limit;\n"
        "                   above: no one-back-swing throw keeps it\n");
    std::printf("  solves           %d throws in %.3g s\n", w.solves, secs);
  } else {
    std::cout << "  no window: " << w.message << '\n';
  }
  // An empty window, or one cut short by the budget, is an answer too (issue 19): exit 0.
  return 0;
}

int run_figure(const std::string& name, const std::string& out_dir) {
  const auto known = repro::figure_names();
  if (std::find(known.begin(), known.end(), name) == known.end()) {
    std::string list;
    for (const std::string& n : known) list += (list.empty() ? "" : ", ") + n;
    throw io::InputError("figure", 0, "",
                         "no data for figure " + name + " yet; available: " + list);
  }
  check_out(out_dir);
  std::cerr << "vsaopt figure: computing Fig. " << name << " ...\n";
  const repro::FigureData f = repro::figure(name);
  io::write_files_atomically(out_dir, {{f.file_name, f.to_csv()}});
  std::cout << f.caption << "\n  wrote " << out_dir << "/" << f.file_name << " (" << f.rows.size()
            << " rows)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vsaopt — maximal link velocity of elastic and variable-stiffness joints"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vsaopt " + version() + " (" + commit() + ")");

  std::string file;
  OutputFlags out;
  SimulateFlags sim_flags;

  CLI::App* check = app.add_subcommand("check", "Validate a problem file and print it with units");
  check->add_option("FILE", file, "Problem file (YAML; - reads standard input)")->required();

  CLI::App* simulate =
      app.add_subcommand("simulate", "Simulate a bang-bang motor command and report q_dot(t_f)");
  simulate->add_option("FILE", file, "Problem file (YAML; - reads standard input)")->required();
  simulate
      ->add_option("--switch-times", sim_flags.switch_times,
                   "Switch times, e.g. 0.1,0.25 or 100ms,250ms; 'resonant' for eq. (10)")
      ->type_name("T1,T2,...|resonant");
  // (upper or lower; for an arm also NAME=upper;NAME=lower, checked where it is read)
  simulate->add_option("--first-level", sim_flags.first_level, "Bound of the first arc");
  simulate
      ->add_option("--command", sim_flags.command_file,
                   "An arm's bang-bang command from a summary.json (its joints' switch_times "
                   "and first_level), in place of --switch-times and --first-level")
      ->type_name("SUMMARY.json");
  simulate
      ->add_option("--rest-until", sim_flags.rest_until,
                   "Hold u = 0 on [0, T) before the first arc (as solve's rest_until)")
      ->type_name("T");
  simulate->add_option("--stiffness", sim_flags.stiffness,
                       "Constant stiffness command for an adjustable spring (K_J or sigma)");
  add_output_flags(simulate, out);
  std::string max_time;
  add_max_time_flag(simulate, max_time,
                    "Budget of the simulation (default: solver.max_time, 60 s)");

  CLI::App* solve = app.add_subcommand("solve", "Solve the problem with solver.method");
  solve->add_option("FILE", file, "Problem file (YAML; - reads standard input)")->required();
  add_output_flags(solve, out);
  std::vector<std::string> solve_sets;
  std::string solve_method;
  solve
      ->add_option("--set", solve_sets,
                   "KEY=VALUE: set a key of the file, e.g. horizon.final_time=0.4 (as sweep's)")
      ->type_name("KEY=VALUE");
  solve->add_option("--method", solve_method, "Solver, over solver.method (auto, pmp, ...)")
      ->type_name("NAME");
  add_max_time_flag(solve, max_time,
                    "Wall-clock budget of the solve, e.g. 30s or 2min (default: solver.max_time, "
                    "60 s); past it: status time_limit with the best point so far");

  cli::SweepFlags sweep_flags;
  CLI::App* sweep_cmd =
      app.add_subcommand("sweep", "Solve a grid of variants of a problem in parallel");
  sweep_cmd->add_option("FILE", file, "Problem file (YAML)")->required();
  sweep_cmd
      ->add_option(
          "--set", sweep_flags.sets,
          "KEY=VALUES: a key path and a list (3,6,9deg) or range (20deg/s:140deg/s:5deg/s)")
      ->required();
  sweep_cmd
      ->add_option("--out", sweep_flags.out_dir,
                   "Output folder for sweep.csv and the journal of finished points")
      ->type_name("DIR")
      ->capture_default_str();
  add_max_time_flag(sweep_cmd, sweep_flags.max_time,
                    "Budget of each point (default: solver.max_time, 60 s)");
  sweep_cmd
      ->add_option("--max-total-time", sweep_flags.max_total_time,
                   "Budget of the whole sweep; points not done by then are rows with status "
                   "time_limit (default: none, each point bounded by its own)")
      ->type_name("T");
  sweep_cmd->add_flag("--resume", sweep_flags.resume,
                      "Continue the sweep journaled in --out: solve only the points not done");
  sweep_cmd
      ->add_option("--shard", sweep_flags.shard,
                   "Solve only shard K of N of the grid (points i with i mod N = K-1), e.g. for "
                   "a job array; join the shards with vsaopt merge")
      ->type_name("K/N");
  sweep_cmd
      ->add_option("--progress", sweep_flags.progress,
                   "Progress on stderr: auto (a bar on a terminal, else lines), bar, lines, json")
      ->type_name("STYLE")
      ->capture_default_str();

  cli::DesignFlags design_flags;
  CLI::App* design_cmd = app.add_subcommand(
      "design",
      "Find the values of some keys that make the best throws over a band of operating "
      "points (which actuator to build)");
  design_cmd->add_option("FILE", file, "Problem file (YAML)")->required();
  design_cmd
      ->add_option("--vary", design_flags.vary,
                   "KEY=LOW:HIGH: a numeric key of the file and its bounds, e.g. "
                   "joint.spring.a=20:80 or joint.spring.sigma=3deg:15deg")
      ->type_name("KEY=LOW:HIGH")
      ->required();
  design_cmd
      ->add_option("--over", design_flags.over,
                   "KEY=VALUES: the band every design is solved over, as sweep's --set, e.g. "
                   "control.motor_velocity=40deg/s:120deg/s:10deg/s")
      ->type_name("KEY=VALUES")
      ->required();
  design_cmd
      ->add_option("--metric", design_flags.metric,
                   "AGG:OUTPUT to maximize over the band: mean, min or max of objective or "
                   "speed_gain")
      ->capture_default_str();
  design_cmd
      ->add_option("--constraint", design_flags.constraints,
                   "AGG:OUTPUT<=BOUND or >=BOUND over the band, e.g. max:tau_j<=60 (a "
                   "trajectory column is its peak |value|)")
      ->type_name("SPEC");
  design_cmd
      ->add_option("--max-evaluations", design_flags.max_evaluations,
                   "Designs evaluated at most (each one band of solves)")
      ->capture_default_str();
  design_cmd->add_option("--samples", design_flags.samples,
                         "Space-filling designs before the local searches (default 2d+2)");
  add_max_time_flag(design_cmd, design_flags.max_time,
                    "Budget of each band point (default: solver.max_time, 60 s)");
  design_cmd
      ->add_option("--max-total-time", design_flags.max_total_time,
                   "Budget of the whole study; the best design so far is kept")
      ->type_name("T");
  design_cmd->add_option("--out", design_flags.out_dir, "Output folder")
      ->type_name("DIR")
      ->capture_default_str();

  std::vector<std::string> merge_dirs;
  std::string merge_out = "out/sweep";
  CLI::App* merge = app.add_subcommand(
      "merge", "Join the shards of a sweep (their output folders) into one sweep.csv");
  merge->add_option("DIR", merge_dirs, "Output folders of the shards' sweeps")->required();
  merge->add_option("--out", merge_out, "Output folder for the joined sweep.csv")
      ->type_name("DIR")
      ->capture_default_str();

  std::string window_from = "5 deg/s", window_to = "300 deg/s", window_resolution = "0.5 deg/s";
  bool window_json = false;
  CLI::App* window = app.add_subcommand(
      "window", "Motor velocities at which one back-swing reaches and keeps the deflection limit");
  window->add_option("FILE", file, "Problem file (YAML); its t_f or t_f range is used")->required();
  window->add_option("--from", window_from, "Lowest velocity tried")->capture_default_str();
  window->add_option("--to", window_to, "Highest velocity tried")->capture_default_str();
  window->add_option("--resolution", window_resolution, "Bisection resolution")
      ->capture_default_str();
  window->add_flag("--json", window_json, "Print one JSON object");
  add_max_time_flag(window, max_time,
                    "Budget of the whole bisection (default: solver.max_time, 60 s)");

  std::string figure_name;
  std::string figure_out = "out/figures";
  CLI::App* figure =
      app.add_subcommand("figure", "Write the data (CSV) of one of the paper's figures");
  figure->add_option("N", figure_name, "Figure: 3, 4, 5, 6, 7, 8, 9, 10, 11 or A1")->required();
  figure->add_option("--out", figure_out, "Output folder")->type_name("DIR")->capture_default_str();

  std::string reproduce_out = "out/paper";
  CLI::App* reproduce = app.add_subcommand(
      "reproduce", "Run every experiment of the paper: figures (CSV, PNG, SVG) and report.md");
  reproduce->add_option("--out", reproduce_out, "Output folder")
      ->type_name("DIR")
      ->capture_default_str();

  std::string plot_dir;
  CLI::App* plot = app.add_subcommand(
      "plot", "Draw the standard figures of a solve, simulate or sweep output folder");
  plot->add_option("DIR", plot_dir, "Folder with trajectory.csv or sweep.csv")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "vsaopt: " << e.what() << " (see vsaopt --help)\n";
    return kExitBadInput;
  }

  try {
    if (check->parsed()) return run_check(file);
    if (simulate->parsed()) return run_simulate(file, sim_flags, out, max_time);
    if (solve->parsed())
      return run_solve(file, out, max_time, solve_settings(solve_sets, solve_method));
    if (figure->parsed()) return run_figure(figure_name, figure_out);
    if (reproduce->parsed()) return cli::run_reproduce(reproduce_out);
    if (plot->parsed()) return cli::run_plot(plot_dir);
    if (sweep_cmd->parsed()) return cli::run_sweep(file, sweep_flags);
    if (merge->parsed()) return cli::run_merge(merge_dirs, merge_out);
    if (design_cmd->parsed()) return cli::run_design(file, design_flags);
    if (window->parsed())
      return run_window(file, window_from, window_to, window_resolution, window_json, max_time);
  } catch (const io::InputError& e) {
    if (!cli::MpiPool::launched_as_worker()) std::cerr << "vsaopt: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const io::UnsupportedProblem& e) {
    if (!cli::MpiPool::launched_as_worker()) std::cerr << "vsaopt: " << e.what() << '\n';
    return kExitUnsupported;
  } catch (const std::exception& e) {
    if (!cli::MpiPool::launched_as_worker()) std::cerr << "vsaopt: " << e.what() << '\n';
    return kExitFailed;
  }
  return kExitBadInput;
}
