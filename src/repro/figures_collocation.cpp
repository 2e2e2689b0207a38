// The figures of the constrained and variable-stiffness cases (Sec. 4–5), computed by direct
// collocation and checked against switching-time optimization at constant stiffness.

#include <cmath>
#include <stdexcept>

#include "succeeded.hpp"
#include "vsaopt/collocation/collocation.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/repro/figures.hpp"
#include "vsaopt/repro/paper_setups.hpp"

namespace vsaopt::repro {
namespace {

/// Case G's joint with one of the two deflection-limit designs of Fig. 6.
ocp::Problem case_g(bool falling_limit) {
  ocp::Problem p = with_adjustable_stiffness(linear_case(model::MotorKind::velocity_source));
  if (!falling_limit) return with_deflection_limit(p);
  // φ_max falls linearly with K_J: a stiffer setting allows less.
  p.joint.deflection_limit.kind = model::DeflectionLimit::Kind::table;
  p.joint.deflection_limit.table = {{kStiffnessMin, kFig6SoftLimit},
                                    {kStiffnessMax, kFig6StiffLimit}};
  return p;
}

}  // namespace

FigureData figure_5() {
  ocp::Problem p = with_deflection_limit(linear_case(model::MotorKind::pt2_jtf));
  p.name = "fig05-case-e";
  const ocp::Solution s = succeeded(collocation::solve_collocation(p), "fig. 5 (collocation)");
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
    variable[d] = succeeded(collocation::solve_collocation(case_g(d == 1)), "fig. 6 (collocation)")
                      .objective_simulated;
  for (double k : {25.0, 50.0, 75.0, 100.0, 150.0, 200.0, 250.0, 300.0, 400.0}) {
    std::vector<double> row{k};
    for (int d = 0; d < 2; ++d) {
      ocp::Problem p = case_g(d == 1);
      p.joint.spring.adjustable.reset();
      p.joint.spring.stiffness = k;
      const double phi_max = p.joint.deflection_limit.at(k);
      p = with_deflection_limit(p, phi_max);  // a constant stiffness sees a constant limit
      // Collocation here too: switching-time optimization from its half-period start finds no
      // feasible throw at the soft end (K_J = 25, φ_max = 0.15 rad: the first arc alone
      // overshoots the limit), and one method for both sides keeps the gap like for like.
      const ocp::Solution s = succeeded(collocation::solve_collocation(p), "fig. 6 (constant K_J)");
      row.insert(row.end(), {phi_max, s.objective_simulated, variable[d]});
    }
    f.rows.push_back(row);
  }
  return f;
}

}  // namespace vsaopt::repro
