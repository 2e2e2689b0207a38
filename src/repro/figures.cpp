#include "vsaopt/repro/figures.hpp"

#include <cstdio>
#include <stdexcept>

#include "vsaopt/model/presets.hpp"
#include "vsaopt/pmp/linear_pmp.hpp"
#include "vsaopt/sim/simulate.hpp"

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
  ocp::Problem p;
  p.name = "fig03-case-a";
  p.source = "preset case_a";
  p.joint = model::linear_case_preset(model::MotorKind::velocity_source);
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = 1.2;
  p.simulation.samples = 601;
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
    runs.push_back(sim::simulate(m, model::Vector::Zero(m.state_dim()), step, o));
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

std::vector<int> figure_numbers() { return {3, 4}; }

FigureData figure(int number) {
  switch (number) {
    case 3:
      return figure_3();
    case 4:
      return figure_4();
    default:
      throw std::invalid_argument("no figure " + std::to_string(number));
  }
}

}  // namespace vsaopt::repro
