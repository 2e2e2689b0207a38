// `vsaopt reproduce` and `vsaopt plot`: valid images with the paper's layout, a report whose
// numbers are the solvers' outputs, plausible figure data.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>

#include "support/cli_run.hpp"
#include "vsaopt/io/plots.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/io/report.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"

namespace vsaopt {
namespace {

namespace fs = std::filesystem;
using testing::run;

bool is_png(const std::string& bytes) { return bytes.rfind("\x89PNG\r\n\x1a\n", 0) == 0; }
bool is_svg(const std::string& bytes) {
  return bytes.find("<svg") != std::string::npos && bytes.find("</svg>") != std::string::npos;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The CSV as numbers: header, then rows ("nan" read as NaN).
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Table read_table(const fs::path& p) {
  Table t;
  const std::string text = slurp(p);
  t.columns = io::csv_columns(text);
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');)
      row.push_back(std::strtod(c.c_str(), nullptr));
    EXPECT_EQ(row.size(), t.columns.size()) << p;
    t.rows.push_back(row);
  }
  return t;
}

TEST(Plots, PaperFiguresRenderAsValidPngAndSvg) {
  for (const repro::FigureData& f : {repro::figure_3(), repro::figure_4()}) {
    const auto files = io::render_plot(io::paper_plot(f), f.to_csv(), "fig");
    ASSERT_EQ(files.size(), 2u);
    EXPECT_TRUE(is_png(files[0].second)) << f.file_name;
    EXPECT_TRUE(is_svg(files[1].second)) << f.file_name;
    EXPECT_GT(files[0].second.size(), 10000u) << f.file_name;  // a drawn figure, not a blank page
  }
  // Every figure vsaopt knows has a layout.
  for (const std::string& name : repro::figure_names()) {
    repro::FigureData f;
    f.file_name = (name == "A1" ? std::string("figA1")
                                : "fig" + std::string(name.size() == 1 ? "0" : "") + name) +
                  ".csv";
    EXPECT_NO_THROW(io::paper_plot(f)) << name;
  }
  repro::FigureData unknown;
  unknown.file_name = "fig99.csv";
  EXPECT_THROW(io::paper_plot(unknown), std::invalid_argument);
}

TEST(Plots, MissingColumnIsAClearError) {
  repro::FigureData f = repro::figure_4();
  f.columns[2] = "renamed";
  try {
    io::render_plot(io::paper_plot(f), f.to_csv(), "fig04");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("theta_dot_pt1"), std::string::npos) << e.what();
  }
}

TEST(Plots, PlotCommandDrawsSolveAndSweepOutputs) {
  const fs::path dir = fs::path(::testing::TempDir()) / "vsaopt_plot_solve";
  fs::remove_all(dir);
  const std::string examples = VSAOPT_SOURCE_DIR "/examples/";
  ASSERT_EQ(run("solve " + examples + "case_d.yaml --out " + dir.string()).status, 0);
  const auto r = run("plot " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(is_png(slurp(dir / "trajectory.png")));
  EXPECT_TRUE(is_svg(slurp(dir / "trajectory.svg")));

  const fs::path sweep = fs::path(::testing::TempDir()) / "vsaopt_plot_sweep";
  fs::remove_all(sweep);
  ASSERT_EQ(run("sweep " + examples +
                "case_d.yaml --set control.motor_velocity=1,2,3 --set horizon.final_time=0.6,1.2 "
                "--out " +
                sweep.string())
                .status,
            0);
  const auto s = run("plot " + sweep.string());
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_TRUE(is_png(slurp(sweep / "sweep.png")));

  const fs::path empty = fs::path(::testing::TempDir()) / "vsaopt_plot_empty";
  fs::create_directories(empty);
  const auto e = run("plot " + empty.string());
  EXPECT_EQ(e.status, 2);
  EXPECT_NE(e.err.find("neither trajectory.csv nor sweep.csv"), std::string::npos) << e.err;
}

// Issue 19, item 7: points without an answer are left out and counted in the title, and the
// curves of the second key come in numeric order (they came as text: 10, 2, 4).
TEST(Plots, SweepPlotLeavesOutUnansweredPointsAndOrdersCurvesByValue) {
  const std::string header =
      "control.motor_velocity,solver.switches,status,method,objective,objective_deg_s,"
      "speed_gain,final_time,switches,switch_times,max_abs_deflection,deflection_excess,"
      "solve_time_s,iterations,message\n";
  auto row = [](const char* v, const char* n, const char* status) {
    return std::string(v) + "," + n + "," + status +
           ",switching_time,1,57.3,1,0.5,1,0.1,0.1,-0.01,0.01,10,\"\"\n";
  };
  const std::string csv = header + row("1 rad/s", "10", "converged") +
                          row("1 rad/s", "2", "suboptimal") + row("1 rad/s", "4", "infeasible") +
                          row("2 rad/s", "4", "converged") + row("2 rad/s", "2", "time_limit");
  const io::PlotJob job = io::output_plot("sweep.csv", csv);
  EXPECT_NE(job.spec.title.find("2 of 5 points without an answer, left out"), std::string::npos)
      << job.spec.title;
  ASSERT_EQ(job.spec.panels.size(), 2u);
  std::vector<std::string> labels;
  for (const io::Series& series : job.spec.panels[0].series) labels.push_back(series.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"solver.switches = 2", "solver.switches = 4",
                                              "solver.switches = 10"}));
  // Three points drawn: one row each in the data (the header first).
  EXPECT_EQ(std::count(job.csv.begin(), job.csv.end(), '\n'), 1 + 3);
}

