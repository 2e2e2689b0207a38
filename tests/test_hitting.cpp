// Hitting (issue 15) by the switching-time methods: the motion ends where the link first reaches
// a position. Checked against central differences (the gradients through the hit's instant),
// against collocation (the independent method) and against a brute-force grid of commands
// judged by ocp::evaluate, which finds the hit on its own (a watch on q − position and the
// sampled rows), on seeded random joints.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "support/derivative_check.hpp"
#include "support/joint_variants.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/ocp/objective.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sto/sensitivity.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt {
namespace {

using model::Vector;

ocp::Objective hit_at(double position) {
  ocp::Objective o;
  o.kind = ocp::ObjectiveKind::link_velocity_at;
  o.position = position;
  return o;
}

/// The instant a constant upper command first reaches `position` (for choosing switch times).
double constant_hit_time(const model::JointModel& m, double position, double u_max,
                         double horizon) {
  const sto::SwitchingEvaluation e = sto::evaluate_switching(
      m, {}, sim::Level::upper, -u_max, u_max, horizon, {}, false, nullptr, hit_at(position));
  return e.hit ? e.hit_time : std::nan("");
}

TEST(HittingGradients, MatchCentralDifferencesOnEveryVariantWithoutCoulombFriction) {
  for (const testing::Variant& v : testing::all_variants()) {
    if (v.params.spring.friction.coulomb != 0.0) continue;  // refused: needs saltation
    SCOPED_TRACE(v.name);
    model::JointParams params = v.params;
    params.link.range = model::Range{-10.0, 10.0};  // tracked too: q's extremes on every arc
    params.motor.velocity_limit = 1e3;              // and θ̇'s, for a PD motor
    const model::JointModel m(params);
    const bool pd = std::isfinite(m.motor_velocity_excess(m.initial_state()));
    const double u_max = 1.0, q0 = m.initial_state()[m.q_index()];
    // A position the constant command reaches at ~0.6 s, then a back-swing before the hit.
    sim::SimOptions probe;
    probe.samples = 2;
    const sim::SimResult run = sim::simulate(
        m, m.initial_state(),
        sim::bang_bang(
            {}, sim::Level::upper, -u_max, u_max, 0.6,
            m.input_dim() > 1 ? std::optional<double>(v.params.spring.preset()) : std::nullopt),
        probe);
    ASSERT_TRUE(run.ok) << run.message;
    const double position = q0 + 0.8 * (run.x_final[m.q_index()] - q0);
    const double t_star = constant_hit_time(m, position, u_max, 5.0);
    ASSERT_TRUE(std::isfinite(t_star));
    const ocp::Objective objective = hit_at(position);
    sim::SimOptions o;
    o.rel_tol = 1e-12;
    o.abs_tol = 1e-14;
    const double cap = 20.0 * t_star;
    auto eval = [&](const Vector& tau, bool gradients) {
      return sto::evaluate_switching(m, {tau.data(), tau.data() + tau.size()}, sim::Level::upper,
                                     -u_max, u_max, cap, o, gradients, nullptr, objective);
    };
    const Vector tau = (Vector(2) << 0.3 * t_star, 0.5 * t_star).finished();
    const sto::SwitchingEvaluation e = eval(tau, true);
    ASSERT_TRUE(e.ok) << e.message;
    ASSERT_TRUE(e.hit);
    ASSERT_GT(e.hit_time, tau[1]);  // the hit on the last arc: both switches move it
    // Value, hit instant, each arc's approach and q's extremes, as one vector function of τ.
    const int per_arc = pd ? 5 : 3;
    auto values = [&](const sto::SwitchingEvaluation& r) {
      Vector out(2 + 3 * per_arc);
      out[0] = r.q_dot;
      out[1] = r.hit_time;
      for (std::size_t k = 0; k < 3; ++k) {
        const auto row = 2 + per_arc * static_cast<Eigen::Index>(k);
        out[row] = r.approach[k].value;
        out[row + 1] = r.q_high[k].value;
        out[row + 2] = r.q_low[k].value;
        if (pd) {
          out[row + 3] = r.theta_dot_high[k].value;
          out[row + 4] = r.theta_dot_low[k].value;
        }
      }
      return out;
    };
    ASSERT_EQ(e.approach.size(), 3u);
    ASSERT_EQ(e.q_high.size(), 3u);
    ASSERT_EQ(e.theta_dot_high.size(), pd ? 3u : 0u);
    Eigen::MatrixXd analytic(2 + 3 * per_arc, 2);
    analytic.row(0) = e.gradient.transpose();
    analytic.row(1) = e.hit_time_gradient.transpose();
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const int row = 2 + per_arc * k;
      analytic.row(row) = e.approach[i].gradient.transpose();
      analytic.row(row + 1) = e.q_high[i].gradient.transpose();
      analytic.row(row + 2) = e.q_low[i].gradient.transpose();
      if (pd) {
        analytic.row(row + 3) = e.theta_dot_high[i].gradient.transpose();
        analytic.row(row + 4) = e.theta_dot_low[i].gradient.transpose();
      }
    }
    const Eigen::MatrixXd numeric = testing::central_difference(
        [&](const Vector& t) { return values(eval(t, false)); }, tau, 1e-6);
    // Simulations to 1e-12 over steps of 1e-6 s: central differences good to ~1e-6 of the
    // values' size (q̇, θ̇ ~ 1 rad/s, t ~ 1 s, margins ~ 0.1 rad).
    EXPECT_LT(testing::jacobian_error(analytic, numeric), 1e-5) << "analytic\n"
                                                                << analytic << "\nnumeric\n"
                                                                << numeric;
    // The hit's value is s q̇ there, as a plain simulation to the hit instant finds it.
    const sim::SimResult to_hit = sim::simulate(
        m, m.initial_state(),
        sim::bang_bang(
            {tau[0], tau[1]}, sim::Level::upper, -u_max, u_max, e.hit_time,
            m.input_dim() > 1 ? std::optional<double>(v.params.spring.preset()) : std::nullopt),
        o);
    ASSERT_TRUE(to_hit.ok);
    EXPECT_NEAR(to_hit.x_final[m.q_index()], position, 1e-9);
    EXPECT_NEAR(ocp::terminal_value(objective, m, to_hit.x_final), e.q_dot, 1e-8);
  }
}

