#pragma once
// Sweeps and designs on more than one machine (issue 18): `mpirun -n N vsaopt sweep|design …`.
// Rank 0 reads the problem, keeps the journal, writes every output and hands points out one at a
// time as workers finish (solve times differ by 100× across a grid, so a static split would
// leave ranks idle); ranks 1 … N−1 solve. A point is sent as the (key, value) settings that
// make it from the problem text every rank read, and comes back as a journal line, so that
// a point's answer is the same whichever rank solved it.

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "vsaopt/sim/deadline.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::cli {

class MpiPool {
 public:
  /// Joins the MPI job when mpirun started this process among two or more ranks (its
  /// environment says so), nullptr otherwise. Throws io::InputError when started so by a
  /// vsaopt built without MPI.
  static std::unique_ptr<MpiPool> join_if_launched();
  ~MpiPool();  ///< rank 0 stops the workers still waiting; every rank finalizes MPI
  MpiPool(const MpiPool&) = delete;
  MpiPool& operator=(const MpiPool&) = delete;

  /// Whether mpirun started this process as a rank other than 0: it prints no errors of its
  /// own (rank 0 prints the same one once).
  static bool launched_as_worker();

  bool root() const { return rank_ == 0; }
  int rank() const { return rank_; }
  int workers() const { return size_ - 1; }

  /// The problem text every rank works from: read by rank 0 with `read` and sent to all, so
  /// that ranks on other machines need no copy of the file and cannot solve another text. When
  /// `read` throws on rank 0, every rank throws (rank 0 its error; the workers one that main
  /// does not print).
  std::string share_text(const std::function<std::string()>& read);

  /// A worker's life: solve the points rank 0 sends — each its settings applied to `text`
  /// (named `source` in messages), with the point's budget — until told to stop.
  void serve(const std::string& text, const std::string& source);

  /// Rank 0: solves `points` on the workers (each rebuilt there from Point::settings and
  /// solved with its problem's solver.max_time), as sweep::run would here: `finished(row)` and
  /// `progress(done, total)` for each finished point, rows in the order of `points`, points
  /// not started by `total` rows with status time_limit. A worker silent for kSilentLimit
  /// seconds (no heartbeat: it exited or its machine went away) loses its point to another;
  /// run mpirun with --enable-recovery so that the job survives such a rank. When no worker
  /// is heard from for that long, the points left are rows "no MPI worker left".
  /// `peaks` names trajectory columns whose peak |value| each worker returns in Row::peaks
  /// (a row crosses ranks without its trajectory).
  std::vector<sweep::Row> run(const std::vector<sweep::Point>& points,
                              const std::function<void(int, int)>& progress,
                              const sim::Deadline& total, const sweep::RowFn& finished,
                              const std::vector<std::string>& peaks = {});

  /// Rank 0: tells every worker to stop (once; the destructor does it too).
  void stop_workers();

  static constexpr double kSilentLimit = 5.0;      ///< s without a heartbeat: the rank is gone
  static constexpr double kHeartbeatPeriod = 0.5;  ///< s between a worker's heartbeats

 private:
  MpiPool(int rank, int size, bool heartbeats)
      : rank_(rank), size_(size), heartbeats_(heartbeats) {}
  int rank_ = 0, size_ = 1;
  bool heartbeats_ = true;  ///< MPI_THREAD_MULTIPLE: a worker's heartbeat thread may send
  bool stopped_ = false;
  /// rank 0: workers declared silent
  std::unique_ptr<std::atomic<bool>[]> gone_;
  std::deque<int> idle_;  ///< rank 0: workers waiting for a point, between runs too
  std::vector<std::chrono::steady_clock::time_point> last_seen_;  ///< rank 0: per worker
};

}  // namespace vsaopt::cli
