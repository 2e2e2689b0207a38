#include "sweep_commands.hpp"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>

#include "mpi_pool.hpp"
#include "progress_line.hpp"
#include "stop_signals.hpp"
#include "sweep_progress.hpp"
#include "vsaopt/io/atomic_files.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/sweep/journal.hpp"
#include "vsaopt/sweep/shard.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::cli {
namespace {

namespace fs = std::filesystem;
constexpr int kExitFailed = 1;

/// The rows printed and written at the end, and the exit status they give.
int summarize(const std::vector<sweep::Axis>& axes, const std::vector<sweep::Row>& rows,
              const std::string& out_dir) {
  io::write_files_atomically(out_dir, {{"sweep.csv", sweep::to_csv(axes, rows)}});
  int ok = 0;
  const sweep::Row* best = nullptr;
  for (const auto& r : rows) {
    const bool good = ocp::answered(r.solution.status);
    ok += good;
    if (good && (!best || r.speed_gain > best->speed_gain)) best = &r;
  }
  std::cout << "  points         " << rows.size() << " (" << ok << " solved, " << rows.size() - ok
            << " not)\n";
  if (best) {
    std::string where;
    for (std::size_t a = 0; a < axes.size(); ++a)
      where += (a ? ", " : "") + axes[a].key + " = " + best->values[a];
    std::printf("  best gain      %.4g at %s (q_dot(t_f) %.6g rad/s)\n", best->speed_gain,
                where.c_str(), best->solution.objective);
  }
  std::cout << "  wrote          " << out_dir << "/sweep.csv\n";
  return ok == static_cast<int>(rows.size()) ? 0 : kExitFailed;
}

/// The rows the journal at `path` already holds for `header`'s sweep (with --resume), and a
/// writer that goes on from there; without --resume a new journal, unless one of an unfinished
/// run is there (its points would be lost: the user says which they meant).
using Journaled = std::pair<std::map<std::size_t, sweep::Row>, sweep::JournalWriter>;

Journaled open_journal(const std::string& path, const sweep::JournalHeader& header, bool resume) {
  std::optional<sweep::JournalContents> old = sweep::read_journal(path);
  if (!resume) {
    if (old && !old->complete)
      throw io::InputError(path, 0, "",
                           "an unfinished sweep (" + std::to_string(old->rows.size()) +
                               " points done): pass --resume to finish it, or remove the file to "
                               "start over");
    return Journaled(std::map<std::size_t, sweep::Row>{},
                     sweep::JournalWriter::create(path, header));
  }
  if (!old) {
    std::cerr << "vsaopt sweep: no journal in the output folder yet: starting the sweep\n";
    return Journaled(std::map<std::size_t, sweep::Row>{},
                     sweep::JournalWriter::create(path, header));
  }
  if (old->header.fingerprint != header.fingerprint || old->header.points != header.points ||
      old->header.keys != header.keys)
    throw io::InputError(path, 0, "",
                         "the journal is of another sweep (the problem file, the --set axes or "
                         "--max-time differ): resume with the same ones, or use another --out");
  if (old->header.shard.k != header.shard.k || old->header.shard.n != header.shard.n)
    throw io::InputError(
        path, 0, "",
        "the journal is of shard " + old->header.shard.label() + ", not " + header.shard.label());
  return Journaled(std::move(old->rows), sweep::JournalWriter::resume(path, old->valid_bytes));
}

}  // namespace

