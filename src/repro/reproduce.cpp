#include "vsaopt/repro/reproduce.hpp"

#include <chrono>
#include <ctime>

#include "vsaopt/io/atomic_files.hpp"
#include "vsaopt/io/plots.hpp"
#include "vsaopt/io/report.hpp"

namespace vsaopt::repro {
namespace {

/// The report's date line.
std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

}  // namespace

Reproduction reproduce(const std::string& out_dir,
                       const std::function<void(const std::string&)>& progress) {
  io::check_output_folder(out_dir);  // before the 30 s of work, not after
  const auto t0 = std::chrono::steady_clock::now();
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  Reproduction out;
  out.run = run_paper(say);
  say("drawing " + std::to_string(out.run.figures.size()) + " figures");
  std::vector<std::pair<std::string, std::string>> files;
  for (const FigureData& f : out.run.figures) {
    const std::string csv = f.to_csv();
    const std::string stem = f.file_name.substr(0, f.file_name.size() - 4);
    for (auto& image : io::render_plot(io::paper_plot(f), csv, stem))
      files.push_back(std::move(image));
    files.emplace_back(f.file_name, csv);
  }
  files.emplace_back("report.md", io::paper_report(out.run, utc_now()));
  io::write_files_atomically(out_dir, files);
  for (const auto& f : files) out.files.push_back(f.first);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace vsaopt::repro