// A throw's trajectory view (issue 15): q with the joint range, and the ball's flight from the
// release in summary.json, landing at the distance it reports.
TEST(Plots, TrajectoryPlotShowsTheRangeAndTheBallsFlight) {
  const std::string csv = "t,u,q,q_dot,phi\n0,1,0,0,0\n0.5,1,0.4,3,0.1\n";
  const std::string summary =
      R"({"range": [-1.0, 1.0], "release": {"angle": 0.4, "speed": 0.9, "distance": 0.0},)"
      R"( "ball": {"radius": 0.3, "height": 1.0, "gravity": 9.81}})";
  const io::PlotJob job = io::output_plot("trajectory.csv", csv, summary);
  ASSERT_EQ(job.spec.panels.size(), 4u);  // velocities, φ, q with its range, the flight
  EXPECT_EQ(job.spec.panels[2].series.size(), 3u);
  EXPECT_EQ(job.spec.panels[3].x_label, "x [m]");
  // Two trajectory rows and 101 flight rows after the header; the last one on the floor.
  std::vector<std::string> lines;
  std::istringstream in(job.csv);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 1u + 2u + 101u);
  const std::string last = lines.back();
  const auto fields = [&] {
    std::vector<std::string> f;
    std::istringstream row(last);
    for (std::string c; std::getline(row, c, ',');) f.push_back(c);
    return f;
  }();
  ASSERT_EQ(fields.size(), 5u + 7u);
  EXPECT_NEAR(std::stod(fields[9]), 0.0, 1e-12);  // flight_y at landing
  // Without a summary the view is as before: three panels' worth of data, untouched.
  EXPECT_EQ(io::output_plot("trajectory.csv", csv).csv, csv);
}

