#include "vsaopt/io/atomic_files.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace vsaopt::io {

namespace fs = std::filesystem;

void write_files_atomically(const std::string& dir,
                            const std::vector<std::pair<std::string, std::string>>& files) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the output folder: " + ec.message());
  std::vector<fs::path> temps;
  auto cleanup = [&] {
    for (const fs::path& t : temps) fs::remove(t, ec);
  };
  const std::string suffix = ".tmp." + std::to_string(::getpid());
  for (const auto& [name, content] : files) {
    const fs::path temp = fs::path(dir) / (name + suffix);
    temps.push_back(temp);
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      cleanup();
      throw std::runtime_error((fs::path(dir) / name).string() + ": cannot write the file");
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    fs::rename(temps[i], fs::path(dir) / files[i].first, ec);
    if (ec) {
      cleanup();
      throw std::runtime_error((fs::path(dir) / files[i].first).string() +
                               ": cannot move the file into place: " + ec.message());
    }
  }
}

void check_output_folder(const std::string& dir) {
  std::error_code ec;
  fs::path existing = fs::absolute(fs::path(dir), ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the output folder: " + ec.message());
  // The folder itself, or the nearest ancestor that exists: where create_directories would start.
  while (!fs::exists(existing, ec) && existing.has_parent_path() &&
         existing.parent_path() != existing)
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    throw std::runtime_error(dir + ": cannot create the output folder: " + existing.string() +
                             " is not a folder");
  if (::access(existing.c_str(), W_OK | X_OK) != 0)
    throw std::runtime_error(dir + ": cannot create the output folder: " + existing.string() +
                             " is not writable");
}

}  // namespace vsaopt::io
