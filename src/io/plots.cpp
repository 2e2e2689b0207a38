#include "vsaopt/io/plots.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "vsaopt/ocp/status.hpp"

namespace vsaopt::io {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 180.0 / std::numbers::pi;

Series line(std::string x, std::string y, std::string label, double y_scale = 1.0,
            double x_scale = 1.0) {
  return {std::move(x), std::move(y), std::move(label), x_scale, y_scale, false, "", ""};
}

/// Splits one CSV line, honouring double quotes (sweep messages contain commas).
std::vector<std::string> split_csv_line(const std::string& text) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (char ch : text) {
    if (ch == '"')
      quoted = !quoted;
    else if (ch == ',' && !quoted)
      out.emplace_back();
    else
      out.back() += ch;
  }
  return out;
}

std::string quote(const std::string& text) {  // a gnuplot single-quoted string
  std::string out = "'";
  for (char ch : text) out += ch == '\'' ? std::string("''") : std::string(1, ch);
  return out + "'";
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

/// The gnuplot program for one terminal.
std::string program(const PlotSpec& spec, const std::vector<std::string>& columns,
                    const std::string& data, const std::string& terminal,
                    const std::string& output) {
  auto index = [&](const std::string& name) {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return static_cast<int>(i) + 1;
    throw std::invalid_argument("plot: the data has no column '" + name + "'");
  };
  const int height = 60 + 250 * static_cast<int>(spec.panels.size());
  std::size_t longest = 0;  // the legend sits right of the panels; leave it room
  for (const Panel& p : spec.panels)
    for (const Series& s : p.series) longest = std::max(longest, s.label.size());
  const std::size_t right_margin = std::min<std::size_t>(60, 6 + longest * 3 / 4);
  // Enhanced text (x_{sub}) for the paper's symbols; raw column names stay literal.
  const std::string text_mode = spec.enhanced ? "enhanced" : "noenhanced";
  std::ostringstream g;
  g << "set encoding utf8\nset terminal " << terminal << " " << text_mode << " size 1000," << height
    << " font 'Sans,10'\nset output " << quote(output)
    << "\nset datafile separator ','\nset datafile missing 'nan'\nset grid\n"
    << "set key outside right top\nset lmargin 12\nset rmargin " << right_margin
    << "\nset offsets 0, 0, graph 0.05, graph 0.05\n"
    << "set multiplot layout " << spec.panels.size() << ",1 title " << quote(spec.title) << "\n";
  for (const Panel& p : spec.panels) {
    g << "set xlabel " << quote(p.x_label) << "\nset ylabel " << quote(p.y_label) << "\n";
    if (p.equal_axes) g << "set size ratio -1\n";
    g << "plot ";
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      const Series& s = p.series[k];
      g << (k ? ", \\\n     " : "") << quote(data) << " skip 1 using ($" << index(s.x) << "*"
        << fmt(s.x_scale) << "):($" << index(s.y) << "*" << fmt(s.y_scale) << ")";
      if (!s.dx.empty() && !s.dy.empty())
        g << ":($" << index(s.dx) << "):($" << index(s.dy) << ") with vectors head filled";
      else
        g << " with " << (s.points ? "linespoints pt 7 ps 0.6" : "lines");
      g << " lw 1.6 title " << quote(s.label);
    }
    g << "\n";
    if (p.equal_axes) g << "set size noratio\n";
  }
  g << "unset multiplot\nunset output\n";
  return g.str();
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Whether a numeric column takes more than one value (a stiffness held constant is not
/// worth a panel).
bool column_varies(const std::string& csv, const std::vector<std::string>& cols,
                   const std::string& name) {
  const auto k = static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
  std::istringstream in(csv);
  std::string text;
  std::getline(in, text);
  std::optional<double> first;
  while (std::getline(in, text)) {
    const std::vector<std::string> f = split_csv_line(text);
    if (k >= f.size()) continue;
    const double v = std::strtod(f[k].c_str(), nullptr);
    if (!first)
      first = v;
    else if (v != *first)
      return true;
  }
  return false;
}

}  // namespace

std::vector<std::string> csv_columns(const std::string& csv) {
  return split_csv_line(csv.substr(0, csv.find('\n')));
}

std::vector<std::pair<std::string, std::string>> render_plot(const PlotSpec& spec,
                                                             const std::string& csv,
                                                             const std::string& stem) {
  std::string dir_template = (fs::temp_directory_path() / "vsaopt-plot-XXXXXX").string();
  if (::mkdtemp(dir_template.data()) == nullptr)
    throw std::runtime_error("plot: cannot create a temporary folder");
  const fs::path dir = dir_template;
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};
  const fs::path data = dir / "data.csv", script = dir / "plot.gp", log = dir / "gnuplot.log";
  std::ofstream(data, std::ios::binary) << csv;
  const std::vector<std::string> columns = csv_columns(csv);
  {
    std::ofstream out(script);
    out << program(spec, columns, data.string(), "pngcairo", (dir / "out.png").string())
        << program(spec, columns, data.string(), "svg dynamic", (dir / "out.svg").string());
  }
  const std::string command =
      "gnuplot " + quote(script.string()) + " > " + quote(log.string()) + " 2>&1";
  if (std::system(command.c_str()) != 0) {
    std::string why = read_file(log);
    if (why.size() > 400) why = why.substr(0, 400) + " …";
    throw std::runtime_error("plot " + stem +
                             ": gnuplot failed (is gnuplot-nox installed?): " + why);
  }
  return {{stem + ".png", read_file(dir / "out.png")}, {stem + ".svg", read_file(dir / "out.svg")}};
}

