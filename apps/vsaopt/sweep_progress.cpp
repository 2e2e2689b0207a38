#include "sweep_progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vsaopt/io/input_error.hpp"

namespace vsaopt::cli {

ProgressStyle progress_style(const std::string& text) {
  if (text == "auto") return ::isatty(STDERR_FILENO) ? ProgressStyle::bar : ProgressStyle::lines;
  if (text == "bar") return ProgressStyle::bar;
  if (text == "lines") return ProgressStyle::lines;
  if (text == "json") return ProgressStyle::json;
  throw io::InputError("--progress", 0, "",
                       "expected auto, bar, lines or json, got " + io::quoted(text));
}

SweepProgress::SweepProgress(std::string command, ProgressStyle style, int total, int already)
    : command_(std::move(command)),
      style_(style),
      total_(total),
      already_(already),
      start_(Clock::now()) {}

void SweepProgress::report(int done_now) {
  const double s = std::chrono::duration<double>(Clock::now() - start_).count();
  const int done = already_ + done_now;
  const bool last = done >= total_;
  // A bar redraws at most 10 times a second; lines and JSON come at every tenth of the points
  // and at least every 5 s while points finish (a log stays short, a watcher is never left out).
  const double interval = style_ == ProgressStyle::bar ? 0.1 : 5.0;
  const bool tenth = done * 10 >= next_tenth_ * total_;
  if (!last && s - last_ < interval && !(style_ != ProgressStyle::bar && tenth)) return;
  last_ = s;
  while (next_tenth_ * total_ <= done * 10) ++next_tenth_;
  const double rate = done_now / std::max(s, 1e-9);
  const double eta = rate > 0 ? (total_ - done) / rate : INFINITY;
  char eta_text[32] = "?";
  if (std::isfinite(eta)) std::snprintf(eta_text, sizeof eta_text, "%.0f s", eta);
  switch (style_) {
    case ProgressStyle::bar: {
      constexpr int kWidth = 30;
      const int filled = total_ > 0 ? kWidth * done / total_ : kWidth;
      std::fprintf(stderr, "\r%s [%s%s] %d/%d points, %.3g points/s, %s left  ", command_.c_str(),
                   std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(),
                   done, total_, rate, eta_text);
      bar_drawn_ = true;
      break;
    }
    case ProgressStyle::lines:
      std::fprintf(stderr, "%s: %d/%d points, %.1f s, %.3g points/s, about %s left\n",
                   command_.c_str(), done, total_, s, rate, eta_text);
      break;
    case ProgressStyle::json:
      std::fprintf(stderr,
                   "{\"done\": %d, \"total\": %d, \"elapsed_s\": %.3f, \"rate_per_s\": %.6g, "
                   "\"eta_s\": %s}\n",
                   done, total_, s, rate,
                   std::isfinite(eta) ? std::to_string(eta).c_str() : "null");
      break;
  }
  std::fflush(stderr);
}

void SweepProgress::finish() {
  if (bar_drawn_) std::fputc('\n', stderr);
  bar_drawn_ = false;
}

}  // namespace vsaopt::cli
