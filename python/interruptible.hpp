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

#include "vsaopt/sim/deadline.hpp"

namespace vsaopt::python {

/// The flag a deadline carries to be cancelled (sim::Deadline::cancelled_by).
using Flag = std::shared_ptr<std::atomic<bool>>;

/// Runs `work(deadline)` off the GIL with `deadline` cancelled by Ctrl-C. Returns its result, or,
/// after a signal handler raised, calls `on_interrupt(result, error)` (with the GIL held: it may
/// attach what was done to the exception) and raises that Python error; the work's own C++
/// exceptions propagate unchanged.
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
    while (done.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
      if (interrupt) continue;
      py::gil_scoped_acquire locked;
      if (PyErr_CheckSignals() != 0) {  // the handler raised (KeyboardInterrupt)
        interrupt.emplace();            // takes the Python error out of the interpreter
        flag->store(true);
      }
    }
    worker.join();
  }
  Result result = done.get();  // rethrows the work's own exception
  if (interrupt) {
    if (on_interrupt) on_interrupt(result, *interrupt);
    throw std::move(*interrupt);
  }
  return result;
}

}  // namespace vsaopt::python
