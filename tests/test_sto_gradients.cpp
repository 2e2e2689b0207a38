// Switch-time gradients from forward sensitivities against central differences, on linear and
// nonlinear (QA spring, torque limit) joints, for the objective and for every arc's peak |φ|.

#include <gtest/gtest.h>

#include <numbers>

#include "support/derivative_check.hpp"
#include "support/joint_variants.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/sto/sensitivity.hpp"

namespace vsaopt {
namespace {

using model::Vector;

struct Case {
  std::string name;
  model::JointParams joint;
  std::vector<double> tau;
  sim::Level first;
  double v, t_f;
};

std::vector<Case> cases() {
  const double deg = std::numbers::pi / 180.0;
  return {
      {"A",
       testing::linear_joint(model::MotorKind::velocity_source),
       {0.21, 0.55},
       sim::Level::upper,
       1.0,
       0.9},
      {"D",
       testing::linear_joint(model::MotorKind::pt2_jtf),
       {0.13, 0.42, 0.71},
       sim::Level::lower,
       1.0,
       1.0},
      {"QA one back-swing", model::qa_joint_preset(), {0.08}, sim::Level::lower, 65 * deg, 0.38},
      {"QA three switches",
       model::qa_joint_preset(),
       {0.05, 0.19, 0.33},
       sim::Level::upper,
       100 * deg,
       0.6},
  };
}

// Central differences with h = 1e-6 s on values simulated to rtol 1e-11: truncation ~h²·|f'''|,
// noise ~1e-11/h ≈ 1e-5 relative at worst; 1e-4 of the gradient's size separates a right
// gradient from a wrong one (a missing term is O(1)).
constexpr double kGradientTol = 1e-4;

TEST(StoGradients, ObjectiveAndPeaksMatchCentralDifferences) {
  for (const Case& c : cases()) {
    const model::JointModel m(c.joint);
    sim::SimOptions o;
    const auto eval = [&](const std::vector<double>& t) {
      return sto::evaluate_switching(m, t, c.first, -c.v, c.v, c.t_f, o);
    };
    const sto::SwitchingEvaluation base = eval(c.tau);
    ASSERT_TRUE(base.ok) << c.name << ": " << base.message;
    const Vector x0 =
        Eigen::Map<const Vector>(c.tau.data(), static_cast<Eigen::Index>(c.tau.size()));
    auto values = [&](const Vector& x) {
      const sto::SwitchingEvaluation e = eval(std::vector<double>(x.data(), x.data() + x.size()));
      Vector v(1 + static_cast<Eigen::Index>(e.peaks.size()));
      v[0] = e.q_dot;
      for (std::size_t k = 0; k < e.peaks.size(); ++k)
        v[static_cast<Eigen::Index>(k) + 1] = e.peaks[k].abs_phi;
      return v;
    };
    const model::Matrix numeric = testing::central_difference(values, x0, 1e-6);
    model::Matrix analytic(numeric.rows(), numeric.cols());
    analytic.row(0) = base.gradient.transpose();
    for (std::size_t k = 0; k < base.peaks.size(); ++k)
      analytic.row(static_cast<Eigen::Index>(k) + 1) = base.peaks[k].gradient.transpose();
    for (Eigen::Index r = 0; r < numeric.rows(); ++r) {
      const double scale = std::max(1e-3, numeric.row(r).cwiseAbs().maxCoeff());
      EXPECT_LT((analytic.row(r) - numeric.row(r)).cwiseAbs().maxCoeff() / scale, kGradientTol)
          << c.name << (r == 0 ? " objective" : " peak of arc " + std::to_string(r - 1))
          << "\n analytic " << analytic.row(r) << "\n numeric  " << numeric.row(r);
    }
  }
}

// ∂/∂t_f of the objective and of the last arc's peak (which sits at t_f when the deflection
// still grows there).
TEST(StoGradients, FinalTimeDerivativesMatchCentralDifferences) {
  for (const Case& c : cases()) {
    const model::JointModel m(c.joint);
    auto eval = [&](double t_f) {
      return sto::evaluate_switching(m, c.tau, c.first, -c.v, c.v, t_f, {});
    };
    const sto::SwitchingEvaluation e = eval(c.t_f);
    const double h = 1e-6;
    const sto::SwitchingEvaluation up = eval(c.t_f + h), down = eval(c.t_f - h);
    const double numeric = (up.q_dot - down.q_dot) / (2 * h);
    EXPECT_NEAR(e.d_final_time, numeric, kGradientTol * std::max(1.0, std::abs(numeric))) << c.name;
    const double peak_numeric = (up.peaks.back().abs_phi - down.peaks.back().abs_phi) / (2 * h);
    EXPECT_NEAR(e.peaks.back().d_final_time, peak_numeric,
                kGradientTol * std::max(1e-3, std::abs(peak_numeric)))
        << c.name;
  }
}

// Pontryagin's form λ(τ_j)ᵀ(f(u⁻) − f(u⁺)) with λ integrated backwards along the trajectory gives
// the same gradient as the forward sensitivities — the costate formula, held against the
// method the optimizer uses. Magnus steps of t_f/2000 per arc are second order: 1e-3 relative.
TEST(StoGradients, CostateFormEqualsSensitivities) {
  for (const Case& c : cases()) {
    const model::JointModel m(c.joint);
    const auto e = sto::evaluate_switching(m, c.tau, c.first, -c.v, c.v, c.t_f, {});
    const Vector g = sto::costate_gradient(m, c.tau, c.first, -c.v, c.v, c.t_f, {});
    const double scale = std::max(1e-3, e.gradient.cwiseAbs().maxCoeff());
    EXPECT_LT((g - e.gradient).cwiseAbs().maxCoeff() / scale, 1e-3)
        << c.name << "\n costates      " << g.transpose() << "\n sensitivities "
        << e.gradient.transpose();
  }
}

// Continuing the stored first arc from its grid must give what simulating the arc gives: both
// are integrations at rtol 1e-11 (the q̇ error of either is ~1e-12 on the QA throw, theory.md
// §4), so 1e-9 relative; a wrong grid point or a lost extremum is off by 1e-3 or more. Switches
// between grid points, on one, at t = 0 and none at all; values and gradients.
TEST(StoGradients, ContinuingTheStoredFirstArcChangesNothing) {
  for (const Case& c : cases()) {
    const model::JointModel m(c.joint);
    const sim::SimOptions o;
    auto arc = sto::start_first_arc(m, c.first, -c.v, c.v, c.t_f, o);
    ASSERT_TRUE(arc.has_value()) << c.name;
    // Out to 1.5 times the first switch first, so the cases below extend it (past it) as well
    // as continue it (before it).
    ASSERT_TRUE(sto::extend_first_arc(m, *arc, 1.5 * c.tau[0])) << c.name;
    ASSERT_LT(arc->grid.t.back(), c.t_f) << c.name << ": nothing left to extend";
    std::vector<double> on_grid = c.tau;
    on_grid[0] = arc->grid.t[100];
    std::vector<double> at_start = c.tau;
    at_start[0] = 0.0;
    for (const std::vector<double>& tau : {c.tau, on_grid, at_start, std::vector<double>{}}) {
      for (bool gradients : {true, false}) {
        const auto direct =
            sto::evaluate_switching(m, tau, c.first, -c.v, c.v, c.t_f, o, gradients);
        const auto continued =
            sto::evaluate_switching(m, tau, c.first, -c.v, c.v, c.t_f, o, gradients, &*arc);
        ASSERT_TRUE(direct.ok && continued.ok) << c.name;
        const std::string what = c.name + ", first switch at " +
                                 (tau.empty() ? std::string("none") : std::to_string(tau[0]));
        EXPECT_NEAR(continued.q_dot, direct.q_dot, 1e-9 * std::abs(direct.q_dot)) << what;
        ASSERT_EQ(continued.gradient.size(), direct.gradient.size()) << what;
        if (direct.gradient.size() > 0) {
          const double scale = std::max(1.0, direct.gradient.cwiseAbs().maxCoeff());
          EXPECT_LT((continued.gradient - direct.gradient).cwiseAbs().maxCoeff(), 1e-9 * scale)
              << what;
        }
        ASSERT_EQ(continued.peaks.size(), direct.peaks.size()) << what;
        for (std::size_t k = 0; k < direct.peaks.size(); ++k) {
          EXPECT_NEAR(continued.peaks[k].abs_phi, direct.peaks[k].abs_phi, 1e-9) << what << k;
          EXPECT_NEAR(continued.peaks[k].t, direct.peaks[k].t, 1e-7) << what << k;
        }
      }
    }
  }
}

// At the PMP optimum the gradient of q̇(t_f) with respect to every switch time vanishes
// (switches sit where s = 0), an independent check that sensitivities and costates agree.
TEST(StoGradients, VanishAtThePmpOptimum) {
  ocp::Problem p;
  p.joint = testing::linear_joint(model::MotorKind::pt2_jtf);
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = 1.2;
  const ocp::Solution opt = pmp::solve_pmp(p);
  const model::JointModel m(p.joint);
  const auto e = sto::evaluate_switching(m, opt.switch_times, opt.first_level, -1.0, 1.0, 1.2, {});
  ASSERT_TRUE(e.ok);
  EXPECT_NEAR(e.q_dot, opt.objective, 1e-9);
  EXPECT_LT(e.gradient.cwiseAbs().maxCoeff(), 1e-8) << e.gradient.transpose();
}

}  // namespace
}  // namespace vsaopt
