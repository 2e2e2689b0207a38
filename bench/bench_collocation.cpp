// Direct collocation (issue 5's target: case E, 200 intervals, IPOPT solve under 100 ms).

#include <benchmark/benchmark.h>

#include "solve_loop.hpp"
#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/repro/paper_setups.hpp"

namespace {

using namespace vsaopt;

void BM_CollocationCaseE(benchmark::State& state) {
  // examples/case_e.yaml: case D with |φ| ≤ 0.15 rad, v = 1 rad/s, t_f = 1.2 s.
  const ocp::Problem p =
      repro::with_deflection_limit(repro::linear_case(model::MotorKind::pt2_jtf));
  collocation::CollocationOptions o;
  o.intervals = static_cast<int>(state.range(0));
  o.refinements = 0;
  o.resimulate = false;
  bench::time_solves(state, "ipopt_iterations",
                     [&] { return collocation::solve_collocation(p, o); });
}
BENCHMARK(BM_CollocationCaseE)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace
