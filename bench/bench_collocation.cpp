// Direct collocation: case E by each NLP solver over the mesh size (issue 14's target: 200
// intervals in 30 ms), and the other problems (QA-joint with σ free, a QA throw with t_f
// free, case F) with the default refinement, by each solver.

#include <benchmark/benchmark.h>

#include "solve_loop.hpp"
#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/repro/paper_setups.hpp"

namespace {

using namespace vsaopt;

ocp::Problem example(const char* name) {
  return io::load_problem(std::string(VSAOPT_SOURCE_DIR) + "/examples/" + name + ".yaml");
}

ocp::NlpSolver solver_of(int64_t arg) {
  return arg == 0 ? ocp::NlpSolver::internal : ocp::NlpSolver::ipopt;
}

void BM_CollocationCaseE(benchmark::State& state) {
  // examples/case_e.yaml: case D with |φ| ≤ 0.15 rad, v = 1 rad/s, t_f = 1.2 s.
  const ocp::Problem p =
      repro::with_deflection_limit(repro::linear_case(model::MotorKind::pt2_jtf));
  collocation::CollocationOptions o;
  o.intervals = static_cast<int>(state.range(0));
  o.nlp_solver = solver_of(state.range(1));
  o.refinements = 0;
  o.resimulate = false;
  bench::time_solves(state, "iterations", [&] { return collocation::solve_collocation(p, o); });
  state.SetLabel(state.range(1) == 0 ? "internal" : "ipopt");
}
BENCHMARK(BM_CollocationCaseE)
    ->ArgsProduct({{50, 100, 200, 400, 800}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

/// An example file, solved by collocation with its default options and the NLP solver of the
/// benchmark's argument.
void collocation_of(benchmark::State& state, const ocp::Problem& p) {
  collocation::CollocationOptions o;
  o.nlp_solver = solver_of(state.range(0));
  bench::time_solves(state, "iterations", [&] { return collocation::solve_collocation(p, o); });
  state.SetLabel(state.range(0) == 0 ? "internal" : "ipopt");
}

void BM_CollocationQaSigmaFree(benchmark::State& state) {  // case H at 65 deg/s
  collocation_of(state, example("case_h"));
}
BENCHMARK(BM_CollocationQaSigmaFree)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_CollocationQaFreeFinalTime(benchmark::State& state) {
  ocp::Problem p = example("qa_joint");
  p.final_time_range = model::Range{0.2, 0.6};  // the release instant free
  p.final_time = 0.6;
  collocation_of(state, p);
}
BENCHMARK(BM_CollocationQaFreeFinalTime)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_CollocationCaseF(benchmark::State& state) { collocation_of(state, example("case_f")); }
BENCHMARK(BM_CollocationCaseF)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
