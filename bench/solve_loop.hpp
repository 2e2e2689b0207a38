#pragma once
// The loop every solver benchmark runs: solve, keep the objective alive, report the solver's
// iteration count as a counter.

#include <benchmark/benchmark.h>

#include "vsaopt/ocp/solution.hpp"

namespace vsaopt::bench {

template <class Solve>
void time_solves(benchmark::State& state, const char* counter, Solve&& solve) {
  int iterations = 0;
  for (auto _ : state) {
    const ocp::Solution s = solve();
    iterations = s.iterations;
    benchmark::DoNotOptimize(s.objective);
  }
  state.counters[counter] = iterations;
}

}  // namespace vsaopt::bench
