#include "vsaopt/io/outputs.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "vsaopt/chain/rigid_body_dynamics.hpp"
#include "vsaopt/model/spring.hpp"
#include "vsaopt/model/time_scale.hpp"

namespace vsaopt::io {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string problem_name(const ocp::Problem& p) {
  if (!p.name.empty()) return p.name;
  return std::filesystem::path(p.source).stem().string();
}

std::string_view level_name(sim::Level l) { return l == sim::Level::upper ? "upper" : "lower"; }

/// Whether φ_max changes during a motion: the stiffness is an input and the limit depends on it
/// (φ ≤ σ, or a table over the stiffness). Then the preset's φ_max says nothing of the answer.
bool limit_moves(const ocp::Problem& p) {
  const auto kind = p.joint.deflection_limit.kind;
  return p.joint.spring.adjustable && (kind == model::DeflectionLimit::Kind::equals_sigma ||
                                       kind == model::DeflectionLimit::Kind::table);
}

/// φ_max at the preset stiffness, for reports; NaN without a limit.
double preset_deflection_limit(const ocp::Problem& p) {
  const double lim = p.model().params().deflection_limit.at(p.joint.spring.preset());
  return std::isfinite(lim) ? lim : std::nan("");
}

/// NaN as JSON null (nlohmann writes null for non-finite numbers anyway; this says so).
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

nlohmann::json optimality_json(const ocp::Optimality& o) {
  return {{"verdict", std::string(ocp::to_string(o.verdict))},
          {"checked_share", o.checked_share},
          {"sign_gain", o.sign_gain},
          {"worst_disagreement", o.worst_disagreement},
          {"switch_residual", number_or_null(o.switch_residual)},
          {"kkt_residual", number_or_null(o.kkt_residual)},
          {"starts", o.starts},
          {"winning_start", o.winning_start},
          {"runner_up", number_or_null(o.runner_up)},
          {"runner_up_gap", number_or_null(o.runner_up_gap)},
          {"collocation_value", number_or_null(o.collocation_value)},
          {"collocation_excess", number_or_null(o.collocation_excess)},
          {"note", o.note},
          {"units",
           {{"sign_gain", "rad/s"},
            {"switch_residual", "rad/s^2"},
            {"kkt_residual", "rad/s^2"},
            {"runner_up", "rad/s"},
            {"runner_up_gap", "rad/s"},
            {"collocation_value", "rad/s"},
            {"collocation_excess", "rad"}}}};
}

}  // namespace

std::string summary_json(const ocp::Problem& problem, const ocp::Solution& s) {
  nlohmann::json j;
  j["problem"] = problem_name(problem);
  j["source"] = problem.source;
  j["status"] = std::string(ocp::to_string(s.status));
  j["method"] = s.method;
  j["message"] = s.message;
  const ocp::ObjectiveKind kind = problem.objective.kind;
  j["objective"] = s.objective;
  j["objective_kind"] = std::string(ocp::to_string(kind));
  j["objective_unit"] = std::string(ocp::objective_unit(kind));
  if (kind != ocp::ObjectiveKind::throw_distance) {
    j["objective_deg_s"] = s.objective * kDeg;
    j["speed_gain"] = s.speed_gain(problem);
  }
  if (s.release)
    j["release"] = {{"angle", s.release->angle},
                    {"speed", s.release->speed},
                    {"distance", s.release->distance}};
  if (kind == ocp::ObjectiveKind::throw_distance) {
    const ocp::ThrowGeometry& b = problem.objective.ball;
    j["ball"] = {{"radius", b.radius}, {"height", b.height}, {"gravity", b.gravity}};
  }
  if (kind == ocp::ObjectiveKind::link_velocity_at) {
    j["target_position"] = problem.objective.position;
    j["hit_time"] = number_or_null(s.hit_time);
  }
  j["final_time"] = s.final_time;
  j["switch_times"] = s.switch_times;
  j["first_level"] = std::string(level_name(s.first_level));
  j["motor_velocity"] = {problem.motor_velocity.min, problem.motor_velocity.max};
  j["max_abs_deflection"] = s.max_abs_deflection;
  j["deflection_limit"] = limit_moves(problem) ? std::nan("") : preset_deflection_limit(problem);
  j["deflection_limit_moves"] = limit_moves(problem);
  j["deflection_excess"] = std::isfinite(s.deflection_excess) ? s.deflection_excess : std::nan("");
  if (problem.joint.link.range) {
    j["range"] = {problem.joint.link.range->min, problem.joint.link.range->max};
    j["range_excess"] = number_or_null(s.range_excess);
  }
  if (problem.joint.motor.velocity_limit) {
    j["motor_velocity_limit"] = *problem.joint.motor.velocity_limit;
    j["motor_velocity_excess"] = number_or_null(s.motor_velocity_excess);
  }
  j["solve_time_s"] = s.solve_time_s;
  j["iterations"] = s.iterations;
  if (!std::isnan(s.objective_adjoint)) j["objective_adjoint"] = s.objective_adjoint;
  if (!std::isnan(s.objective_simulated)) j["objective_simulated"] = s.objective_simulated;
  j["rest_until"] = s.rest_until;
  j["optimality"] = optimality_json(s.optimality);
  j["units"] = {{"objective", std::string(ocp::objective_unit(kind))},
                {"release", "angle rad, speed m/s, distance m"},
                {"ball", "radius m, height m, gravity m/s^2"},
                {"target_position", "rad"},
                {"hit_time", "s"},
                {"final_time", "s"},
                {"switch_times", "s"},
                {"motor_velocity", "rad/s"},
                {"max_abs_deflection", "rad"},
                {"deflection_limit", "rad"},
                {"deflection_excess", "rad"},
                {"range", "rad"},
                {"range_excess", "rad"},
                {"motor_velocity_limit", "rad/s"},
                {"motor_velocity_excess", "rad/s"},
                {"solve_time_s", "s"},
                {"objective_adjoint", std::string(ocp::objective_unit(kind))},
                {"objective_simulated", std::string(ocp::objective_unit(kind))},
                {"rest_until", "s"}};
  return j.dump(2) + "\n";
}

