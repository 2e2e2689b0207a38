// Switching-time optimization of the QA-joint throw (issue 4's target: <= 5 ms at the least,
// <= 1 ms as the goal): one back-swing, 65 deg/s, sigma = 9 deg, phi <= sigma, t_f = 0.38 s.

#include <benchmark/benchmark.h>

#include <numbers>

#include "vsaopt/model/presets.hpp"
#include "vsaopt/repro/figures.hpp"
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

// Cost over the number of switches (SLSQP, t_f = 0.5 s so that three fit).
void BM_StoQaThrowOverSwitches(benchmark::State& state) {
  ocp::Problem p = qa_throw();
  p.final_time = 0.5;
  sto::StoOptions o;
  o.switches = static_cast<int>(state.range(0));
  int evaluations = 0;
  for (auto _ : state) {
    const ocp::Solution s = sto::solve_switching_time(p, o);
    evaluations = s.iterations;
    benchmark::DoNotOptimize(s.objective);
  }
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_StoQaThrowOverSwitches)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

// The 5 σ × 25 velocities grid of Fig. 7/8 (one back-swing, t_f free), in parallel on every
// core; its grid-size scaling: argument = velocity step in deg/s (5: 25 columns, 10: 13, 20: 7).
void BM_Fig7Grid(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(repro::figures_7_and_8(static_cast<double>(state.range(0))));
}
BENCHMARK(BM_Fig7Grid)->Arg(20)->Arg(10)->Arg(5)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
