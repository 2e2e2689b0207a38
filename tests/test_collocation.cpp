// Direct collocation (Hermite–Simpson + an NLP solver) against independent methods: the exact PMP
// optimum and costates on the linear cases, the closed-form bound v + ωφ_max, switching-time
// optimization on the constrained and nonlinear cases, and central differences for the NLP's
// own derivatives. ctest runs every test three times: with the default NLP solver (auto), and
// as "internal.*" and "ipopt.*" with VSAOPT_TEST_NLP set (issue 14: every collocation test
// passes with each solver).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>

#include "support/derivative_check.hpp"
#include "support/nlp_check.hpp"
#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/collocation/hermite_simpson.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/pmp/linear_costates.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt {
namespace {

using collocation::CollocationOptions;
using collocation::solve_collocation;
using collocation::Vector;

ocp::Problem example(const std::string& name) {
  return io::load_problem(std::string(VSAOPT_SOURCE_DIR) + "/examples/" + name + ".yaml");
}

/// The options every test starts from: the NLP solver this run of the suite tests.
CollocationOptions defaults() {
  CollocationOptions o;
  const std::string nlp = std::getenv("VSAOPT_TEST_NLP") ? std::getenv("VSAOPT_TEST_NLP") : "";
  if (nlp == "ipopt") o.nlp_solver = ocp::NlpSolver::ipopt;
  if (nlp == "internal") {
    o.nlp_solver = ocp::NlpSolver::internal;
    o.ipopt_fallback = false;  // what the internal solver does, with nothing behind it
  }
  return o;
}

CollocationOptions uniform(int intervals) {
  CollocationOptions o = defaults();
  o.intervals = intervals;
  o.refinements = 0;
  return o;
}

double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Issue 5: collocation within 1e-4 relative of the exact optimum on A–D, the error shrinking as
// the mesh is refined. Refinement near the switches is what gets it there: a switch inside an
// interval costs O(h) of the value, so the uniform meshes alone converge slowly.
TEST(Collocation, MatchesPmpOnCasesAToDAndConvergesWithTheMesh) {
  for (const char* name : {"case_a", "case_b", "case_c", "case_d"}) {
    const ocp::Problem p = example(name);
    const ocp::Solution exact = pmp::solve_pmp(p);
    ASSERT_EQ(exact.status, ocp::Status::optimal) << name;
    const ocp::Solution coarse = solve_collocation(p, uniform(40));
    const ocp::Solution fine = solve_collocation(p, uniform(160));
    CollocationOptions refined = defaults();
    const ocp::Solution best = solve_collocation(p, refined);
    ASSERT_EQ(best.status, ocp::Status::converged) << name << ": " << best.message;
    const double e_coarse = relative(coarse.objective, exact.objective);
    const double e_fine = relative(fine.objective, exact.objective);
    const double e_best = relative(best.objective, exact.objective);
    EXPECT_LT(e_fine, e_coarse) << name;
    EXPECT_LT(e_best, 1e-4) << name << ": " << best.objective << " vs " << exact.objective;
    // The command itself, simulated exactly, is as good (the NLP did not exploit its
    // discretization).
    EXPECT_LT(relative(best.objective_simulated, exact.objective), 1e-4) << name;
    // Never better than the proven optimum beyond the discretization error.
    EXPECT_LT(best.objective_simulated, exact.objective * (1 + 1e-9)) << name;
    // Same switching structure.
    ASSERT_EQ(best.switch_times.size(), exact.switch_times.size()) << name;
    for (std::size_t k = 0; k < exact.switch_times.size(); ++k)
      EXPECT_NEAR(best.switch_times[k], exact.switch_times[k], 2e-3) << name << " switch " << k;
  }
}

// Costates from the Simpson-defect multipliers against λ(t) = e^{Aᵀ(t_f−t)} e_q̇: the error
// falls as the mesh is refined (O(h), limited by the switches inside intervals).
TEST(Collocation, DefectMultipliersEstimatePmpCostates) {
  const ocp::Problem p = example("case_d");
  const model::JointModel m = p.model();
  model::Matrix A(m.state_dim(), m.state_dim()), B(m.state_dim(), 1);
  m.jacobians(model::Vector::Zero(m.state_dim()), model::Vector::Zero(1), {}, A, B);
  model::Vector c = model::Vector::Zero(m.state_dim());
  c[m.q_dot_index()] = 1.0;
  const pmp::LinearCostates exact(A, B, c, p.final_time);
  auto worst_error = [&](int intervals) {
    const ocp::Solution s = solve_collocation(p, uniform(intervals));
    EXPECT_EQ(s.costates.rows(), s.trajectory.size());
    double worst = 0.0, scale = 0.0;
    for (int j = 0; j < s.trajectory.size(); ++j) {
      const model::Vector l = exact.lambda(s.trajectory.t[static_cast<std::size_t>(j)]);
      worst = std::max(worst, (s.costates.row(j).transpose() - l).cwiseAbs().maxCoeff());
      scale = std::max(scale, l.cwiseAbs().maxCoeff());
    }
    return worst / scale;
  };
  const double e50 = worst_error(50), e200 = worst_error(200);
  EXPECT_LT(e200, 0.5 * e50);
  EXPECT_LT(e200, 2e-2);
}

// Sec. 4 / docs/theory.md §9: a velocity-source joint with |φ| ≤ φ_max cannot beat v + ωφ_max
// (energy: the link can hold at most ½Mv²-shifted kinetic plus ½Kφ_max² of spring energy) and
// the optimum reaches it when t_f allows a full swing.
TEST(Collocation, VelocitySourceWithDeflectionLimitApproachesVPlusOmegaPhiMax) {
  ocp::Problem p = example("case_a");
  p.joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
  p.joint.deflection_limit.value = 0.1;
  const double v = p.motor_velocity.max;
  const double bound = v + std::sqrt(p.joint.spring.stiffness / p.joint.link_inertia) * 0.1;
  const ocp::Solution s = solve_collocation(p, defaults());
  ASSERT_EQ(s.status, ocp::Status::converged) << s.message;
  // The NLP's own value may pass the bound by its discretization error (the limit holds at the
  // collocation points only; measured +1.5e-6 relative at the default mesh), the simulated
  // command only by the integrator's tolerance.
  EXPECT_LT(s.objective, bound * (1 + 1e-5)) << s.objective - bound;
  EXPECT_LT(s.objective_simulated, bound * (1 + 1e-8)) << s.objective_simulated - bound;
  EXPECT_GT(s.objective, bound * (1 - 1e-3));
  EXPECT_LT(s.deflection_excess, 1e-4);
}

// The NLP's Jacobian and Hessian against central differences of its own constraints and of the
// Lagrangian's gradient, on the hardest layout: QA spring, σ as an input, φ ≤ σ, free t_f, and
// points on all three torque branches. Tolerance 1e-5 relative: the differences are accurate to
// ~1e-8 here (the exponential spring has large third derivatives), the Hessian itself is a central
// difference of analytic Jacobians (~1e-9); any structural or sign error is O(1).
TEST(Collocation, NlpDerivativesMatchCentralDifferences) {
  ocp::Problem p;
  p.source = "test";
  p.joint = model::qa_joint_preset();
  p.joint.spring.adjustable = model::Range{0.05, 0.26};
  p.motor_velocity = {-1.2, 1.2};
  p.final_time = 0.3;
  p.final_time_range = model::Range{0.2, 0.3};
  const model::JointModel m = p.model();
  const collocation::Mesh mesh =
      collocation::refine(collocation::uniform_mesh(4), {false, true, false, false}, 2);
  std::vector<model::Mode> modes(static_cast<std::size_t>(2 * mesh.intervals() + 1));
  for (std::size_t j = 0; j < modes.size(); ++j)
    modes[j].branch[0] = static_cast<std::int8_t>(static_cast<int>(j % 3) - 1);
  const collocation::HermiteSimpson nlp(p, m, mesh, modes);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-0.1, 0.1);
  Vector z = nlp.rest_guess();
  for (Eigen::Index i = 0; i < z.size(); ++i) z[i] += d(rng);
  for (int j = 0; j < nlp.points(); ++j) z[nlp.u_index(j, 1)] = 0.15 + d(rng);
  z[nlp.final_time_index()] = 0.25;

  Vector mu(nlp.constraint_count());
  for (Eigen::Index i = 0; i < mu.size(); ++i) mu[i] = d(rng) * 10;
  ASSERT_TRUE(testing::hessian_is_lower(nlp));
  const testing::NlpDerivativeErrors e = testing::nlp_derivative_errors(nlp, z, mu);
  EXPECT_LT(e.jacobian, 1e-5);
  EXPECT_LT(e.hessian, 1e-5);
}

// With the torque clip (38) binding, the branch of each point is held fixed and corrected after
// each solve. Checked against the exact clipped model: the returned command, simulated with
// event location, must reach the NLP's value (1e-3: the kinks inside intervals are resolved by
// refinement only), and come near switching-time optimization, which simulates the clip exactly
// but only over bang-bang commands. The branch search is local: here it ends 0.4 % below STO
// (measured), at t_f = 1.2 s it ends 7 % above it (STO's best of 1-4 switches is poor there);
// 1 % is the bar.
TEST(Collocation, TorqueClipIsExactAfterBranchUpdates) {
  ocp::Problem p = example("case_d");
  p.joint.motor.torque_limit = 40.0;
  p.final_time = 0.6;  // one switch: short enough for the sanitizer run
  const ocp::Solution s = solve_collocation(p, defaults());
  ASSERT_EQ(s.status, ocp::Status::converged) << s.message;
  EXPECT_EQ(s.message.find(" 0 branch update"), std::string::npos) << s.message;
  EXPECT_LT(relative(s.objective_simulated, s.objective), 1e-3) << s.message;
  const ocp::Solution sto = sto::solve_switching_time(p);
  ASSERT_TRUE(ocp::answered(sto.status)) << sto.message;
  EXPECT_LT(relative(s.objective_simulated, sto.objective), 1e-2)
      << s.objective_simulated << " vs " << sto.objective;
  int saturated = 0;  // points on the clip
  for (int j = 0; j < s.trajectory.size(); ++j) {
    const model::Vector x = s.trajectory.x.row(j).transpose(),
                        u = s.trajectory.u.row(j).transpose();
    saturated += std::abs(p.model().desired_motor_torque(x, u)) >= 40.0 - 1e-6;
  }
  EXPECT_GT(saturated, 3);
}

// Issue 5: the QA-joint throw (one back-swing) by collocation is at least the STO value minus
// 1e-3 relative, since collocation is not restricted to bang-bang commands.
TEST(Collocation, QaThrowIsAtLeastTheSwitchingTimeOptimum) {
  const ocp::Problem p = example("qa_joint");
  sto::StoOptions one;
  one.switches = 1;
  const ocp::Solution sto = sto::solve_switching_time(p, one);
  ASSERT_TRUE(ocp::answered(sto.status)) << sto.message;
  const ocp::Solution s = solve_collocation(p, defaults());
  ASSERT_EQ(s.status, ocp::Status::converged) << s.message;
  EXPECT_GT(s.objective_simulated, sto.objective * (1 - 1e-3))
      << s.objective_simulated << " vs " << sto.objective;
  EXPECT_LT(s.deflection_excess, 1e-3);
}

// Issue 5: on the constrained cases E and G the two methods agree within 1 % (collocation may be
// higher: it can ride the deflection limit with an interior command, a bang-bang cannot).
TEST(Collocation, AgreesWithSwitchingTimeOnCasesEAndG) {
  // Switch counts fixed so the sanitizer run stays short: case E with 3 switches reaches
  // 2.49874 rad/s in 72 ms (4 switches: 2.50218 in 1.25 s, 170 s under ASan); case G's best is 3.
  for (const auto& [name, switches] : {std::pair{"case_e", 3}, std::pair{"case_g", 3}}) {
    ocp::Problem p = example(name);
    const ocp::Solution s = solve_collocation(p, defaults());
    ASSERT_EQ(s.status, ocp::Status::converged) << name << ": " << s.message;
    if (p.joint.spring.adjustable) {  // at K_max for case G, eq. (35)
      p.joint.spring.stiffness = p.joint.spring.adjustable->max;
      p.joint.spring.adjustable.reset();
    }
    sto::StoOptions o;
    o.switches = switches;
    p.solver.max_time = 600.0;  // the sanitizer build is ~20x slower than release
    const ocp::Solution sto = sto::solve_switching_time(p, o);
    ASSERT_TRUE(ocp::answered(sto.status)) << name << ": " << sto.message;
    EXPECT_LT(relative(s.objective_simulated, sto.objective), 1e-2)
        << name << ": " << s.objective_simulated << " vs " << sto.objective;
    EXPECT_GT(s.objective_simulated, sto.objective * (1 - 1e-3)) << name;
  }
}

// Case F (Sec. 5.1): with the stiffness as an input the optimum is at least the best constant
// stiffness (each constant K_J is an admissible stiffness command) and the stiffness command is
// bang-bang between its bounds (eq. 31) wherever its switching function is not negligible.
TEST(Collocation, VariableStiffnessBeatsEveryConstantStiffness) {
  const ocp::Problem p = example("case_f");
  CollocationOptions o = defaults();  // coarser than the default: the sanitizer run
  o.intervals = 60;
  const ocp::Solution s = solve_collocation(p, o);
  ASSERT_EQ(s.status, ocp::Status::converged) << s.message;
  double best_constant = 0.0;
  for (double k :
       {p.joint.spring.adjustable->min, p.joint.spring.stiffness, p.joint.spring.adjustable->max}) {
    ocp::Problem c = p;
    c.joint.spring.adjustable.reset();
    c.joint.spring.stiffness = k;
    best_constant = std::max(best_constant, pmp::solve_pmp(c).objective);
  }
  EXPECT_GT(s.objective_simulated, best_constant);
  EXPECT_LT(relative(s.objective_simulated, s.objective), 1e-3);
  const auto [k_min, k_max] = *p.joint.spring.adjustable;
  int on_bound = 0;
  for (int j = 0; j < s.trajectory.size(); ++j) {
    const double k = s.trajectory.u(j, 1);
    on_bound += std::abs(k - k_min) < 1e-3 * (k_max - k_min) ||
                std::abs(k - k_max) < 1e-3 * (k_max - k_min);
  }
  EXPECT_GT(on_bound, 0.9 * s.trajectory.size());
}

// Case G (Sec. 5.2, eq. 35): once the deflection limit is reached at t_b the stiffness stays at
// K_max until the spring has released (φ = 0), and the final velocity approaches v + ω_max φ_max.
// With t_f after that zero crossing the optimum drops to K_min for the rest (φ < 0 there, so a
// soft spring decelerates the link least): eq. (35) holds on [t_b, t_0], not on all of
// [t_b, t_f] (docs/theory.md §9).
TEST(Collocation, CaseGHoldsMaximalStiffnessWhileTheSpringReleases) {
  const ocp::Problem p = example("case_g");
  const ocp::Solution s = solve_collocation(p, defaults());
  ASSERT_EQ(s.status, ocp::Status::converged) << s.message;
  const model::JointModel m = p.model();
  const double phi_max = p.joint.deflection_limit.value;
  auto phi = [&](int j) { return m.deflection(s.trajectory.x.row(j).transpose()); };
  int t_b = -1;
  for (int j = s.trajectory.size() - 1; j >= 0 && t_b < 0; --j)
    if (std::abs(phi(j)) > phi_max * (1 - 1e-6)) t_b = j;
  ASSERT_GE(t_b, 0);
  int t_0 = t_b;
  while (t_0 + 1 < s.trajectory.size() && phi(t_0 + 1) * phi(t_b) > 0) ++t_0;
  const auto [k_min, k_max] = *p.joint.spring.adjustable;
  // From the first point after t_b (the node at t_b may carry the switch itself) to t_0.
  for (int j = t_b + 1; j <= t_0; ++j)
    EXPECT_NEAR(s.trajectory.u(j, 1), k_max, 1e-3 * k_max)
        << "t = " << s.trajectory.t[static_cast<std::size_t>(j)];
  for (int j = t_0 + 2; j + 1 < s.trajectory.size(); ++j)
    EXPECT_NEAR(s.trajectory.u(j, 1), k_min, 1e-3 * k_max)
        << "t = " << s.trajectory.t[static_cast<std::size_t>(j)];
  const double bound = p.motor_velocity.max + std::sqrt(k_max / p.joint.link_inertia) * phi_max;
  EXPECT_LT(s.objective_simulated, bound * (1 + 1e-8));
  EXPECT_GT(s.objective_simulated, bound * (1 - 2e-3));
}

}  // namespace
}  // namespace vsaopt
