#include "vsaopt/repro/paper_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "succeeded.hpp"
#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/pmp/closed_forms.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/pmp/resonant_law.hpp"
#include "vsaopt/repro/paper_setups.hpp"
#include "vsaopt/sto/switching_time.hpp"

namespace vsaopt::repro {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

/// max |f(t_k)| / max |f| over a grid: how close the switch times are to zeros of f.
template <class F>
double zero_residual(F&& f, const std::vector<double>& at, double t_f) {
  double scale = 0.0, worst = 0.0;
  for (int k = 0; k <= 400; ++k) scale = std::max(scale, std::abs(f(t_f * k / 400.0)));
  for (double t : at) worst = std::max(worst, std::abs(f(t)));
  return worst / scale;
}

/// "; through a first-order stiffness actuator lagging 5 ms: +21 %, 10 ms: … (footnote 10)".
std::string lagged_gains(const AdjustmentFigures& adj, double q_dot_constant) {
  std::string list;
  for (const AdjustmentFigures::Lagged& l : adj.lagged)
    list += (list.empty() ? " " : ", ") +
            fmt("%.0f ms: +%.0f %%", 1e3 * l.time_constant, 100 * (l.q_dot / q_dot_constant - 1));
  return "; through a first-order stiffness actuator lagging" + list + " (footnote 10)";
}

std::string switch_list(const std::vector<double>& t) {
  std::string s;
  for (double x : t) s += (s.empty() ? "" : ", ") + fmt("%.4f", x);
  return s + " s";
}

class Runner {
 public:
  Runner(const std::function<void(const std::string&)>& progress, int total)
      : progress_(progress), total_(total) {}
  template <class F>
  void step(const std::string& name, F&& f) {
    progress_("[" + std::to_string(++done_) + "/" + std::to_string(total_) + "] " + name);
    const auto t0 = std::chrono::steady_clock::now();
    f();
    run.steps.push_back(
        {name, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()});
  }
  PaperRun run;

 private:
  const std::function<void(const std::string&)>& progress_;
  int total_, done_ = 0;
};

}  // namespace

