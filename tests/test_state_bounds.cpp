// State bounds (issue 15) on seeded random joints: a joint range, or a PD motor's velocity
// limit, set tighter than the free optimum swings. The switching-time answer is checked against
// a brute-force grid of bang-bang commands that each keep the bounds when simulated by
// ocp::evaluate (its own watch functions and rows), and against collocation, the independent
// method; every answer is re-simulated and must keep the bounds.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "support/derivative_check.hpp"
#include "support/joint_variants.hpp"
#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/model/joint_model.hpp"
#include "vsaopt/solve/solve.hpp"
#include "vsaopt/sto/sensitivity.hpp"
#include "vsaopt/sto/starts.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt {
namespace {

using model::Vector;

/// The largest value of `column` over the rows of a trajectory.
template <typename F>
double max_over_rows(const sim::Trajectory& tr, F column) {
  double m = -std::numeric_limits<double>::infinity();
  for (int j = 0; j < tr.size(); ++j) m = std::max(m, column(Vector(tr.x.row(j).transpose())));
  return m;
}

/// Whether an evaluated command keeps every bound of the problem (to the evaluation's own
/// tolerances, which are the ones every answer is held to).
bool keeps_bounds(const ocp::Problem& p, const ocp::Solution& s) {
  const double v = p.joint.motor.velocity_limit.value_or(1.0);
  return s.status == ocp::Status::converged && s.deflection_excess <= ocp::kDeflectionTolerance &&
         s.range_excess <= ocp::kRangeTolerance &&
         s.motor_velocity_excess <= ocp::kMotorVelocityTolerance * v;
}

/// The best command of one or two switches that keeps the bounds, each judged by
/// ocp::evaluate: a rest at u = 0 for one of `rests` even fractions of t_f, then switches on a
/// grid of `cells` over the rest of the horizon (both first levels). A tight bound is kept only
/// by a short throw at the end, which is why the grid rests first as the search may. −∞ if no
/// grid command keeps the bounds.
double brute_force(const ocp::Problem& p, int switches, int cells, int rests) {
  const model::JointModel m = p.model();
  ocp::Problem fine = p;
  fine.simulation.rel_tol = 1e-10;
  const double t_f = p.final_time;
  double best = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < rests; ++k) {
    const double rest = k * t_f / rests, span = t_f - rest;
    auto judge = [&](const std::vector<double>& tau, sim::Level first) {
      const ocp::Solution s =
          ocp::evaluate(fine, m,
                        sim::bang_bang(tau, first, p.motor_velocity.min, p.motor_velocity.max, t_f,
                                       std::nullopt, rest));
      if (keeps_bounds(p, s)) best = std::max(best, s.objective);
    };
    for (sim::Level first : {sim::Level::lower, sim::Level::upper})
      for (int i = 1; i < cells; ++i) {
        if (switches == 1) {
          judge({rest + i * span / cells}, first);
          continue;
        }
        for (int j = i + 1; j < cells; ++j)
          judge({rest + i * span / cells, rest + j * span / cells}, first);
      }
  }
  return best;
}

/// The answer's command simulated again, on its own: it must keep the bounds.
void expect_feasible_when_simulated(const ocp::Problem& p, const ocp::Solution& s,
                                    const std::string& what) {
  const model::JointModel m = p.model();
  const ocp::Solution again =
      ocp::evaluate(p, m,
                    sim::bang_bang(s.switch_times, s.first_level, p.motor_velocity.min,
                                   p.motor_velocity.max, s.final_time, {}, s.rest_until));
  EXPECT_TRUE(keeps_bounds(p, again)) << what << ": " << again.message;
  EXPECT_NEAR(again.objective, s.objective, 1e-6 * std::max(1.0, std::abs(s.objective))) << what;
}

