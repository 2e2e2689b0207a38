// Sweep journals, shards and merges (issue 18): what a kill leaves is read back exactly, a cut
// line is skipped, a bad one named, every grid point is in exactly one shard.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "vsaopt/io/input_error.hpp"
#include "vsaopt/sweep/journal.hpp"
#include "vsaopt/sweep/shard.hpp"

namespace vsaopt::sweep {
namespace {

namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  return (fs::path(::testing::TempDir()) / ("vsaopt_journal_" + name)).string();
}

Row some_row(std::size_t index) {
  Row r;
  r.index = index;
  r.values = {std::to_string(index) + " deg/s", "[0.15, 0.8]"};
  r.solution.status = ocp::Status::converged;
  r.solution.method = "switching_time";
  r.solution.objective = 1.0 / 3.0 + static_cast<double>(index);  // needs all 17 digits
  r.speed_gain = 2.0 / 7.0;
  r.solution.final_time = 0.38;
  r.solution.switch_times = {0.1, 0.2 + 1e-13};
  r.solution.max_abs_deflection = 0.157;
  r.solution.deflection_excess = -INFINITY;  // no limit: written as "-inf"
  r.solution.solve_time_s = 0.25;
  r.solution.iterations = 42;
  r.solution.message = "a \"quoted\", message\nwith a newline and 6\u00b0";
  return r;
}

JournalHeader some_header(std::size_t points, Shard shard = {}) {
  return {"qa.yaml",
          "0123456789abcdef",
          points,
          {"control.motor_velocity", "horizon.final_time"},
          shard};
}

void expect_same(const Row& a, const Row& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.solution.status, b.solution.status);
  EXPECT_EQ(a.solution.method, b.solution.method);
  // Exactly: a resumed sweep's rows must equal an uninterrupted run's.
  EXPECT_EQ(a.solution.objective, b.solution.objective);
  EXPECT_EQ(a.speed_gain, b.speed_gain);
  EXPECT_EQ(a.solution.switch_times, b.solution.switch_times);
  EXPECT_EQ(a.solution.deflection_excess, b.solution.deflection_excess);
  EXPECT_EQ(a.solution.iterations, b.solution.iterations);
  EXPECT_EQ(a.solution.message, b.solution.message);
}

TEST(SweepJournal, RowsComeBackExactlyWithNonFiniteNumbers) {
  const std::string path = temp_path("round_trip");
  {
    JournalWriter w = JournalWriter::create(path, some_header(10));
    w.append(some_row(3));
    Row failed = some_row(7);
    failed.solution.status = ocp::Status::failed;
    failed.solution.objective = std::nan("");
    failed.speed_gain = std::nan("");
    w.append(failed);
    w.mark_complete();
  }
  const auto c = read_journal(path);
  ASSERT_TRUE(c);
  EXPECT_TRUE(c->complete);
  EXPECT_EQ(c->header.keys, some_header(10).keys);
  EXPECT_EQ(c->header.points, 10u);
  ASSERT_EQ(c->rows.size(), 2u);
  expect_same(c->rows.at(3), some_row(3));
  EXPECT_TRUE(std::isnan(c->rows.at(7).solution.objective));
  EXPECT_EQ(c->rows.at(7).solution.status, ocp::Status::failed);
  EXPECT_EQ(to_csv(axes_named(c->header.keys), {c->rows.at(3)}),
            to_csv(axes_named(c->header.keys), {some_row(3)}));
}

TEST(SweepJournal, ALineCutShortByAKillIsSkippedAndOverwrittenOnResume) {
  const std::string path = temp_path("cut");
  {
    JournalWriter w = JournalWriter::create(path, some_header(10));
    w.append(some_row(0));
    w.append(some_row(1));
  }
  const auto whole = fs::file_size(path);
  {  // what a SIGKILL in the middle of a write leaves: part of a line, no newline
    std::ofstream out(path, std::ios::app | std::ios::binary);
    out << "{\"point\":2,\"values\":[\"2 de";
  }
  auto c = read_journal(path);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->rows.size(), 2u);
  EXPECT_FALSE(c->complete);
  EXPECT_EQ(c->valid_bytes, whole);
  {
    JournalWriter w = JournalWriter::resume(path, c->valid_bytes);
    w.append(some_row(2));
  }
  c = read_journal(path);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->rows.size(), 3u);
  expect_same(c->rows.at(2), some_row(2));
}

