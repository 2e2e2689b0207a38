// The module `vsaopt._vsaopt`: the library's loader, solve, simulate, sweep and reproduction for
// Python (issue 17). Thin on purpose (DESIGN.md, `python/`): every check and every number comes
// from the library; what is here converts types, releases the GIL and hands Ctrl-C to the work.
// The Python package `vsaopt` (python/vsaopt/__init__.py) builds the documented API on it.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "interruptible.hpp"
#include "vsaopt/io/arm_command.hpp"
#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/io/arm_outputs.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/outputs.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/repro/reproduce.hpp"
#include "vsaopt/solve/arm_solve.hpp"
#include "vsaopt/solve/simulate_command.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sweep/sweep.hpp"
#include "vsaopt/version.hpp"

namespace py = pybind11;

namespace vsaopt::python {
namespace {

using Settings = std::vector<std::pair<std::string, std::string>>;

/// A problem as the loader read it — a single joint or a multi-joint arm (`robot:`) — with its
/// text and source kept so that settings (`with_values`) are applied to the text and checked
/// again, as `vsaopt solve --set` does.
struct LoadedProblem {
  std::string text;
  std::string source;
  std::string folder;  ///< where an arm's relative URDF path starts
  Settings settings;
  std::optional<ocp::Problem> joint;
  std::optional<ocp::ArmProblem> arm;

  static LoadedProblem parse(std::string text, std::string source, std::string folder) {
    LoadedProblem out{std::move(text), std::move(source), std::move(folder), {}, {}, {}};
    out.read(sweep::SetText{out.text, {}});
    return out;
  }

  LoadedProblem with(const Settings& more) const {
    LoadedProblem out = *this;
    out.settings.insert(out.settings.end(), more.begin(), more.end());
    out.read(sweep::with_settings_text(text, source, out.settings));
    return out;
  }

  const std::string& name() const { return joint ? joint->name : arm->name; }

