#pragma once
// sweep.csv read back for comparisons between runs (resumed, sharded, over MPI).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace vsaopt::testing {

using SweepTable = std::vector<std::map<std::string, std::string>>;

/// sweep.csv as rows of named fields, without solve_time_s (the only one that differs between
/// two runs of a point: a wall-clock time).
inline SweepTable read_sweep_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  auto fields = [](const std::string& line) {
    std::vector<std::string> out{""};
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (c == '"' && quoted && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        out.emplace_back();
      } else {
        out.back() += c;
      }
    }
    return out;
  };
  std::string line;
  std::getline(in, line);
  const auto names = fields(line);
  SweepTable t;
  while (std::getline(in, line)) {
    const auto f = fields(line);
    EXPECT_EQ(f.size(), names.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < f.size() && i < names.size(); ++i)
      if (names[i] != "solve_time_s") row[names[i]] = f[i];
    t.push_back(row);
  }
  return t;
}

}  // namespace vsaopt::testing
