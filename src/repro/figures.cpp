#include "vsaopt/repro/figures.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "succeeded.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/repro/paper_setups.hpp"
#include "vsaopt/sim/simulate.hpp"
#include "vsaopt/sto/stiffness_adjustment.hpp"
#include "vsaopt/sto/switching_time.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::repro {

std::string FigureData::to_csv() const {
  std::string out;
  for (std::size_t i = 0; i < columns.size(); ++i) out += (i ? "," : "") + columns[i];
  out += '\n';
  char buf[32];
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::snprintf(buf, sizeof buf, i ? ",%.17g" : "%.17g", row[i]);
      out += buf;
    }
    out += '\n';
  }
  return out;
}

FigureData figure_3() {
  ocp::Problem p = linear_case(model::MotorKind::velocity_source);
  p.name = "fig03-case-a";
  const ocp::Solution sol = pmp::solve_pmp(p);
  if (sol.status != ocp::Status::optimal) throw std::runtime_error("fig. 3: " + sol.message);
  FigureData f;
  f.file_name = "fig03.csv";
  f.caption = "Fig. 3: case A, adjoints, states and input (PMP, v = 1 rad/s, t_f = 1.2 s)";
  f.columns = {"t",
               "u",
               "theta",
               "q",
               "q_dot",
               "lambda_theta",
               "lambda_q",
               "lambda_q_dot",
               "switching_function"};
  const auto& tr = sol.trajectory;
  const model::JointModel model = p.model();
  const model::StateLayout& layout = model.layout();
  const int theta = layout.index("theta"), q = layout.index("q"), q_dot = layout.index("q_dot");
  for (int j = 0; j < tr.size(); ++j) {
    f.rows.push_back({tr.t[static_cast<std::size_t>(j)], tr.u(j, 0), tr.x(j, theta), tr.x(j, q),
                      tr.x(j, q_dot), sol.costates(j, theta), sol.costates(j, q),
                      sol.costates(j, q_dot), sol.switching_function[j]});
  }
  return f;
}

FigureData figure_4() {
  FigureData f;
  f.file_name = "fig04.csv";
  f.caption = "Fig. 4: theta_dot after a step of the velocity command, PT1 / PT2 / PT2+tau_J";
  f.columns = {"t", "u", "theta_dot_pt1", "theta_dot_pt2", "theta_dot_pt2_jtf"};
  const double t_end = 0.1;
  sim::SimOptions o;
  o.samples = 501;
  const auto step = sim::bang_bang({}, sim::Level::upper, -1.0, 1.0, t_end);
  std::vector<sim::SimResult> runs;
  std::vector<int> theta_dot;
  for (auto kind : {model::MotorKind::pt1, model::MotorKind::pt2, model::MotorKind::pt2_jtf}) {
    const model::JointModel m(model::linear_case_preset(kind));
    runs.push_back(sim::simulate(m, m.initial_state(), step, o));
    theta_dot.push_back(m.theta_dot_index());
    if (!runs.back().ok) throw std::runtime_error("fig. 4: " + runs.back().message);
  }
  for (int j = 0; j < o.samples; ++j) {
    f.rows.push_back({runs[0].trajectory.t[static_cast<std::size_t>(j)], 1.0,
                      runs[0].trajectory.x(j, theta_dot[0]), runs[1].trajectory.x(j, theta_dot[1]),
                      runs[2].trajectory.x(j, theta_dot[2])});
  }
  return f;
}

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

ocp::Solution best_throw(const ocp::Problem& p) {
  sto::StoOptions o;
  o.switches = 1;
  o.first_level = sim::Level::lower;  // "throwing with striking out once", as the paper defines:
  o.scan.rest = false;                // from rest at t = 0, no waiting first
  return succeeded(sto::solve_switching_time(p, o), "QA throw");
}

/// The best constant-σ throw at σ = 9°, 100°/s, and the same joint with σ adjustable.
struct AdjustmentSetup {
  ocp::Solution constant;
  ocp::Problem adjustable;
};

AdjustmentSetup adjustment_setup() {
  AdjustmentSetup a;
  const ocp::Problem p = qa_throw(100.0, 9.0);
  a.constant = best_throw(p);
  a.adjustable = p;
  a.adjustable.final_time_range.reset();
  a.adjustable.final_time = a.constant.final_time;
  a.adjustable.joint.spring.adjustable = model::Range{kSigmaMinDeg * kDeg, kSigmaMaxDeg * kDeg};
  return a;
}

/// That throw with the law (47) from t_b, through a stiffness actuator with `time_constant`
/// (0: ideal) — the data of Fig. 10, 11 and A.1.
sto::AdjustmentResult adjustment_run(const AdjustmentSetup& a, double time_constant) {
  sto::AdjustmentResult r = sto::stiffness_adjustment(a.adjustable, a.constant.switch_times,
                                                      a.constant.first_level, time_constant, 601);
  if (!r.ok) throw std::runtime_error("stiffness adjustment: " + r.message);
  return r;
}

sto::AdjustmentResult adjustment_experiment() { return adjustment_run(adjustment_setup(), 0.0); }

}  // namespace

namespace {

/// The Fig. 7/8 grid, solved in parallel once: (Fig. 7: q̇ in deg/s, Fig. 8: speed gain).
std::pair<FigureData, FigureData> velocity_grid(double step_deg_s) {
  const std::vector<double> sigmas{3, 6, 9, 12, 15};
  std::vector<double> velocities;
  for (double v = 20.0; v <= 140.0 + 1e-9; v += step_deg_s) velocities.push_back(v);
  std::vector<sweep::Point> points;
  for (double v : velocities)
    for (double s : sigmas) {
      sweep::Point pt;
      pt.problem = qa_throw(v, s);
      // One back-swing, lower first, as the paper defines: bang-bang by definition, so not
      // `auto` (which would also try collocation where riding the limit does better).
      pt.problem.solver.method = ocp::SolverMethod::switching_time;
      pt.problem.solver.switches = 1;
      pt.problem.solver.first_level = sim::Level::lower;
      pt.problem.simulation.samples = 11;
      points.push_back(std::move(pt));
    }
  const std::vector<sweep::Row> rows = sweep::run(points);
  FigureData f7, f8;
  f7.file_name = "fig07.csv";
  f8.file_name = "fig08.csv";
  f7.caption = "Fig. 7: final link velocity over motor velocity, sigma = 3 ... 15 deg";
  f8.caption = "Fig. 8: speed gain over motor velocity, sigma = 3 ... 15 deg";
  f7.columns = f8.columns = {"motor_velocity_deg_s"};
  for (double s : sigmas) {
    f7.columns.push_back("q_dot_deg_s_sigma_" + std::to_string(static_cast<int>(s)));
    f8.columns.push_back("gain_sigma_" + std::to_string(static_cast<int>(s)));
  }
  for (std::size_t i = 0; i < velocities.size(); ++i) {
    std::vector<double> r7{velocities[i]}, r8{velocities[i]};
    for (std::size_t k = 0; k < sigmas.size(); ++k) {
      const sweep::Row& r = rows[i * sigmas.size() + k];
      const bool usable = ocp::answered(r.solution.status) && r.speed_gain >= 1.0;
      r7.push_back(usable ? r.solution.objective / kDeg : std::nan(""));
      r8.push_back(usable ? r.speed_gain : std::nan(""));
    }
    f7.rows.push_back(std::move(r7));
    f8.rows.push_back(std::move(r8));
  }
  return {f7, f8};
}

}  // namespace

FigureData figure_7(double step_deg_s) { return velocity_grid(step_deg_s).first; }
FigureData figure_8(double step_deg_s) { return velocity_grid(step_deg_s).second; }
std::pair<FigureData, FigureData> figures_7_and_8(double step_deg_s) {
  return velocity_grid(step_deg_s);
}

FigureData figure_9() {
  FigureData f;
  f.file_name = "fig09.csv";
  f.caption = "Fig. 9: QA throws, 60 deg/s at sigma 3 deg (a) and 100 deg/s at sigma 11 deg (b)";
  f.columns = {"t_a", "q_dot_a", "phi_a", "tau_j_a", "t_b", "q_dot_b", "phi_b", "tau_j_b"};
  const ocp::Problem pa = qa_throw(kFig9A.v_deg_s, kFig9A.sigma_deg),
                     pb = qa_throw(kFig9B.v_deg_s, kFig9B.sigma_deg);
  const ocp::Solution a = best_throw(pa), b = best_throw(pb);
  const model::JointModel ma = pa.model(), mb = pb.model();
  for (int j = 0; j < a.trajectory.size(); ++j) {
    const model::Vector xa = a.trajectory.x.row(j).transpose(),
                        ua = a.trajectory.u.row(j).transpose();
    const model::Vector xb = b.trajectory.x.row(j).transpose(),
                        ub = b.trajectory.u.row(j).transpose();
    f.rows.push_back({a.trajectory.t[static_cast<std::size_t>(j)], xa[ma.q_dot_index()],
                      ma.deflection(xa), ma.joint_torque(xa, ua, ma.mode_at(xa, ua)),
                      b.trajectory.t[static_cast<std::size_t>(j)], xb[mb.q_dot_index()],
                      mb.deflection(xb), mb.joint_torque(xb, ub, mb.mode_at(xb, ub))});
  }
  return f;
}

namespace {

FigureData figure_10_from(const sto::AdjustmentResult& r) {
  FigureData f;
  f.file_name = "fig10.csv";
  f.caption =
      "Fig. 10: link velocity with and without stiffness adjustment (sigma 9 deg, 100 deg/s)";
  f.columns = {"t_constant", "q_dot_constant", "t_adjusted", "q_dot_adjusted"};
  const int n = std::min(r.constant.size(), r.adjusted.size());
  for (int j = 0; j < n; ++j)
    f.rows.push_back({r.constant.t[static_cast<std::size_t>(j)], r.constant.x(j, 4),
                      r.adjusted.t[static_cast<std::size_t>(j)], r.adjusted.x(j, 4)});
  return f;
}

FigureData figure_11_from(const sto::AdjustmentResult& r) {
  const model::JointModel m(model::qa_joint_preset());
  model::JointParams adjustable = model::qa_joint_preset();
  adjustable.spring.adjustable = model::Range{kSigmaMinDeg * kDeg, kSigmaMaxDeg * kDeg};
  const model::JointModel ma(adjustable);
  FigureData f;
  f.file_name = "fig11.csv";
  f.caption = "Fig. 11: deflection, joint torque and sigma with and without adjustment";
  f.columns = {"t_constant",   "phi_constant",   "tau_j_constant", "t_adjusted",
               "phi_adjusted", "tau_j_adjusted", "sigma_adjusted"};
  const int n = std::min(r.constant.size(), r.adjusted.size());
  for (int j = 0; j < n; ++j) {
    const model::Vector xc = r.constant.x.row(j).transpose();
    const model::Vector uc = r.constant.u.row(j).transpose().head(1);
    const model::Vector xa = r.adjusted.x.row(j).transpose(), ua = r.adjusted.u.row(j).transpose();
    f.rows.push_back({r.constant.t[static_cast<std::size_t>(j)], m.deflection(xc),
                      m.joint_torque(xc, uc, m.mode_at(xc, uc)),
                      r.adjusted.t[static_cast<std::size_t>(j)], ma.deflection(xa),
                      ma.joint_torque(xa, ua, ma.mode_at(xa, ua)), ua[1]});
  }
  return f;
}

FigureData figure_a1_from(const sto::AdjustmentResult& r) {
  FigureData f;
  f.file_name = "figA1.csv";
  f.caption = "Fig. A.1: lambda* = lambda_q_dot/M - lambda_theta_dot/B during the adjustment";
  f.columns = {"t", "lambda_star", "dH_dsigma"};
  for (std::size_t k = 0; k < r.check_t.size(); ++k)
    f.rows.push_back({r.check_t[k], r.lambda_star[k], r.dh_dsigma[k]});
  return f;
}

}  // namespace

FigureData figure_10() { return figure_10_from(adjustment_experiment()); }
FigureData figure_11() { return figure_11_from(adjustment_experiment()); }
FigureData figure_a1() { return figure_a1_from(adjustment_experiment()); }

AdjustmentFigures adjustment_figures() {
  AdjustmentFigures a;
  const AdjustmentSetup setup = adjustment_setup();
  a.result = adjustment_run(setup, 0.0);
  for (double t : {0.005, 0.01, 0.02, 0.05})
    a.lagged.push_back({t, adjustment_run(setup, t).q_dot_adjusted});
  a.fig10 = figure_10_from(a.result);
  a.fig11 = figure_11_from(a.result);
  a.fig_a1 = figure_a1_from(a.result);
  return a;
}

std::vector<std::string> figure_names() {
  return {"3", "4", "5", "6", "7", "8", "9", "10", "11", "A1"};
}

FigureData figure(const std::string& name) {
  if (name == "3") return figure_3();
  if (name == "4") return figure_4();
  if (name == "5") return figure_5();
  if (name == "6") return figure_6();
  if (name == "7") return figure_7();
  if (name == "8") return figure_8();
  if (name == "9") return figure_9();
  if (name == "10") return figure_10();
  if (name == "11") return figure_11();
  if (name == "A1" || name == "a1") return figure_a1();
  throw std::invalid_argument("no figure " + name);
}

}  // namespace vsaopt::repro
