#include "mpi_pool.hpp"

#include <cstdio>
#include <cstdlib>

#include "vsaopt/io/input_error.hpp"

#ifdef VSAOPT_WITH_MPI
#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>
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
std::string MpiPool::share_text(const std::function<std::string()>& read) { return read(); }
void MpiPool::serve(const std::string&, const std::string&) {}
std::vector<sweep::Row> MpiPool::run(const std::vector<sweep::Point>& points,
                                     const std::function<void(int, int)>& progress,
                                     const sim::Deadline& total, const sweep::RowFn& finished,
                                     const std::vector<std::string>& peaks) {
  return sweep::run(points, progress, total, 0, finished, peaks);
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

#ifdef VSAOPT_FAULT_INJECTION
/// Tests only (tests/test_mpi_sweep.cpp): VSAOPT_TEST_MPI_EXIT=RANK:POINTS makes that worker
/// (RANK -1: every worker) exit, unannounced, when it is handed a point after answering POINTS.
bool injected_exit(int rank, int answered) {
  const char* spec = std::getenv("VSAOPT_TEST_MPI_EXIT");
  if (!spec) return false;
  int r = 0, n = -1;
  return std::sscanf(spec, "%d:%d", &r, &n) == 2 && (r == rank || (r == -1 && rank > 0)) &&
         answered >= n;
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
  pool->gone_ = std::make_unique<std::atomic<bool>[]>(static_cast<std::size_t>(size));
  for (int w = 0; w < size; ++w) pool->gone_[static_cast<std::size_t>(w)] = false;
  if (rank == 0 && !pool->heartbeats_)
    std::cerr << "vsaopt: this MPI gives no MPI_THREAD_MULTIPLE: workers send no heartbeats, "
                 "and a lost rank is not noticed\n";
  return pool;
}

MpiPool::~MpiPool() {
  if (root()) stop_workers();
  // OpenMPI 4.1's MPI_Finalize can wait forever for a rank that is gone (seen when every
  // worker was lost): rank 0 then leaves without it. mpirun --enable-recovery, the only way
  // the job got here, takes that as one more rank that ended.
  for (int w = 1; w < size_; ++w)
    if (gone_[static_cast<std::size_t>(w)]) {
      std::fflush(nullptr);
      return;
    }
  MPI_Finalize();
}

void MpiPool::stop_workers() {
  if (!root() || stopped_) return;
  stopped_ = true;
  const std::string stop = json{{"stop", true}}.dump();
  for (int w = 1; w < size_; ++w)
    if (!gone_[static_cast<std::size_t>(w)]) send_text(stop, w, kTask);
}

std::string MpiPool::share_text(const std::function<std::string()>& read) {
  std::string text;
  long long size = -1;  // -1: rank 0 could not read it
  std::exception_ptr error;
  if (root()) {
    try {
      text = read();
      size = static_cast<long long>(text.size());
    } catch (...) {
      error = std::current_exception();
    }
  }
  MPI_Bcast(&size, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  if (size < 0) {
    if (error) std::rethrow_exception(error);
    throw io::InputError("mpirun", 0, "", "rank 0 could not read the problem file");
  }
  text.resize(static_cast<std::size_t>(size));
  MPI_Bcast(text.data(), static_cast<int>(size), MPI_CHAR, 0, MPI_COMM_WORLD);
  return text;
}

void MpiPool::serve(const std::string& text, const std::string& source) {
  std::atomic<bool> done{false};
  // Joined on every way out of this function: a joinable thread's destructor would terminate.
  struct Heartbeat {
    std::atomic<bool>& done;
    std::thread thread;
    ~Heartbeat() {
      done = true;
      if (thread.joinable()) thread.join();
    }
  } heartbeat{done, {}};
  if (heartbeats_)
    heartbeat.thread = std::thread([&done] {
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
    int flag = 0;
    MPI_Status status;
    if (MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status) != MPI_SUCCESS) break;
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
      continue;
    }
    const std::string message = receive_text(status);
    sweep::Row row;
    json reply = {{"peaks", json::object()}, {"answered", true}};
    try {
      const json task = json::parse(message);
      if (task.contains("stop")) break;
      if (injected_exit(rank_, answered)) std::_Exit(1);
      sweep::Point point;
      point.index = task.at("point").get<std::size_t>();
      point.values = task.at("values").get<std::vector<std::string> >();
      point.settings =
          task.at("settings").get<std::vector<std::pair<std::string, std::string> > >();
      row.index = point.index;
      row.values = point.values;
      point.problem = sweep::with_settings(text, source, point.settings);
      point.problem.solver.max_time = task.at("max_time").get<double>();
      const sim::Deadline deadline =
          task.at("remaining_s").is_null()
              ? sim::Deadline{}
              : sim::Deadline::after(task.at("remaining_s").get<double>());
      // One point at a time on one core: a machine runs as many ranks as it has cores.
      row = sweep::run({point}, {}, deadline, 1, {},
                       task.at("peaks").get<std::vector<std::string> >())
                .front();
      for (const auto& [name, v] : row.peaks)
        reply["peaks"][name] = std::isfinite(v) ? json(v) : json(nullptr);
    } catch (const std::exception& e) {
      // Rank 0 validated every point: this is this rank's trouble (memory, a bad message), not
      // the point's answer, and a resume solves the point again.
      row.solution = ocp::Solution{};
      row.solution.message = std::string("MPI worker: ") + e.what();
      reply["answered"] = false;
    }
    // The row's journal line, then the rest: two lines (a JSON dump holds no newline).
    send_text(sweep::row_line(row) + "\n" + reply.dump(), 0, kResult);
    ++answered;
  }
}

std::vector<sweep::Row> MpiPool::run(const std::vector<sweep::Point>& points,
                                     const std::function<void(int, int)>& progress,
                                     const sim::Deadline& total, const sweep::RowFn& finished,
                                     const std::vector<std::string>& peaks) {
  const int n = static_cast<int>(points.size());
  std::vector<sweep::Row> rows(points.size());
  std::vector<bool> have(points.size(), false);
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < points.size(); ++i) queue.push_back(i);
  std::map<int, std::size_t> busy;  // worker → position of its point
  std::map<int, std::size_t> lost;  // worker thought lost → its point (a late answer counts)
  std::deque<int>& idle = idle_;    // kept between runs: a design runs one per design
  // Every worker not yet lost has kSilentLimit from now to be heard from.
  last_seen_.assign(static_cast<std::size_t>(size_), Clock::now());
  auto is_gone = [&](int w) -> bool { return gone_[static_cast<std::size_t>(w)]; };
  int done = 0;
  // `own`: the row is the point's answer (else no rank could finish it, and a resume will).
  auto record = [&](std::size_t pos, sweep::Row row, bool own = true) {
    row.index = points[pos].index;
    row.values = points[pos].values;
    row.cancelled = total.cancelled();
    row.interrupted = !own || row.interrupted || sweep::interrupted_by(total);
    if (finished) finished(row);
    rows[pos] = std::move(row);
    have[pos] = true;
    ++done;
    if (progress && !total.cancelled()) progress(done, n);
  };
  auto unsolved = [&](std::size_t pos, const std::string& why) {
    sweep::Row row;
    row.solution.method = std::string(ocp::to_string(points[pos].problem.solver.method));
    row.solution.message = why;
    record(pos, std::move(row), false);
  };
  auto answer = [&](std::size_t pos, const std::string& text) {
    if (have[pos] || text.empty()) return;
    const auto newline = text.find('\n');
    sweep::Row row = sweep::row_from_line(text.substr(0, newline));
    const json rest =
        newline == std::string::npos ? json::object() : json::parse(text.substr(newline + 1));
    if (const auto p = rest.find("peaks"); p != rest.end())
      for (auto v = p->begin(); v != p->end(); ++v)
        row.peaks[v.key()] = v->is_number() ? v->get<double>() : NAN;
    record(pos, std::move(row), rest.value("answered", true));
  };
  // One message from a worker: a heartbeat, or an answer (which also says it is ready).
  auto receive = [&](const MPI_Status& status) {
    const int from = status.MPI_SOURCE;
    last_seen_[static_cast<std::size_t>(from)] = Clock::now();
    const bool was_gone = is_gone(from);
    gone_[static_cast<std::size_t>(from)] = false;  // heard again: slow, not lost
    if (status.MPI_TAG == kHeartbeat) {
      int alive = 0;
      MPI_Recv(&alive, 1, MPI_INT, from, kHeartbeat, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (was_gone && !busy.count(from) && !lost.count(from) &&
          std::find(idle.begin(), idle.end(), from) == idle.end())
        idle.push_back(from);  // an idle rank that was silent a while
      return;
    }
    const std::string text = receive_text(status);
    if (const auto b = busy.find(from); b != busy.end()) {
      answer(b->second, text);
      busy.erase(b);
    } else if (const auto l = lost.find(from); l != lost.end()) {
      answer(l->second, text);
      lost.erase(l);
    }
    if (std::find(idle.begin(), idle.end(), from) == idle.end()) idle.push_back(from);
  };
  Clock::time_point last_scan = Clock::now();
  while (done < n) {
    if (total.cancelled()) {
      // Ctrl-C or SIGTERM: the points in flight are not waited for; their rows are not
      // answers, and a resume solves them again.
      for (const auto& [worker, pos] : busy) unsolved(pos, "stopped: the sweep was cancelled");
      busy.clear();
    }
    if (total.passed() && !queue.empty()) {
      for (const std::size_t pos : queue) record(pos, sweep::not_started(points[pos], total));
      queue.clear();
    }
    // Every message waiting, before any rank is judged silent (a backlog is not silence).
    int received = 0;
    for (int flag = 1; flag && received < 100000;) {
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
      if (flag) {
        receive(status);
        ++received;
      }
    }
    while (!idle.empty() && !queue.empty()) {
      const std::size_t pos = queue.front();
      queue.pop_front();
      if (have[pos]) continue;  // answered late by a rank thought lost
      const int w = idle.front();
      idle.pop_front();
      const double left = total.remaining_s();
      send_text(json{{"point", points[pos].index},
                     {"values", points[pos].values},
                     {"settings", points[pos].settings},
                     {"max_time", points[pos].problem.solver.max_time},
                     {"remaining_s", std::isfinite(left) ? json(left) : json(nullptr)},
                     {"peaks", peaks}}
                    .dump(-1, ' ', false, json::error_handler_t::replace),
                w, kTask);
      busy[w] = pos;
      last_seen_[static_cast<std::size_t>(w)] = Clock::now();  // silent from now on counts
    }
    if (received == 0) std::this_thread::sleep_for(std::chrono::microseconds(50));
    const Clock::time_point now = Clock::now();
    // Without heartbeats no rank can be told lost; with them, look every 0.1 s (a scan reads
    // every worker's time: not on every turn of a loop that serves a thousand ranks).
    if (!heartbeats_ || now - last_scan < std::chrono::milliseconds(100)) continue;
    last_scan = now;
    auto silent = [&](int w) {
      return std::chrono::duration<double>(now - last_seen_[static_cast<std::size_t>(w)]).count() >
             kSilentLimit;
    };
    for (auto b = busy.begin(); b != busy.end();) {
      if (!silent(b->first)) {
        ++b;
        continue;
      }
      std::cerr << "vsaopt: MPI rank " << b->first << " silent for " << kSilentLimit
                << " s: its point " << points[b->second].index << " goes to another rank\n";
      gone_[static_cast<std::size_t>(b->first)] = true;
      if (!have[b->second]) queue.push_front(b->second);
      lost[b->first] = b->second;
      b = busy.erase(b);
    }
    // A worker is live while it is heard from (heartbeats come every kHeartbeatPeriod, busy or
    // idle); one never heard from (it failed before serving) or gone quiet is lost, idle or not.
    int live = 0;
    for (int w = 1; w < size_; ++w) {
      if (!is_gone(w) && silent(w)) {
        gone_[static_cast<std::size_t>(w)] = true;
        idle.erase(std::remove(idle.begin(), idle.end(), w), idle.end());
      }
      live += !is_gone(w);
    }
    if (live == 0 && busy.empty() && !queue.empty()) {
      std::cerr << "vsaopt: no MPI worker rank heard from for " << kSilentLimit << " s\n";
      for (const std::size_t pos : queue) unsolved(pos, "no MPI worker left to solve it");
      queue.clear();
    }
  }
  return rows;
}

#endif

}  // namespace vsaopt::cli