 private:
  void read(const sweep::SetText& set) {
    joint.reset();
    arm.reset();
    if (io::describes_arm(text)) {
      arm = io::parse_arm_problem(set.text, set.labelled(source), folder);
      arm->source = source;
    } else {
      joint = io::parse_problem(set.text, set.labelled(source));
      joint->source = source;
    }
  }
};

/// The rows × columns matrix as a Fortran-ordered array that owns it (no copy): each column,
/// a contiguous view, keeps the memory alive after the solution object is gone.
py::array owned_columns(Eigen::MatrixXd&& values) {
  auto* m = new Eigen::MatrixXd(std::move(values));
  py::capsule owner(m, [](void* p) { delete static_cast<Eigen::MatrixXd*>(p); });
  const auto rows = static_cast<py::ssize_t>(m->rows());
  const auto item = static_cast<py::ssize_t>(sizeof(double));
  return py::array_t<double>({rows, static_cast<py::ssize_t>(m->cols())}, {item, item * rows},
                             m->data(), owner);
}

/// (summary.json text, column names, columns): what Solution is made of.
py::tuple solution_parts(std::string summary, io::TrajectoryTable table) {
  return py::make_tuple(std::move(summary), std::move(table.names),
                        owned_columns(std::move(table.values)));
}

/// Solves with `method` (empty: the file's) over solver.method, as `vsaopt solve --method`: a
/// joint takes it as a setting checked by the loader; an arm, whose loader knows only its own
/// methods, takes any method name and refuses the others as unsupported, as the CLI does.
py::tuple solve(const LoadedProblem& given, const std::string& method) {
  if (given.arm) {
    ocp::ArmProblem arm = *given.arm;
    if (!method.empty()) arm.solver.method = solve::arm_method_named(method, "method");
    solve::require_arm_method(arm);
    const ocp::ArmSolution sol = run_interruptible<ocp::ArmSolution>([&](const sim::Deadline& d) {
      return solve::solve_arm(arm, {d, {}});
    });
    return solution_parts(io::arm_summary_json(arm, sol),
                          io::arm_trajectory_table(arm, arm.model(), sol));
  }
  const LoadedProblem p = method.empty() ? given : given.with({{"solver.method", method}});
  std::string why;
  if (!solve::resolve_method(*p.joint, why)) throw io::UnsupportedProblem(p.source + ": " + why);
  const ocp::Solution sol = run_interruptible<ocp::Solution>([&](const sim::Deadline& d) {
    return solve::solve(*p.joint, {d, {}});
  });
  return solution_parts(io::summary_json(*p.joint, sol),
                        io::trajectory_table(p.joint->model(), sol));
}

/// What the bindings do for single joints only, as the CLI's sweep.
const ocp::Problem& joint_only(const LoadedProblem& p, const char* what) {
  if (p.arm)
    throw io::UnsupportedProblem(p.source + ": " + what +
                                 " takes single joints so far, as vsaopt sweep does");
  return *p.joint;
}

py::tuple simulate(const LoadedProblem& p, const std::string& switch_times,
                   const std::string& first_level, const std::string& stiffness,
                   const std::string& rest_until) {
  if (p.arm) {  // switch_times "NAME=T1,T2;NAME=T3", first_level "lower" or "NAME=lower;…"
    if (!stiffness.empty() || !rest_until.empty())
      throw io::InputError(stiffness.empty() ? "rest_until" : "stiffness", 0, "",
                           "not for a multi-joint arm (its command: switch_times and first_level "
                           "per joint)");
    const ocp::ArmCommand command = io::arm_command_from_text(*p.arm, switch_times, first_level,
                                                              {"switch_times", "first_level"});
    ocp::ArmSolution sol;
    {
      py::gil_scoped_release unlocked;
      sol = solve::simulate_arm_command(*p.arm, command);
    }
    return solution_parts(io::arm_summary_json(*p.arm, sol),
                          io::arm_trajectory_table(*p.arm, p.arm->model(), sol));
  }
  const ocp::Problem& problem = *p.joint;
  const solve::CommandNames names{"switch_times", "first_level", "stiffness", "rest_until"};
  ocp::Solution sol;
  {
    py::gil_scoped_release unlocked;  // a simulation is short: no Ctrl-C needed
    sol =
        solve::simulate_command(problem, {switch_times, first_level, stiffness, rest_until}, names);
  }
  return solution_parts(io::summary_json(problem, sol), io::trajectory_table(problem.model(), sol));
}

/// The rows of a sweep as columns named and ordered as sweep.csv's (sweep::to_csv), then
/// `cancelled` (which rows are answers).
py::dict sweep_columns(const std::vector<sweep::Axis>& axes, const std::vector<sweep::Row>& rows) {
  py::dict out;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    py::list values;
    for (const sweep::Row& r : rows) values.append(r.values[a]);
    out[py::str(axes[a].key)] = values;
  }
  auto column = [&](const char* name, auto value_of) {
    py::list values;
    for (const sweep::Row& r : rows) values.append(value_of(r.solution, r));
    out[name] = values;
  };
  using S = const ocp::Solution&;
  using R = const sweep::Row&;
  column("status", [](S s, R) { return std::string(ocp::to_string(s.status)); });
  column("method", [](S s, R) { return s.method; });
  column("objective", [](S s, R) { return s.objective; });
  column("objective_deg_s", [](S s, R) { return s.objective * 180.0 / std::numbers::pi; });
  column("speed_gain", [](S, R r) { return r.speed_gain; });
  column("final_time", [](S s, R) { return s.final_time; });
  column("switches", [](S s, R) { return s.switch_times.size(); });
  column("switch_times", [](S s, R) { return s.switch_times; });
  column("max_abs_deflection", [](S s, R) { return s.max_abs_deflection; });
  column("deflection_excess", [](S s, R) { return s.deflection_excess; });
  column("solve_time_s", [](S s, R) { return s.solve_time_s; });
  column("iterations", [](S s, R) { return s.iterations; });
  column("message", [](S s, R) { return s.message; });
  column("cancelled", [](S, R r) { return r.cancelled; });
  return out;
}

py::dict run_sweep(const LoadedProblem& p,
                   const std::vector<std::pair<std::string, std::vector<std::string>>>& grid,
                   int threads, const py::object& progress) {
  joint_only(p, "vsaopt.sweep");
  std::vector<sweep::Axis> axes;
  for (const auto& [key, values] : grid) axes.push_back({key, values});
  const sweep::SetText base = sweep::with_settings_text(p.text, p.source, p.settings);
  const std::vector<sweep::Point> points = sweep::expand(base.text, base.labelled(p.source), axes);
  std::function<void(int, int)> report;
  if (!progress.is_none())
    report = [&progress](int done, int total) {
      py::gil_scoped_acquire locked;
      try {
        progress(done, total);
      } catch (py::error_already_set& e) {
        e.discard_as_unraisable("vsaopt.sweep progress");  // a sweep never stops for its printer
      }
    };
  using Rows = std::vector<sweep::Row>;
  const Rows rows = run_interruptible<Rows>(
      [&](const sim::Deadline& d) { return sweep::run(points, report, d, threads); },
      [&](Rows& done, py::error_already_set& e) {
        Rows finished;
        for (sweep::Row& r : done)
          if (!r.cancelled) finished.push_back(std::move(r));
        py::setattr(e.value(), "partial", sweep_columns(axes, finished));
      });
  return sweep_columns(axes, rows);
}

/// Thrown between the reproduction's steps once Ctrl-C cancelled it: nothing is written then.
struct Interrupted : std::exception {};

py::dict reproduce(const std::string& out_dir, const py::object& progress) {
  // The paper's experiments have no cancel points of their own; the reproduction stops at the
  // start of its next step (each of a few seconds) and writes nothing.
  const repro::Reproduction r = run_interruptible<repro::Reproduction>([&](const sim::Deadline& d) {
    return repro::reproduce(out_dir, [&](const std::string& line) {
      if (d.cancelled()) throw Interrupted{};
      if (progress.is_none()) return;
      py::gil_scoped_acquire locked;
      progress(line);
    });
  });
  py::list cases;
  for (const repro::ClaimRow& c : r.run.cases)
    cases.append(py::dict(py::arg("item") = c.item, py::arg("model") = c.model,
                          py::arg("method") = c.method, py::arg("ours") = c.ours,
                          py::arg("paper") = c.paper, py::arg("verdict") = c.verdict,
                          py::arg("why") = c.why));
  return py::dict(py::arg("out_dir") = out_dir, py::arg("files") = r.files,
                  py::arg("seconds") = r.seconds, py::arg("cases") = cases);
}

}  // namespace
}  // namespace vsaopt::python