int run_sweep(const std::string& file, const SweepFlags& flags) {
  if (file == "-")
    throw io::InputError("-", 0, "", "a sweep reads its problem from a file, not standard input");
  const std::unique_ptr<MpiPool> mpi = MpiPool::join_if_launched();
  // Every rank solves from rank 0's reading of the file (ranks may run on other machines), the
  // text the journal's fingerprint is of.
  const std::string text = mpi ? mpi->share_text([&] { return io::read_problem_text(file); })
                               : io::read_problem_text(file);
  if (mpi && !mpi->root()) {
    // A worker: rank 0 validates, journals and writes; this rank solves what it is sent.
    mpi->serve(text, file);
    return 0;
  }
  ocp::Problem base = io::parse_problem(text, io::source_name(file));  // the file must be valid
  if (!flags.max_time.empty()) base.solver.max_time = parse_max_time(flags.max_time);
  const double total_budget = flags.max_total_time.empty()
                                  ? std::numeric_limits<double>::infinity()
                                  : parse_max_time(flags.max_total_time, "--max-total-time");
  const sweep::Shard shard = flags.shard.empty() ? sweep::Shard{} : sweep::parse_shard(flags.shard);
  const ProgressStyle style = progress_style(flags.progress);
  io::check_output_folder(flags.out_dir);
  std::vector<sweep::Axis> axes;
  for (const std::string& spec : flags.sets) axes.push_back(sweep::parse_axis(spec));
  std::vector<sweep::Point> points = sweep::expand(text, file, axes);
  const std::size_t grid = points.size();
  points = sweep::points_of(points, shard);
  if (!flags.max_time.empty())
    for (sweep::Point& p : points) p.problem.solver.max_time = base.solver.max_time;

  sweep::JournalHeader header{
      base.source, sweep::sweep_fingerprint(text, axes, flags.max_time), grid, {}, shard};
  for (const sweep::Axis& a : axes) header.keys.push_back(a.key);
  std::error_code ec;
  fs::create_directories(flags.out_dir, ec);
  if (ec) throw std::runtime_error(flags.out_dir + ": cannot create the output folder");
  const std::string journal_path = (fs::path(flags.out_dir) / sweep::kJournalName).string();
  auto [done, journal] = open_journal(journal_path, header, flags.resume);

  std::vector<sweep::Point> todo;
  for (sweep::Point& p : points)
    if (!done.count(p.index)) todo.push_back(std::move(p));
  std::cerr << "vsaopt sweep: " << points.size() << " points of " << base.source
            << (shard.whole() ? ""
                              : " (shard " + shard.label() + " of " + std::to_string(grid) + ")");
  if (!done.empty()) std::cerr << ", " << done.size() << " done before (journal)";
  if (mpi) std::cerr << ", on " << mpi->workers() << " MPI worker ranks";
  std::cerr << '\n';

  StopOnSignals stop;
  const sim::Deadline deadline = sim::Deadline::after(total_budget).cancelled_by(stop.flag());
  SweepProgress progress("vsaopt sweep", style, static_cast<int>(points.size()),
                         static_cast<int>(done.size()));
  const auto report = [&](int n, int) { progress.report(n); };
  const auto keep = [&](const sweep::Row& row) {
    if (!row.interrupted) journal.append(row);
  };
  const std::vector<sweep::Row> rows =
      mpi ? mpi->run(todo, report, deadline, keep) : sweep::run(todo, report, deadline, 0, keep);
  progress.finish();
  if (stop.signal() != 0) {
    std::size_t kept = done.size();
    for (const sweep::Row& r : rows) kept += !r.interrupted;
    std::cerr << "vsaopt sweep: stopped by " << (stop.signal() == SIGINT ? "SIGINT" : "SIGTERM")
              << ": " << kept << " of " << points.size() << " points are in " << journal_path
              << "; run the same command with --resume to finish\n";
    return stop.exit_status();
  }
  bool interrupted = false;
  for (const sweep::Row& r : rows) {
    interrupted = interrupted || r.interrupted;
    done[r.index] = r;
  }
  if (!interrupted) journal.mark_complete();
  std::vector<sweep::Row> all;
  for (auto& [index, row] : done) all.push_back(std::move(row));
  return summarize(axes, all, flags.out_dir);
}

int run_merge(const std::vector<std::string>& dirs, const std::string& out_dir) {
  io::check_output_folder(out_dir);
  std::vector<std::string> paths;
  for (const std::string& d : dirs) paths.push_back((fs::path(d) / sweep::kJournalName).string());
  const sweep::Merged m = sweep::merge_journals(paths);
  auto some = [&](const std::vector<std::size_t>& indices) {
    std::string s;
    for (std::size_t i = 0; i < indices.size() && i < 5; ++i)
      s += (i ? ", " : "") + std::to_string(indices[i]);
    return s + (indices.size() > 5 ? ", ..." : "");
  };
  std::cerr << "vsaopt merge: " << dirs.size() << " journals, " << m.rows.size() << " of "
            << m.header.points << " points\n";
  if (!m.duplicates.empty())
    std::cerr << "vsaopt merge: " << m.duplicates.size()
              << " points in more than one journal (the first one's row kept): grid index "
              << some(m.duplicates) << '\n';
  if (!m.missing.empty())
    std::cerr << "vsaopt merge: " << m.missing.size() << " points in no journal: grid index "
              << some(m.missing) << " (run their shards again with --resume)\n";
  const int status = summarize(sweep::axes_named(m.header.keys), m.rows, out_dir);
  return m.missing.empty() ? status : kExitFailed;
}

}  // namespace vsaopt::cli
