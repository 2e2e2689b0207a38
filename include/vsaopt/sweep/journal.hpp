#pragma once
/// @file
/// A sweep's journal (issue 18): every finished point appended as one JSON line, flushed and
/// fsync'd, so that an interrupted sweep — Ctrl-C, a scheduler's SIGTERM, a SIGKILL, a lost
/// machine — keeps every point it finished and `--resume` solves only the rest. The same
/// journals are what `vsaopt merge` joins when a grid was split into shards.
///
/// The file (`sweep.journal` in the sweep's output folder) is JSON Lines: a header line naming
/// the sweep, one line per finished point, and a last line `{"complete": true}` once every point
/// of its shard is done. A line cut short by a kill (no newline) is ignored when it is read.

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vsaopt/sweep/shard.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::sweep {

inline constexpr const char* kJournalName = "sweep.journal";

/// What a journal is of: the same problem text, axes and per-point budget give the same
/// fingerprint; shards of one grid share it and differ in `shard`.
struct JournalHeader {
  std::string problem;            ///< the problem file, as messages name it
  std::string fingerprint;        ///< hex FNV-1a of the problem text, the axes and the budget
  std::size_t points = 0;         ///< points of the whole grid
  std::vector<std::string> keys;  ///< the swept keys, in sweep.csv's order
  Shard shard;
};

/// The fingerprint of a sweep: FNV-1a (64 bit) over the problem text, each axis (key, values)
/// and the per-point budget override `max_time` ("" when the file's own applies). Stable
/// across builds and machines, unlike std::hash.
std::string sweep_fingerprint(const std::string& problem_text, const std::vector<Axis>& axes,
                              const std::string& max_time);

/// A journal as read back: its header, the rows it holds (by grid index; a later line for the
/// same index replaces an earlier one) and whether its last line says it is complete.
struct JournalContents {
  JournalHeader header;
  std::map<std::size_t, Row> rows;
  bool complete = false;
  std::uintmax_t valid_bytes = 0;  ///< up to the end of the last whole line
};

/// Reads `path`; nullopt when there is no such file (or a kill cut its header line short:
/// nothing was done). Throws io::InputError naming the file and
/// the line for a header or row that is not the journal's format (a whole line; a last line
/// without its newline is a write cut short and is skipped).
std::optional<JournalContents> read_journal(const std::string& path);

/// One row as a journal line (JSON, no newline), and back: also how an MPI worker returns its
/// answer to rank 0. row_from_line throws std::exception for a line that is not a row.
std::string row_line(const Row& row);
Row row_from_line(const std::string& line);

/// Appends to a journal: opened once per sweep, written under the sweep's lock (RowFn).
class JournalWriter {
 public:
  /// A new journal at `path` (replacing any file there) starting with `header`.
  static JournalWriter create(const std::string& path, const JournalHeader& header);
  /// The journal at `path` continued: cut to `valid_bytes` (a partial last line goes) and
  /// appended to.
  static JournalWriter resume(const std::string& path, std::uintmax_t valid_bytes);

  JournalWriter(JournalWriter&& other) noexcept;
  JournalWriter& operator=(JournalWriter&&) = delete;
  ~JournalWriter();

  /// One line for `row`, flushed and fsync'd before it returns: once it has, a kill loses
  /// nothing of it. Throws std::runtime_error naming the file when the write fails.
  void append(const Row& row);
  /// The last line: every point of the journal's shard is done.
  void mark_complete();

 private:
  JournalWriter(std::string path, std::FILE* file) : path_(std::move(path)), file_(file) {}
  void write_line(const std::string& line);
  std::string path_;
  std::FILE* file_ = nullptr;
};

/// Shards' journals joined (`vsaopt merge`): the rows of the whole grid in grid order, with the
/// points held twice (the first journal's row is kept) and those in none.
struct Merged {
  JournalHeader header;  ///< the first journal's, as the whole grid (shard 1/1)
  std::vector<Row> rows;
  std::vector<std::size_t> duplicates;
  std::vector<std::size_t> missing;
};

/// Joins the journals at `paths`. Throws io::InputError naming a journal that does not exist
/// or is of another sweep (its fingerprint, grid size or keys differ from the first's).
Merged merge_journals(const std::vector<std::string>& paths);

}  // namespace vsaopt::sweep