model::DeflectionLimit constant_limit(double phi_max) {
  model::DeflectionLimit d;
  d.kind = model::DeflectionLimit::Kind::constant;
  d.value = phi_max;
  return d;
}

ocp::Problem hammer(double deflection_limit) {
  ocp::Problem p;
  p.source = "test";
  p.joint = testing::linear_joint(model::MotorKind::velocity_source);  // M = 1, K_J = 100
  if (deflection_limit > 0.0) p.joint.deflection_limit = constant_limit(deflection_limit);
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = 1.2;
  p.final_time_range = model::Range{0.1, 1.2};
  p.objective = hit_at(0.5);
  return p;
}

/// The answer reaches the position first at its end: the simulated rows before it short of it.
void expect_hit_at_end(const ocp::Problem& p, const ocp::Solution& s) {
  const model::JointModel m = p.model();
  EXPECT_NEAR(s.hit_time, s.final_time, 1e-6 * s.final_time) << s.message;
  const sim::Trajectory& tr = s.trajectory;
  for (int j = 0; j + 1 < tr.size(); ++j)
    ASSERT_LT(ocp::hit_margin(p.objective, m, tr.x.row(j).transpose()), 0.0) << "row " << j;
}

TEST(Hitting, SwitchingTimeAndCollocationAgreeOnTheHammer) {
  // examples/hammer_hit.yaml: the hit comes at the horizon's end after three switches.
  const ocp::Problem p = hammer(0.0);
  ocp::Problem by_sto = p, by_collocation = p;
  by_sto.solver.method = ocp::SolverMethod::switching_time;
  by_collocation.solver.method = ocp::SolverMethod::collocation;
  const ocp::Solution sto = solve::solve(by_sto), direct = solve::solve(by_collocation);
  ASSERT_EQ(sto.status, ocp::Status::converged) << sto.message;
  ASSERT_TRUE(ocp::answered(direct.status)) << direct.message;
  expect_hit_at_end(p, sto);
  EXPECT_NEAR(sto.final_time, 1.2, 1e-9);
  // Collocation keeps its points 2e-4 rad short of the position before t_f (its back-off), the
  // switching-time answer 1e-6 of the way: the bang-bang command is at least as fast, and both
  // agree to the discretization's 1e-5.
  EXPECT_GE(sto.objective, direct.objective_simulated - 1e-9);
  EXPECT_NEAR(sto.objective, direct.objective_simulated, 1e-5 * sto.objective);
  ASSERT_EQ(sto.switch_times.size(), direct.switch_times.size());
  for (std::size_t k = 0; k < direct.switch_times.size(); ++k)
    EXPECT_NEAR(sto.switch_times[k], direct.switch_times[k], 5e-3);
  // `auto` takes the switching-time answer and records collocation's beside it.
  const ocp::Solution chosen = solve::solve(p);
  EXPECT_EQ(chosen.method, "switching_time");
  EXPECT_NEAR(chosen.optimality.collocation_value, direct.objective_simulated, 1e-6);
}

