#pragma once
/// @file
/// A deterministic share of a sweep's grid (issue 18): `--shard K/N` for a cluster's job array.

#include <cstddef>
#include <string>
#include <vector>

#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::sweep {

/// Shard `k` of `n` (1 ≤ k ≤ n) holds the points whose grid index i has i mod n = k − 1:
/// interleaved, so that the costly corners of a grid (solve times differ by 100× across one)
/// spread over the shards instead of landing in one.
struct Shard {
  int k = 1;
  int n = 1;
  bool holds(std::size_t index) const {
    return index % static_cast<std::size_t>(n) == static_cast<std::size_t>(k - 1);
  }
  bool whole() const { return n == 1; }
  std::string label() const { return std::to_string(k) + "/" + std::to_string(n); }
};

/// Parses "K/N"; throws io::InputError naming `--shard` unless 1 ≤ K ≤ N ≤ 100000.
Shard parse_shard(const std::string& text);

/// The points of `points` that `shard` holds, in grid order.
std::vector<Point> points_of(const std::vector<Point>& points, const Shard& shard);

}  // namespace vsaopt::sweep
