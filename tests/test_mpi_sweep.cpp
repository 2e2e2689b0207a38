// `mpirun -n 3 vsaopt sweep|design` on this machine (issue 18): the same outputs as one process,
// a rank that exits midway loses only its point in flight (retried by another rank), and bad
// input is one message, from rank 0.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "support/cli_run.hpp"
#include "support/sweep_csv.hpp"

namespace vsaopt {
namespace {

namespace fs = std::filesystem;
using testing::read_sweep_csv;
using testing::run;

const std::string kSweep = std::string(VSAOPT_SOURCE_DIR) +
                           "/examples/qa_joint.yaml --set control.motor_velocity=40deg/s:135deg/s:"
                           "5deg/s --set solver.method=switching_time";

/// `mpirun ... -n 3 vsaopt ARGS`: rank 0 dispatches, two ranks solve (oversubscribed: 2 cores).
testing::CliRun mpirun(const std::string& mpi_flags, const std::string& args,
                       const std::string& cli = VSAOPT_CLI) {
  // CI runs as root, which OpenMPI refuses unless both variables say that it is meant.
  const std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
                          std::string(VSAOPT_MPIEXEC) + " --oversubscribe " + mpi_flags + " -n 3 " +
                          cli + " " + args;
  // One stderr file per test: ctest runs the tests of this file in parallel processes.
  const std::string err = ::testing::TempDir() + "/vsaopt_mpi_err_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".txt";
  testing::CliRun r;
  FILE* pipe = popen((cmd + " 2>" + err + " </dev/null").c_str(), "r");
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) r.out.append(buf, n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream e(err);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("vsaopt_mpi_" + name);
  fs::remove_all(d);
  return d;
}

const testing::SweepTable& one_process() {
  static const testing::SweepTable table = [] {
    const fs::path dir = fresh("one");
    EXPECT_EQ(run("sweep " + kSweep + " --out " + dir.string()).status, 0);
    return read_sweep_csv(dir / "sweep.csv");
  }();
  return table;
}

TEST(MpiSweep, ThreeRanksWriteWhatOneProcessWrites) {
  const fs::path dir = fresh("three");
  const auto r = mpirun("", "sweep " + kSweep + " --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("on 2 MPI worker ranks"), std::string::npos) << r.err;
  EXPECT_EQ(read_sweep_csv(dir / "sweep.csv"), one_process());
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3) << "one report, rank 0's:\n" << r.out;
}

TEST(MpiSweep, ARankThatExitsLosesOnlyItsPointInFlight) {
  // Rank 2 exits, unannounced, when handed its third point (VSAOPT_TEST_MPI_EXIT, obeyed by
  // the tests' copy of the CLI only); --enable-recovery keeps the job alive, rank 0 notices the
  // silence and hands the point to rank 1.
  const fs::path dir = fresh("fault");
  const auto r = mpirun("--enable-recovery -x VSAOPT_TEST_MPI_EXIT=2:2",
                        "sweep " + kSweep + " --out " + dir.string(), VSAOPT_CLI_FAULT_INJECTION);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("MPI rank 2 silent"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("goes to another rank"), std::string::npos) << r.err;
  EXPECT_EQ(read_sweep_csv(dir / "sweep.csv"), one_process());
}

TEST(MpiSweep, WhenEveryWorkerIsLostThePointsLeftAreRowsNotAHang) {
  const fs::path dir = fresh("all_lost");
  const auto r = mpirun("--enable-recovery -x VSAOPT_TEST_MPI_EXIT=-1:1",
                        "sweep " + kSweep + " --out " + dir.string(), VSAOPT_CLI_FAULT_INJECTION);
  // (mpirun --enable-recovery exits 0 whatever its ranks return: the report says it.)
  EXPECT_NE(r.out.find("(2 solved, 18 not)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("no MPI worker rank heard from"), std::string::npos) << r.err;
  // The two points answered (one per worker) are journaled; the rest are not answers.
  std::ifstream journal(dir / "sweep.journal");
  int lines = 0;
  for (std::string l; std::getline(journal, l);) ++lines;
  EXPECT_EQ(lines, 1 + 2);
}

TEST(MpiSweep, ADesignOverRanksTakesTheSameSteps) {
  const fs::path f = fs::path(::testing::TempDir()) / "vsaopt_mpi_vs.yaml";
  std::ofstream(f) << "joint:\n  link_inertia: 1.0\n  motor: {model: velocity_source}\n"
                      "  spring: {model: linear, stiffness: 150}\n  deflection_limit: 0.2\n"
                      "control: {motor_velocity: 0.8}\nhorizon: {final_time: [0.1, 0.8]}\n";
  const std::string args = "design " + f.string() +
                           " --vary joint.spring.stiffness=100:400 --over "
                           "control.motor_velocity=0.5,1.5 --metric mean:objective "
                           "--constraint 'max:tau_j<=60' --max-evaluations 6 --out ";
  const fs::path one = fresh("design_one"), three = fresh("design_three");
  ASSERT_EQ(run(args + one.string()).status, 0);
  const auto r = mpirun("", args + three.string());
  ASSERT_EQ(r.status, 0) << r.err;
  // design.csv without its time_s and message columns: the same designs, the same metrics.
  auto designs = [](const fs::path& dir) {
    std::ifstream in(dir / "design.csv");
    std::string text, line;
    while (std::getline(in, line))
      text += line.substr(0, line.rfind(",", line.rfind(",") - 1)) + "\n";
    return text;
  };
  EXPECT_EQ(designs(three), designs(one));
  // The peak torque crossed the ranks (a row does without its trajectory there): some designs
  // are feasible, some not (K_J phi_max <= 60 N m: K_J <= 300).
  const std::string d = designs(three);
  EXPECT_NE(d.find(",1,0,"), std::string::npos) << d;
  EXPECT_NE(d.find(",0,0,"), std::string::npos) << d;
}

TEST(MpiSweep, BadInputIsOneMessageFromRankZero) {
  const auto r =
      mpirun("", "sweep " + kSweep + " --set horizon.final_tme=1 --out " + fresh("bad").string());
  EXPECT_NE(r.status, 0);
  const std::string line = "unknown key";
  std::size_t count = 0;
  for (std::size_t at = r.err.find(line); at != std::string::npos; at = r.err.find(line, at + 1))
    ++count;
  EXPECT_EQ(count, 1u) << r.err;
}

}  // namespace
}  // namespace vsaopt