Eigen::Index checked_column(const TrajectoryTable& table, Eigen::Index c) {
  if (c >= table.values.cols())
    throw std::logic_error("trajectory table: more values than its " +
                           std::to_string(table.names.size()) + " column names");
  return c;
}

TrajectoryTable trajectory_table(const model::JointModel& model, const ocp::Solution& sol) {
  const sim::Trajectory& tr = sol.trajectory;
  const auto states = static_cast<Eigen::Index>(model.layout().names().size());
  const bool costates = sol.costates.rows() == tr.size() && sol.costates.cols() == states;
  const bool switching = sol.switching_function.size() == tr.size() && tr.size() > 0;
  TrajectoryTable table;
  table.names = {"t", "u"};
  for (const std::string& name : model.layout().names()) table.names.push_back(name);
  for (const char* name : {"phi", "tau_j", "stiffness", "k_j", "energy"})
    table.names.emplace_back(name);
  if (costates)
    for (const std::string& name : model.layout().names()) table.names.push_back("lambda_" + name);
  if (switching) table.names.emplace_back("switching_function");
  table.values.resize(tr.size(), static_cast<Eigen::Index>(table.names.size()));
  for (int j = 0; j < tr.size(); ++j) {
    const model::Vector x = tr.x.row(j).transpose();
    const model::Vector u = tr.u.row(j).transpose();
    Eigen::Index c = 0;
    auto put = [&](double v) { table.values(j, checked_column(table, c++)) = v; };
    put(tr.t[static_cast<std::size_t>(j)]);
    put(u[0]);
    for (int i = 0; i < x.size(); ++i) put(x[i]);
    const double s = model.stiffness_variable(u);
    const double phi = model.deflection(x);
    put(phi);
    put(model.joint_torque(x, u, model.mode_at(x, u)));
    put(s);
    put(model::spring_torque(model.params().spring, phi, s).d_phi);
    put(model.energy(x, s).total());
    if (costates)
      for (Eigen::Index i = 0; i < sol.costates.cols(); ++i) put(sol.costates(j, i));
    if (switching) put(sol.switching_function[j]);
  }
  return table;
}

std::string trajectory_csv(const model::JointModel& model, const ocp::Solution& sol) {
  return table_csv(trajectory_table(model, sol));
}

std::string table_csv(const TrajectoryTable& table) {
  std::ostringstream out;
  for (std::size_t c = 0; c < table.names.size(); ++c) out << (c ? "," : "") << table.names[c];
  out << '\n';
  char buf[32];
  for (Eigen::Index j = 0; j < table.values.rows(); ++j) {
    for (Eigen::Index c = 0; c < table.values.cols(); ++c) {
      std::snprintf(buf, sizeof buf, c ? ",%.17g" : "%.17g", table.values(j, c));
      out << buf;
    }
    out << '\n';
  }
  return out.str();
}

