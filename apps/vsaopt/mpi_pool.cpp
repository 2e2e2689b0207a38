#include "mpi_pool.hpp"

#include <cstdlib>

#include "vsaopt/io/input_error.hpp"

#ifdef VSAOPT_WITH_MPI
#include <mpi.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "vsaopt/ocp/run_control.hpp"
#include "vsaopt/sweep/journal.hpp"
#endif

namespace vsaopt::cli {
namespace {

/// The rank count mpirun (OpenMPI) or a PMI launcher (MPICH, Slurm) put in the environment.
int launched_ranks() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) return std::atoi(v);
  return 1;
}

}  // namespace

bool MpiPool::launched_as_worker() {
  if (launched_ranks() <= 1) return false;
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMI_RANK"})
    if (const char* v = std::getenv(name)) return std::atoi(v) != 0;
  return false;
}

#ifndef VSAOPT_WITH_MPI

std::unique_ptr<MpiPool> MpiPool::join_if_launched() {
  if (launched_ranks() > 1)
    throw io::InputError("mpirun", 0, "",
                         "this vsaopt was built without MPI (libopenmpi-dev was not found at "
                         "configure time): run it without mpirun, or rebuild");
  return nullptr;
}
MpiPool::~MpiPool() = default;
void MpiPool::serve(const std::string&, const std::string&) {}
std::vector<sweep::Row> MpiPool::run(const std::vector<sweep::Point>& points,
                                     const std::function<void(int, int)>& progress,
                                     const sim::Deadline& total, const sweep::RowFn& finished) {
  return sweep::run(points, progress, total, 0, finished);
}
void MpiPool::stop_workers() {}

#else

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

enum Tag : int {
  kResult = 1,     ///< worker → 0: a row as a journal line ("" when it is ready for its first)
  kHeartbeat = 2,  ///< worker → 0: alive
  kTask = 3,       ///< 0 → worker: a point to solve, or {"stop": true}
};

