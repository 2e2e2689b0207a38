#pragma once
/// @file
/// A wall-clock deadline that every long loop of a solve checks (issue 20): simulations between
/// steps, searches between evaluations, the global phase between starts, IPOPT between
/// iterations, sweeps between points. It lives in sim/, the lowest layer that checks it.

#include <chrono>
#include <limits>

namespace vsaopt::sim {

class Deadline {
 public:
  using Clock = std::chrono::steady_clock;

  /// Never passes.
  Deadline() = default;
  /// `seconds` from now; +∞ (or anything beyond a century) never passes, ≤ 0 has passed.
  static Deadline after(double seconds);

  bool never() const { return at_ == Clock::time_point::max(); }
  bool passed() const { return !never() && Clock::now() >= at_; }
  /// Seconds left (0 once passed, +∞ for never).
  double remaining_s() const;
  /// The budget this deadline was made with [s] (+∞ for never): for messages.
  double budget_s() const { return budget_s_; }
  /// When it passes (time_point::max() for never).
  Clock::time_point instant() const { return at_; }
  /// Whichever of the two passes first.
  Deadline earlier(const Deadline& other) const { return other.at_ < at_ ? other : *this; }

 private:
  Clock::time_point at_ = Clock::time_point::max();
  double budget_s_ = std::numeric_limits<double>::infinity();
};

}  // namespace vsaopt::sim