std::string solution_report(const ocp::Problem& p, const ocp::Solution& s) {
  std::ostringstream out;
  auto row = [&](const char* label, const std::string& value) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "  %-14s ", label);
    out << buf << value << '\n';
  };
  row("problem", problem_name(p) + " (" + p.source + ")");
  row("method", s.method);
  row("status",
      std::string(ocp::to_string(s.status)) + (s.message.empty() ? "" : " — " + s.message));
  switch (p.objective.kind) {
    case ocp::ObjectiveKind::link_velocity:
      row("q_dot(t_f)", fmt("%.6g rad/s", s.objective) + fmt("  (%.6g deg/s)", s.objective * kDeg));
      row("speed gain", fmt("%.4g", s.speed_gain(p)) + "  (q_dot(t_f) / max|u|)");
      break;
    case ocp::ObjectiveKind::link_velocity_at:
      row("q_dot at hit", fmt("%.6g rad/s", s.objective) +
                              fmt("  (%.6g deg/s)", s.objective * kDeg) +
                              fmt(" toward q = %.6g rad", p.objective.position));
      row("hit at", fmt("%.6g s", s.hit_time));
      row("speed gain", fmt("%.4g", s.speed_gain(p)) + "  (speed at the hit / max|u|)");
      break;
    case ocp::ObjectiveKind::throw_distance:
      row("distance", fmt("%.6g m", s.objective));
      if (s.release)
        row("release", fmt("q = %.6g rad", s.release->angle) +
                           fmt(" (%.4g deg), ", s.release->angle * kDeg) +
                           fmt("ball speed %.6g m/s", s.release->speed));
      break;
  }
  row("t_f", fmt("%.6g s", s.final_time));
  if (s.rest_until > 0.0)
    row("rest until", fmt("%.6g s", s.rest_until) + "  (u = 0 before the first arc)");
  std::string switches;
  for (double t : s.switch_times) switches += (switches.empty() ? "" : ", ") + fmt("%.6g", t);
  row("switch times", switches.empty() ? "none" : switches + " s");
  const double first_u =
      s.first_level == sim::Level::upper ? p.motor_velocity.max : p.motor_velocity.min;
  row("first level", std::string(level_name(s.first_level)) + fmt("  (u = %.6g rad/s)", first_u));
  std::string phi =
      fmt("%.6g rad", s.max_abs_deflection) + fmt("  (%.4g deg)", s.max_abs_deflection * kDeg);
  const double lim = preset_deflection_limit(p);
  if (limit_moves(p)) {
    phi += ";  limit phi_max(s(t)) moves with the stiffness: max(|phi| - phi_max) " +
           fmt("%.3g rad", s.deflection_excess);
  } else if (std::isfinite(lim)) {
    phi += fmt(";  limit %.6g rad", lim);
  }
  row("max |phi|", phi);
  if (const auto& r = p.joint.link.range)
    row("joint range",
        fmt("q in [%.6g, ", r->min) + fmt("%.6g] rad", r->max) +
            (std::isfinite(s.range_excess) ? fmt(";  max excess %.3g rad", s.range_excess)
                                           : std::string()));
  if (const auto& v = p.joint.motor.velocity_limit; v && std::isfinite(s.motor_velocity_excess))
    row("motor velocity", fmt("|theta_dot| <= %.6g rad/s", *v) +
                              fmt(";  max excess %.3g rad/s", s.motor_velocity_excess));
  const ocp::Optimality& o = s.optimality;
  if (o.verdict != ocp::Verdict::not_checked) {
    std::string line = std::string(ocp::to_string(o.verdict));
    if (o.verdict == ocp::Verdict::local_only) {
      line += " — " + o.note;
    } else {
      line += fmt(" — PMP checked on %.0f %% of t_f", 100.0 * o.checked_share) +
              fmt(", first-order gain %.2g ", o.sign_gain) +
              std::string(ocp::objective_unit(p.objective.kind));
    }
    if (o.starts > 1) {
      line += fmt("; %.0f starts", o.starts) + ", best from " + o.winning_start;
      if (std::isfinite(o.runner_up_gap))
        line += fmt(", runner-up %.3g rad/s below", o.runner_up_gap);
    }
    row("optimality", line);
  }
  row("solve time", fmt("%.3g ms", s.solve_time_s * 1e3));
  if (s.iterations > 0) row("iterations", std::to_string(s.iterations));
  return out.str();
}

namespace {

using Row = std::function<void(const char*, const std::string&)>;

/// The rows of a joint's motor and spring (with its adjustable range and friction).
void motor_and_spring_rows(const model::JointParams& j, const Row& row) {
  row("motor", std::string(model::to_string(j.motor.kind)));
  if (j.motor.kind != model::MotorKind::velocity_source) {
    row("  inertia B", fmt("%.6g kg m^2", j.motor.inertia));
    row("  K_P", fmt("%.6g ", j.motor.kp) +
                     (j.motor.kind == model::MotorKind::pt1 ? "N m s/rad" : "N m/rad"));
    if (j.motor.kind != model::MotorKind::pt1) row("  K_D", fmt("%.6g N m s/rad", j.motor.kd));
    row("  torque limit", j.motor.torque_limit ? fmt("%.6g N m", *j.motor.torque_limit) : "none");
  }
  const model::SpringParams& s = j.spring;
  row("spring", std::string(model::to_string(s.kind)));
  switch (s.kind) {
    case model::SpringKind::linear:
      row("  K_J", fmt("%.6g N m/rad", s.stiffness));
      break;
    case model::SpringKind::qa_exponential:
      row("  a", fmt("%.6g N m", s.a));
      row("  c", fmt("%.6g 1/rad", s.c));
      row("  sigma", fmt("%.6g rad", s.sigma) + fmt("  (%.4g deg)", s.sigma * kDeg));
      break;
    case model::SpringKind::table: {
      const model::SpringTable& c = *s.table;
      row("  table", std::to_string(c.points()) + fmt(" points, phi in [%.6g, ", c.first()) +
                         fmt("%.6g] rad, monotone cubic", c.last()));
      if (c.adjustable())
        row("  settings", std::to_string(c.settings().size()) +
                              fmt(" curves, s in [%.6g, ", c.settings().front()) +
                              fmt("%.6g], blended by cubic Hermite; preset ", c.settings().back()) +
                              fmt("%.6g", s.setting));
      row("  beyond the table",
          c.extrapolate() ? "end tangents (linear)" : "an error: a deflection limit");
      break;
    }
    case model::SpringKind::maccepa: {
      const model::MaccepaParams& mc = s.maccepa;
      row("  kappa, B, C, r", fmt("%.6g N/m, ", mc.spring_constant) + fmt("%.6g m, ", mc.lever) +
                                  fmt("%.6g m, ", mc.pin_distance) + fmt("%.6g m", mc.drum_radius));
      row("  pretension p",
          fmt("%.6g rad", s.pretension) + fmt("  (%.4g deg)", s.pretension * kDeg));
      break;
    }
  }
  if (s.adjustable) {
    const bool lin = s.kind == model::SpringKind::linear;
    const char* name = s.kind == model::SpringKind::maccepa ? "p"
                       : s.kind == model::SpringKind::table ? "s"
                                                            : "sigma";
    row("  adjustable", lin ? fmt("K_J in [%.6g, ", s.adjustable->min) +
                                  fmt("%.6g] N m/rad (second input)", s.adjustable->max)
                            : std::string(name) + fmt(" in [%.4g, ", s.adjustable->min * kDeg) +
                                  fmt("%.4g] deg (second input)", s.adjustable->max * kDeg));
  }
  if (s.friction.active())
    row("  friction", fmt("viscous %.6g N m s/rad, ", s.friction.viscous) +
                          fmt("Coulomb %.6g N m", s.friction.coulomb));
}

/// The rows of a joint's bounds: its range, its motor's velocity limit, its deflection limit.
void limit_rows(const model::JointParams& j, const Row& row) {
  if (j.link.range)
    row("joint range", fmt("q in [%.6g, ", j.link.range->min) +
                           fmt("%.6g] rad", j.link.range->max) +
                           fmt("  ([%.4g, ", j.link.range->min * kDeg) +
                           fmt("%.4g] deg)", j.link.range->max * kDeg));
  if (j.motor.velocity_limit)
    row("motor velocity limit",
        fmt("|theta_dot| <= %.6g rad/s", *j.motor.velocity_limit) +
            (j.motor.kind == model::MotorKind::velocity_source ? " (narrows the command bounds)"
                                                               : " (a path constraint)"));
  // (The model's: a measured spring's table range joins it there.)
  const model::DeflectionLimit d = model::JointModel(j).params().deflection_limit;
  switch (d.kind) {
    case model::DeflectionLimit::Kind::none:
      row("deflection limit", "none");
      break;
    case model::DeflectionLimit::Kind::constant:
      row("deflection limit",
          fmt("|phi| <= %.6g rad", d.value) + fmt("  (%.4g deg)", d.value * kDeg));
      break;
    case model::DeflectionLimit::Kind::equals_sigma:
      row("deflection limit", "|phi| <= sigma (eq. 44)");
      break;
    case model::DeflectionLimit::Kind::table:
      row("deflection limit", "table of " + std::to_string(d.table.size()) +
                                  " (stiffness, phi_max) rows, interpolated");
      break;
  }
  if (std::isfinite(d.cap))
    row("  spring table's range",
        fmt("|phi| <= %.6g rad", d.cap) + fmt("  (%.4g deg)", d.cap * kDeg));
}

}  // namespace