TEST(StateBoundGradients, ExtremesAtTheReleaseMoveWithIt) {
  // A free release (t_f a variable) moves the last arc's extreme of q or θ̇ where that extreme
  // is t_f itself: ∂value/∂t_f is the component's rate there. Without it a search with a joint
  // range and a free end stalled at its start (5.93 rad/s found after, 4.40 before, on
  // case 2 of the random test below).
  for (const testing::Variant& v : testing::all_variants()) {
    if (v.params.spring.friction.coulomb != 0.0) continue;  // refused: needs saltation
    SCOPED_TRACE(v.name);
    model::JointParams params = v.params;
    params.link.range = model::Range{-10.0, 10.0};
    params.motor.velocity_limit = 1e3;
    const model::JointModel m(params);
    const bool pd = m.bounds_motor_velocity();
    sim::SimOptions o;
    o.rel_tol = 1e-12;
    o.abs_tol = 1e-14;
    const std::vector<double> tau = {0.15, 0.35};
    auto values = [&](const Vector& t_f) {
      const sto::SwitchingEvaluation e =
          sto::evaluate_switching(m, tau, sim::Level::upper, -1.0, 1.0, t_f[0], o, false);
      Vector out(pd ? 4 : 2);
      out[0] = e.q_high.back().value;
      out[1] = e.q_low.back().value;
      if (pd) {
        out[2] = e.theta_dot_high.back().value;
        out[3] = e.theta_dot_low.back().value;
      }
      return out;
    };
    // Last arcs of 0.01–0.15 s: on the shorter ones q moves one way (the slowest joints' half
    // period is ~0.3 s), so one of its extremes there is the end, which moves with t_f.
    int moving = 0;
    for (double t_f : {0.36, 0.38, 0.42, 0.45, 0.5}) {
      const sto::SwitchingEvaluation e =
          sto::evaluate_switching(m, tau, sim::Level::upper, -1.0, 1.0, t_f, o, true);
      ASSERT_TRUE(e.ok) << e.message;
      Eigen::MatrixXd analytic(pd ? 4 : 2, 1);
      analytic(0, 0) = e.q_high.back().d_final_time;
      analytic(1, 0) = e.q_low.back().d_final_time;
      if (pd) {
        analytic(2, 0) = e.theta_dot_high.back().d_final_time;
        analytic(3, 0) = e.theta_dot_low.back().d_final_time;
      }
      if (analytic.block(0, 0, 2, 1).cwiseAbs().maxCoeff() > 1e-3) ++moving;
      const Eigen::MatrixXd numeric =
          testing::central_difference(values, (Vector(1) << t_f).finished(), 1e-6);
      // Simulations to 1e-12 over steps of 1e-6 s: central differences good to ~1e-6.
      EXPECT_LT(testing::jacobian_error(analytic, numeric), 1e-5) << "t_f " << t_f << "\nanalytic\n"
                                                                  << analytic << "\nnumeric\n"
                                                                  << numeric;
    }
    EXPECT_GE(moving, 2);  // the check saw extremes at the release, not only fixed ones
  }
}

