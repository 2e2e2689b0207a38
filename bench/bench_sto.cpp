// Switching-time optimization of the QA-joint throw (issue 4's target: <= 5 ms at the least,
// <= 1 ms as the goal): one back-swing, 65 deg/s, sigma = 9 deg, phi <= sigma, t_f = 0.38 s.

#include <benchmark/benchmark.h>

#include <numbers>

#include "vsaopt/model/presets.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace {

using namespace vsaopt;

ocp::Problem qa_throw() {
  ocp::Problem p;
  p.source = "bench";
  p.joint = model::qa_joint_preset();
  const double v = 65.0 * std::numbers::pi / 180.0;
  p.motor_velocity = {-v, v};
  p.final_time = 0.38;
  p.simulation.samples = 2;
  return p;
}

void run(benchmark::State& state, sto::Algorithm algorithm) {
  const ocp::Problem p = qa_throw();
  sto::StoOptions o;
  o.algorithm = algorithm;
  o.switches = 1;
  int evaluations = 0;
  for (auto _ : state) {
    const ocp::Solution s = sto::solve_switching_time(p, o);
    evaluations = s.iterations;
    benchmark::DoNotOptimize(s.objective);
  }
  state.counters["evaluations"] = evaluations;
}

void BM_StoQaThrowSlsqp(benchmark::State& state) { run(state, sto::Algorithm::slsqp); }
void BM_StoQaThrowNelderMead(benchmark::State& state) { run(state, sto::Algorithm::nelder_mead); }
BENCHMARK(BM_StoQaThrowSlsqp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StoQaThrowNelderMead)->Unit(benchmark::kMillisecond);

}  // namespace
