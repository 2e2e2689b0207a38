#pragma once
// SIGINT and SIGTERM as a request to stop (issue 18): a sweep that a user's Ctrl-C or a cluster
// scheduler's SIGTERM ends keeps every finished point in its journal and says how to resume.

#include "vsaopt/sim/deadline.hpp"

namespace vsaopt::cli {

/// While it lives, the first SIGINT or SIGTERM sets flag() (work under a deadline cancelled by
/// it winds down within milliseconds); a second one ends the process at once, as the signal's
/// default action would have. The previous handlers come back when it goes.
class StopOnSignals {
 public:
  StopOnSignals();
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

  sim::Deadline::CancelFlag flag() const;
  /// The signal that asked to stop (0: none yet).
  int signal() const;
  /// The conventional exit status after it: 128 + the signal (130 for SIGINT, 143 for SIGTERM).
  int exit_status() const { return 128 + signal(); }
};

}  // namespace vsaopt::cli
