#include "picture_commands.hpp"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "vsaopt/io/atomic_files.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/plots.hpp"
#include "vsaopt/io/report.hpp"
#include "vsaopt/repro/paper_run.hpp"

namespace vsaopt::cli {
namespace {

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

}  // namespace

int run_reproduce(const std::string& out_dir) {
  io::check_output_folder(out_dir);  // before the 30 s of work, not after
  const auto t0 = std::chrono::steady_clock::now();
  const repro::PaperRun run = repro::run_paper(
      [](const std::string& line) { std::cerr << "vsaopt reproduce " << line << " ...\n"; });
  std::cerr << "vsaopt reproduce: drawing " << run.figures.size() << " figures ...\n";
  std::vector<std::pair<std::string, std::string>> files;
  for (const repro::FigureData& f : run.figures) {
    const std::string csv = f.to_csv();
    const std::string stem = f.file_name.substr(0, f.file_name.size() - 4);
    for (auto& image : io::render_plot(io::paper_plot(f), csv, stem))
      files.push_back(std::move(image));
    files.emplace_back(f.file_name, csv);
  }
  files.emplace_back("report.md", io::paper_report(run, utc_now()));
  io::write_files_atomically(out_dir, files);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int agree = 0;
  for (const auto& c : run.cases) agree += c.verdict.rfind("agrees", 0) == 0;
  std::cout << "vsaopt reproduce: " << run.figures.size() << " figures and report.md in " << out_dir
            << " (" << static_cast<int>(secs + 0.5) << " s)\n  cases A-H: " << agree << " of "
            << run.cases.size() << " agree with the paper (see report.md for how and why)\n";
  for (const auto& c : run.cases)
    std::cout << "    " << c.item << "  " << c.verdict << " — " << c.ours << '\n';
  return 0;
}

int run_plot(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir))
    throw io::InputError(dir, 0, "", "is not a folder with vsaopt output");
  std::vector<std::pair<std::string, std::string>> files;
  for (const char* name : {"trajectory.csv", "sweep.csv"}) {
    const fs::path p = fs::path(dir) / name;
    if (!fs::exists(p)) continue;
    std::ifstream in(p, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    std::ostringstream summary;
    if (const fs::path s = fs::path(dir) / "summary.json"; fs::exists(s))
      summary << std::ifstream(s, std::ios::binary).rdbuf();
    io::PlotJob job;
    try {
      job = io::output_plot(name, text.str(), summary.str());
    } catch (const std::invalid_argument& e) {
      throw io::InputError(p.string(), 1, "", e.what());
    }
    const std::string stem = fs::path(name).stem().string();
    for (auto& image : io::render_plot(job.spec, job.csv, stem)) files.push_back(std::move(image));
  }
  if (files.empty()) throw io::InputError(dir, 0, "", "holds neither trajectory.csv nor sweep.csv");
  io::write_files_atomically(dir, files);
  for (const auto& f : files) std::cout << "  wrote " << (fs::path(dir) / f.first).string() << '\n';
  return 0;
}

}  // namespace vsaopt::cli