PlotSpec paper_plot(const repro::FigureData& f) {
  const std::string& n = f.file_name;
  const std::string t = "t [s]";
  if (n == "fig03.csv")
    return {"Fig. 3: case A, adjoints, states and input (PMP)",
            {{t, "u [rad/s]", {line("t", "u", "u = θ̇"), line("t", "switching_function", "λ₁")}},
             {t, "θ, q [rad]", {line("t", "theta", "θ"), line("t", "q", "q")}},
             {t, "q̇ [rad/s]", {line("t", "q_dot", "q̇")}},
             {t,
              "costates",
              {line("t", "lambda_theta", "λ₁"), line("t", "lambda_q", "λ₂"),
               line("t", "lambda_q_dot", "λ₃")}}}};
  if (n == "fig04.csv")
    return {"Fig. 4: motor velocity after a step of the command",
            {{t,
              "θ̇ [rad/s]",
              {line("t", "u", "θ̇_{d}"), line("t", "theta_dot_pt1", "PT1 (case B)"),
               line("t", "theta_dot_pt2", "PT2 (case C)"),
               line("t", "theta_dot_pt2_jtf", "PT2 + τ_{J} feedback (D)")}}}};
  if (n == "fig05.csv")
    return {"Fig. 5: case E, |φ| ≤ φ_{max} (collocation)",
            {{t,
              "[rad/s]",
              {line("t", "u", "θ̇_{d}"), line("t", "theta_dot", "θ̇"), line("t", "q_dot", "q̇")}},
             {t,
              "φ [rad]",
              {line("t", "phi", "φ"), line("t", "phi_max", "+φ_{max}"),
               line("t", "phi_max", "−φ_{max}", -1.0)}},
             {t,
              "costate, switching function",
              {line("t", "lambda_q_dot", "λ_{q̇}"), line("t", "switching_function", "∂H/∂u")}}}};
  if (n == "fig06.csv") {
    const std::string k = "K_{J} [N m/rad]";
    Series c1 = line("k_j", "q_dot_constant_1", "K_{J} constant"),
           c2 = line("k_j", "q_dot_constant_2", "K_{J} constant");
    c1.points = c2.points = true;
    return {"Fig. 6 counterpart: when adjusting the stiffness pays",
            {{k, "q̇(t_{f}) [rad/s]", {c1, line("k_j", "q_dot_variable_1", "K_{J}(t) an input")}},
             {k, "q̇(t_{f}) [rad/s]", {c2, line("k_j", "q_dot_variable_2", "K_{J}(t) an input")}},
             {k,
              "φ_{max} [rad]",
              {line("k_j", "phi_max_1", "design 1: constant"),
               line("k_j", "phi_max_2", "design 2: falling with K_{J}")}}}};
  }
  if (n == "fig07.csv" || n == "fig08.csv") {
    const bool gain = n == "fig08.csv";
    Panel p{"θ̇_{d} [°/s]", gain ? "speed gain q̇(t_{f})/θ̇_{d}" : "q̇(t_{f}) [°/s]", {}};
    for (int s : {3, 6, 9, 12, 15}) {
      const std::string col = (gain ? "gain_sigma_" : "q_dot_deg_s_sigma_") + std::to_string(s);
      Series ser = line("motor_velocity_deg_s", col, "σ = " + std::to_string(s) + "°");
      ser.points = true;
      p.series.push_back(ser);
    }
    return {gain ? "Fig. 8: speed gain, QA-joint, one back-swing"
                 : "Fig. 7: final link velocity, QA-joint, one back-swing",
            {p}};
  }
  if (n == "fig09.csv")
    return {
        "Fig. 9: QA throws",
        {{t,
          "q̇ [°/s]",
          {line("t_a", "q_dot_a", "60°/s, σ = 3°", kDeg),
           line("t_b", "q_dot_b", "100°/s, σ = 11°", kDeg)}},
         {t,
          "φ [°]",
          {line("t_a", "phi_a", "60°/s, σ = 3°", kDeg),
           line("t_b", "phi_b", "100°/s, σ = 11°", kDeg)}},
         {t,
          "τ_{J} [N m]",
          {line("t_a", "tau_j_a", "60°/s, σ = 3°"), line("t_b", "tau_j_b", "100°/s, σ = 11°")}}}};
  if (n == "fig10.csv")
    return {"Fig. 10: link velocity with and without stiffness adjustment (σ = 9°, 100°/s)",
            {{t,
              "q̇ [°/s]",
              {line("t_constant", "q_dot_constant", "σ constant", kDeg),
               line("t_adjusted", "q_dot_adjusted", "law (47)", kDeg)}}}};
  if (n == "fig11.csv")
    return {"Fig. 11: deflection, joint torque and σ with and without adjustment",
            {{t,
              "[°]",
              {line("t_constant", "phi_constant", "φ, σ constant", kDeg),
               line("t_adjusted", "phi_adjusted", "φ, law (47)", kDeg),
               line("t_adjusted", "sigma_adjusted", "σ, law (47)", kDeg)}},
             {t,
              "τ_{J} [N m]",
              {line("t_constant", "tau_j_constant", "σ constant"),
               line("t_adjusted", "tau_j_adjusted", "law (47)")}}}};
  if (n == "figA1.csv")
    return {"Fig. A.1: the switching function of the stiffness during adjustment",
            {{t, "λ*", {line("t", "lambda_star", "λ* = λ_{q̇}/M − λ_{θ̇}/B")}},
             {t, "∂H/∂σ", {line("t", "dH_dsigma", "∂H/∂σ")}}}};
  throw std::invalid_argument("no plot layout for " + n);
}