TEST(Report, TablesCarryTheRunsNumbersAndTheErrata) {
  repro::PaperRun run;
  run.cases.push_back(
      {"A", "model a", "pmp", "q̇ = 7.843854 rad/s", "eq. (10)", "agrees", "why | not"});
  run.claims.push_back({"claim", "m", "x", "266.0°/s", "\"quoted\"", "differs", ""});
  run.parameters.push_back({"K_P", "1e5 N m/rad", true});
  run.steps.push_back({"step one", 1.5});
  run.figures.push_back(repro::figure_4());
  const std::string md = io::paper_report(run, "2026-12-12 00:00 UTC");
  EXPECT_NE(
      md.find("| A | model a | pmp | q̇ = 7.843854 rad/s | eq. (10) | **agrees** | why \\| not |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("K_P ✱"), std::string::npos);
  EXPECT_NE(md.find("![fig04](fig04.png)"), std::string::npos);
  EXPECT_NE(md.find("| step one | 1.50 s |"), std::string::npos);
  EXPECT_NE(md.find("E1"), std::string::npos);  // the errata list is included
  EXPECT_NE(md.find("2026-12-12 00:00 UTC"), std::string::npos);
}

// The whole reproduction, end to end (~40 s). Skipped in the sanitizer build, where it would
// take ~15 min; its parts run there (the tests above, test_figures, test_collocation).
TEST(Reproduce, WritesEveryFigureAndAReportWithTheSolversNumbers) {
#ifdef VSAOPT_SANITIZER_BUILD
  GTEST_SKIP() << "end-to-end reproduction is too slow under ASan; its parts are tested";
#endif
  const fs::path dir = fs::path(::testing::TempDir()) / "vsaopt_reproduce";
  fs::remove_all(dir);
  const auto r = run("reproduce --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("[12/12]"), std::string::npos) << "progress lines";
  for (const char* stem :
       {"fig03", "fig04", "fig05", "fig06", "fig07", "fig08", "fig09", "fig10", "fig11", "figA1"}) {
    EXPECT_TRUE(is_png(slurp(dir / (std::string(stem) + ".png")))) << stem;
    EXPECT_TRUE(is_svg(slurp(dir / (std::string(stem) + ".svg")))) << stem;
    EXPECT_TRUE(fs::exists(dir / (std::string(stem) + ".csv"))) << stem;
  }
  // Fig. 5: the deflection within its limit (up to the discretization between points: the
  // collocation points themselves satisfy it to IPOPT's tolerance).
  const Table f5 = read_table(dir / "fig05.csv");
  for (const auto& row : f5.rows)
    EXPECT_LE(std::abs(row[f5.col("phi")]), row[f5.col("phi_max")] + 1e-7);
  // Fig. 7/8: every plotted throw releases the link faster than the motor (NaN = none).
  const Table f8 = read_table(dir / "fig08.csv");
  int finite = 0;
  for (const auto& row : f8.rows)
    for (std::size_t k = 1; k < row.size(); ++k)
      if (std::isfinite(row[k])) {
        EXPECT_GE(row[k], 1.0);
        ++finite;
      }
  EXPECT_GT(finite, 60);
  // Fig. 9: at release the link is faster than the motor (the paper: about twice).
  const Table f9 = read_table(dir / "fig09.csv");
  const double deg = std::numbers::pi / 180.0;
  EXPECT_GT(f9.rows.back()[f9.col("q_dot_a")], 60 * deg);
  EXPECT_GT(f9.rows.back()[f9.col("q_dot_b")], 100 * deg);
  // Fig. 10: adjustment helps.
  const Table f10 = read_table(dir / "fig10.csv");
  double best_constant = 0, best_adjusted = 0;
  for (const auto& row : f10.rows) {
    best_constant = std::max(best_constant, row[f10.col("q_dot_constant")]);
    best_adjusted = std::max(best_adjusted, row[f10.col("q_dot_adjusted")]);
  }
  EXPECT_GT(best_adjusted, best_constant);

  // The report's numbers are the solvers' outputs: case A and D by PMP here and in the report,
  // the adjustment's release velocities as in Fig. 10's data.
  const std::string md = slurp(dir / "report.md");
  const std::string examples = VSAOPT_SOURCE_DIR "/examples/";
  for (const char* c : {"case_a", "case_d"}) {
    const ocp::Solution s = pmp::solve_pmp(io::load_problem(examples + c + ".yaml"));
    char buf[64];
    std::snprintf(buf, sizeof buf, "q̇(t_f) = %.6f rad/s", s.objective);
    EXPECT_NE(md.find(buf), std::string::npos) << c << ": " << buf;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f°/s → %.1f°/s",
                f10.rows.back()[f10.col("q_dot_constant")] / deg, best_adjusted / deg);
  EXPECT_NE(md.find(buf), std::string::npos) << buf;
  for (const char* item : {"| A |", "| B |", "| C |", "| D |", "| E |", "| F |", "| G |", "| H |"})
    EXPECT_NE(md.find(item), std::string::npos) << item;
  // Footnote 10 quantified: the slower the stiffness actuator, the less the law (47) gains, and
  // never more than the ideal actuator.
  std::smatch ideal;
  ASSERT_TRUE(std::regex_search(md, ideal, std::regex("°/s \\(\\+([0-9]+) %\\); through")));
  std::vector<int> gains;
  const std::regex lagged("([0-9]+) ms: \\+([0-9]+) %");
  for (auto it = std::sregex_iterator(md.begin(), md.end(), lagged); it != std::sregex_iterator();
       ++it)
    gains.push_back(std::stoi((*it)[2]));
  ASSERT_EQ(gains.size(), 4u) << "5, 10, 20, 50 ms";
  EXPECT_LE(gains[0], std::stoi(ideal[1]));
  for (std::size_t k = 1; k < gains.size(); ++k) EXPECT_LT(gains[k], gains[k - 1]);
}

}  // namespace
}  // namespace vsaopt
