// `vsaopt sweep` interrupted (issue 18): a SIGKILL midway loses nothing that a resume does not
// redo, a SIGINT stops it promptly with every finished point kept, and shards merged equal the
// whole grid. Each run is compared with an uninterrupted one, field by field.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "support/cli_run.hpp"
#include "support/sweep_csv.hpp"

namespace vsaopt {
namespace {

namespace fs = std::filesystem;
using testing::run;

// Throws of the QA joint by switching-time optimization, 20 of them (8 under ASan, ~20x
// slower): ~0.1 s each here, enough for a signal to land midway.
#ifdef VSAOPT_SANITIZER_BUILD
constexpr int kPoints = 8;
constexpr double kStopWithin = 20.0;  // ASan runs ~20x slower (tests/CMakeLists.txt)
#else
constexpr int kPoints = 20;
constexpr double kStopWithin = 1.0;  // the "within a second"
#endif
const std::string kSweep = std::string(VSAOPT_SOURCE_DIR) +
                           "/examples/qa_joint.yaml --set control.motor_velocity=40deg/s:" +
                           std::to_string(40 + 5 * (kPoints - 1)) +
                           "deg/s:5deg/s --set solver.method=switching_time";

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("vsaopt_resume_" + name);
  fs::remove_all(d);
  return d;
}

/// `vsaopt ARGS` started in the background (its output to files in `dir`'s parent): its pid.
pid_t start(const std::string& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    const std::string cmd = std::string("exec ") + VSAOPT_CLI + " " + args + " </dev/null";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

int journaled_points(const fs::path& dir) {
  std::ifstream in(dir / "sweep.journal");
  int lines = 0;
  for (std::string l; std::getline(in, l);) lines += !in.eof();
  return std::max(0, lines - 1);  // the header
}

/// Waits until `pid`'s journal in `dir` holds `points` finished points (or it ended).
void wait_for_points(pid_t pid, const fs::path& dir, int points) {
  while (journaled_points(dir) < points) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) FAIL() << "the sweep ended before the signal";
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

using testing::read_sweep_csv;
using testing::SweepTable;

const SweepTable& uninterrupted() {
  static const SweepTable table = [] {
    const fs::path dir = fresh_dir("whole");
    const auto r = run("sweep " + kSweep + " --out " + dir.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return read_sweep_csv(dir / "sweep.csv");
  }();
  return table;
}

TEST(SweepResume, AKilledSweepResumedEqualsAnUninterruptedOne) {
  const fs::path dir = fresh_dir("killed");
  const pid_t pid = start("sweep " + kSweep + " --out " + dir.string(), dir.string() + ".log");
  wait_for_points(pid, dir, 3);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const int kept = journaled_points(dir);
  EXPECT_GE(kept, 3);
  EXPECT_LT(kept, kPoints) << "the sweep finished before the kill";
  EXPECT_FALSE(fs::exists(dir / "sweep.csv"));

  // Run again without --resume: refused, the journal untouched.
  const auto refused = run("sweep " + kSweep + " --out " + dir.string());
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find("sweep.journal: an unfinished sweep"), std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("--resume"), std::string::npos);
  EXPECT_EQ(journaled_points(dir), kept);

  // Another grid into the same folder: refused too.
  const auto other =
      run("sweep " + kSweep + " --set horizon.final_time=0.4 --out " + dir.string() + " --resume");
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.err.find("another sweep"), std::string::npos) << other.err;

  const auto resumed = run("sweep " + kSweep + " --out " + dir.string() + " --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.err.find(std::to_string(kept) + " done before"), std::string::npos)
      << resumed.err;
  EXPECT_EQ(read_sweep_csv(dir / "sweep.csv"), uninterrupted());
  EXPECT_EQ(journaled_points(dir), kPoints + 1);  // the points and the "complete" line
}

TEST(SweepResume, SigintAndSigtermStopPromptlyKeepingEveryFinishedPoint) {
  for (const int sig : {SIGINT, SIGTERM}) {
    const fs::path dir = fresh_dir("signal" + std::to_string(sig));
    const fs::path log = dir.string() + ".log";
    const pid_t pid = start("sweep " + kSweep + " --out " + dir.string(), log);
    wait_for_points(pid, dir, 3);
    const auto sent = std::chrono::steady_clock::now();
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
    EXPECT_LT(took, kStopWithin);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    EXPECT_FALSE(fs::exists(dir / "sweep.csv")) << "an incomplete sweep.csv";
    std::stringstream err;
    err << std::ifstream(log).rdbuf();
    const int kept = journaled_points(dir);
    EXPECT_NE(
        err.str().find(std::to_string(kept) + " of " + std::to_string(kPoints) + " points are in"),
        std::string::npos)
        << err.str();
    EXPECT_NE(err.str().find("--resume"), std::string::npos);

    // Every kept point is an answer of its own (none cut short by the stop): equal to the
    // uninterrupted run's row.
    const auto resumed = run("sweep " + kSweep + " --out " + dir.string() + " --resume");
    ASSERT_EQ(resumed.status, 0) << resumed.err;
    EXPECT_EQ(read_sweep_csv(dir / "sweep.csv"), uninterrupted());
  }
}

TEST(SweepResume, ShardsMergedEqualTheWholeGridAndGapsAreReported) {
  std::vector<std::string> dirs;
  for (int k = 1; k <= 3; ++k) {
    dirs.push_back(fresh_dir("shard" + std::to_string(k)).string());
    const auto r = run("sweep " + kSweep + " --shard " + std::to_string(k) + "/3 --out " +
                       dirs.back() + " --progress json");
    ASSERT_EQ(r.status, 0) << r.err;
    // Shard k holds the indices i with i mod 3 = k - 1.
    const std::size_t held = (kPoints - k) / 3 + 1;
    EXPECT_EQ(read_sweep_csv(fs::path(dirs.back()) / "sweep.csv").size(), held);
    // Machine-readable progress: every line after the first is one JSON object.
    std::istringstream lines(r.err);
    std::string line;
    std::getline(lines, line);
    int objects = 0;
    while (std::getline(lines, line)) {
      const auto j = nlohmann::json::parse(line);
      EXPECT_EQ(j.at("total").get<std::size_t>(), held);
      ++objects;
    }
    EXPECT_GE(objects, 1);
  }
  const fs::path merged = fresh_dir("merged");
  const auto m =
      run("merge " + dirs[0] + " " + dirs[1] + " " + dirs[2] + " --out " + merged.string());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_EQ(read_sweep_csv(merged / "sweep.csv"), uninterrupted());

  const auto gap = run("merge " + dirs[0] + " " + dirs[0] + " --out " + merged.string());
  EXPECT_EQ(gap.status, 1);
  const std::size_t first = (kPoints - 1) / 3 + 1;  // shard 1's points
  EXPECT_NE(gap.err.find(std::to_string(first) + " points in more than one journal"),
            std::string::npos)
      << gap.err;
  EXPECT_NE(gap.err.find(std::to_string(kPoints - first) + " points in no journal"),
            std::string::npos)
      << gap.err;
  const auto none = run("merge " + fresh_dir("empty").string() + " --out " + merged.string());
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("no sweep journal"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace vsaopt