/// The task's marks on a trajectory, from summary.json: q's range and a hitting position as
/// constant columns, and a thrown ball's flight (x, y) from its release as rows of their own.
struct TaskMarks {
  std::optional<std::pair<double, double>> range;
  std::optional<double> target;
  std::vector<std::pair<double, double>> flight;  ///< (x, y) [m] from release to landing
};

TaskMarks task_marks(const std::string& summary) {
  TaskMarks m;
  if (summary.empty()) return m;
  const nlohmann::json j = nlohmann::json::parse(summary, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return m;
  auto number = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : NAN; };
  if (j.contains("range") && j["range"].is_array() && j["range"].size() == 2)
    m.range = {number(j["range"][0]), number(j["range"][1])};
  if (j.contains("target_position")) m.target = number(j["target_position"]);
  if (j.contains("release") && j.contains("ball")) {
    const double q = number(j["release"]["angle"]), v = number(j["release"]["speed"]);
    const double r = number(j["ball"]["radius"]), h = number(j["ball"]["height"]),
                 g = number(j["ball"]["gravity"]);
    const double x0 = r * std::sin(q), y0 = h - r * std::cos(q);
    const double vx = v * std::cos(q), vy = v * std::sin(q);
    const double flight_time = (vy + std::sqrt(vy * vy + 2.0 * g * y0)) / g;
    if (std::isfinite(flight_time))
      for (int k = 0; k <= 100; ++k) {
        const double t = flight_time * k / 100.0;
        m.flight.emplace_back(x0 + vx * t, y0 + vy * t - 0.5 * g * t * t);
      }
  }
  return m;
}