void send_text(const std::string& text, int to, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

std::string receive_text(const MPI_Status& probed) {
  int count = 0;
  MPI_Get_count(&probed, MPI_CHAR, &count);
  std::string text(static_cast<std::size_t>(count), '\0');
  MPI_Recv(text.data(), count, MPI_CHAR, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return text;
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

#ifdef VSAOPT_FAULT_INJECTION
/// Tests only (tests/test_mpi_sweep.cpp): VSAOPT_TEST_MPI_EXIT=RANK:POINTS makes that worker
/// exit, unannounced, when it is handed a point after answering POINTS of them.
bool injected_exit(int rank, int answered) {
  const char* spec = std::getenv("VSAOPT_TEST_MPI_EXIT");
  if (!spec) return false;
  int r = -1, n = -1;
  return std::sscanf(spec, "%d:%d", &r, &n) == 2 && r == rank && answered >= n;
}
#else
bool injected_exit(int, int) { return false; }
#endif

}  // namespace

std::unique_ptr<MpiPool> MpiPool::join_if_launched() {
  if (launched_ranks() <= 1) return nullptr;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
  // A lost rank must not end the job through MPI's default error handler (with mpirun's
  // --enable-recovery the other ranks go on): errors are return codes.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  std::unique_ptr<MpiPool> pool(new MpiPool(rank, size, provided >= MPI_THREAD_MULTIPLE));
  pool->gone_.assign(static_cast<std::size_t>(size), false);
  if (rank == 0 && !pool->heartbeats_)
    std::cerr << "vsaopt: this MPI gives no MPI_THREAD_MULTIPLE: workers send no heartbeats, "
                 "and a lost rank is not noticed\n";
  return pool;
}

MpiPool::~MpiPool() {
  if (root()) stop_workers();
  MPI_Finalize();
}

void MpiPool::stop_workers() {
  if (!root() || stopped_) return;
  stopped_ = true;
  const std::string stop = json{{"stop", true}}.dump();
  for (int w = 1; w < size_; ++w)
    if (!gone_[static_cast<std::size_t>(w)]) send_text(stop, w, kTask);
}

void MpiPool::serve(const std::string& text, const std::string& source) {
  std::atomic<bool> done{false};
  std::thread heartbeat;
  if (heartbeats_)
    heartbeat = std::thread([&] {
      const int alive = 1;
      while (!done) {
        MPI_Send(&alive, 1, MPI_INT, 0, kHeartbeat, MPI_COMM_WORLD);
        for (int i = 0; i < 10 && !done; ++i)
          std::this_thread::sleep_for(std::chrono::duration<double>(kHeartbeatPeriod / 10));
      }
    });
  send_text("", 0, kResult);  // ready
  int answered = 0;
  for (;;) {
    MPI_Status status;
    if (MPI_Probe(0, kTask, MPI_COMM_WORLD, &status) != MPI_SUCCESS) break;
    const json task = json::parse(receive_text(status));
    if (task.contains("stop")) break;
    if (injected_exit(rank_, answered)) std::_Exit(1);
    sweep::Point point;
    point.index = task.at("point").get<std::size_t>();
    point.values = task.at("values").get<std::vector<std::string> >();
    point.settings = task.at("settings").get<std::vector<std::pair<std::string, std::string> > >();
    sweep::Row row;
    try {
      point.problem = sweep::with_settings(text, source, point.settings);
      point.problem.solver.max_time = task.at("max_time").get<double>();
      const sim::Deadline deadline =
          task.at("remaining_s").is_null()
              ? sim::Deadline{}
              : sim::Deadline::after(task.at("remaining_s").get<double>());
      // One point at a time on one core: a machine runs as many ranks as it has cores.
      row = sweep::run({point}, {}, deadline, 1).front();
    } catch (const std::exception& e) {  // rank 0 validated every point; this is a safety net
      row.index = point.index;
      row.values = point.values;
      row.solution.message = e.what();
    }
    send_text(sweep::row_line(row), 0, kResult);
    ++answered;
  }
  done = true;
  if (heartbeat.joinable()) heartbeat.join();
}

std::vector<sweep::Row> MpiPool::run(const std::vector<sweep::Point>& points,
                                     const std::function<void(int, int)>& progress,
                                     const sim::Deadline& total, const sweep::RowFn& finished) {
  const int n = static_cast<int>(points.size());
  std::vector<sweep::Row> rows(points.size());
  std::vector<bool> have(points.size(), false);
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < points.size(); ++i) queue.push_back(i);
  std::map<int, std::size_t> busy;  // worker → position of its point
  std::deque<int>& idle = idle_;    // kept between runs: a design runs one per design
  std::vector<Clock::time_point>& last_seen = last_seen_;
  last_seen.resize(static_cast<std::size_t>(size_), Clock::now());
  int done = 0;
  // `own`: the row is the point's answer (else: no rank could finish it, and a resume will).
  auto record = [&](std::size_t pos, sweep::Row row, bool own = true) {
    row.index = points[pos].index;
    row.values = points[pos].values;
    row.cancelled = total.cancelled();
    row.interrupted =
        !own || row.cancelled || (row.solution.status == ocp::Status::time_limit && total.passed());
    if (finished) finished(row);
    rows[pos] = std::move(row);
    have[pos] = true;
    ++done;
    if (progress && !total.cancelled()) progress(done, n);
  };
  while (done < n) {
    if (total.cancelled()) {
      // Ctrl-C or SIGTERM (which mpirun passes on to every rank): the points in flight are
      // not waited for; their rows are not answers, a resume solves them again.
      for (const auto& [worker, pos] : busy) {
        sweep::Row row;
        row.solution.message = "stopped: the sweep was cancelled";
        record(pos, std::move(row), false);
      }
      busy.clear();
    }
    if (total.passed() && !queue.empty()) {
      for (const std::size_t pos : queue) {
        sweep::Row row;
        row.solution.method = std::string(ocp::to_string(points[pos].problem.solver.method));
        row.solution.final_time = points[pos].problem.final_time;
        ocp::mark_time_limit(row.solution, total, "");
        row.solution.message = "not started: " + row.solution.message;
        record(pos, std::move(row));
      }
      queue.clear();
    }
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (flag) {
      const int from = status.MPI_SOURCE;
      last_seen[static_cast<std::size_t>(from)] = Clock::now();
      if (status.MPI_TAG == kHeartbeat) {
        int alive = 0;
        MPI_Recv(&alive, 1, MPI_INT, from, kHeartbeat, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      } else if (status.MPI_TAG == kResult) {
        const std::string line = receive_text(status);
        if (const auto b = busy.find(from); b != busy.end()) {
          if (!have[b->second] && !line.empty()) record(b->second, sweep::row_from_line(line));
          busy.erase(b);
        }
        gone_[static_cast<std::size_t>(from)] = false;  // a slow rank, not a lost one
        idle.push_back(from);
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    while (!idle.empty() && !queue.empty()) {
      const std::size_t pos = queue.front();
      queue.pop_front();
      if (have[pos]) continue;  // answered by a rank thought lost after it was queued again
      const int w = idle.front();
      idle.pop_front();
      const double left = total.remaining_s();
      send_text(json{{"point", points[pos].index},
                     {"values", points[pos].values},
                     {"settings", points[pos].settings},
                     {"max_time", points[pos].problem.solver.max_time},
                     {"remaining_s", std::isfinite(left) ? json(left) : json(nullptr)}}
                    .dump(-1, ' ', false, json::error_handler_t::replace),
                w, kTask);
      busy[w] = pos;
      last_seen[static_cast<std::size_t>(w)] = Clock::now();  // silent from now on counts
    }
    for (auto b = busy.begin(); heartbeats_ && b != busy.end();) {
      if (seconds_since(last_seen[static_cast<std::size_t>(b->first)]) <= kSilentLimit) {
        ++b;
        continue;
      }
      std::cerr << "vsaopt: MPI rank " << b->first << " silent for " << kSilentLimit
                << " s: its point " << points[b->second].index << " goes to another rank\n";
      gone_[static_cast<std::size_t>(b->first)] = true;
      if (!have[b->second]) queue.push_front(b->second);
      b = busy.erase(b);
    }
    int live = 0;
    for (int w = 1; w < size_; ++w) live += !gone_[static_cast<std::size_t>(w)];
    if (live == 0 && busy.empty() && !queue.empty()) {
      for (const std::size_t pos : queue) {
        sweep::Row row;
        row.solution.message = "no MPI worker left to solve it";
        record(pos, std::move(row), false);
      }
      queue.clear();
    }
  }
  return rows;
}

#endif

}  // namespace vsaopt::cli
