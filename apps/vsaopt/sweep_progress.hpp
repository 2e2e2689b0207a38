#pragma once
// A sweep's progress on stderr (issue 18): points done of the total, the rate and the time left,
// as a bar on a terminal, plain lines in a log, or JSON lines for a machine.

#include <chrono>
#include <string>

namespace vsaopt::cli {

enum class ProgressStyle { bar, lines, json };

/// `--progress auto|bar|lines|json`; auto is a bar when stderr is a terminal, else lines.
/// Throws io::InputError naming `--progress` for another word.
ProgressStyle progress_style(const std::string& text);

class SweepProgress {
 public:
  /// `command` prefixes lines ("vsaopt sweep"); `already` points of `total` were done before
  /// (a resumed sweep's): they count as done but not in the rate.
  SweepProgress(std::string command, ProgressStyle style, int total, int already);
  /// `done` points of this run finished (as sweep::run reports them).
  void report(int done);
  /// Ends a bar's line, so that what follows starts on its own.
  void finish();

 private:
  using Clock = std::chrono::steady_clock;
  std::string command_;
  ProgressStyle style_;
  int total_, already_;
  Clock::time_point start_;
  double last_ = -1.0;
  int next_tenth_ = 1;
  bool bar_drawn_ = false;
};

}  // namespace vsaopt::cli
