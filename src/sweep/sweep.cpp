#include "vsaopt/sweep/sweep.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>

#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/outputs.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/io/units.hpp"
#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/solve/solve.hpp"

namespace vsaopt::sweep {
namespace {

std::string trim(const std::string& s) { return std::string(io::trim_blanks(s)); }

/// "65deg/s" → (65, "deg/s"); nullopt unless the text starts with a finite number.
std::optional<std::pair<double, std::string>> number_and_unit(const std::string& item) {
  const std::string t = trim(item);
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || !std::isfinite(v)) return std::nullopt;
  return std::pair{v, trim(std::string(end))};
}

/// The same, failing for anything else (the ends and step of a range).
std::pair<double, std::string> split_number(const std::string& flag, const std::string& spec,
                                            const std::string& item) {
  const auto n = number_and_unit(item);
  if (!n)
    throw io::InputError(flag, 0, "",
                         "'" + spec + "': a range takes numbers, got '" + trim(item) + "'");
  return *n;
}

/// `v` to `digits` significant digits, or (digits 0) the shortest text that reads back as `v`.
std::string format(double v, const std::string& unit, int digits = 12) {
  char buf[48];
  for (int d = digits ? digits : 12; d <= 17; ++d) {
    std::snprintf(buf, sizeof buf, "%.*g", d, v);
    if (digits || std::strtod(buf, nullptr) == v) break;
  }
  return unit.empty() ? std::string(buf) : std::string(buf) + " " + unit;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  for (std::string p; std::getline(in, p, sep);) parts.push_back(p);
  return parts;
}

/// "[a, b],[c, d]": the lists, each kept as written ("[a, b]") for the loader; throws
/// io::InputError for text between or after them, or a bracket left open.
std::vector<std::string> bracketed_lists(const std::string& flag, const std::string& spec,
                                         const std::string& values) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < values.size()) {
    while (i < values.size() && (values[i] == ' ' || values[i] == '\t')) ++i;
    std::size_t close = i;  // the bracket that closes this list (a nested one is the loader's)
    for (int depth = 0; close < values.size(); ++close) {
      depth += values[close] == '[' ? 1 : values[close] == ']' ? -1 : 0;
      if (depth == 0) break;
    }
    if (i >= values.size() || values[i] != '[' || close >= values.size())
      throw io::InputError(flag, 0, "",
                           io::quoted(spec) + ": expected lists such as [0.15, 0.8],[0.2, 1.0]");
    out.push_back(values.substr(i, close + 1 - i));
    i = close + 1;
    while (i < values.size() && (values[i] == ' ' || values[i] == '\t')) ++i;
    if (i < values.size() && values[i] != ',')
      throw io::InputError(flag, 0, "", io::quoted(spec) + ": expected a comma between the lists");
    if (i < values.size() && ++i == values.size())
      throw io::InputError(flag, 0, "", io::quoted(spec) + ": a list after the last comma");
  }
  return out;
}

/// A value as one CSV field: quoted where it holds a comma or a quote (a list value).
std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

