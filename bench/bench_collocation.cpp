// Direct collocation (issue 5's target: case E, 200 intervals, IPOPT solve under 100 ms).

#include <benchmark/benchmark.h>

#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/model/presets.hpp"

namespace {

using namespace vsaopt;

/// Case E as in examples/case_e.yaml: case D with |φ| ≤ 0.15 rad, v = 1 rad/s, t_f = 1.2 s.
ocp::Problem case_e() {
  ocp::Problem p;
  p.source = "bench";
  p.joint = model::linear_case_preset(model::MotorKind::pt2_jtf);
  p.joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
  p.joint.deflection_limit.value = 0.15;
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = 1.2;
  return p;
}

void BM_CollocationCaseE(benchmark::State& state) {
  const ocp::Problem p = case_e();
  collocation::CollocationOptions o;
  o.intervals = static_cast<int>(state.range(0));
  o.refinements = 0;
  o.resimulate = false;
  int iterations = 0;
  for (auto _ : state) {
    const ocp::Solution s = collocation::solve_collocation(p, o);
    iterations = s.iterations;
    benchmark::DoNotOptimize(s.objective);
  }
  state.counters["ipopt_iterations"] = iterations;
}
BENCHMARK(BM_CollocationCaseE)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace
