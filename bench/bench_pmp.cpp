// PMP solve of case D with about ten switches (issue 3's speed target: under 20 µs).

#include <benchmark/benchmark.h>

#include "vsaopt/pmp/linear_pmp.hpp"

namespace {

using namespace vsaopt;

ocp::Problem case_d_ten_switches() {
  ocp::Problem p;
  p.source = "bench";
  p.joint.link_inertia = 1.0;
  p.joint.motor = {model::MotorKind::pt2_jtf, 0.5, 1.0e4, 150.0, std::nullopt};
  p.joint.spring.stiffness = 100.0;
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = 3.3;  // ω = 10 rad/s: about ten half periods, ten switches
  p.simulation.samples = 2;
  return p;
}

void BM_PmpSolveCaseD(benchmark::State& state) {
  const ocp::Problem p = case_d_ten_switches();
  std::size_t switches = 0;
  for (auto _ : state) {
    const ocp::Solution sol = pmp::solve_pmp(p);
    switches = sol.switch_times.size();
    benchmark::DoNotOptimize(sol.objective);
  }
  state.counters["switches"] = static_cast<double>(switches);
}
BENCHMARK(BM_PmpSolveCaseD)->Unit(benchmark::kMicrosecond);

// What a sweep or a replanning loop calls: value, switch times and the forward/backward
// cross-check, no dense trajectory.
void BM_PmpSolveCaseDNoDenseOutput(benchmark::State& state) {
  const ocp::Problem p = case_d_ten_switches();
  pmp::PmpOptions o;
  o.dense_output = false;
  for (auto _ : state) benchmark::DoNotOptimize(pmp::solve_pmp(p, o).objective);
}
BENCHMARK(BM_PmpSolveCaseDNoDenseOutput)->Unit(benchmark::kMicrosecond);

// How the cost grows with t_f (and so with the number of switches, one per half period):
// argument = t_f in tenths of a second.
void BM_PmpSolveCaseDOverFinalTime(benchmark::State& state) {
  ocp::Problem p = case_d_ten_switches();
  p.final_time = static_cast<double>(state.range(0)) / 10.0;
  pmp::PmpOptions o;
  o.dense_output = false;
  std::size_t switches = 0;
  for (auto _ : state) {
    const ocp::Solution sol = pmp::solve_pmp(p, o);
    switches = sol.switch_times.size();
    benchmark::DoNotOptimize(sol.objective);
  }
  state.counters["switches"] = static_cast<double>(switches);
}
BENCHMARK(BM_PmpSolveCaseDOverFinalTime)
    ->Arg(6)
    ->Arg(12)
    ->Arg(33)
    ->Arg(66)
    ->Arg(132)
    ->Unit(benchmark::kMicrosecond);

void BM_PmpSwitchingStructureCaseD(benchmark::State& state) {
  const ocp::Problem p = case_d_ten_switches();
  const model::JointModel m = p.model();
  model::Vector c = model::Vector::Zero(5);
  c[m.q_dot_index()] = 1.0;
  for (auto _ : state) benchmark::DoNotOptimize(pmp::analyze_switching(m, c, p.final_time));
}
BENCHMARK(BM_PmpSwitchingStructureCaseD)->Unit(benchmark::kMicrosecond);

}  // namespace