/// The trajectory's CSV with the marks' columns appended (q_min, q_max, target on every row;
/// the flight on rows of its own, every trajectory column `nan` there, which gnuplot skips).
std::string with_marks(const std::string& csv, const TaskMarks& m) {
  std::istringstream in(csv);
  std::ostringstream out;
  std::string text;
  std::getline(in, text);
  const std::size_t columns = split_csv_line(text).size();
  out << text << ",q_min,q_max,target,flight_x,flight_y,release_x,release_y\n";
  const std::string range = m.range ? fmt(m.range->first) + "," + fmt(m.range->second) : "nan,nan";
  const std::string target = m.target ? fmt(*m.target) : "nan";
  while (std::getline(in, text))
    if (!text.empty()) out << text << "," << range << "," << target << ",nan,nan,nan,nan\n";
  for (std::size_t k = 0; k < m.flight.size(); ++k) {
    for (std::size_t c = 0; c < columns + 3; ++c) out << "nan,";
    out << fmt(m.flight[k].first) << "," << fmt(m.flight[k].second) << ","
        << (k == 0 ? fmt(m.flight[k].first) + "," + fmt(m.flight[k].second) : "nan,nan") << "\n";
  }
  return out.str();
}

/// An arm's trajectory view (output_plot): the joints are the columns origin_x_NAME, in order.
PlotJob arm_trajectory_plot(const std::string& csv, const std::vector<std::string>& cols) {
  std::vector<std::string> names;
  for (const std::string& c : cols)
    if (c.rfind("origin_x_", 0) == 0) names.push_back(c.substr(9));
  auto col = [&](const std::string& c) {
    const auto it = std::find(cols.begin(), cols.end(), c);
    return it == cols.end() ? -1 : static_cast<int>(it - cols.begin());
  };
  const std::string t = "t [s]";
  PlotSpec s{"vsaopt arm trajectory", {}, false};
  Panel commands{t, "motor command θ̇_d [rad/s]", {}}, speeds{t, "link velocity q̇ [rad/s]", {}},
      deflections{t, "deflection φ [rad]", {}};
  for (const std::string& n : names) {
    if (col("u_" + n) >= 0) commands.series.push_back(line("t", "u_" + n, n));
    if (col(n + ".q_dot") >= 0) speeds.series.push_back(line("t", n + ".q_dot", n));
    if (col("phi_" + n) >= 0) deflections.series.push_back(line("t", "phi_" + n, n));
  }
  for (Panel* p : {&commands, &speeds, &deflections})
    if (!p->series.empty()) s.panels.push_back(*p);

  // The stick figure at ten instants: rows of its own after the trajectory's, a `gap` (invalid
  // for gnuplot, so the line breaks) between instants; the tip's velocity as arrows scaled so
  // that the fastest is a quarter of the arm's reach.
  std::vector<std::vector<double>> rows;
  {
    std::istringstream in(csv);
    std::string text;
    std::getline(in, text);
    while (std::getline(in, text)) {
      std::vector<double> r;
      for (const std::string& f : split_csv_line(text))
        r.push_back(std::strtod(f.c_str(), nullptr));
      if (r.size() >= cols.size()) rows.push_back(std::move(r));
    }
  }
  const int tx = col("tip_x"), ty = col("tip_y"), tvx = col("tip_vx"), tvy = col("tip_vy");
  auto point_of = [&](const std::vector<double>& r, std::size_t j) {
    return std::pair{r[static_cast<std::size_t>(col("origin_x_" + names[j]))],
                     r[static_cast<std::size_t>(col("origin_y_" + names[j]))]};
  };
  std::vector<std::size_t> instants;
  constexpr int kInstants = 10;
  for (int k = 0; k < kInstants && !rows.empty(); ++k)
    instants.push_back((rows.size() - 1) * static_cast<std::size_t>(k) / (kInstants - 1));
  double reach = 0.0, fastest = 0.0;
  for (std::size_t r : instants) {
    const auto [x0, y0] = point_of(rows[r], 0);
    if (tx >= 0) {
      const auto [x, y] =
          std::pair{rows[r][static_cast<std::size_t>(tx)], rows[r][static_cast<std::size_t>(ty)]};
      reach = std::max(reach, std::hypot(x - x0, y - y0));
      fastest = std::max(fastest, std::hypot(rows[r][static_cast<std::size_t>(tvx)],
                                             rows[r][static_cast<std::size_t>(tvy)]));
    }
    for (std::size_t j = 0; j < names.size(); ++j) {
      const auto [x, y] = point_of(rows[r], j);
      reach = std::max(reach, std::hypot(x - x0, y - y0));
    }
  }
  const double scale = fastest > 0.0 ? 0.25 * reach / fastest : 0.0;
  std::ostringstream out;
  {
    std::istringstream in(csv);
    std::string text;
    std::getline(in, text);
    out << text << ",stick_x,stick_y,tip_arrow_x,tip_arrow_y,tip_arrow_dx,tip_arrow_dy\n";
    while (std::getline(in, text))
      if (!text.empty()) out << text << ",nan,nan,nan,nan,nan,nan\n";
  }
  const std::string blank = [&] {
    std::string b;
    for (std::size_t c = 0; c < cols.size(); ++c) b += c ? ",nan" : "nan";
    return b;
  }();
  for (std::size_t r : instants) {
    for (std::size_t j = 0; j < names.size(); ++j) {
      const auto [x, y] = point_of(rows[r], j);
      out << blank << ',' << fmt(x) << ',' << fmt(y) << ",nan,nan,nan,nan\n";
    }
    if (tx >= 0) {
      const double x = rows[r][static_cast<std::size_t>(tx)],
                   y = rows[r][static_cast<std::size_t>(ty)];
      out << blank << ',' << fmt(x) << ',' << fmt(y) << ',' << fmt(x) << ',' << fmt(y) << ','
          << fmt(scale * rows[r][static_cast<std::size_t>(tvx)]) << ','
          << fmt(scale * rows[r][static_cast<std::size_t>(tvy)]) << "\n";
    }
    out << blank << ",gap,gap,nan,nan,nan,nan\n";
  }
  Panel stick{"x [m]", "y [m]", {line("stick_x", "stick_y", "arm at 10 instants")}};
  stick.equal_axes = true;
  if (tx >= 0) {
    Series arrows = line("tip_arrow_x", "tip_arrow_y", "tip velocity (scaled)");
    arrows.dx = "tip_arrow_dx";
    arrows.dy = "tip_arrow_dy";
    stick.series.push_back(arrows);
  }
  s.panels.push_back(stick);
  return {s, out.str()};
}

