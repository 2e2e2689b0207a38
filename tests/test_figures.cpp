// Figure data: columns as documented, and values checked against closed forms.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "vsaopt/repro/figures.hpp"

namespace vsaopt::repro {
namespace {

int column(const FigureData& f, const std::string& name) {
  const auto it = std::find(f.columns.begin(), f.columns.end(), name);
  EXPECT_NE(it, f.columns.end()) << name;
  return static_cast<int>(it - f.columns.begin());
}

TEST(Figures, Fig3CaseAStatesCostatesAndCommandAgree) {
  const FigureData f = figure_3();
  ASSERT_EQ(f.rows.size(), 601u);
  const int t = column(f, "t"), u = column(f, "u"), s = column(f, "switching_function"),
            lt = column(f, "lambda_theta"), lqd = column(f, "lambda_q_dot"),
            qd = column(f, "q_dot");
  for (const auto& row : f.rows) {
    // Case A: s = λ_θ = ω sin(ω(t_f − t)) (eq. 9 corrected) and λ_q̇ = cos(ω(t − t_f)).
    EXPECT_NEAR(row[s], 10.0 * std::sin(10.0 * (1.2 - row[t])), 1e-9);
    EXPECT_NEAR(row[lt], row[s], 1e-12);
    EXPECT_NEAR(row[lqd], std::cos(10.0 * (row[t] - 1.2)), 1e-10);
    // u* = v sgn(s), except on the sample exactly at a switch.
    if (std::abs(row[s]) > 1e-6) {
      EXPECT_EQ(row[u], row[s] > 0 ? 1.0 : -1.0) << row[t];
    }
  }
  // The link ends faster than the motor ever moves: the point of the paper.
  EXPECT_GT(f.rows.back()[qd], 7.0);
}

TEST(Figures, Fig4Pt1IsFirstOrderAndTorqueFeedbackBarelyMatters) {
  const FigureData f = figure_4();
  const int t = column(f, "t"), pt1 = column(f, "theta_dot_pt1"), pt2 = column(f, "theta_dot_pt2"),
            jtf = column(f, "theta_dot_pt2_jtf");
  double max_jtf_effect = 0.0;
  for (const auto& row : f.rows) {
    // PT1 (preset case_b: K_P/B = 100 1/s) without link feedback: θ̇ = 1 − e^{−100 t}.
    EXPECT_NEAR(row[pt1], 1.0 - std::exp(-100.0 * row[t]), 1e-12);
    max_jtf_effect = std::max(max_jtf_effect, std::abs(row[jtf] - row[pt2]));
  }
  // The paper's observation for Fig. 4: the elastic torque hardly changes the PT2 response
  // within the motor's settling time (here < 1 % of the command).
  EXPECT_LT(max_jtf_effect, 0.01);
  EXPECT_GT(max_jtf_effect, 0.0);
}

TEST(Figures, UnknownFigureIsRejected) { EXPECT_THROW(figure("99"), std::invalid_argument); }

}  // namespace
}  // namespace vsaopt::repro

namespace vsaopt::repro {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double column_max_abs(const FigureData& f, const std::string& name) {
  const int c = column(f, name);
  double m = 0.0;
  for (const auto& row : f.rows) m = std::max(m, std::abs(row[static_cast<std::size_t>(c)]));
  return m;
}

// Fig. 9: both throws keep φ ≤ σ and end about twice as fast as the motor (the paper: "at final
// time the velocity is approximately twice the motor velocity").
TEST(Figures, Fig9ThrowsStayWithinTheLimitAndDoubleTheMotorVelocity) {
  const FigureData f = figure_9();
  EXPECT_LE(column_max_abs(f, "phi_a"), 3 * kDeg + 1e-9);
  EXPECT_LE(column_max_abs(f, "phi_b"), 11 * kDeg + 1e-9);
  const auto& last = f.rows.back();
  const double gain_a = last[static_cast<std::size_t>(column(f, "q_dot_a"))] / (60 * kDeg);
  const double gain_b = last[static_cast<std::size_t>(column(f, "q_dot_b"))] / (100 * kDeg);
  EXPECT_GT(gain_a, 1.7);
  EXPECT_LT(gain_a, 2.5);
  EXPECT_GT(gain_b, 1.7);
  EXPECT_LT(gain_b, 2.5);
}

// Fig. 7/8 on a coarse grid (60°/s steps): from 50°/s on (inside every preset's window; at
// 20°/s the softest spring is limited by t_f ≤ 0.8 s instead) the gain falls with motor
// velocity, stiffer presets leave the window first, and Fig. 7 = gain × velocity.
TEST(Figures, Fig7And8AgreeAndTheGainFallsWithVelocity) {
  const auto [f7, f8] = figures_7_and_8(60.0);
  ASSERT_EQ(f7.rows.size(), 3u);  // 20, 80, 140 deg/s
  for (std::size_t i = 0; i < f8.rows.size(); ++i) {
    for (std::size_t k = 1; k < f8.columns.size(); ++k) {
      const double g = f8.rows[i][k];
      if (std::isnan(g)) continue;
      EXPECT_NEAR(f7.rows[i][k], g * f7.rows[i][0], 1e-6 * f7.rows[i][k]);
      if (i > 0 && !std::isnan(f8.rows[i - 1][k]) && f8.rows[i - 1][0] >= 50.0) {
        EXPECT_LT(g, f8.rows[i - 1][k] + 1e-9) << f8.columns[k] << " at " << f8.rows[i][0];
      }
    }
  }
  // σ = 3° has left its window (~65°/s) at 80°/s; σ = 15° is still inside.
  EXPECT_TRUE(std::isnan(f8.rows[1][1]));
  EXPECT_FALSE(std::isnan(f8.rows[1][5]));
}

// Fig. 10/11/A.1: the adjusted throw is faster, its σ follows φ during release, and λ* ends at 1/M.
TEST(Figures, Fig10To11AndA1DescribeOneAdjustmentExperiment) {
  const FigureData f10 = figure_10();
  const auto& last = f10.rows.back();
  EXPECT_GT(last[static_cast<std::size_t>(column(f10, "q_dot_adjusted"))],
            1.2 * last[static_cast<std::size_t>(column(f10, "q_dot_constant"))]);
  const FigureData f11 = figure_11();
  EXPECT_LE(column_max_abs(f11, "phi_constant"), 9 * kDeg + 1e-9);
  for (const auto& row : f11.rows) {
    EXPECT_LE(row[static_cast<std::size_t>(column(f11, "phi_adjusted"))],
              row[static_cast<std::size_t>(column(f11, "sigma_adjusted"))] + 1e-9);
  }
  const FigureData a1 = figure_a1();
  EXPECT_NEAR(a1.rows.back()[static_cast<std::size_t>(column(a1, "lambda_star"))], 1.0 / 1.2,
              1e-12);
}

}  // namespace
}  // namespace vsaopt::repro