Axis parse_axis(const std::string& spec, const std::string& flag) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw io::InputError(flag, 0, "",
                         "'" + spec +
                             "': expected KEY=VALUES, e.g. "
                             "control.motor_velocity=20deg/s:140deg/s:5deg/s");
  Axis axis;
  axis.key = trim(spec.substr(0, eq));
  const std::string values = spec.substr(eq + 1);
  if (!trim(values).empty() && trim(values).front() == '[') {
    axis.values =
        bracketed_lists(flag, spec, values);  // e.g. free t_f ranges: [0.15, 0.8],[0.2, 1]
    return axis;
  }
  if (values.find(':') != std::string::npos) {
    const auto parts = split(values, ':');
    if (parts.size() != 3)
      throw io::InputError(flag, 0, "", "'" + spec + "': a range is start:stop:step");
    const auto [start, u0] = split_number(flag, spec, parts[0]);
    const auto [stop, u1] = split_number(flag, spec, parts[1]);
    const auto [step, u2] = split_number(flag, spec, parts[2]);
    const std::string unit = !u0.empty() ? u0 : (!u1.empty() ? u1 : u2);
    for (const std::string& u : {u0, u1, u2})
      if (!u.empty() && u != unit)
        throw io::InputError(flag, 0, "", "'" + spec + "': one unit for start, stop and step");
    if (!(step > 0.0) || !(stop >= start))
      throw io::InputError(flag, 0, "", "'" + spec + "': expected start <= stop and step > 0");
    const double count = std::floor((stop - start) / step + 1e-9) + 1;
    if (count > 100000) throw io::InputError(flag, 0, "", "'" + spec + "': over 100000 values");
    for (int i = 0; i < static_cast<int>(count); ++i)
      axis.values.push_back(format(start + i * step, unit));
    return axis;
  }
  const auto items = split(values, ',');
  // Words (a method, a first level, a model or preset name) are kept as they are: the loader
  // checks them like any value of the file.
  const bool words = std::any_of(items.begin(), items.end(),
                                 [](const std::string& i) { return !number_and_unit(i); });
  if (words) {
    for (const std::string& item : items) {
      if (trim(item).empty())
        throw io::InputError(flag, 0, "", "'" + spec + "': an empty value in the list");
      axis.values.push_back(trim(item));
    }
    return axis;
  }
  std::vector<std::pair<double, std::string>> parsed;
  for (const std::string& item : items) parsed.push_back(split_number(flag, spec, item));
  // "3,6,9deg": a unit on the last item only applies to all.
  const std::string last_unit = parsed.back().second;
  bool only_last = !last_unit.empty();
  for (std::size_t i = 0; i + 1 < parsed.size(); ++i)
    only_last = only_last && parsed[i].second.empty();
  for (const auto& [v, u] : parsed) axis.values.push_back(format(v, only_last ? last_unit : u, 0));
  return axis;
}

namespace {

/// A setting's value as YAML: "[a, b]" a list of scalars (a range such as a free t_f), anything
/// else one scalar, written as it came.
YAML::Node value_node(const std::string& value, const std::string& source, const std::string& key) {
  const std::string v = trim(value);
  if (v.size() < 2 || v.front() != '[' || v.back() != ']') return YAML::Node(value);
  YAML::Node list;
  try {
    list = YAML::Load(v);
  } catch (const YAML::Exception&) {
    list = YAML::Node();
  }
  const bool scalars = list.IsSequence() && std::all_of(list.begin(), list.end(),
                                                        [](const auto& n) { return n.IsScalar(); });
  if (!scalars)
    throw io::InputError(source, 0, key,
                         "expected a list of values such as [0.15, 0.8], got " + io::quoted(value));
  return list;
}

}  // namespace

SetText with_settings_text(const std::string& problem_text, const std::string& source,
                           const std::vector<std::pair<std::string, std::string>>& settings) {
  YAML::Node root = YAML::Load(problem_text);
  SetText out;
  for (const auto& [key, value] : settings) {
    YAML::Node node = root;
    for (const std::string& part : split(key, '.')) {
      if (!node.IsMap() && node.IsDefined() && !node.IsNull())
        throw io::InputError(source, 0, key, "--set names a key inside a value that is not a map");
      YAML::Node child = node[part];
      node.reset(child);
    }
    node = value_node(value, source, key);
    out.label += (out.label.empty() ? "" : ", ") + key + "=" + value;
  }
  YAML::Emitter emitter;
  emitter << root;
  out.text = emitter.c_str();
  return out;
}

ocp::Problem with_settings(const std::string& problem_text, const std::string& source,
                           const std::vector<std::pair<std::string, std::string>>& settings) {
  const SetText set = with_settings_text(problem_text, source, settings);
  ocp::Problem p = io::parse_problem(set.text, set.labelled(source));
  p.source = source;
  return p;
}

std::vector<Point> expand(const std::string& problem_text, const std::string& source,
                          const std::vector<Axis>& axes) {
  double count = 1.0;
  for (const Axis& a : axes) count *= static_cast<double>(a.values.size());
  if (count > kMaxPoints)
    throw io::InputError("--set", 0, "",
                         "the axes make " + format(count, "") + " points, over " +
                             format(kMaxPoints, "") + ": split the sweep");
  std::vector<Point> points;
  std::vector<std::size_t> index(axes.size(), 0);
  for (;;) {
    Point point;
    std::vector<std::pair<std::string, std::string>> settings;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      settings.emplace_back(axes[a].key, axes[a].values[index[a]]);
      point.values.push_back(axes[a].values[index[a]]);
    }
    point.problem = with_settings(problem_text, source, settings);
    point.index = points.size();
    point.settings = std::move(settings);
    points.push_back(std::move(point));
    std::size_t a = 0;  // odometer over the axes, last axis fastest
    for (a = axes.size(); a-- > 0;) {
      if (++index[a] < axes[a].values.size()) break;
      index[a] = 0;
    }
    if (a == static_cast<std::size_t>(-1) || axes.empty()) break;
  }
  return points;
}

