#include "design_command.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>

#include "mpi_pool.hpp"
#include "progress_line.hpp"
#include "stop_signals.hpp"
#include "vsaopt/design/design.hpp"
#include "vsaopt/design/design_outputs.hpp"
#include "vsaopt/io/atomic_files.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/plots.hpp"
#include "vsaopt/io/problem_loader.hpp"

namespace vsaopt::cli {
namespace {

std::string parameters_text(const design::Study& study, const std::vector<double>& x) {
  std::string s;
  char buf[64];
  for (std::size_t i = 0; i < x.size(); ++i) {
    const std::string unit(io::si_unit(study.variables[i].dimension));
    std::snprintf(buf, sizeof buf, "%s%s = %.6g%s%s", i ? ", " : "", study.variables[i].key.c_str(),
                  x[i], unit.empty() ? "" : " ", unit.c_str());
    s += buf;
  }
  return s;
}

std::vector<std::pair<std::string, std::string>> plots(const design::Study& study,
                                                       const std::string& evaluations_csv,
                                                       const std::string& band_csv) {
  const std::string m = study.metric.output;
  const std::string unit = design::output_unit(m);
  const std::string y = study.metric.label() + (unit.empty() ? "" : " [" + unit + "]");
  const auto over = io::parse_any_quantity(study.over.values.front());
  const std::string over_unit(over ? io::si_unit(over->second) : "");
  auto series = [](std::string x, std::string y_column, std::string label, bool points) {
    io::Series s;
    s.x = std::move(x);
    s.y = std::move(y_column);
    s.label = std::move(label);
    s.points = points;
    return s;
  };
  // Plain text: the keys' underscores are not gnuplot subscripts.
  io::PlotSpec history{"vsaopt design: the metric of each design evaluated",
                       {{"evaluation", y, {series("evaluation", "metric", "design", true)}}},
                       false};
  io::PlotSpec band{"vsaopt design: the best design over the band, beside the start",
                    {{study.over.key + (over_unit.empty() ? "" : " [" + over_unit + "]"),
                      m + (unit.empty() ? "" : " [" + unit + "]"),
                      {series(study.over.key, "start_" + m, "start design", false),
                       series(study.over.key, "best_" + m, "best design", false)}}},
                    false};
  auto files = io::render_plot(history, evaluations_csv, "design");
  for (auto& f : io::render_plot(band, band_csv, "band")) files.push_back(std::move(f));
  return files;
}

}  // namespace

int run_design(const std::string& file, const DesignFlags& flags) {
  if (file == "-")
    throw io::InputError("-", 0, "", "a design reads its problem from a file, not standard input");
  const std::unique_ptr<MpiPool> mpi = MpiPool::join_if_launched();
  design::Study study;
  study.source = io::source_name(file);
  // Every rank designs from rank 0's reading of the file (ranks may run on other machines).
  study.problem_text = mpi ? mpi->share_text([&] { return io::read_problem_text(file); })
                           : io::read_problem_text(file);
  if (mpi && !mpi->root()) {
    // A worker: solves the band points rank 0 sends, each rebuilt from the same text.
    mpi->serve(study.problem_text, study.source);
    return 0;
  }
  ocp::Problem base = io::parse_problem(study.problem_text, study.source);
  for (const std::string& v : flags.vary) study.variables.push_back(design::parse_variable(v));
  study.over = sweep::parse_axis(flags.over, "--over");
  study.metric = design::parse_metric(flags.metric);
  for (const std::string& c : flags.constraints) {
    study.constraints.push_back(design::parse_constraint(c));
    design::check_output(base, study.constraints.back().output, "--constraint");
  }
  if (flags.max_evaluations < 1)
    throw io::InputError("--max-evaluations", 0, "", "expected at least 1");
  if (flags.samples < -1)
    throw io::InputError("--samples", 0, "", "expected 0 or more (-1, the default: 2d + 2)");
  if (!flags.max_time.empty()) study.point_max_time = parse_max_time(flags.max_time);
  const double total = flags.max_total_time.empty()
                           ? INFINITY
                           : parse_max_time(flags.max_total_time, "--max-total-time");
  io::check_output_folder(flags.out_dir);
  {
    // The start design's band, read by the loader now: a misspelt key is bad input before any
    // solve (later designs the loader refuses are infeasible instead).
    std::vector<std::string> notes;
    design::band_points(study, design::start_design(study, notes));
  }

  StopOnSignals stop;
  design::Options options;
  options.max_evaluations = flags.max_evaluations;
  options.samples = flags.samples;
  options.deadline = sim::Deadline::after(total).cancelled_by(stop.flag());
  if (mpi)
    options.solve_band = [&](const std::vector<sweep::Point>& points, const sim::Deadline& d,
                             const std::vector<std::string>& peaks) {
      return mpi->run(points, {}, d, {}, peaks);
    };
  std::cerr << "vsaopt design: " << study.variables.size() << " variables, "
            << study.over.values.size() << " band points per design, up to "
            << options.max_evaluations << " designs (" << study.metric.label() << ")"
            << (mpi ? ", on " + std::to_string(mpi->workers()) + " MPI worker ranks" : "") << '\n';
  const design::Result result =
      design::optimize(study, options, [&](const design::Evaluation& e, const design::Result& r) {
        char best[32] = "none yet";
        if (r.best >= 0) std::snprintf(best, sizeof best, "%.6g", r.evaluations[r.best].metric);
        char line[160];
        std::snprintf(line, sizeof line, "%.6g (%s%d/%zu answered), %.1f s; best %s", e.metric,
                      e.feasible ? "" : "infeasible, ",
                      static_cast<int>(e.band.size()) - e.unanswered, e.band.size(), e.time_s,
                      best);
        std::cerr << "vsaopt design: " << e.number << "/" << options.max_evaluations << " ("
                  << e.phase << ") " << parameters_text(study, e.x) << ": " << line << '\n';
      });
  for (const std::string& n : result.start_notes) std::cerr << "vsaopt design: " << n << '\n';

  const std::string csv = design::design_csv(study, result);
  const std::string band = design::band_csv(study, result);
  auto files = plots(study, csv, band);
  files.insert(files.begin(), {{"design.json", design::design_json(study, options, result)},
                               {"design.csv", csv},
                               {"band.csv", band}});
  io::write_files_atomically(flags.out_dir, files);

  std::cout << "  status         " << result.status
            << (result.message.empty() ? "" : " (" + result.message + ")") << '\n';
  if (!result.evaluations.empty()) {
    const design::Evaluation& start = result.evaluations.front();
    std::printf("  start          %s: %s %.6g%s\n", parameters_text(study, start.x).c_str(),
                study.metric.label().c_str(), start.metric, start.feasible ? "" : " (infeasible)");
  }
  if (result.best >= 0) {
    const design::Evaluation& b = result.evaluations[result.best];
    std::printf("  best           %s: %s %.6g (evaluation %d of %zu)\n",
                parameters_text(study, b.x).c_str(), study.metric.label().c_str(), b.metric,
                b.number, result.evaluations.size());
  }
  std::cout << "  wrote          " << flags.out_dir
            << "/design.json, design.csv, band.csv, design.png/svg, band.png/svg\n";
  if (stop.signal() != 0) return stop.exit_status();
  return result.best >= 0 ? 0 : 1;
}

}  // namespace vsaopt::cli
