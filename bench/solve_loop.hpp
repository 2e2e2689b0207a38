#pragma once
// The loop every solver benchmark runs: solve, keep the objective alive, report the solver's
// iteration count as a counter; the last answer is returned for checks after the timing.

#include <benchmark/benchmark.h>

#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::bench {

template <class Solve>
ocp::Solution time_solves(benchmark::State& state, const char* counter, Solve&& solve) {
  ocp::Solution last;
  for (auto _ : state) {
    last = solve();
    benchmark::DoNotOptimize(last.objective);
  }
  state.counters[counter] = last.iterations;
  return last;
}

}  // namespace vsaopt::bench