TEST(Hitting, AnEarlyHitRestsFirstToComeAtAFixedFinalTime) {
  // With the deflection limit at 0.15 rad the link reaches its speed within ~0.75 s; t_f fixed
  // at 3 s: the answer rests at u = 0 first and hits at t_f.
  ocp::Problem p = hammer(0.15);
  p.final_time_range.reset();
  p.final_time = 3.0;
  p.solver.method = ocp::SolverMethod::switching_time;
  const ocp::Solution s = solve::solve(p);
  ASSERT_TRUE(ocp::answered(s.status)) << s.message;
  EXPECT_GT(s.rest_until, 1.0);
  EXPECT_NEAR(s.final_time, 3.0, 1e-12);
  expect_hit_at_end(p, s);
  ocp::Problem free = p;
  free.final_time_range = model::Range{0.01, 3.0};
  const ocp::Solution unrested = solve::solve(free);
  ASSERT_TRUE(ocp::answered(unrested.status)) << unrested.message;
  EXPECT_NEAR(s.objective, unrested.objective, 1e-8);
  EXPECT_NEAR(s.final_time - s.rest_until, unrested.final_time, 1e-6);
}

/// The best command with `switches` switches on a grid (both first levels), each judged by
/// ocp::evaluate: it hits by the horizon, keeps the deflection limit. −∞ if none does.
double brute_force(const ocp::Problem& p, int switches, int cells) {
  const model::JointModel m = p.model();
  ocp::Problem coarse = p;
  coarse.simulation.samples = 401;
  coarse.simulation.rel_tol = 1e-10;
  const double horizon = p.final_time;
  double best = -std::numeric_limits<double>::infinity();
  auto judge = [&](const std::vector<double>& tau, sim::Level first) {
    const ocp::Solution s = ocp::evaluate(
        coarse, m, sim::bang_bang(tau, first, p.motor_velocity.min, p.motor_velocity.max, horizon));
    if (s.status == ocp::Status::converged && s.deflection_excess <= 0.0 && s.hit_time <= horizon)
      best = std::max(best, s.objective);
  };
  for (sim::Level first : {sim::Level::lower, sim::Level::upper})
    for (int i = 1; i < cells; ++i) {
      if (switches == 1) {
        judge({i * horizon / cells}, first);
        continue;
      }
      for (int j = i + 1; j < cells; ++j) judge({i * horizon / cells, j * horizon / cells}, first);
    }
  return best;
}

TEST(Hitting, SwitchingTimeBeatsABruteForceGridOnRandomJoints) {
  std::mt19937 rng(20261217);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const model::MotorKind motors[] = {model::MotorKind::velocity_source, model::MotorKind::pt1,
                                     model::MotorKind::pt2};
  int compared = 0;
  for (int c = 0; c < 6; ++c) {
    ocp::Problem p;
    p.source = "test";
    p.joint = testing::linear_joint(motors[c % 3]);
    p.joint.link_inertia = uniform(0.5, 2.0);
    p.joint.spring.stiffness = uniform(40.0, 200.0);
    const double omega = std::sqrt(p.joint.spring.stiffness / p.joint.link_inertia);
    const double v = uniform(0.5, 2.0);
    p.motor_velocity = {-v, v};
    if (c >= 3) p.joint.deflection_limit = constant_limit(uniform(1.2, 2.0) * v / omega);
    p.final_time = uniform(0.8, 1.5);
    p.final_time_range = model::Range{0.05, p.final_time};
    // Every other case hits backwards (s = −1): the first arc's level toward it is the lower.
    p.objective = hit_at((c % 2 == 0 ? 1.0 : -1.0) * uniform(0.3, 0.7) * v * p.final_time);
#ifdef VSAOPT_SANITIZER_BUILD
    // There the six cases took 86 s: one without and one with a deflection limit exercise the
    // same code for the memory checks (drawn as in release); the release build checks values.
    if (c != 0 && c != 3) continue;
#endif
    SCOPED_TRACE("case " + std::to_string(c) + ": motor " + std::to_string(c % 3) + ", position " +
                 std::to_string(p.objective.position));
    for (int n : {1, 2}) {
      const double brute = brute_force(p, n, n == 1 ? 160 : 28);
      if (!std::isfinite(brute)) continue;  // no grid command hits in time within the limit
      sto::StoOptions o;
      o.switches = n;
      const ocp::Solution s = sto::solve_switching_time(p, o);
      ASSERT_TRUE(ocp::answered(s.status)) << n << " switches: " << s.message;
      // The search refines the grid's best command (or finds a better basin): never below it,
      // up to the clearance of 1e-6 of the way that its answers keep before the hit.
      EXPECT_GE(s.objective, brute - 1e-6 * std::max(1.0, brute)) << n << " switches";
      ++compared;
      EXPECT_LE(s.deflection_excess, 1e-8);
      expect_hit_at_end(p, s);
    }
  }
#ifndef VSAOPT_SANITIZER_BUILD
  EXPECT_GE(compared, 10);  // of 12: a grid with no command in time would skip one
#else
  EXPECT_GE(compared, 1);  // of 4 (the count is the release build's check)
#endif
}

TEST(HittingGradients, AMissContinuesValueAndHitTimeSmoothly) {
  // Ending the evaluation before the hit: J = s q̇ − ω d and t_h = t_f + d/(ω reach), whose
  // gradients are checked like the hit's; at the boundary (the hit exactly at t_f) they meet.
  const model::JointModel m(testing::linear_joint(model::MotorKind::pt2));
  const double position = -0.3;  // backwards: s = −1
  const ocp::Objective objective = hit_at(position);
  sim::SimOptions o;
  o.rel_tol = 1e-12;
  o.abs_tol = 1e-14;
  const sto::SwitchingEvaluation full = sto::evaluate_switching(
      m, {0.05}, sim::Level::upper, -1.0, 1.0, 5.0, o, false, nullptr, objective);
  ASSERT_TRUE(full.ok && full.hit) << full.message;
  const double cap = 0.8 * full.hit_time;
  auto eval = [&](const Vector& tau, bool gradients) {
    return sto::evaluate_switching(m, {tau[0]}, sim::Level::upper, -1.0, 1.0, cap, o, gradients,
                                   nullptr, objective);
  };
  const Vector tau = Vector::Constant(1, 0.05);
  const sto::SwitchingEvaluation e = eval(tau, true);
  ASSERT_TRUE(e.ok);
  ASSERT_FALSE(e.hit);
  EXPECT_GT(e.shortfall, 0.0);
  EXPECT_GT(e.hit_time, cap);
  Eigen::MatrixXd analytic(2, 1);
  analytic << e.gradient[0], e.hit_time_gradient[0];
  const Eigen::MatrixXd numeric = testing::central_difference(
      [&](const Vector& t) {
        const sto::SwitchingEvaluation r = eval(t, false);
        return Vector((Vector(2) << r.q_dot, r.hit_time).finished());
      },
      tau, 1e-6);
  EXPECT_LT(testing::jacobian_error(analytic, numeric), 1e-5) << analytic << "\n" << numeric;
  // Continuity where the hit leaves the horizon: ending just before and just after it.
  auto at_cap = [&](double t_f) {
    return sto::evaluate_switching(m, {0.05}, sim::Level::upper, -1.0, 1.0, t_f, o, false, nullptr,
                                   objective);
  };
  const sto::SwitchingEvaluation before = at_cap(full.hit_time * (1.0 - 1e-7));
  const sto::SwitchingEvaluation after = at_cap(full.hit_time * (1.0 + 1e-7));
  EXPECT_FALSE(before.hit);
  EXPECT_TRUE(after.hit);
  EXPECT_NEAR(before.q_dot, after.q_dot, 1e-5 * std::abs(after.q_dot));
  EXPECT_NEAR(before.hit_time, after.hit_time, 1e-6);
}

TEST(HittingGradients, ContinuingTheStoredFirstArcChangesNothing) {
  // The first arc stored on its grid (with the hit among its watched zeros) gives the same
  // evaluation as simulating it afresh: for a hit on the first arc and one after two switches.
  const model::JointModel m(model::qa_joint_preset());
  const double v = 65.0 * std::numbers::pi / 180.0;
  const ocp::Objective objective = hit_at(0.1);
  sim::SimOptions o;
  o.rel_tol = 1e-10;
  auto arc = sto::start_first_arc(m, sim::Level::upper, -v, v, 1.0, o, objective);
  ASSERT_TRUE(arc.has_value());
  for (const std::vector<double>& tau :
       {std::vector<double>{}, std::vector<double>{0.9}, std::vector<double>{0.08, 0.16}}) {
    const sto::SwitchingEvaluation fresh =
        sto::evaluate_switching(m, tau, sim::Level::upper, -v, v, 1.0, o, true, nullptr, objective);
    const sto::SwitchingEvaluation stored =
        sto::evaluate_switching(m, tau, sim::Level::upper, -v, v, 1.0, o, true, &*arc, objective);
    ASSERT_TRUE(fresh.ok && stored.ok);
    ASSERT_TRUE(fresh.hit);
    EXPECT_EQ(fresh.hit, stored.hit);
    // The stored grid's interpolant restarts the integrator: agreement to its tolerance.
    EXPECT_NEAR(fresh.q_dot, stored.q_dot, 1e-7 * std::abs(fresh.q_dot));
    EXPECT_NEAR(fresh.hit_time, stored.hit_time, 1e-8);
    ASSERT_EQ(fresh.gradient.size(), stored.gradient.size());
    for (Eigen::Index j = 0; j < fresh.gradient.size(); ++j)
      EXPECT_NEAR(fresh.gradient[j], stored.gradient[j], 1e-5 * fresh.gradient.norm());
  }
}

TEST(Hitting, NelderMeadTakesItToo) {
  // The derivative-free method on the hammer: its value (a penalty of eq. 42 for a late hit) is
  // continuous across the horizon, so it reaches the gradient search's answer closely.
  ocp::Problem p = hammer(0.0);
  ocp::Problem by_sto = p;
  by_sto.solver.method = ocp::SolverMethod::switching_time;
  const ocp::Solution sto = solve::solve(by_sto);
  sto::StoOptions o;
  o.algorithm = sto::Algorithm::nelder_mead;
  o.switches = 3;
  const ocp::Solution nm = sto::solve_switching_time(p, o);
  ASSERT_TRUE(ocp::answered(nm.status)) << nm.message;
  expect_hit_at_end(p, nm);
  EXPECT_LE(nm.objective, sto.objective + 1e-9);
  EXPECT_GT(nm.objective, 0.99 * sto.objective);
}

}  // namespace
}  // namespace vsaopt
