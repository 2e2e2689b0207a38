#pragma once
/// @file
/// The filter of Wächter & Biegler's line search (Math. Program. 106, 2006, §2.3): pairs
/// (θ, φ) of constraint violation and barrier function that a trial point must improve on in
/// one of the two, and the violation no point may reach.

#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

namespace vsaopt::nlp {

/// The filter: pairs (θ, φ) an accepted point must improve on in one of the two.
class Filter {
 public:
  void reset(double theta_max) {
    entries_.clear();
    theta_max_ = theta_max;
  }
  bool acceptable(double theta, double phi) const {
    if (!(theta < theta_max_)) return false;
    for (const auto& [t, p] : entries_)
      if (theta >= t && phi >= p) return false;
    return true;
  }
  void add(double theta, double phi) {
    std::erase_if(entries_, [&](const auto& e) { return e.first >= theta && e.second >= phi; });
    entries_.emplace_back(theta, phi);
  }
  bool empty() const { return entries_.empty(); }

 private:
  std::vector<std::pair<double, double>> entries_;
  double theta_max_ = std::numeric_limits<double>::infinity();
};

}  // namespace vsaopt::nlp