TEST(StateBounds, SwitchingTimesKeepThemOnRandomJointsAndBeatABruteForceGrid) {
  std::mt19937 rng(20261221);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const model::MotorKind motors[] = {model::MotorKind::velocity_source, model::MotorKind::pt1,
                                     model::MotorKind::pt2, model::MotorKind::pt2_jtf};
  int compared = 0, active = 0;
  for (int c = 0; c < 6; ++c) {
    ocp::Problem p;
    p.source = "test";
    // Cases 0–3 get a joint range (every motor). Cases 4–5 get a velocity limit on a PD motor
    // with a torque clip: there θ_d − θ winds up and θ̇ overshoots the command, which is what
    // the limit is for (without the clip θ̇ follows a bang-bang command to within a few %).
    const bool range = c < 4;
    p.joint = testing::linear_joint(range ? motors[c] : motors[2 + c % 2]);
    p.joint.link_inertia = uniform(0.5, 2.0);
    p.joint.spring.stiffness = uniform(40.0, 200.0);
    const double v = uniform(0.5, 2.0);
    p.motor_velocity = {-v, v};
    p.final_time = uniform(0.8, 1.5);
    const double omega = std::sqrt(p.joint.spring.stiffness / p.joint.link_inertia);
    // A clip at 20–40 % of the spring torque of one arc's deflection, v/ω.
    if (!range)
      p.joint.motor.torque_limit = uniform(0.2, 0.4) * p.joint.spring.stiffness * v / omega;
    const model::JointModel free_model = p.model();
    const ocp::Solution free = solve::solve(p);
    ASSERT_TRUE(ocp::answered(free.status)) << free.message;
    // Bounds at 50–80 % of the free optimum's swing (of its overshoot past v for θ̇), so that
    // they bind.
    const double tighter = uniform(0.5, 0.8);
    if (range) {
      const int iq = free_model.q_index();
      const double high = max_over_rows(free.trajectory, [&](const Vector& x) { return x[iq]; });
      const double low = -max_over_rows(free.trajectory, [&](const Vector& x) { return -x[iq]; });
      // (q(0) = 0 strictly inside.)
      p.joint.link.range =
          model::Range{std::min(-1e-3, tighter * low), std::max(1e-3, tighter * high)};
    } else {
      const int it = free_model.theta_dot_index();
      const double fastest =
          max_over_rows(free.trajectory, [&](const Vector& x) { return std::abs(x[it]); });
      ASSERT_GT(fastest, 1.05 * v) << "the clip should make θ̇ overshoot the command";
      p.joint.motor.velocity_limit = v + tighter * (fastest - v);
    }
#ifdef VSAOPT_SANITIZER_BUILD
    // There the six cases took 376 s: one of each kind exercises the same code for the memory
    // checks (drawn as in release, so they are the same cases); the release build checks values.
    if (c != 0 && c != 4) continue;
#endif
    SCOPED_TRACE("case " + std::to_string(c) + (range ? ": range" : ": velocity limit"));
    for (int n : {1, 2}) {
      const double brute = brute_force(p, n, n == 1 ? 60 : 16, 8);
      sto::StoOptions o;
      o.switches = n;
      const ocp::Solution s = sto::solve_switching_time(p, o);
      ASSERT_TRUE(ocp::answered(s.status)) << n << " switches: " << s.message;
      expect_feasible_when_simulated(p, s, std::to_string(n) + " switches");
      if (!std::isfinite(brute)) continue;  // no grid command keeps the bounds
      // The search refines the grid's best feasible command (or finds a better basin).
      EXPECT_GE(s.objective, brute - 1e-6 * std::max(1.0, brute)) << n << " switches";
      ++compared;
    }
    // Collocation, the independent method, and `auto`, which runs both where bounds are set.
    ocp::Problem by_collocation = p;
    by_collocation.solver.method = ocp::SolverMethod::collocation;
    const ocp::Solution direct = solve::solve(by_collocation);
    ASSERT_TRUE(ocp::answered(direct.status)) << direct.message;
    const ocp::Solution simulated =
        ocp::evaluate(p, p.model(), collocation::command_of(direct.trajectory, p));
    EXPECT_TRUE(keeps_bounds(p, simulated)) << "collocation: " << simulated.message;
    const ocp::Solution chosen = solve::solve(p);
    ASSERT_TRUE(ocp::answered(chosen.status)) << chosen.message;
    EXPECT_GE(chosen.objective, direct.objective_simulated - 1e-9);
    EXPECT_LE(chosen.range_excess, ocp::kRangeTolerance);
    EXPECT_LE(chosen.motor_velocity_excess,
              ocp::kMotorVelocityTolerance * p.joint.motor.velocity_limit.value_or(1.0));
    // The bounds bind: the bounded optimum is slower than the free one.
    if (chosen.objective < free.objective - 1e-3 * free.objective) ++active;
  }
#ifndef VSAOPT_SANITIZER_BUILD
  EXPECT_GE(compared, 10);  // of 12
  EXPECT_GE(active, 5);     // of 6: bounds at 50–80 % of the free swing nearly always bind
#else
  EXPECT_GE(compared, 1);  // of 4 (the counts are the release build's check)
#endif
}

}  // namespace
}  // namespace vsaopt