bool interrupted_by(const sim::Deadline& total) { return total.passed(); }

double peak_of(const ocp::Problem& problem, const ocp::Solution& solution,
               const std::string& column) {
  const io::TrajectoryTable table = io::trajectory_table(problem.model(), solution);
  const auto at = std::find(table.names.begin(), table.names.end(), column);
  if (at == table.names.end() || table.values.rows() == 0) return std::nan("");
  return table.values.col(at - table.names.begin()).cwiseAbs().maxCoeff();
}

Row not_started(const Point& point, const sim::Deadline& total) {
  Row row;
  row.index = point.index;
  row.values = point.values;
  row.solution.method = std::string(ocp::to_string(point.problem.solver.method));
  row.solution.final_time = point.problem.final_time;
  ocp::mark_time_limit(row.solution, total, "");
  row.solution.message = "not started: " + row.solution.message;
  row.interrupted = true;
  return row;
}

std::vector<Row> run(const std::vector<Point>& points,
                     const std::function<void(int, int)>& progress, const sim::Deadline& total,
                     int threads, const RowFn& finished, const std::vector<std::string>& peaks) {
  std::vector<Row> rows(points.size());
  std::mutex lock;
  int done = 0;
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, points.size(), [&](std::size_t i) {
      Row row;
      row.index = points[i].index;
      row.values = points[i].values;
      try {
        if (total.passed()) {
          row = not_started(points[i], total);
        } else {
          row.solution = solve::solve(points[i].problem, ocp::RunControl{total, {}});
        }
      } catch (const std::exception& e) {  // a sweep records failures, it never aborts on one
        row.solution = ocp::Solution{};
        row.solution.message = e.what();
      }
      row.speed_gain = row.solution.speed_gain(points[i].problem);
      for (const std::string& name : peaks)
        row.peaks[name] = peak_of(points[i].problem, row.solution, name);
      row.solution.trajectory = {};  // see run()'s comment: what a sweep keeps is its summary
      row.solution.costates = {};
      row.solution.switching_function = {};
      row.cancelled = total.cancelled();
      row.interrupted = interrupted_by(total);
      const std::lock_guard<std::mutex> guard(lock);
      if (finished) finished(row);
      rows[i] = std::move(row);
      ++done;
      // Once cancelled, the rest are "not started" rows at once: no progress for them (a
      // caller's slow printer would otherwise delay the stop by one call per point).
      if (progress && !total.cancelled()) progress(done, static_cast<int>(points.size()));
    });
  });
  return rows;
}

std::string to_csv(const std::vector<Axis>& axes, const std::vector<Row>& rows) {
  std::ostringstream out;
  for (const Axis& a : axes) out << a.key << ',';
  out << "status,method,objective,objective_deg_s,speed_gain,final_time,switches,switch_times,"
         "max_abs_deflection,deflection_excess,solve_time_s,iterations,message\n";
  char buf[40];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.12g", v);
    return std::string(buf);
  };
  for (const Row& r : rows) {
    for (const std::string& v : r.values) out << csv_field(v) << ',';
    const ocp::Solution& s = r.solution;
    std::string times;
    for (double t : s.switch_times) times += (times.empty() ? "" : " ") + num(t);
    std::string message = s.message;
    for (char& ch : message)
      if (ch == '"' || ch == '\n') ch = '\'';
    out << ocp::to_string(s.status) << ',' << s.method << ',' << num(s.objective) << ','
        << num(s.objective * 180.0 / std::numbers::pi) << ',' << num(r.speed_gain) << ','
        << num(s.final_time) << ',' << s.switch_times.size() << ',' << times << ','
        << num(s.max_abs_deflection) << ','
        << num(std::isfinite(s.deflection_excess) ? s.deflection_excess : std::nan("")) << ','
        << num(s.solve_time_s) << ',' << s.iterations << ",\"" << message << "\"\n";
  }
  return out.str();
}

std::vector<Axis> axes_named(const std::vector<std::string>& keys) {
  std::vector<Axis> axes;
  for (const std::string& k : keys) axes.push_back({k, {}});
  return axes;
}

}  // namespace vsaopt::sweep
