// Sweeps: value syntax, grid expansion through the loader, parallel runs that record failures.

#include <gtest/gtest.h>

#include <fstream>
#include <numbers>
#include <sstream>

#include "vsaopt/io/input_error.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::sweep {
namespace {

TEST(Sweep, ListsAndRangesKeepTheirUnits) {
  const Axis a = parse_axis("joint.spring.sigma=3,6,9deg");
  EXPECT_EQ(a.key, "joint.spring.sigma");
  EXPECT_EQ(a.values, (std::vector<std::string>{"3 deg", "6 deg", "9 deg"}));
  const Axis r = parse_axis("control.motor_velocity=20deg/s:140deg/s:40deg/s");
  EXPECT_EQ(r.values, (std::vector<std::string>{"20 deg/s", "60 deg/s", "100 deg/s", "140 deg/s"}));
  EXPECT_EQ(parse_axis("horizon.final_time=0.1:0.3:0.1").values.size(), 3u);  // stop included
  EXPECT_EQ(parse_axis("x=1 rad,2 deg").values, (std::vector<std::string>{"1 rad", "2 deg"}));
}

TEST(Sweep, BadSpecificationsAreInputErrors) {
  for (const char* bad : {"no_equals", "=1,2", "k=", "k=a:b:c", "k=1,,2", "k=1:2", "k=2:1:0.5",
                          "k=1:2:0", "k=1deg:2rad:1deg"})
    EXPECT_THROW(parse_axis(bad), io::InputError) << bad;
}

const std::string kQaThrow =
    "joint: {preset: qa_joint}\ncontrol: {motor_velocity: 65 deg/s}\n"
    "horizon: {final_time: 0.38}\nsolver: {switches: 1}\nsimulation: {samples: 11}\n";

TEST(Sweep, GridPointsAreValidatedProblems) {
  const auto points = expand(kQaThrow, "qa.yaml",
                             {parse_axis("control.motor_velocity=40,80deg/s"),
                              parse_axis("joint.spring.sigma=3,9,15deg")});
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[0].values, (std::vector<std::string>{"40 deg/s", "3 deg"}));
  EXPECT_EQ(points[5].values, (std::vector<std::string>{"80 deg/s", "15 deg"}));
  EXPECT_DOUBLE_EQ(points[5].problem.motor_velocity.max, 80 * std::numbers::pi / 180);
  EXPECT_DOUBLE_EQ(points[5].problem.joint.spring.sigma, 15 * std::numbers::pi / 180);
  EXPECT_THROW(expand(kQaThrow, "qa.yaml", {parse_axis("horizon.final_time=0.3,-1")}),
               io::InputError);
  EXPECT_THROW(expand(kQaThrow, "qa.yaml", {parse_axis("joint.spring.sigmaa=3deg")}),
               io::InputError);
}

TEST(Sweep, ABracketedValueIsOneListValue) {
  // A free t_f through --set (and Python's with_values): one value, a YAML list in the text.
  const Axis a = parse_axis("horizon.final_time=[0.15, 0.5]");
  EXPECT_EQ(a.values, (std::vector<std::string>{"[0.15, 0.5]"}));
  const ocp::Problem p = with_settings(kQaThrow, "qa.yaml", {{a.key, a.values.front()}});
  ASSERT_TRUE(p.final_time_range.has_value());
  EXPECT_DOUBLE_EQ(p.final_time_range->min, 0.15);
  EXPECT_DOUBLE_EQ(p.final_time_range->max, 0.5);
  EXPECT_FALSE(with_settings(kQaThrow, "qa.yaml", {}).final_time_range.has_value());
  for (const char* bad : {"[0.15, [1]]", "[0.15, {a: 1}]", "[0.15,"}) {
    try {
      with_settings(kQaThrow, "qa.yaml", {{"horizon.final_time", bad}});
      ADD_FAILURE() << bad;
    } catch (const io::InputError& e) {
      EXPECT_EQ(e.key(), "horizon.final_time") << bad;
    }
  }
  // Brackets that do not close at the end are a scalar, refused by the loader as usual.
  EXPECT_THROW(with_settings(kQaThrow, "qa.yaml", {{"horizon.final_time", "[0.15"}}),
               io::InputError);
}

