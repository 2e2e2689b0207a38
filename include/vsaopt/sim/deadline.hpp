#pragma once
/// @file
/// A wall-clock deadline that every long loop of a solve checks (issue 20): simulations between
/// steps, searches between evaluations, the global phase between starts, IPOPT between
/// iterations, sweeps between points. It lives in sim/, the lowest layer that checks it.
/// A deadline may also carry a caller's cancel flag (the Python bindings' Ctrl-C, issue 17):
/// once the flag is set it has passed, wherever the work is.

#include <atomic>
#include <chrono>
#include <limits>
#include <memory>

namespace vsaopt::sim {

class Deadline {
 public:
  using Clock = std::chrono::steady_clock;

  /// Never passes.
  Deadline() = default;
  /// `seconds` from now; +∞ (or anything beyond a century) never passes, ≤ 0 has passed.
  static Deadline after(double seconds);

  using CancelFlag = std::shared_ptr<const std::atomic<bool>>;

  /// The same deadline, also passed once `*flag` is true.
  Deadline cancelled_by(CancelFlag flag) const {
    Deadline d = *this;
    d.cancel_ = std::move(flag);
    return d;
  }
  /// The same deadline with `other`'s cancel flag (where it has one and this has none): a
  /// deadline derived from another with `after` keeps its caller's way to stop it.
  Deadline cancelled_with(const Deadline& other) const {
    return cancel_ || !other.cancel_ ? *this : cancelled_by(other.cancel_);
  }
  bool cancelled() const { return cancel_ && cancel_->load(std::memory_order_relaxed); }

  /// Whether it can never pass: no time and no cancel flag.
  bool never() const { return at_ == Clock::time_point::max() && !cancel_; }
  bool passed() const {
    return cancelled() || (at_ != Clock::time_point::max() && Clock::now() >= at_);
  }
  /// Seconds left (0 once passed, +∞ without a time).
  double remaining_s() const;
  /// The budget this deadline was made with [s] (+∞ for never): for messages.
  double budget_s() const { return budget_s_; }
  /// When it passes (time_point::max() for never).
  Clock::time_point instant() const { return at_; }
  /// Whichever of the two times passes first, with either's cancel flag (this one's if both).
  Deadline earlier(const Deadline& other) const {
    return other.at_ < at_ ? other.cancelled_by(cancel_ ? cancel_ : other.cancel_)
                           : cancelled_with(other);
  }

 private:
  Clock::time_point at_ = Clock::time_point::max();
  double budget_s_ = std::numeric_limits<double>::infinity();
  CancelFlag cancel_;
};

}  // namespace vsaopt::sim
