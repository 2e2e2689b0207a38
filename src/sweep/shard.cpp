#include "vsaopt/sweep/shard.hpp"

#include <cstdlib>

#include "vsaopt/io/input_error.hpp"

namespace vsaopt::sweep {

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  auto whole_number = [](const std::string& s, long& out) {
    char* end = nullptr;
    out = std::strtol(s.c_str(), &end, 10);
    return !s.empty() && end == s.c_str() + s.size();
  };
  long k = 0, n = 0;
  if (slash == std::string::npos || !whole_number(text.substr(0, slash), k) ||
      !whole_number(text.substr(slash + 1), n) || k < 1 || n < 1 || k > n || n > 100000)
    throw io::InputError(
        "--shard", 0, "",
        "expected K/N with 1 <= K <= N <= 100000 (e.g. 3/8), got " + io::quoted(text));
  return {static_cast<int>(k), static_cast<int>(n)};
}

std::vector<Point> points_of(const std::vector<Point>& points, const Shard& shard) {
  std::vector<Point> out;
  for (const Point& p : points)
    if (shard.holds(p.index)) out.push_back(p);
  return out;
}

}  // namespace vsaopt::sweep
