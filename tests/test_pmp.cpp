// The PMP solver for linear joints: its optimum against an independent quadrature of the
// switching function, against 10⁴ random bang-bang commands, and its scaling laws.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "support/joint_variants.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/pmp/resonant_law.hpp"
#include "vsaopt/sim/exact_propagator.hpp"

namespace vsaopt {
namespace {

using model::MotorKind;
using model::Vector;

constexpr std::array<MotorKind, 4> kLinearCases{MotorKind::velocity_source, MotorKind::pt1,
                                                MotorKind::pt2, MotorKind::pt2_jtf};

ocp::Problem random_problem(std::mt19937& rng, MotorKind kind) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  ocp::Problem p;
  p.source = "test";
  p.joint = testing::linear_joint(kind);
  p.joint.link_inertia = uni(0.5, 2.0);
  p.joint.spring.stiffness = uni(50.0, 500.0);
  p.joint.motor.inertia = uni(0.1, 1.0);
  p.joint.motor.kp = kind == MotorKind::pt1 ? uni(10.0, 200.0) : uni(1e3, 1e5);
  p.joint.motor.kd = uni(0.6, 1.6) * 2.0 * std::sqrt(p.joint.motor.kp * p.joint.motor.inertia);
  const double v = uni(0.2, 3.0);
  p.motor_velocity = {-v * uni(0.5, 1.0), v};  // asymmetric bounds containing 0
  p.final_time = uni(0.2, 2.0);
  p.simulation.samples = 11;
  return p;
}

pmp::LinearCostates costates_of(const ocp::Problem& p) {
  const model::JointModel m = p.model();
  const sim::ExactPropagator prop(m);
  Vector c = Vector::Zero(m.state_dim());
  c[m.q_dot_index()] = 1.0;
  return pmp::LinearCostates(prop.A(), prop.B(), c, p.final_time);
}

/// The adjoint system λ' = Aᵀλ in reversed time τ = t_f − t (so that it runs forward), as a
/// Dynamics for the adaptive integrator: the paper's "adjoint integration", done numerically.
class ReversedAdjoint final : public model::Dynamics {
 public:
  explicit ReversedAdjoint(model::Matrix at)
      : at_(std::move(at)),
        layout_(std::vector<std::string>(static_cast<std::size_t>(at_.rows()), "l")) {}
  const model::StateLayout& layout() const override { return layout_; }
  int input_dim() const override { return 1; }
  bool is_linear() const override { return true; }
  void f(const model::ConstVectorRef& x, const model::ConstVectorRef&, const model::Mode&,
         model::VectorRef xdot) const override {
    xdot = at_ * x;
  }
  void jacobians(const model::ConstVectorRef&, const model::ConstVectorRef&, const model::Mode&,
                 model::MatrixRef fx, model::MatrixRef fu) const override {
    fx = at_;
    fu.setZero();
  }