TEST(Sweep, ListValuesAreAxesAndQuotedFieldsOfTheCsv) {
  const Axis a = parse_axis("horizon.final_time=[0.3, 0.5],[0.35, 0.6]");
  EXPECT_EQ(a.values, (std::vector<std::string>{"[0.3, 0.5]", "[0.35, 0.6]"}));
  for (const char* bad : {"k=[1, 2],", "k=[1, 2] [3, 4]", "k=[1, 2],3", "k=[1, 2"})
    EXPECT_THROW(parse_axis(bad), io::InputError) << bad;
  const auto points = expand(kQaThrow, "qa.yaml", {a, parse_axis("joint.spring.sigma=3,9deg")});
  ASSERT_EQ(points.size(), 4u);
  EXPECT_DOUBLE_EQ(points[3].problem.final_time_range->max, 0.6);
  // The CSV quotes a list value: every row has the header's number of fields.
  std::vector<Row> rows(points.size());
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].values = points[i].values;
  std::istringstream csv(to_csv({a, parse_axis("joint.spring.sigma=3,9deg")}, rows));
  auto fields = [](const std::string& line) {  // commas outside quotes, + 1
    std::size_t n = 1;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      n += c == ',' && !quoted;
    }
    return n;
  };
  std::string header, line;
  std::getline(csv, header);
  for (int r = 0; std::getline(csv, line); ++r) {
    EXPECT_EQ(fields(line), fields(header)) << line;
    EXPECT_EQ(line.rfind(r < 2 ? "\"[0.3, 0.5]\"," : "\"[0.35, 0.6]\",", 0), 0u) << line;
  }
}

TEST(Sweep, FailedPointsAreRowsNotAborts) {
  const auto points = expand(kQaThrow, "qa.yaml", {parse_axis("simulation.max_steps=10,200000")});
  const auto rows = run(points);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].solution.status, ocp::Status::failed);
  EXPECT_TRUE(std::isnan(rows[0].solution.objective));
  EXPECT_TRUE(ocp::answered(rows[1].solution.status)) << rows[1].solution.message;
  EXPECT_GT(rows[1].speed_gain, 2.5);
  const std::string csv = to_csv({parse_axis("simulation.max_steps=10,200000")}, rows);
  std::istringstream in(csv);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header.rfind("simulation.max_steps,status,method,objective,", 0), 0u) << header;
  EXPECT_EQ(first.rfind("10,failed,", 0), 0u) << first;
}

// Parallel and serial give the same numbers: the points share nothing.
TEST(Sweep, ParallelRunsMatchOneByOne) {
  const auto axis = parse_axis("control.motor_velocity=50,60,70,80deg/s");
  const auto points = expand(kQaThrow, "qa.yaml", {axis});
  const auto together = run(points);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto alone = run({points[i]});
    EXPECT_EQ(alone[0].solution.objective, together[i].solution.objective) << i;
  }
}

// Issue 19, item 5: words can be swept (methods, levels, model names), and the CSV records them.
TEST(Sweep, WordsAreSweptAsTheyAreWritten) {
  const Axis a = parse_axis("solver.method=auto, collocation");
  EXPECT_EQ(a.values, (std::vector<std::string>{"auto", "collocation"}));
  const auto points = expand(kQaThrow, "qa.yaml", {a});
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].problem.solver.method, ocp::SolverMethod::automatic);
  EXPECT_EQ(points[1].problem.solver.method, ocp::SolverMethod::collocation);
  try {
    expand(kQaThrow, "qa.yaml", {parse_axis("solver.method=auto,magic")});
    ADD_FAILURE() << "accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.method: expected one of"), std::string::npos)
        << e.what();
  }
  std::vector<Row> rows(2);
  rows[0].values = points[0].values;
  rows[1].values = points[1].values;
  const std::string csv = to_csv({a}, rows);
  EXPECT_NE(csv.find("\nauto,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\ncollocation,"), std::string::npos) << csv;
}

}  // namespace
}  // namespace vsaopt::sweep
