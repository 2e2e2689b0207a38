// Switching-time optimization of the QA-joint throw (issue 4's target: <= 5 ms at the least,
// <= 1 ms as the goal): one back-swing, 65 deg/s, sigma = 9 deg, phi <= sigma, t_f = 0.38 s.

#include <benchmark/benchmark.h>

#include <cmath>

#include "solve_loop.hpp"
#include "vsaopt/repro/figures.hpp"
#include "vsaopt/repro/paper_setups.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace {

using namespace vsaopt;

/// One back-swing at 65°/s, σ = 9° (preset), φ ≤ σ, t_f = 0.38 s, final state only.
ocp::Problem qa_throw(double t_f = 0.38) {
  ocp::Problem p = repro::qa_problem(65.0, 9.0, t_f);
  p.simulation.samples = 2;
  return p;
}

void run(benchmark::State& state, const ocp::Problem& p, const sto::StoOptions& o) {
  bench::time_solves(state, "evaluations", [&] { return sto::solve_switching_time(p, o); });
}

void run_one_switch(benchmark::State& state, sto::Algorithm algorithm) {
  sto::StoOptions o;
  o.algorithm = algorithm;
  o.switches = 1;
  run(state, qa_throw(), o);
}

void BM_StoQaThrowSlsqp(benchmark::State& state) { run_one_switch(state, sto::Algorithm::slsqp); }
// Issue 13's rows. One local search, the global phase off (issue 4's benchmark as it was).
void BM_StoQaThrowLocalOnly(benchmark::State& state) {
  sto::StoOptions o;
  o.switches = 1;
  o.global_phase = false;
  run(state, qa_throw(), o);
}
// The global phase with every switch count (`switches: auto`), the certificate included.
void BM_StoQaThrowGlobalAuto(benchmark::State& state) { run(state, qa_throw(), {}); }
// `vsaopt solve` with method auto: the global phase, and collocation where the certificate finds
// the bang-bang answer improvable (it is here: riding σ does better).
void BM_SolveAutoQaThrow(benchmark::State& state) {
  const ocp::Problem p = qa_throw();
  bench::time_solves(state, "evaluations", [&] { return solve::solve(p); });
}
BENCHMARK(BM_StoQaThrowLocalOnly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StoQaThrowGlobalAuto)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolveAutoQaThrow)->Unit(benchmark::kMillisecond)->Iterations(3);
void BM_StoQaThrowNelderMead(benchmark::State& state) {
  run_one_switch(state, sto::Algorithm::nelder_mead);
}
// Replanning: the problem asks for rtol 1e-{arg} (search and answer), what a controller that
// needs only the switch time would. Its price in optimality is measured, not assumed: the
// command found, re-simulated at rtol 1e-12, against the optimum of a search at 1e-11 that ends
// on the limit to 1e-13 rad (counter `gap`, relative; the issue asks for 1e-6).
void BM_StoQaThrowSlsqpReplanning(benchmark::State& state) {
  ocp::Problem p = qa_throw();
  p.simulation.rel_tol = std::pow(10.0, -static_cast<double>(state.range(0)));
  sto::StoOptions o;
  o.switches = 1;
  const ocp::Solution s =
      bench::time_solves(state, "evaluations", [&] { return sto::solve_switching_time(p, o); });
  ocp::Problem exact = qa_throw();
  exact.simulation.rel_tol = 1e-12;
  sto::StoOptions tight = o;
  tight.search_rel_tol = 1e-11;
  tight.constraint_tolerance = 1e-13;  // on the limit, not just within 1e-9 rad of it
  const double optimum = sto::solve_switching_time(exact, tight).objective;
  const ocp::Solution found =
      ocp::evaluate(exact, exact.model(),
                    sim::bang_bang(s.switch_times, s.first_level, exact.motor_velocity.min,
                                   exact.motor_velocity.max, exact.final_time));
  state.counters["gap"] = (optimum - found.objective) / optimum;
  state.counters["excess_rad"] = found.deflection_excess;
}
BENCHMARK(BM_StoQaThrowSlsqp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StoQaThrowSlsqpReplanning)->Arg(9)->Arg(6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StoQaThrowNelderMead)->Unit(benchmark::kMillisecond);

// Cost over the number of switches (SLSQP, t_f = 0.5 s so that three fit).
void BM_StoQaThrowOverSwitches(benchmark::State& state) {
  sto::StoOptions o;
  o.switches = static_cast<int>(state.range(0));
  run(state, qa_throw(0.5), o);
}
BENCHMARK(BM_StoQaThrowOverSwitches)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

// The 5 σ × 25 velocities grid of Fig. 7/8 (one back-swing, t_f free), in parallel on every
// core; its grid-size scaling: argument = velocity step in deg/s (5: 25 columns, 10: 13, 20: 7).
void BM_Fig7Grid(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(repro::figures_7_and_8(static_cast<double>(state.range(0))));
}
BENCHMARK(BM_Fig7Grid)
    ->Arg(20)
    ->Arg(10)
    ->Arg(5)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