 private:
  model::Matrix at_;
  model::StateLayout layout_;
};

// J* = ∫₀^{t_f} max(u_max s, u_min s) dt, with λ integrated backwards from λ(t_f) = e_q̇ by CVODES
// and the integrand accumulated by its quadrature, stopping at every switch (where |s| has a
// kink): a value computed without matrix exponentials, the forward simulation or the solver's
// own arc integrals.
double quadrature_value(const ocp::Problem& p, const std::vector<double>& switches) {
  const model::JointModel m = p.model();
  const sim::ExactPropagator prop(m);
  const ReversedAdjoint adjoint(prop.A().transpose());
  const Vector b = prop.B().col(0);
  std::vector<double> breakpoints{0.0};
  for (auto it = switches.rbegin(); it != switches.rend(); ++it)
    breakpoints.push_back(p.final_time - *it);
  breakpoints.push_back(p.final_time);
  const auto control = sim::ControlSchedule::piecewise_constant(
      breakpoints, std::vector<Vector>(breakpoints.size() - 1, Vector::Zero(1)));
  sim::SimOptions o;
  o.method = sim::Method::adaptive;
  o.samples = 2;
  o.rel_tol = 1e-12;
  o.abs_tol = 1e-14;
  o.quadrature.size = 1;
  o.quadrature.integrand = [&](const Vector& l, const Vector&, const Vector&, const model::Mode&,
                               model::VectorRef out) {
    const double s = b.dot(l);
    out[0] = std::max(p.motor_velocity.max * s, p.motor_velocity.min * s);
  };
  Vector l0 = Vector::Zero(m.state_dim());
  l0[m.q_dot_index()] = 1.0;
  const sim::SimResult r = sim::simulate(adjoint, l0, control, o);
  EXPECT_TRUE(r.ok) << r.message;
  return r.quadrature_final[0];
}

TEST(Pmp, OptimumEqualsTheIntegralOfTheSwitchingFunctionOnRandomCases) {
  std::mt19937 rng(21);
  for (MotorKind kind : kLinearCases) {
    for (int trial = 0; trial < 8; ++trial) {
      const ocp::Problem p = random_problem(rng, kind);
      const ocp::Solution sol = pmp::solve_pmp(p);
      ASSERT_EQ(sol.status, ocp::Status::optimal) << sol.message;
      const double scale = std::max(1.0, std::abs(sol.objective));
      // The bar: 1e-9. Both sides are exact up to rounding of ε‖A t_f‖ ≲ 1e-11.
      EXPECT_NEAR(sol.objective, sol.objective_adjoint, 1e-9 * scale) << model::to_string(kind);
      EXPECT_NEAR(sol.objective, quadrature_value(p, sol.switch_times), 1e-9 * scale)
          << model::to_string(kind) << " t_f " << p.final_time;
    }
  }
}

TEST(Pmp, NoRandomBangBangCommandBeatsTheOptimum) {
  std::mt19937 rng(22);
  int tried = 0;
  for (MotorKind kind : kLinearCases) {
    const ocp::Problem p = random_problem(rng, kind);
    const ocp::Solution sol = pmp::solve_pmp(p);
    ASSERT_EQ(sol.status, ocp::Status::optimal);
    const model::JointModel m = p.model();
    sim::SimOptions o;
    o.samples = 2;
    std::uniform_int_distribution<int> count(0, 12);
    std::uniform_real_distribution<double> when(0.0, p.final_time);
    for (int trial = 0; trial < 2500; ++trial, ++tried) {
      std::vector<double> t(static_cast<std::size_t>(count(rng)));
      for (double& x : t) x = when(rng);
      std::sort(t.begin(), t.end());
      t.erase(std::unique(t.begin(), t.end()), t.end());
      std::erase_if(t, [&](double x) { return !(x > 0.0 && x < p.final_time); });
      const auto c = sim::bang_bang(t, trial % 2 ? sim::Level::upper : sim::Level::lower,
                                    p.motor_velocity.min, p.motor_velocity.max, p.final_time);
      const double q_dot =
          sim::simulate(m, Vector::Zero(m.state_dim()), c, o).x_final[m.q_dot_index()];
      // Rounding of exact propagation is ≲ 1e-11 relative; nothing can beat J* by more.
      EXPECT_LE(q_dot, sol.objective * (1 + 1e-10) + 1e-12) << model::to_string(kind);
    }
  }
  EXPECT_EQ(tried, 10000);
}

// With x(0) = 0, J* = ∫₀^{t_f} max(u_max g(τ), u_min g(τ)) dτ where g(τ) = bᵀe^{Aᵀτ}c does not
// depend on t_f, and the integrand is ≥ 0 when u_min ≤ 0 ≤ u_max: J* grows with t_f.
TEST(Pmp, OptimumIsNonDecreasingInFinalTimeAndProportionalToV) {
  std::mt19937 rng(23);
  for (MotorKind kind : kLinearCases) {
    ocp::Problem p = random_problem(rng, kind);
    double previous = 0.0;
    for (double t_f = 0.05; t_f <= 2.0; t_f += 0.05) {
      p.final_time = t_f;
      const double j = pmp::solve_pmp(p).objective;
      EXPECT_GE(j, previous - 1e-12 * std::max(1.0, previous))
          << model::to_string(kind) << " " << t_f;
      previous = j;
    }
    const double j1 = pmp::solve_pmp(p).objective;
    p.motor_velocity = {2.5 * p.motor_velocity.min, 2.5 * p.motor_velocity.max};
    EXPECT_NEAR(pmp::solve_pmp(p).objective, 2.5 * j1, 1e-11 * std::abs(j1));
  }
}

// On a damped joint g(τ) decays like e^(−ζωτ), so the switching function s(t) = g(t_f − t) sinks
// into its rounding (~1e-13 of its peak) hundreds of periods before t_f. The first level used to
// be read mid-way through the first arc, in that noise, and came out wrong in 8 of 24 joints and
// horizons tried, flipping every arc: case D's parameters at 9000 periods gave −876.3 rad/s with
// the forward and adjoint values agreeing. J* is non-decreasing in t_f (see above) and converges
// (the integrand decays): checked at 1000, 3000 and 9000 periods.
TEST(Pmp, LongHorizonsOfADampedJointKeepGrowingTowardsTheirLimit) {
  ocp::Problem p;
  p.source = "test";
  p.joint = testing::linear_joint(MotorKind::pt2_jtf);
  p.joint.link_inertia = 1.0;
  p.joint.spring.stiffness = 100.0;  // ω = 10 rad/s
  p.joint.motor.inertia = 0.5;
  p.motor_velocity = {-1.0, 1.0};
  p.simulation.samples = 11;
  const double period = 2.0 * std::numbers::pi / 10.0;
  for (const auto& [kp, kd] : {std::pair{1e4, 150.0}, std::pair{1e3, 1000.0}}) {  // case D; damped
    p.joint.motor.kp = kp;
    p.joint.motor.kd = kd;
    std::vector<double> values;
    pmp::PmpOptions values_only;
    values_only.dense_output = false;
    for (double periods : {1000.0, 3000.0, 9000.0}) {
      p.final_time = periods * period;
      const ocp::Solution s = pmp::solve_pmp(p, values_only);
      ASSERT_EQ(s.status, ocp::Status::optimal) << kd << ", " << periods << ": " << s.message;
      values.push_back(s.objective);
    }
    // 1e-9: the values sum thousands of arcs' exact responses, each to rounding.
    const double rounding = 1e-9 * values[0];
    EXPECT_GT(values[0], 0.0) << kd;
    EXPECT_GE(values[1], values[0] - rounding) << kd;
    EXPECT_GE(values[2], values[1] - rounding) << kd;
    EXPECT_LE(values[2] - values[1], values[1] - values[0] + rounding) << kd;
  }
}

TEST(Pmp, CaseAAtHalfPeriodDoublesTheLinkVelocity) {
  ocp::Problem p;
  p.joint = testing::linear_joint(MotorKind::velocity_source);
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = std::numbers::pi / 10.0;
  const ocp::Solution sol = pmp::solve_pmp(p);
  EXPECT_EQ(sol.status, ocp::Status::optimal);
  EXPECT_NEAR(sol.objective, 2.0, 1e-12);
  EXPECT_TRUE(sol.switch_times.empty());
  EXPECT_EQ(sol.first_level, sim::Level::upper);
}

TEST(Pmp, CaseASwitchTimesAreTheResonantLaw) {
  ocp::Problem p;
  p.joint = testing::linear_joint(MotorKind::velocity_source);
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = 1.7;
  const ocp::Solution sol = pmp::solve_pmp(p);
  const pmp::BangBangLaw law = pmp::resonant_switching(10.0, 1.7);
  ASSERT_EQ(sol.switch_times.size(), law.switch_times.size());
  for (std::size_t k = 0; k < law.switch_times.size(); ++k)
    EXPECT_NEAR(sol.switch_times[k], law.switch_times[k], 1e-12);  // the 1e-12 s
  EXPECT_EQ(sol.first_level, law.first_level);
}

// The modal fast path (sum of exponentials) and the matrix-exponential path give the same
// structure and value; without dense output the value comes from modal state propagation.
TEST(Pmp, ModalAndExponentialPathsAgree) {
  std::mt19937 rng(24);
  for (MotorKind kind : kLinearCases) {
    for (int trial = 0; trial < 5; ++trial) {
      const ocp::Problem p = random_problem(rng, kind);
      const auto lc = costates_of(p);
      ASSERT_TRUE(lc.modal().has_value()) << model::to_string(kind);
      for (double frac : {0.0, 0.4, 0.9, 0.999}) {
        const double t = frac * p.final_time;
        const double by_exp = lc.B().col(0).dot(lc.lambda(t));
        EXPECT_NEAR(lc.switching(t), by_exp, 1e-9 * std::max(1.0, std::abs(by_exp)));
      }
      const ocp::Solution dense = pmp::solve_pmp(p);
      pmp::PmpOptions fast;
      fast.dense_output = false;
      const ocp::Solution quick = pmp::solve_pmp(p, fast);
      ASSERT_EQ(quick.status, ocp::Status::optimal) << quick.message;
      EXPECT_NEAR(quick.objective, dense.objective, 1e-9 * std::max(1.0, dense.objective));
      ASSERT_EQ(quick.switch_times.size(), dense.switch_times.size());
    }
  }
}

// A critically damped PT2 motor (K_D² = 4 K_P B) has a repeated eigenvalue: no usable modal
// form, so the solver must fall back to matrix exponentials and still be right.
TEST(Pmp, DefectiveSystemFallsBackToExponentials) {
  ocp::Problem p;
  p.joint = testing::linear_joint(MotorKind::pt2);
  p.joint.motor.kd = 2.0 * std::sqrt(p.joint.motor.kp * p.joint.motor.inertia);
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = 1.0;
  p.simulation.samples = 11;
  const auto lc = costates_of(p);
  EXPECT_FALSE(lc.modal().has_value());
  const ocp::Solution sol = pmp::solve_pmp(p);
  EXPECT_EQ(sol.status, ocp::Status::optimal) << sol.message;
  EXPECT_NEAR(sol.objective, quadrature_value(p, sol.switch_times), 1e-9 * sol.objective);
}

// Case A with the objective q(t_f) instead of q̇(t_f): s(t) = 1 − cos(ω(t_f − t)) ≥ 0 touches 0
// at t_f − 2π/ω without changing sign. That is not a switch, even when a grid point lands on it.
TEST(Pmp, TangentialZerosAreNotSwitches) {
  const model::JointModel m(testing::linear_joint(MotorKind::velocity_source));
  Vector c = Vector::Zero(3);
  c[m.q_index()] = 1.0;
  for (int cells : {64, 96}) {  // 96 puts a grid point exactly on the touching point
    pmp::PmpOptions o;
    o.min_cells = cells;
    const auto structure = pmp::analyze_switching(m, c, 3.0 * std::numbers::pi / 10.0, o);
    EXPECT_FALSE(structure.singular);
    EXPECT_TRUE(structure.switch_times.empty())
        << cells << " cells: " << structure.switch_times.size();
    EXPECT_EQ(structure.first_level, sim::Level::upper);
  }
}

// A model whose input cannot reach the objective: s ≡ 0, a singular arc on all of [0, t_f].
class UnreachableToy final : public model::Dynamics {
 public:
  const model::StateLayout& layout() const override { return layout_; }
  int input_dim() const override { return 1; }
  bool is_linear() const override { return true; }
  void f(const model::ConstVectorRef& x, const model::ConstVectorRef& u, const model::Mode&,
         model::VectorRef xdot) const override {
    xdot[0] = u[0];
    xdot[1] = -x[1];
  }
  void jacobians(const model::ConstVectorRef&, const model::ConstVectorRef&, const model::Mode&,
                 model::MatrixRef fx, model::MatrixRef fu) const override {
    fx << 0, 0, 0, -1;
    fu << 1, 0;
  }

 private:
  model::StateLayout layout_{{"a", "b"}};
};

TEST(Pmp, VanishingSwitchingFunctionIsSingularNotChattering) {
  const UnreachableToy toy;
  const auto structure = pmp::analyze_switching(toy, Vector{{0.0, 1.0}}, 1.0);
  EXPECT_TRUE(structure.singular);
  EXPECT_TRUE(structure.switch_times.empty());
}

TEST(Pmp, RefusesWhatItCannotProve) {
  ocp::Problem p;
  p.joint = model::qa_joint_preset();
  p.motor_velocity = {-1, 1};
  p.final_time = 0.5;
  EXPECT_EQ(pmp::solve_pmp(p).status, ocp::Status::failed);
  p.joint = testing::linear_joint(MotorKind::pt2_jtf);
  p.joint.deflection_limit = {model::DeflectionLimit::Kind::constant, 0.1, {}};
  EXPECT_NE(pmp::pmp_unsupported_reason(p).find("deflection"), std::string::npos);
}

}  // namespace
}  // namespace vsaopt