TEST(SweepJournal, AHeaderCutShortIsNoJournalAndABadLineIsNamed) {
  const std::string path = temp_path("bad");
  { std::ofstream(path) << "{\"vsaopt_sweep_jour"; }
  EXPECT_FALSE(read_journal(path));
  EXPECT_FALSE(read_journal(temp_path("none_at_all")));
  {
    JournalWriter w = JournalWriter::create(path, some_header(10));
    w.append(some_row(1));
  }
  { std::ofstream(path, std::ios::app) << "{\"point\": 99}\n"; }
  try {
    read_journal(path);
    FAIL() << "a bad line was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":3"), std::string::npos) << e.what();
  }
  { std::ofstream(path) << "{\"something\": \"else\"}\n"; }
  EXPECT_THROW(read_journal(path), io::InputError);
}

TEST(SweepJournal, TheFingerprintNamesTheProblemTheAxesAndTheBudget) {
  const std::vector<Axis> axes{{"control.motor_velocity", {"40 deg/s", "60 deg/s"}}};
  const std::string f = sweep_fingerprint("joint: {preset: qa_joint}\n", axes, "");
  // A fixed value: FNV-1a is the same on every machine and build (unlike std::hash), so a
  // journal written on one cluster node resumes on another.
  EXPECT_EQ(f, sweep_fingerprint("joint: {preset: qa_joint}\n", axes, ""));
  EXPECT_EQ(sweep_fingerprint("", {}, ""), "9a50e000c533d071");  // two empty fields (Python)
  EXPECT_NE(f, sweep_fingerprint("joint: {preset: qa_joint} \n", axes, ""));
  EXPECT_NE(f, sweep_fingerprint("joint: {preset: qa_joint}\n", axes, "10s"));
  EXPECT_NE(f, sweep_fingerprint("joint: {preset: qa_joint}\n",
                                 {{"control.motor_velocity", {"40 deg/s", "61 deg/s"}}}, ""));
  // Fields cannot run together: ("ab", "c") differs from ("a", "bc").
  EXPECT_NE(sweep_fingerprint("", {{"ab", {"c"}}}, ""), sweep_fingerprint("", {{"a", {"bc"}}}, ""));
}

TEST(SweepShard, EveryPointIsInExactlyOneShard) {
  std::vector<Point> grid(101);
  for (std::size_t i = 0; i < grid.size(); ++i) grid[i].index = i;
  for (int n : {1, 2, 3, 7, 101, 150}) {
    std::multiset<std::size_t> seen;
    for (int k = 1; k <= n; ++k)
      for (const Point& p :
           points_of(grid, parse_shard(std::to_string(k) + "/" + std::to_string(n))))
        seen.insert(p.index);
    EXPECT_EQ(seen.size(), grid.size()) << n;
    for (std::size_t i = 0; i < grid.size(); ++i) EXPECT_EQ(seen.count(i), 1u) << n << " " << i;
  }
  for (const char* bad : {"", "3", "0/2", "3/2", "1/0", "a/b", "1/2/3", "-1/2", "1/200000", "1 /2"})
    EXPECT_THROW(parse_shard(bad), io::InputError) << bad;
}

TEST(SweepMerge, ShardsJoinInGridOrderAndGapsAndDoublesAreNamed) {
  std::vector<std::string> paths;
  for (int k = 1; k <= 3; ++k) {
    paths.push_back(temp_path("shard" + std::to_string(k)));
    JournalWriter w = JournalWriter::create(paths.back(), some_header(9, {k, 3}));
    for (std::size_t i = k - 1; i < 9; i += 3)
      if (i != 7) w.append(some_row(i));  // point 7 (shard 2) never finished
  }
  Merged m = merge_journals(paths);
  ASSERT_EQ(m.rows.size(), 8u);
  for (std::size_t r = 1; r < m.rows.size(); ++r) EXPECT_LT(m.rows[r - 1].index, m.rows[r].index);
  EXPECT_EQ(m.missing, (std::vector<std::size_t>{7}));
  EXPECT_TRUE(m.duplicates.empty());
  m = merge_journals({paths[0], paths[0]});
  EXPECT_EQ(m.duplicates, (std::vector<std::size_t>{0, 3, 6}));
  EXPECT_EQ(m.missing.size(), 6u);

  const std::string other = temp_path("other");
  { JournalWriter::create(other, {"qa.yaml", "fedcba9876543210", 9, some_header(9).keys, {}}); }
  EXPECT_THROW(merge_journals({paths[0], other}), io::InputError);
  EXPECT_THROW(merge_journals({paths[0], temp_path("missing")}), io::InputError);
}

}  // namespace
}  // namespace vsaopt::sweep