std::string problem_report(const ocp::Problem& p) {
  const model::JointParams& j = p.joint;
  std::ostringstream out;
  auto row = [&](const char* label, const std::string& value) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "  %-18s ", label);
    out << buf << value << '\n';
  };
  out << problem_name(p) << " (" << p.source << ")\n";
  row("link inertia M", fmt("%.6g kg m^2", j.link_inertia));
  motor_and_spring_rows(j, row);
  const model::SpringParams& s = j.spring;
  const model::JointModel m(j);
  row("  omega (phi = 0)",
      fmt("%.6g rad/s", m.natural_frequency(s.preset())) +
          fmt("  (period %.6g s)", 2 * std::numbers::pi / m.natural_frequency(s.preset())));
  if (j.link.active())
    row("link load", fmt("gravity m g l = %.6g N m, ", j.link.gravity_torque) +
                         fmt("damping %.6g N m s/rad", j.link.damping));
  if (j.initial_position != 0.0)
    row("initial state", fmt("at rest in equilibrium at q = %.6g rad", j.initial_position) +
                             fmt("  (%.4g deg)", j.initial_position * kDeg));
  limit_rows(j, row);
  row("motor velocity", fmt("u in [%.6g, ", p.motor_velocity.min) +
                            fmt("%.6g] rad/s", p.motor_velocity.max) +
                            fmt("  ([%.4g, ", p.motor_velocity.min * kDeg) +
                            fmt("%.4g] deg/s)", p.motor_velocity.max * kDeg));
  const std::string horizon = p.final_time_range ? fmt("free in [%.6g, ", p.final_time_range->min) +
                                                       fmt("%.6g] s", p.final_time_range->max)
                                                 : fmt("%.6g s", p.final_time);
  row("final time t_f", horizon + fmt("  (%.3g natural periods at the stiffest setting)",
                                      model::natural_periods(p.joint, p.final_time)));
  switch (p.objective.kind) {
    case ocp::ObjectiveKind::link_velocity:
      row("objective", "maximize q_dot(t_f) (eq. 4)");
      break;
    case ocp::ObjectiveKind::link_velocity_at:
      row("objective",
          fmt("maximize the link speed where q first reaches %.6g rad", p.objective.position) +
              fmt("  (%.4g deg)", p.objective.position * kDeg));
      break;
    case ocp::ObjectiveKind::throw_distance:
      row("objective", fmt("maximize the throw: ball at r = %.6g m, ", p.objective.ball.radius) +
                           fmt("axis %.6g m above the floor, ", p.objective.ball.height) +
                           fmt("g = %.6g m/s^2", p.objective.ball.gravity));
      break;
  }
  row("solver", std::string(ocp::to_string(p.solver.method)) + ", switches " +
                    (p.solver.switches ? std::to_string(*p.solver.switches) : "auto") +
                    fmt(", budget %.6g s", p.solver.max_time));
  row("model", m.is_linear() ? "linear (exact propagation)" : "nonlinear (adaptive, CVODES)");
  return out.str();
}

