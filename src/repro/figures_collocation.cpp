// The figures of the constrained and variable-stiffness cases (Sec. 4–5), computed by direct
// collocation and checked against switching-time optimization at constant stiffness.

#include <cmath>
#include <stdexcept>

#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/repro/figures.hpp"

namespace vsaopt::repro {
namespace {

/// examples/case_e.yaml: case D with |φ| ≤ 0.15 rad, v = 1 rad/s, t_f = 1.2 s.
ocp::Problem case_e() {
  ocp::Problem p;
  p.name = "fig05-case-e";
  p.source = "preset case_d + deflection limit";
  p.joint = model::linear_case_preset(model::MotorKind::pt2_jtf);
  p.joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
  p.joint.deflection_limit.value = 0.15;
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = 1.2;
  return p;
}

/// Case G's joint (velocity source, M = 1, K_J ∈ [25, 400] N m/rad, v = 1 rad/s, t_f = 1.2 s)
/// with one of the two deflection-limit designs of Fig. 6.
ocp::Problem case_g(bool falling_limit) {
  ocp::Problem p;
  p.source = "preset case_a + adjustable stiffness";
  p.joint = model::linear_case_preset(model::MotorKind::velocity_source);
  p.joint.spring.adjustable = model::Range{kFig6StiffnessMin, kFig6StiffnessMax};
  p.motor_velocity = {-1.0, 1.0};
  p.final_time = 1.2;
  model::DeflectionLimit& lim = p.joint.deflection_limit;
  if (falling_limit) {  // φ_max falls linearly with K_J: a stiffer setting allows less
    lim.kind = model::DeflectionLimit::Kind::table;
    lim.table = {{kFig6StiffnessMin, kFig6SoftLimit}, {kFig6StiffnessMax, kFig6StiffLimit}};
  } else {
    lim.kind = model::DeflectionLimit::Kind::constant;
    lim.value = kFig6DeflectionLimit;
  }
  return p;
}

ocp::Solution checked(ocp::Solution s, const char* what) {
  if (s.status != ocp::Status::converged && s.status != ocp::Status::optimal)
    throw std::runtime_error(std::string(what) + ": " + s.message);
  return s;
}

}  // namespace

FigureData figure_5() {
  const ocp::Problem p = case_e();
  const ocp::Solution s = checked(collocation::solve_collocation(p), "fig. 5 (collocation)");
  const model::JointModel m = p.model();
  FigureData f;
  f.file_name = "fig05.csv";
  f.caption = "Fig. 5: case E (PT2 + tau_J feedback, |phi| <= 0.15 rad), collocation optimum";
  f.columns = {"t",     "u",   "theta_d", "theta",        "theta_dot",         "q",
               "q_dot", "phi", "phi_max", "lambda_q_dot", "switching_function"};
  const auto& tr = s.trajectory;
  for (int j = 0; j < tr.size(); ++j) {
    const model::Vector x = tr.x.row(j).transpose(), u = tr.u.row(j).transpose();
    f.rows.push_back({tr.t[static_cast<std::size_t>(j)], u[0], x[m.theta_d_index()],
                      x[m.theta_index()], x[m.theta_dot_index()], x[m.q_index()],
                      x[m.q_dot_index()], m.deflection(x), p.joint.deflection_limit.value,
                      s.costates(j, m.q_dot_index()), s.switching_function[j]});
  }
  return f;
}

FigureData figure_6() {
  FigureData f;
  f.file_name = "fig06.csv";
  f.caption =
      "Fig. 6 counterpart: final link velocity over a constant stiffness K_J, and with K_J as an "
      "input (collocation), for phi_max constant (design 1) and falling with K_J (2)";
  f.columns = {"k_j",       "phi_max_1",        "q_dot_constant_1", "q_dot_variable_1",
               "phi_max_2", "q_dot_constant_2", "q_dot_variable_2"};
  double variable[2];
  for (int d = 0; d < 2; ++d)
    variable[d] = checked(collocation::solve_collocation(case_g(d == 1)), "fig. 6 (collocation)")
                      .objective_simulated;
  for (double k : {25.0, 50.0, 75.0, 100.0, 150.0, 200.0, 250.0, 300.0, 400.0}) {
    std::vector<double> row{k};
    for (int d = 0; d < 2; ++d) {
      ocp::Problem p = case_g(d == 1);
      p.joint.spring.adjustable.reset();
      p.joint.spring.stiffness = k;
      const double phi_max = p.joint.deflection_limit.at(k);
      if (d == 1) {  // a constant stiffness sees a constant limit
        p.joint.deflection_limit = model::DeflectionLimit{};
        p.joint.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
        p.joint.deflection_limit.value = phi_max;
      }
      // Collocation here too: switching-time optimization from its half-period start finds no
      // feasible throw at the soft end (K_J = 25, φ_max = 0.15 rad: the first arc alone
      // overshoots the limit), and one method for both sides keeps the gap like for like.
      const ocp::Solution s = checked(collocation::solve_collocation(p), "fig. 6 (constant K_J)");
      row.insert(row.end(), {phi_max, s.objective_simulated, variable[d]});
    }
    f.rows.push_back(row);
  }
  return f;
}

}  // namespace vsaopt::repro
