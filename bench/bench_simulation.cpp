// Simulation speed (DESIGN.md: speed is measured here, never in unit tests).
// Run: build/release/bench/vsaopt_bench --benchmark_repetitions=5
// --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/sim/exact_propagator.hpp"
#include "vsaopt/sim/simulate.hpp"

namespace {

using namespace vsaopt;

model::JointParams case_d() {
  model::JointParams p;
  p.link_inertia = 1.0;
  p.motor = {model::MotorKind::pt2_jtf, 0.5, 1.0e4, 150.0, std::nullopt};
  p.spring.stiffness = 100.0;
  return p;
}

// One arc of exact propagation (the kernel of every linear solve): a 7×7 matrix exponential.
void BM_ExactPropagationOneArc(benchmark::State& state) {
  const model::JointModel m(case_d());
  sim::ExactPropagator prop(m);
  const model::Vector x = model::Vector::Constant(5, 0.1);
  const model::Vector u = model::Vector::Constant(1, 1.0), rate = model::Vector::Zero(1);
  model::Vector out(5);
  for (auto _ : state) {
    prop.propagate(x, u, rate, 0.1, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_ExactPropagationOneArc);

// Case D, ten switches, final state only (2 output samples).
void BM_ExactSimulationCaseDTenSwitches(benchmark::State& state) {
  const model::JointModel m(case_d());
  std::vector<double> t;
  for (int k = 1; k <= 10; ++k) t.push_back(0.1 * k);
  const auto c = sim::bang_bang(t, sim::Level::upper, -1, 1, 1.1);
  sim::SimOptions o;
  o.samples = 2;
  for (auto _ : state) benchmark::DoNotOptimize(sim::simulate(m, model::Vector::Zero(5), c, o));
}
BENCHMARK(BM_ExactSimulationCaseDTenSwitches)->Unit(benchmark::kMicrosecond);

// One QA-joint throw (one back-swing) with events, final state only; argument = −log10 of the
// relative tolerance (11: the default, 9: the switching-time search's).
void qa_throw(benchmark::State& state, sim::Method method) {
  const model::JointModel m(model::qa_joint_preset());
  const double v = 65.0 * std::numbers::pi / 180.0;
  const auto c = sim::bang_bang({0.2}, sim::Level::lower, -v, v, 0.5);
  sim::SimOptions o;
  o.method = method;
  o.samples = 2;
  o.rel_tol = std::pow(10.0, -static_cast<double>(state.range(0)));
  long steps = 0;
  for (auto _ : state) {
    const sim::SimResult r = sim::simulate(m, model::Vector::Zero(5), c, o);
    steps = r.steps;
    benchmark::DoNotOptimize(r.x_final.data());
  }
  state.counters["steps"] = static_cast<double>(steps);
}
void BM_AdaptiveQaThrow(benchmark::State& state) { qa_throw(state, sim::Method::adaptive); }
void BM_RungeKuttaQaThrow(benchmark::State& state) { qa_throw(state, sim::Method::runge_kutta); }
BENCHMARK(BM_AdaptiveQaThrow)->Arg(11)->Arg(9)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RungeKuttaQaThrow)->Arg(11)->Arg(9)->Unit(benchmark::kMicrosecond);

}  // namespace
