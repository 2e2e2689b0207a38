#include "picture_commands.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "vsaopt/io/atomic_files.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/plots.hpp"
#include "vsaopt/io/report.hpp"
#include "vsaopt/repro/reproduce.hpp"

namespace vsaopt::cli {

int run_reproduce(const std::string& out_dir) {
  const repro::Reproduction r = repro::reproduce(
      out_dir, [](const std::string& line) {  // "[3/12] Fig. 7 and 8", "drawing 11 figures"
        std::cerr << "vsaopt reproduce" << (line.rfind('[', 0) == 0 ? " " : ": ") << line
                  << " ...\n";
      });
  int agree = 0;
  for (const auto& c : r.run.cases) agree += c.verdict.rfind("agrees", 0) == 0;
  std::cout << "vsaopt reproduce: " << r.run.figures.size() << " figures and report.md in "
            << out_dir << " (" << static_cast<int>(r.seconds + 0.5) << " s)\n  cases A-H: " << agree
            << " of " << r.run.cases.size()
            << " agree with the paper (see report.md for how and why)\n";
  for (const auto& c : r.run.cases)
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