PYBIND11_MODULE(_vsaopt, m) {
  using namespace vsaopt;
  using vsaopt::python::LoadedProblem;
  m.doc() = "vsaopt's library, wrapped for the package `vsaopt` (use that, not this module)";

  static py::exception<io::InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<io::UnsupportedProblem> unsupported(m, "UnsupportedProblem",
                                                           PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::InputError& e) {
      py::object err = py::handle(input_error.ptr())(e.what());  // an instance, to carry fields
      err.attr("file") = e.file();
      err.attr("line") = e.line() > 0 ? py::object(py::int_(e.line())) : py::none();
      err.attr("key") = e.key().empty() ? py::object(py::none()) : py::str(e.key());
      err.attr("message") = e.message();
      PyErr_SetObject(input_error.ptr(), err.ptr());
    } catch (const io::UnsupportedProblem& e) {
      unsupported(e.what());
    }
  });

  py::class_<LoadedProblem>(m, "LoadedProblem")
      .def_readonly("text", &LoadedProblem::text)
      .def_readonly("source", &LoadedProblem::source)
      .def_readonly("settings", &LoadedProblem::settings)
      .def("with_settings", &LoadedProblem::with)
      .def("report",
           [](const LoadedProblem& p) {
             return p.arm ? io::arm_problem_report(*p.arm) : io::problem_report(*p.joint);
           })
      .def_property_readonly("name", &LoadedProblem::name)
      .def_property_readonly("is_arm", [](const LoadedProblem& p) { return p.arm.has_value(); });

  m.def("load", [](const std::string& path) {
    return LoadedProblem::parse(io::read_problem_text(path), io::source_name(path),
                                io::problem_folder(path));
  });
  m.def("parse", [](std::string text, std::string source) {
    return LoadedProblem::parse(std::move(text), std::move(source), ".");
  });
  m.def("solve", &python::solve);
  m.def("simulate", &python::simulate);
  m.def("sweep", &python::run_sweep);
  m.def("reproduce", &python::reproduce);
  m.def("version", &vsaopt::version);
  m.def("commit", &vsaopt::commit);
}