namespace {

std::string vector_text(const Eigen::Vector3d& v, const char* unit) {
  const std::string u = unit;
  return fmt("(%.6g, ", v.x()) + fmt("%.6g, ", v.y()) + fmt("%.6g)", v.z()) +
         (u.empty() ? "" : " " + u);
}

/// ω_k² = eig(M⁻¹ (K + ∂g/∂q)) of the arm linearized at its start with the motors held (K the
/// springs' stiffnesses at rest) [rad/s], ascending; NaN where a mode is unstable.
std::vector<double> natural_frequencies(const chain::ArmModel& arm) {
  const int n = arm.dof();
  const model::Vector q0 = arm.link_angles(arm.initial_state());
  const chain::InverseDynamicsDerivatives id = chain::inverse_dynamics_derivatives(
      arm.params().chain, q0, model::Vector::Zero(n), model::Vector::Zero(n));
  model::Matrix k = id.d_q;  // ∂g/∂q at rest
  for (int i = 0; i < n; ++i) {
    const model::JointParams& j = arm.params().joints[static_cast<std::size_t>(i)];
    const double phi = arm.joint(i).deflection(
        arm.initial_state().segment(arm.state_offset(i), arm.joint(i).state_dim()));
    k(i, i) += model::spring_torque(j.spring, phi, j.spring.preset()).d_phi;
  }
  const Eigen::GeneralizedSelfAdjointEigenSolver<model::Matrix> eig(
      0.5 * (k + k.transpose()), chain::mass_matrix(arm.params().chain, q0));
  std::vector<double> omega;
  for (int i = 0; i < n; ++i) {
    const double w2 = eig.eigenvalues()[i];
    omega.push_back(w2 >= 0.0 ? std::sqrt(w2) : std::nan(""));
  }
  return omega;
}

}  // namespace

std::string arm_problem_report(const ocp::ArmProblem& p) {
  std::ostringstream out;
  std::string indent;  // a joint's rows sit below its name
  auto row = [&](const char* label, const std::string& value) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "  %-20s ", (indent + label).c_str());
    out << buf << value << '\n';
  };
  const chain::RigidChain& c = p.arm.chain;
  out << (p.name.empty() ? std::string("arm") : p.name) << " (" << p.source << ")\n";
  row("chain",
      std::to_string(c.dof()) + " elastic joints, gravity " + vector_text(c.gravity, "m/s^2"));
  const chain::ArmModel arm = p.model();
  for (int i = 0; i < c.dof(); ++i) {
    const chain::Body& b = c.bodies[static_cast<std::size_t>(i)];
    const model::JointParams& j = p.arm.joints[static_cast<std::size_t>(i)];
    out << "  joint " << b.joint << " (carries link " << b.link << ")\n";
    indent = "  ";
    row("axis", vector_text(b.axis, "") + " at " + vector_text(b.joint_origin.translation(), "m") +
                    " in the previous frame");
    row("link mass", fmt("%.6g kg, ", b.mass) + "centre of mass " + vector_text(b.com, "m"));
    row("link inertia", fmt("diag (%.6g, ", b.inertia(0, 0)) + fmt("%.6g, ", b.inertia(1, 1)) +
                            fmt("%.6g) kg m^2 about the centre of mass", b.inertia(2, 2)));
    motor_and_spring_rows(j, row);
    if (j.link.damping > 0.0) row("link damping", fmt("%.6g N m s/rad", j.link.damping));
    if (j.initial_position != 0.0)
      row("initial angle", fmt("q = %.6g rad, at rest", j.initial_position));
    limit_rows(j, row);
    const model::Range& u = p.motor_velocity[static_cast<std::size_t>(i)];
    row("motor velocity", fmt("u in [%.6g, ", u.min) + fmt("%.6g] rad/s", u.max));
    indent.clear();
  }
  std::string omega;
  for (double w : natural_frequencies(arm))
    omega += (omega.empty() ? "" : ", ") + (std::isfinite(w) ? fmt("%.6g", w) : "unstable");
  row("omega at rest", omega + " rad/s (linearized, motors held)");
  row("final time t_f", fmt("%.6g s", p.final_time));
  switch (p.objective.kind) {
    case ocp::ArmObjectiveKind::tip_speed:
      row("objective", "maximize the speed of the point " + vector_text(p.objective.point, "m") +
                           " of " + c.tip_link +
                           (p.objective.direction
                                ? " along " + vector_text(*p.objective.direction, "") + " at t_f"
                                : std::string(" at t_f (its norm)")));
      break;
    case ocp::ArmObjectiveKind::joint_velocity:
      row("objective", "maximize q_dot of " +
                           c.bodies[static_cast<std::size_t>(p.objective.joint)].joint + " at t_f");
      break;
  }
  row("model", "nonlinear (adaptive integration); simulate and solve of arms: not yet");
  return out.str();
}

}  // namespace vsaopt::io
