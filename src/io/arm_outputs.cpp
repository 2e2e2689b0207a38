#include "vsaopt/io/arm_outputs.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vsaopt/chain/rigid_body_dynamics.hpp"

namespace vsaopt::io {
namespace {

const char* unit_of(const ocp::ArmObjective& o) { return ocp::arm_objective_unit(o); }

std::string level_name(sim::Level l) { return l == sim::Level::upper ? "upper" : "lower"; }

}  // namespace

std::string arm_summary_json(const ocp::ArmProblem& p, const ocp::ArmSolution& s) {
  nlohmann::json j;
  j["problem"] = p.name;
  j["source"] = p.source;
  j["status"] = std::string(ocp::to_string(s.status));
  j["method"] = s.method;
  j["message"] = s.message;
  j["objective"] = s.objective;
  j["objective_kind"] =
      p.objective.kind == ocp::ArmObjectiveKind::tip_speed ? "tip_speed" : "joint_velocity";
  j["objective_unit"] = unit_of(p.objective);
  j["final_time"] = s.final_time;
  // A collocation answer's command is sampled (trajectory.csv's u columns); its switch times
  // are the mid-range crossings, a reading, not the command itself.
  j["command"] = s.method == "collocation" ? "sampled" : "bang_bang";
  nlohmann::json joints = nlohmann::json::array();
  for (std::size_t i = 0; i < p.arm.chain.bodies.size(); ++i) {
    nlohmann::json joint;
    joint["name"] = p.arm.chain.bodies[i].joint;
    if (i < s.command.switch_times.size()) {
      joint["switch_times"] = s.command.switch_times[i];
      joint["first_level"] = level_name(s.command.first[i]);
    }
    // Each excess: null for a joint without that bound.
    auto excess = [](const std::vector<double>& e, std::size_t k) {
      return std::isfinite(e[k]) ? nlohmann::json(e[k]) : nlohmann::json(nullptr);
    };
    if (i < s.max_abs_deflection.size()) {
      joint["max_abs_deflection"] = s.max_abs_deflection[i];
      joint["deflection_excess"] = excess(s.deflection_excess, i);
    }
    if (i < s.range_excess.size()) joint["range_excess"] = excess(s.range_excess, i);
    if (i < s.motor_velocity_excess.size())
      joint["motor_velocity_excess"] = excess(s.motor_velocity_excess, i);
    joints.push_back(joint);
  }
  j["joints"] = joints;
  if (p.objective.kind == ocp::ArmObjectiveKind::tip_speed) {
    const Eigen::Vector3d& x = s.tip_position;
    const Eigen::Vector3d& v = s.tip_velocity;
    j["tip"] = {{"position", {x.x(), x.y(), x.z()}}, {"velocity", {v.x(), v.y(), v.z()}}};
  }
  j["solve_time_s"] = s.solve_time_s;
  j["evaluations"] = s.evaluations;
  j["iterations"] = s.iterations;
  j["objective_simulated"] = std::isfinite(s.objective_simulated)
                                 ? nlohmann::json(s.objective_simulated)
                                 : nlohmann::json(nullptr);
  j["kkt_residual"] =
      std::isfinite(s.kkt_residual) ? nlohmann::json(s.kkt_residual) : nlohmann::json(nullptr);
  j["shooting_objective"] = std::isfinite(s.shooting_objective)
                                ? nlohmann::json(s.shooting_objective)
                                : nlohmann::json(nullptr);
  j["units"] = {{"objective", unit_of(p.objective)},
                {"kkt_residual", std::string(unit_of(p.objective)) + "/s"},
                {"shooting_objective", unit_of(p.objective)},
                {"objective_simulated", unit_of(p.objective)},
                {"final_time", "s"},
                {"switch_times", "s"},
                {"max_abs_deflection", "rad"},
                {"deflection_excess", "rad"},
                {"range_excess", "rad"},
                {"motor_velocity_excess", "rad/s"},
                {"tip.position", "m"},
                {"tip.velocity", "m/s"},
                {"solve_time_s", "s"}};
  return j.dump(2) + "\n";
}

TrajectoryTable arm_trajectory_table(const ocp::ArmProblem& p, const chain::ArmModel& arm,
                                     const ocp::ArmSolution& s) {
  const sim::Trajectory& tr = s.trajectory;
  const bool tip = p.objective.kind == ocp::ArmObjectiveKind::tip_speed;
  TrajectoryTable table;
  std::vector<std::string>& names = table.names;
  names.emplace_back("t");
  for (int i = 0; i < arm.dof(); ++i) {
    const std::string& name = p.arm.chain.bodies[static_cast<std::size_t>(i)].joint;
    names.push_back("u_" + name);
    if (arm.joint(i).input_dim() > 1) names.push_back("s_" + name);
  }
  for (const std::string& name : arm.layout().names()) names.push_back(name);
  for (const chain::Body& b : p.arm.chain.bodies) {
    names.push_back("phi_" + b.joint);
    names.push_back("tau_j_" + b.joint);
  }
  if (tip)
    for (const char* name : {"tip_x", "tip_y", "tip_z", "tip_vx", "tip_vy", "tip_vz"})
      names.emplace_back(name);
  for (const chain::Body& b : p.arm.chain.bodies)
    for (const char* axis : {"x", "y", "z"})
      names.push_back(std::string("origin_") + axis + "_" + b.joint);
  table.values.resize(tr.size(), static_cast<Eigen::Index>(names.size()));
  for (int r = 0; r < tr.size(); ++r) {
    const model::Vector x = tr.x.row(r).transpose();
    const model::Vector u = tr.u.row(r).transpose();
    Eigen::Index c = 0;
    auto put = [&](double v) { table.values(r, checked_column(table, c++)) = v; };
    put(tr.t[static_cast<std::size_t>(r)]);
    for (Eigen::Index k = 0; k < u.size(); ++k) put(u[k]);
    for (Eigen::Index k = 0; k < x.size(); ++k) put(x[k]);
    const model::Vector tau = arm.joint_torques(x, u, arm.mode_at(x, u));
    for (int i = 0; i < arm.dof(); ++i) {
      const model::JointModel& j = arm.joint(i);
      put(j.deflection(x.segment(arm.state_offset(i), j.state_dim())));
      put(tau[i]);
    }
    if (tip) {
      const chain::PointMotion pm = chain::tip_point_motion(
          p.arm.chain, arm.link_angles(x), arm.link_velocities(x), p.objective.point);
      for (int k = 0; k < 3; ++k) put(pm.position[k]);
      for (int k = 0; k < 3; ++k) put(pm.velocity[k]);
    }
    const auto origins = chain::joint_origins(p.arm.chain, arm.link_angles(x));
    for (Eigen::Index i = 0; i < origins.cols(); ++i)
      for (int k = 0; k < 3; ++k) put(origins(k, i));
  }
  return table;
}

std::string arm_trajectory_csv(const ocp::ArmProblem& p, const chain::ArmModel& arm,
                               const ocp::ArmSolution& s) {
  return table_csv(arm_trajectory_table(p, arm, s));
}

std::string arm_solution_report(const ocp::ArmProblem& p, const ocp::ArmSolution& s) {
  std::ostringstream out;
  char buf[160];
  auto row = [&](const char* label, const std::string& value) {
    std::snprintf(buf, sizeof buf, "  %-14s ", label);
    out << buf << value << '\n';
  };
  row("problem", (p.name.empty() ? std::string("arm") : p.name) + " (" + p.source + ")");
  row("method", s.method);
  row("status", std::string(ocp::to_string(s.status)));
  std::snprintf(buf, sizeof buf, "%.6g %s", s.objective, unit_of(p.objective));
  row(p.objective.kind == ocp::ArmObjectiveKind::tip_speed ? "tip speed" : "q_dot(t_f)", buf);
  for (std::size_t i = 0; i < s.max_abs_deflection.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s: max |phi| %.6g rad", p.arm.chain.bodies[i].joint.c_str(),
                  s.max_abs_deflection[i]);
    row(i == 0 ? "deflection" : "", buf);
  }
  // The joints' other bounds, where they have them: how far inside (or out) the motion stays.
  auto bound_rows = [&](const char* label, const std::vector<double>& excess, const char* bound,
                        const char* outside, const char* unit) {
    bool first = true;
    for (std::size_t i = 0; i < excess.size(); ++i) {
      if (!std::isfinite(excess[i])) continue;
      const char* joint = p.arm.chain.bodies[i].joint.c_str();
      if (excess[i] > 0.0)
        std::snprintf(buf, sizeof buf, "%s: %s its %s by %.3g %s", joint, outside, bound, excess[i],
                      unit);
      else
        std::snprintf(buf, sizeof buf, "%s: %.3g %s inside its %s", joint, -excess[i], unit, bound);
      row(first ? label : "", buf);
      first = false;
    }
  };
  bound_rows("range", s.range_excess, "range", "leaves", "rad");
  bound_rows("motor speed", s.motor_velocity_excess, "velocity limit", "exceeds", "rad/s");
  const bool sampled = s.method == "collocation";
  for (std::size_t i = 0; i < s.command.switch_times.size(); ++i) {
    std::string times;
    for (double t : s.command.switch_times[i]) {
      std::snprintf(buf, sizeof buf, "%s%.6g", times.empty() ? "" : ", ", t);
      times += buf;
    }
    row(i == 0 ? (sampled ? "crossings" : "switches") : "",
        p.arm.chain.bodies[i].joint + ": " + level_name(s.command.first[i]) + " first" +
            (times.empty() ? "" : "; " + times + " s"));
  }
  std::snprintf(buf, sizeof buf, "%.6g s", s.final_time);
  row("t_f", buf);
  if (s.evaluations > 0 || s.iterations > 0) {
    std::string work;
    if (s.iterations > 0) work = std::to_string(s.iterations) + " NLP iterations, ";
    std::snprintf(buf, sizeof buf, "%d simulations in %.3g s", s.evaluations, s.solve_time_s);
    row("work", work + buf);
  }
  if (std::isfinite(s.shooting_objective)) {
    std::snprintf(buf, sizeof buf, "%.6g %s (direct shooting, a lower bound)", s.shooting_objective,
                  unit_of(p.objective));
    row("cross-check", buf);
  }
  if (std::isfinite(s.kkt_residual)) {
    std::snprintf(buf, sizeof buf, "%.3g %s/s", s.kkt_residual, unit_of(p.objective));
    row("KKT residual", buf);
  }
  if (!s.message.empty()) row("message", s.message);
  return out.str();
}

}  // namespace vsaopt::io
