// The two-link elastic arm's model (issue 16): what one right-hand side with its Jacobians and
// one simulated throw cost, the kernels of the arm's solvers to come.
// Run: build/release/bench/vsaopt_bench --benchmark_filter=Arm --benchmark_repetitions=5
// --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include "vsaopt/chain/arm_model.hpp"
#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/sim/simulate.hpp"
#include "vsaopt/sto/arm_sensitivity.hpp"

namespace {

using namespace vsaopt;

/// The planar two-link arm, each joint the linear PT2 joint with its position feedback.
chain::ArmModel two_link_arm() {
  chain::ArmParams arm;
  arm.chain = chain::planar_chain(
      {{"shoulder", 0.25, 0.42, 0.135, 2.18e-3}, {"elbow", 0.25, 0.23, 0.098, 1.78e-3}},
      Eigen::Vector3d(0.0, -9.81, 0.0));
  model::JointParams joint = model::linear_case_preset(model::MotorKind::pt2_jtf);
  joint.spring.stiffness = 40.0;
  arm.joints = {joint, joint};
  return chain::ArmModel(arm);
}

void BM_ArmTwoLinkFAndJacobians(benchmark::State& state) {
  const chain::ArmModel arm = two_link_arm();
  const int n = arm.state_dim();
  const model::Vector x = arm.initial_state() + model::Vector::Constant(n, 0.05);
  const model::Vector u = model::Vector::Constant(2, 1.0);
  const model::Mode mode = arm.mode_at(x, u);
  model::Vector xdot(n);
  model::Matrix fx(n, n), fu(n, 2);
  for (auto _ : state) {
    arm.f_and_jacobians(x, u, mode, xdot, fx, fu);
    benchmark::DoNotOptimize(fx.data());
  }
}
BENCHMARK(BM_ArmTwoLinkFAndJacobians)->Unit(benchmark::kMicrosecond);

void BM_ArmTwoLinkF(benchmark::State& state) {
  const chain::ArmModel arm = two_link_arm();
  const int n = arm.state_dim();
  const model::Vector x = arm.initial_state() + model::Vector::Constant(n, 0.05);
  const model::Vector u = model::Vector::Constant(2, 1.0);
  const model::Mode mode = arm.mode_at(x, u);
  model::Vector xdot(n);
  for (auto _ : state) {
    arm.f(x, u, mode, xdot);
    benchmark::DoNotOptimize(xdot.data());
  }
}
BENCHMARK(BM_ArmTwoLinkF)->Unit(benchmark::kMicrosecond);

// A 0.5 s throw of the shoulder (two switches) with the elbow swung once, simulated adaptively.
void BM_ArmTwoLinkThrowSimulation(benchmark::State& state) {
  const chain::ArmModel arm = two_link_arm();
  std::vector<model::Vector> levels;
  for (auto [a, b] : {std::pair{1.0, -1.0}, {-1.0, -1.0}, {1.0, 1.0}})
    levels.push_back((model::Vector(2) << a, b).finished());
  const auto command = sim::ControlSchedule::piecewise_constant({0.0, 0.15, 0.3, 0.5}, levels);
  for (auto _ : state) {
    const sim::SimResult r = sim::simulate(arm, arm.initial_state(), command, {});
    benchmark::DoNotOptimize(r.x_final.data());
  }
}
BENCHMARK(BM_ArmTwoLinkThrowSimulation)->Unit(benchmark::kMillisecond);

}  // namespace

namespace vsaopt {
namespace {

// One evaluation of the arm's switching-time search on the example throw (two switches per
// joint): values only at the scan's tolerance, and with the sensitivities at the search's.
void arm_switching_evaluation(benchmark::State& state, bool gradients, double rel_tol) {
  const ocp::ArmProblem p = io::load_arm_problem(VSAOPT_SOURCE_DIR "/examples/two_link_throw.yaml");
  const chain::ArmModel arm = p.model();
  sim::SimOptions o = p.simulation;
  o.rel_tol = rel_tol;
  o.method = sim::fastest_adaptive_method(arm, p.final_time);
  const ocp::ArmCommand c{{{0.08, 0.2}, {0.15, 0.3}}, {sim::Level::lower, sim::Level::lower}};
  for (auto _ : state) {
    const sto::ArmSwitchingEvaluation e = sto::evaluate_arm_switching(p, arm, c, o, gradients);
    benchmark::DoNotOptimize(e.objective);
  }
}
void BM_ArmSwitchingScanEvaluation(benchmark::State& state) {
  arm_switching_evaluation(state, false, 1e-6);
}
void BM_ArmSwitchingGradientEvaluation(benchmark::State& state) {
  arm_switching_evaluation(state, true, 1e-9);
}
BENCHMARK(BM_ArmSwitchingScanEvaluation)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ArmSwitchingGradientEvaluation)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vsaopt