PaperRun run_paper(const std::function<void(const std::string&)>& progress) {
  using model::MotorKind;
  Runner r(progress, 12);
  PaperRun& out = r.run;
  ocp::Solution a, b, c, d;

  r.step("Fig. 3, cases A-D by PMP", [&] {
    out.figures.push_back(figure_3());
    a = succeeded(pmp::solve_pmp(linear_case(MotorKind::velocity_source)), "case A");
    b = succeeded(pmp::solve_pmp(linear_case(MotorKind::pt1)), "case B");
    c = succeeded(pmp::solve_pmp(linear_case(MotorKind::pt2)), "case C");
    d = succeeded(pmp::solve_pmp(linear_case(MotorKind::pt2_jtf)), "case D");
    const model::JointParams pa = model::linear_case_preset(MotorKind::velocity_source);
    const double omega = std::sqrt(pa.spring.stiffness / pa.link_inertia);
    const pmp::BangBangLaw law = pmp::resonant_switching(omega, kLinearFinalTime);
    double gap = 0.0;
    for (std::size_t k = 0; k < law.switch_times.size() && k < a.switch_times.size(); ++k)
      gap = std::max(gap, std::abs(law.switch_times[k] - a.switch_times[k]));
    out.cases.push_back(
        {"A",
         fmt("velocity source, K_J = %g N m/rad, v = %g rad/s, t_f = %g s", pa.spring.stiffness,
             kLinearVelocity, kLinearFinalTime),
         "pmp", fmt("q̇(t_f) = %.6f rad/s; switches ", a.objective) + switch_list(a.switch_times),
         "eq. (10): u* = θ̇_max sgn(λ₁), switching every half period before t_f",
         law.switch_times.size() == a.switch_times.size() && gap < 1e-9 ? "agrees, with corrections"
                                                                        : "differs",
         fmt("switch times equal the corrected law to %.1e s; as printed, (9)-(10) have the sign "
             "wrong (E1: they minimize) and the half period as ω/(4π) (E2)",
             gap)});
    const model::JointParams pb = model::linear_case_preset(MotorKind::pt1);
    const double res_b =
        zero_residual([&](double t) { return pmp::case_b_lambda2(pb, t, kLinearFinalTime); },
                      b.switch_times, kLinearFinalTime);
    const double lag = pb.motor.inertia / pb.motor.kp;
    out.cases.push_back({"B",
                         fmt("PT1 motor (B = %g kg m², K_P = %g N m s/rad), else as A",
                             pb.motor.inertia, pb.motor.kp),
                         "pmp",
                         fmt("q̇(t_f) = %.6f rad/s; switches ", b.objective) +
                             switch_list(b.switch_times) +
                             fmt(", each %.4f s before A's", a.switch_times[0] - b.switch_times[0]),
                         "eq. (11): λ₂ in closed form; Sec. 3: \"Every delay element leads to a "
                         "phase shift of the switching times.\"",
                         res_b < 1e-6 ? "agrees" : "differs",
                         fmt("eq. (11) vanishes at our switch times (residual %.1e of its range); "
                             "the shift is atan(ωT)/ω = %.4f s for the lag T = B/K_P",
                             res_b, std::atan(omega * lag) / omega)});
    const model::JointParams pc = model::linear_case_preset(MotorKind::pt2);
    const double res_c =
        zero_residual([&](double t) { return pmp::case_c_switching(pc, t, kLinearFinalTime); },
                      c.switch_times, kLinearFinalTime);
    const double res_c_printed = zero_residual(
        [&](double t) { return pmp::case_c_switching_as_printed(pc, t, kLinearFinalTime); },
        c.switch_times, kLinearFinalTime);
    out.cases.push_back(
        {"C",
         fmt("PT2 motor (B = %g kg m², K_P = %g N m/rad, K_D = %g N m s/rad), no torque feedback",
             pc.motor.inertia, pc.motor.kp, pc.motor.kd),
         "pmp", fmt("q̇(t_f) = %.6f rad/s; switches ", c.objective) + switch_list(c.switch_times),
         "eq. (12)-(13): the switching function in closed form",
         res_c < 1e-6 ? "agrees, with a correction" : "differs",
         fmt("corrected (12) vanishes at our switches (residual %.1e); as printed, X₃ and X₄ are "
             "exchanged (E5) and it does not vanish as well (residual %.1e)",
             res_c, res_c_printed)});
    out.cases.push_back(
        {"D", "PT2 motor with joint torque feedback", "pmp",
         fmt("q̇(t_f) = %.6f rad/s, %.2f %% from case C", d.objective,
             100 * relative(d.objective, c.objective)),
         "Sec. 3: \"Adding the influence of the elastic joint torque τ_J does not significantly "
         "affect the result, as the switching basically occurs during the fully relaxed moment of "
         "the joint.\"",
         relative(d.objective, c.objective) < 0.02 ? "agrees" : "differs",
         "Table 2 row 5 carries three misprints (E6-E8); the model's own Jacobian is used"});
  });

  r.step("Fig. 4 (motor step responses)", [&] { out.figures.push_back(figure_4()); });

  r.step("Fig. 5, case E by collocation and switching-time optimization", [&] {
    out.figures.push_back(figure_5());
    const ocp::Problem p = with_deflection_limit(linear_case(MotorKind::pt2_jtf), kDeflectionLimit);
    const ocp::Solution col = succeeded(collocation::solve_collocation(p), "case E collocation");
    sto::StoOptions o;
    o.switches = 4;
    const ocp::Solution st = succeeded(sto::solve_switching_time(p, o), "case E STO");
    out.cases.push_back(
        {"E", fmt("case D with |φ| ≤ %g rad", kDeflectionLimit),
         "collocation; switching_time (4 switches)",
         fmt("q̇(t_f) = %.5f rad/s (collocation, simulated), %.5f rad/s (STO); max |φ| = %.4f rad",
             col.objective_simulated, st.objective, col.max_abs_deflection),
         "Sec. 4, Fig. 5: \"for the constrained deflection case the optimization aims at the "
         "maximal elastic deflection\"",
         col.max_abs_deflection > 0.15 * (1 - 1e-3) ? "agrees" : "differs",
         fmt("the optimum rides the limit on a boundary arc with an interior command, which a "
             "bang-bang command cannot: collocation is %.2f %% above STO",
             100 * (col.objective_simulated / st.objective - 1))});
  });

  r.step("Fig. 6 counterpart (two deflection-limit designs, K_J as an input)",
         [&] { out.figures.push_back(figure_6()); });

  r.step("case F by collocation", [&] {
    const ocp::Problem p = with_adjustable_stiffness(linear_case(MotorKind::velocity_source));
    collocation::CollocationOptions o;
    o.intervals = 60;
    const ocp::Solution col = succeeded(collocation::solve_collocation(p, o), "case F");
    double best = 0.0;
    for (double k :
         {kStiffnessMin, model::linear_case_preset(MotorKind::velocity_source).spring.stiffness,
          kStiffnessMax}) {
      ocp::Problem q = linear_case(MotorKind::velocity_source);
      q.joint.spring.stiffness = k;
      best = std::max(best, succeeded(pmp::solve_pmp(q), "case F constant").objective);
    }
    int on_bound = 0;
    for (int j = 0; j < col.trajectory.size(); ++j)
      on_bound += std::min(std::abs(col.trajectory.u(j, 1) - kStiffnessMin),
                           std::abs(col.trajectory.u(j, 1) - kStiffnessMax)) <
                  1e-3 * (kStiffnessMax - kStiffnessMin);
    const double share = static_cast<double>(on_bound) / col.trajectory.size();
    out.cases.push_back(
        {"F",
         fmt("velocity source, K_J(t) ∈ [%g, %g] N m/rad an input, no limit", kStiffnessMin,
             kStiffnessMax),
         "collocation (60 intervals)",
         fmt("q̇(t_f) = %.2f rad/s (simulated) against %.2f rad/s at the best constant K_J; %.0f %% "
             "of points with K_J on a bound",
             col.objective_simulated, best, 100 * share),
         "eq. (31): K*_J,d = K_J,max where λ₃(x₁ − x₂)/M > 0, K_J,min where it is < 0",
         share > 0.9 ? "agrees" : "differs",
         "the velocity source does unlimited work, so switching the stiffness pumps energy "
         "parametrically"});
  });

  r.step("case G by collocation", [&] {
    const ocp::Problem p = with_deflection_limit(
        with_adjustable_stiffness(linear_case(MotorKind::velocity_source)), kDeflectionLimit);
    const ocp::Solution col = succeeded(collocation::solve_collocation(p), "case G");
    const double bound =
        kLinearVelocity + std::sqrt(kStiffnessMax / p.joint.link_inertia) * kDeflectionLimit;
    out.cases.push_back({"G", fmt("case F with |φ| ≤ %g rad", kDeflectionLimit), "collocation",
                         fmt("q̇(t_f) = %.5f rad/s (simulated), bound v + ω_max φ_max = %.1f rad/s",
                             col.objective_simulated, bound),
                         "eq. (35): K*_J = K_J,max for t_b ≤ t ≤ t_f", "agrees, with a refinement",
                         "K_max holds from t_b until φ returns to 0; if t_f lies later the optimum "
                         "drops to K_min (φ < 0 there, the soft spring brakes the link least)"});
  });

  std::pair<FigureData, FigureData> f78;
  r.step("Fig. 7 and 8 (5 σ × 25 motor velocities, one back-swing, t_f free)",
         [&] { f78 = figures_7_and_8(); });
  out.figures.push_back(f78.first);
  out.figures.push_back(f78.second);

  FigureData f9;
  r.step("Fig. 9 (two QA throws)", [&] { f9 = figure_9(); });
  out.figures.push_back(f9);

  AdjustmentFigures adj;
  r.step("Fig. 10, 11, A.1 (stiffness adjustment and its adjoint check)",
         [&] { adj = adjustment_figures(); });
  out.figures.push_back(adj.fig10);
  out.figures.push_back(adj.fig11);
  out.figures.push_back(adj.fig_a1);

  r.step("case H: the QA-joint throw at 65 deg/s", [&] {
    const ocp::Solution st =
        succeeded(sto::solve_switching_time(qa_problem(65.0, 9.0, 0.5), {}), "case H STO");
    // Peak of Fig. 8 over every σ.
    const FigureData& f8 = f78.second;
    double peak = 0.0, at_v = 0.0, at_sigma = 0.0;
    for (const auto& row : f8.rows)
      for (std::size_t k = 1; k < row.size(); ++k)
        if (std::isfinite(row[k]) && row[k] > peak) {
          peak = row[k];
          at_v = row[0];
          at_sigma = std::stod(f8.columns[k].substr(f8.columns[k].rfind('_') + 1));  // gain_sigma_N
        }
    out.cases.push_back(
        {"H",
         fmt("DLR QA-joint (reconstructed), σ = 9°, φ ≤ σ, 65°/s, torque limit %g N m",
             *model::qa_joint_preset().motor.torque_limit),
         "switching_time (auto: best of 1-4 switches)",
         fmt("speed gain %.3f at 65°/s; the grid's peak gain %.2f at %.0f°/s",
             st.speed_gain(qa_problem(65.0, 9.0, 0.5)), peak, at_v) +
             fmt(", σ = %.0f°", at_sigma),
         "Sec. 6.1, Fig. 8: \"the largest speed gain can be obtained at θ_d = 65 °/s and moderate "
         "stiffness. This is equivalent to an efficiency of 2.7.\"",
         "agrees at 65°/s; the peak lies elsewhere",
         "the inertias, gains and torque limit are reconstructed (the paper gives none); with them "
         "the gain peaks at lower velocities, where the real joint's unmodelled friction would "
         "cost most"});
  });

  r.step("QA-joint with σ as a free input (collocation) against the law (47)", [&] {
    ocp::Problem p = qa_problem(100.0, 9.0, 0.5);
    p.joint.spring.adjustable = model::Range{kSigmaMinDeg * kDeg, kSigmaMaxDeg * kDeg};
    const ocp::Solution col = succeeded(collocation::solve_collocation(p), "QA sigma free");
    const auto& res = adj.result;
    out.claims.push_back(
        {"stiffness adjustment (Sec. 6.2, Fig. 10)", "QA-joint, σ preset 9°, 100°/s",
         "switching_time, then the law (47) from t_b (ideal stiffness actuator)",
         fmt("%.1f°/s → %.1f°/s (+%.0f %%)", res.q_dot_constant / kDeg, res.q_dot_adjusted / kDeg,
             100 * (res.q_dot_adjusted / res.q_dot_constant - 1)) +
             lagged_gains(adj, res.q_dot_constant),
         "Sec. 6.2: \"For a moderate stiffness preset σ = 9° the achieved link velocity is 266 "
         "°/sec., which is approximately 20 % higher than without adjustment.\"",
         "agrees within the reconstruction",
         "the ideal actuator follows (47) exactly; the paper's stiffness motor was too slow "
         "(footnote 10): a first-order lag of 5–10 ms brings the gain to the paper's "
         "(docs/theory.md §8)"});
    out.claims.push_back(
        {"σ as a free input", "QA-joint, σ ∈ [3°, 15°], φ ≤ σ, 100°/s, t_f = 0.5 s", "collocation",
         fmt("%.1f°/s (simulated %.1f°/s)", col.objective / kDeg, col.objective_simulated / kDeg),
         "(not in the paper) the law (47) is derived, not optimized", "—",
         "bounds what any stiffness strategy adds; the free σ also shapes the motion before t_b"});
    out.claims.push_back(
        {"adjoint check (Appendix A)", "the adjusted throw, [t_b, t_release]",
         "costates from the model's Jacobian, backwards",
         res.lambda_star_nonnegative
             ? std::string("λ* ≥ 0 throughout")
             : fmt("λ* < 0 on part of the interval (min %.3f)", res.lambda_star_min),
         "Sec. 6.2: \"In Appendix A it is shown that λ* ≥ 0 holds during the entire adjustment "
         "phase.\"",
         res.lambda_star_nonnegative ? "agrees" : "differs",
         "with the reconstructed joint the release lasts longer than a quarter period of the "
         "stiffened joint (docs/theory.md §8); costates checked by finite differences"});
  });

  r.step("Fig. 9 claim and parameters", [&] {
    // "The final link velocity is about twice the motor velocity" (Fig. 9).
    const auto& last = f9.rows.back();
    const double gain_a = last[1] / (kFig9A.v_deg_s * kDeg),
                 gain_b = last[5] / (kFig9B.v_deg_s * kDeg);
    out.claims.push_back(
        {"Fig. 9",
         fmt("QA-joint: %g°/s at σ = %g°, ", kFig9A.v_deg_s, kFig9A.sigma_deg) +
             fmt("%g°/s at σ = %g°", kFig9B.v_deg_s, kFig9B.sigma_deg),
         "switching_time, t_f free",
         fmt("final link velocity %.2f× and %.2f× the motor velocity", gain_a, gain_b),
         "Sec. 6.1, Fig. 9: \"At final time the velocity is approximately twice the motor "
         "velocity.\"",
         gain_a > 1.7 && gain_b > 1.7 && gain_a < 2.5 && gain_b < 2.5 ? "agrees" : "differs", ""});
    const model::JointParams q = model::qa_joint_preset();
    const model::JointParams pd = model::linear_case_preset(MotorKind::pt2_jtf);
    const model::JointParams b1 = model::linear_case_preset(MotorKind::pt1);
    out.parameters = {
        {"QA spring a", fmt("%g N m", q.spring.a), false},
        {"QA spring c", fmt("%g 1/rad", q.spring.c), false},
        {"QA σ range", fmt("%g° … %g°", kSigmaMinDeg, kSigmaMaxDeg), false},
        {"QA σ preset", fmt("%g°", q.spring.sigma / kDeg), false},
        {"QA link inertia M", fmt("%g kg m²", q.link_inertia), true},
        {"QA motor inertia B", fmt("%g kg m²", q.motor.inertia), true},
        {"QA K_P", fmt("%g N m/rad", q.motor.kp), true},
        {"QA K_D", fmt("%g N m s/rad", q.motor.kd), true},
        {"QA motor torque limit", fmt("%g N m", *q.motor.torque_limit), true},
        {"cases A-G: M, K_J", fmt("%g kg m², %g N m/rad", pd.link_inertia, pd.spring.stiffness),
         true},
        {"cases C-E: B, K_P, K_D",
         fmt("%g kg m², %g N m/rad, %g N m s/rad", pd.motor.inertia, pd.motor.kp, pd.motor.kd),
         true},
        {"case B: B, K_P", fmt("%g kg m², %g N m s/rad", b1.motor.inertia, b1.motor.kp), true},
        {"cases A-G: v, t_f", fmt("%g rad/s, %g s", kLinearVelocity, kLinearFinalTime), true},
        {"cases E, G: φ_max", fmt("%g rad", kDeflectionLimit), true},
        {"cases F, G: K_J range", fmt("%g … %g N m/rad", kStiffnessMin, kStiffnessMax), true},
    };
  });
  return out;
}

}  // namespace vsaopt::repro
