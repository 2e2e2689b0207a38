#include "stop_signals.hpp"

#include <csignal>

namespace vsaopt::cli {
namespace {

// Lock-free atomics are what a signal handler may touch (std::atomic<bool>/<int> are on every
// platform we build for; the static_asserts below say so).
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
struct sigaction g_old_int, g_old_term;
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

void on_signal(int sig) {
  if (g_stop.load()) {  // the second one: stop now, as without us
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signal.store(sig);  // before the flag: whoever sees the flag sees which signal set it
  g_stop.store(true);
}

}  // namespace

StopOnSignals::StopOnSignals() {
  g_stop = false;
  g_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_signal;
  action.sa_flags = SA_RESTART;  // a journal write the signal lands in goes on, not fails
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &g_old_int);
  sigaction(SIGTERM, &action, &g_old_term);
}

StopOnSignals::~StopOnSignals() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

sim::Deadline::CancelFlag StopOnSignals::flag() const {
  // A non-owning pointer: the flag is static, and outlives every deadline that carries it.
  return sim::Deadline::CancelFlag(&g_stop, [](const std::atomic<bool>*) {});
}

int StopOnSignals::signal() const { return g_signal.load(); }

}  // namespace vsaopt::cli