PlotJob output_plot(const std::string& kind, const std::string& csv, const std::string& summary) {
  const std::vector<std::string> cols = csv_columns(csv);
  auto has = [&](const std::string& c) {
    return std::find(cols.begin(), cols.end(), c) != cols.end();
  };
  if (kind == "trajectory.csv" && !cols.empty() &&
      std::any_of(cols.begin(), cols.end(),
                  [](const std::string& c) { return c.rfind("origin_x_", 0) == 0; }))
    return arm_trajectory_plot(csv, cols);
  if (kind == "trajectory.csv") {
    const std::string t = "t [s]";
    PlotSpec s{"vsaopt trajectory", {}, false};
    s.panels.push_back({t, "[rad/s]", {line("t", "u", "u = θ̇_d"), line("t", "q_dot", "q̇")}});
    s.panels.push_back({t, "φ [rad]", {line("t", "phi", "φ")}});
    const TaskMarks marks = task_marks(summary);
    if (marks.range || marks.target || !marks.flight.empty()) {
      Panel q{t, "q [rad]", {line("t", "q", "q")}};
      if (marks.range) {
        q.series.push_back(line("t", "q_min", "joint range"));
        q.series.push_back(line("t", "q_max", "joint range"));
      }
      if (marks.target) q.series.push_back(line("t", "target", "hitting position"));
      s.panels.push_back(q);
    }
    if (!marks.flight.empty()) {
      Series release = line("release_x", "release_y", "release");
      release.points = true;
      s.panels.push_back(
          {"x [m]", "y [m] (floor at 0)", {line("flight_x", "flight_y", "ball"), release}});
    }
    if (has("stiffness") && column_varies(csv, cols, "stiffness"))
      s.panels.push_back({t, "stiffness variable", {line("t", "stiffness", "K_J or σ")}});
    Panel costates{t, "costates", {}};
    for (const std::string& c : cols)
      if (c.rfind("lambda_", 0) == 0) costates.series.push_back(line("t", c, c));
    if (!costates.series.empty()) s.panels.push_back(costates);
    if (has("switching_function"))
      s.panels.push_back({t, "∂H/∂u", {line("t", "switching_function", "switching function")}});
    return {s, marks.range || marks.target || !marks.flight.empty() ? with_marks(csv, marks) : csv};
  }
  if (kind == "sweep.csv") {
    const auto status = std::find(cols.begin(), cols.end(), "status");
    const auto axes = static_cast<std::size_t>(status - cols.begin());
    if (status == cols.end() || axes == 0)
      throw std::invalid_argument("sweep.csv: no swept keys before the 'status' column");
    const auto col_of = [&](const std::string& c) {
      return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), c) - cols.begin());
    };
    const std::size_t obj = col_of("objective_deg_s"), gain = col_of("speed_gain");
    // Swept values carry units ("65deg/s"): the number is plotted, the unit labels the axis.
    // Points without an answer (infeasible, failed, out of time) are left out and counted in
    // the title; the curves are ordered by the second key's value (2, 4, 10, not 10, 2, 4).
    std::string x_unit;
    std::vector<std::pair<std::string, std::vector<std::vector<double>>>> groups;
    int left_out = 0, total = 0;
    std::istringstream in(csv);
    std::string text;
    std::getline(in, text);
    while (std::getline(in, text)) {
      const std::vector<std::string> f = split_csv_line(text);
      if (f.size() < cols.size()) continue;
      ++total;
      const std::optional<ocp::Status> st = ocp::status_from_string(f[axes]);
      if (!st || !ocp::answered(*st)) {
        ++left_out;
        continue;
      }
      char* end = nullptr;
      const double x = std::strtod(f[0].c_str(), &end);
      if (x_unit.empty()) x_unit = end;
      const std::string group = axes > 1 ? f[1] : "";
      auto it = std::find_if(groups.begin(), groups.end(),
                             [&](const auto& g) { return g.first == group; });
      if (it == groups.end()) it = groups.insert(groups.end(), {group, {}});
      it->second.push_back(
          {x, std::strtod(f[obj].c_str(), nullptr), std::strtod(f[gain].c_str(), nullptr)});
    }
    std::stable_sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) {
      char *ea = nullptr, *eb = nullptr;
      const double va = std::strtod(a.first.c_str(), &ea), vb = std::strtod(b.first.c_str(), &eb);
      const bool na = ea != a.first.c_str(), nb = eb != b.first.c_str();
      if (na && nb) return va < vb;
      return na && !nb;  // numbers first, words in the order they came
    });
    std::ostringstream data;
    data << "x";
    PlotSpec s{left_out == 0 ? "vsaopt sweep"
                             : "vsaopt sweep (" + std::to_string(left_out) + " of " +
                                   std::to_string(total) + " points without an answer, left out)",
               {},
               false};
    const std::string x_label = cols[0] + (x_unit.empty() ? "" : " [" + x_unit + "]");
    Panel po{x_label, "q̇(t_f) [°/s]", {}}, pg{x_label, "speed gain", {}};
    int g = 0;
    for (const auto& [name, rows] : groups) {
      const std::string label = axes > 1 ? cols[1] + " = " + name : "objective";
      data << ",obj" << g << ",gain" << g;
      Series a = line("x", "obj" + std::to_string(g), label),
             b = line("x", "gain" + std::to_string(g), label);
      a.points = b.points = true;
      po.series.push_back(a);
      pg.series.push_back(b);
      ++g;
    }
    data << "\n";
    // One row per (group, point): the other groups' columns are NaN, so each curve is its own.
    int k = 0;
    for (const auto& [name, rows] : groups) {
      for (const auto& r : rows) {
        data << fmt(r[0]);
        for (int j = 0; j < g; ++j)
          data << ',' << (j == k ? fmt(r[1]) : "nan") << ',' << (j == k ? fmt(r[2]) : "nan");
        data << "\n";
      }
      ++k;
    }
    s.panels = {po, pg};
    return {s, data.str()};
  }
  throw std::invalid_argument(kind + ": vsaopt plot knows trajectory.csv and sweep.csv");
}

}  // namespace vsaopt::io
