#pragma once
// Running library work with the GIL released while Ctrl-C still works (issue 17): the work runs
// on its own thread; the calling thread wakes every 20 ms, takes the GIL to let Python run its
// signal handlers, and on KeyboardInterrupt (or any error they raise) sets the work's cancel
// flag, waits for it to stop, and raises.

#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <thread>
#include <utility>

#include "vsaopt/sim/deadline.hpp"

namespace vsaopt::python {

/// The flag a deadline carries to be cancelled (sim::Deadline::cancelled_by).
using Flag = std::shared_ptr<std::atomic<bool>>;

/// Joins the work's thread however the waiting ends, cancelling the work first if it has not
/// finished: a std::thread destroyed unjoined would terminate the interpreter.
class JoinOnExit {
 public:
  JoinOnExit(std::thread& worker, Flag flag) : worker_(worker), flag_(std::move(flag)) {}
  JoinOnExit(const JoinOnExit&) = delete;
  JoinOnExit& operator=(const JoinOnExit&) = delete;
  ~JoinOnExit() {
    flag_->store(true);  // a no-op for finished work
    worker_.join();
  }

 private:
  std::thread& worker_;
  Flag flag_;
};

/// Runs `work(deadline)` off the GIL with `deadline` cancelled by Ctrl-C. Returns its result.
/// After a signal handler raised, the Python error is raised (KeyboardInterrupt), whatever the
/// work then returned or threw; where it returned, `on_interrupt(result, error)` (with the GIL
/// held) may first attach what was done to the exception. The work's own C++ exceptions
/// propagate unchanged otherwise.
template <class Result>
Result run_interruptible(
    const std::function<Result(const sim::Deadline&)>& work,
    const std::function<void(Result&, pybind11::error_already_set&)>& on_interrupt = {}) {
  namespace py = pybind11;
  const Flag flag = std::make_shared<std::atomic<bool>>(false);
  const sim::Deadline deadline = sim::Deadline{}.cancelled_by(flag);
  std::packaged_task<Result()> task([&] { return work(deadline); });
  std::future<Result> done = task.get_future();
  std::optional<py::error_already_set> interrupt;
  {
    py::gil_scoped_release unlocked;
    std::thread worker(std::move(task));
    const JoinOnExit join(worker, flag);
    while (done.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
      if (interrupt) continue;  // cancelled: waiting for the work to notice
      py::gil_scoped_acquire locked;
      if (PyErr_CheckSignals() != 0) {  // the handler raised (KeyboardInterrupt)
        interrupt.emplace();            // takes the Python error out of the interpreter
        flag->store(true);
      }
    }
  }
  if (!interrupt) return done.get();  // or rethrows the work's own exception
  try {
    Result result = done.get();
    if (on_interrupt) on_interrupt(result, *interrupt);
  } catch (...) {  // the interrupt is what the user asked for: it wins over what came of it
  }
  throw std::move(*interrupt);
}

}  // namespace vsaopt::python
