#include "vsaopt/io/problem_loader.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>

#include "problem_parts.hpp"
#include "vsaopt/io/arm_loader.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/model/time_scale.hpp"
#include "yaml_reader.hpp"

namespace vsaopt::io {
namespace {

using detail::MapReader;
using detail::Quantity;
using detail::Sign;
using model::DeflectionLimit;
using model::JointParams;
using model::MotorKind;
using model::SpringKind;

using detail::kInertia;
using detail::kLength;
using detail::kTime;
const Quantity kAngle{Dimension::angle, "rad", Sign::positive};
const Quantity kAnyAngle{Dimension::angle, "rad", Sign::any};
const Quantity kAngle0{Dimension::angle, "rad", Sign::non_negative};
const Quantity kTorque{Dimension::plain, "N m", Sign::any};

/// The keys of each spring model; a key of another model is reported as belonging there.
const std::vector<std::pair<SpringKind, std::vector<std::string>>> kSpringKeys = {
    {SpringKind::linear, {"stiffness"}},
    {SpringKind::qa_exponential, {"a", "c", "sigma"}},
    {SpringKind::table, {"deflection", "torque", "extrapolation"}},
    {SpringKind::maccepa,
     {"spring_constant", "lever", "pin_distance", "drum_radius", "pretension"}},
};

/// A list of at least two numbers, strictly increasing; `key` names `n` in messages.
std::vector<double> increasing_list_at(MapReader& m, const YAML::Node& n, const std::string& key,
                                       const Quantity& q, const std::string& what) {
  if (!n.IsSequence() || n.size() < 2)
    m.fail(n, key, "expected a list of at least two " + what + ", got " + detail::describe(n));
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    if (!n[i].IsScalar()) m.fail(n[i], k, "expected a number, got " + detail::describe(n[i]));
    const double v = m.number_at(n[i], k, q);
    if (!out.empty() && !(v > out.back()))
      m.fail(n[i], k, "expected " + what + " increasing strictly along the list");
    out.push_back(v);
  }
  return out;
}

std::vector<double> read_increasing_list(MapReader& m, const std::string& key, const Quantity& q,
                                         const std::string& what) {
  return increasing_list_at(m, m.get(key), key, q, what);
}

/// One torque curve over the deflections `phi` (the `torque` list, or one row of it).
model::MonotoneCubic read_curve(MapReader& s, const YAML::Node& n, const std::string& key,
                                const std::vector<double>& phi, bool extrapolate) {
  if (n.IsSequence() && n.size() != phi.size())
    s.fail(n, key,
           "expected one torque per deflection (" + std::to_string(phi.size()) + "), got " +
               std::to_string(n.size()));
  std::vector<double> tau = increasing_list_at(s, n, key, kTorque, "torques [N m]");
  if (!extrapolate && !(tau.front() <= 0.0 && tau.back() >= 0.0))
    s.fail(n, key,
           "expected torques from <= 0 to >= 0: the spring must rest (tau_J = 0) inside the table");
  return model::MonotoneCubic(phi, std::move(tau));
}

/// A measured spring: one curve, or (with `settings`) one curve per setting of the stiffness
/// variable, `setting` its preset.
void read_table_spring(MapReader& s, JointParams& joint) {
  std::vector<double> phi = read_increasing_list(s, "deflection", kAnyAngle, "deflections");
  if (!(phi.front() < 0.0 && phi.back() > 0.0))
    s.fail(s.node()["deflection"], "deflection",
           "expected deflections on both sides of 0 (the joint rests near phi = 0)");
  bool extrapolate = false;
  if (s.has("extrapolation"))
    extrapolate = s.word("extrapolation", {"error", "linear"}) == "linear";
  const YAML::Node tn = s.get("torque");
  if (!s.has("settings")) {
    s.forbid("setting", "belongs to an adjustable table (with settings)");
    joint.spring.table = std::make_shared<model::SpringTable>(
        read_curve(s, tn, "torque", phi, extrapolate), extrapolate);
    return;
  }
  const Quantity setting_q{Dimension::plain, "", Sign::any};
  std::vector<double> settings = read_increasing_list(s, "settings", setting_q, "settings");
  if (!tn.IsSequence() || tn.size() != settings.size())
    s.fail(tn, "torque",
           "expected one row of torques per setting (" + std::to_string(settings.size()) +
               "), got " +
               (tn.IsSequence() ? std::to_string(tn.size()) + " rows" : detail::describe(tn)));
  std::vector<model::MonotoneCubic> curves;
  for (std::size_t i = 0; i < tn.size(); ++i)
    curves.push_back(read_curve(s, tn[i], "torque[" + std::to_string(i) + "]", phi, extrapolate));
  joint.spring.setting = s.has("setting") ? s.number("setting", setting_q) : settings.front();
  if (joint.spring.setting < settings.front() || joint.spring.setting > settings.back())
    s.fail(s.has("setting") ? s.node()["setting"] : s.node()["settings"], "setting",
           "expected the preset within the settings");
  auto table =
      std::make_shared<model::SpringTable>(std::move(settings), std::move(curves), extrapolate);
  // The blend across settings can bend a curve backwards between two of them: refuse that.
  if (const model::SpringTable::Dip dip = table->least_stiffness(); !(dip.slope > 0.0)) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the curves blended between settings are not increasing in deflection (slope "
                  "%.3g N m/rad at phi = %.4g rad, s = %.4g): add settings in between",
                  dip.slope, dip.phi, dip.s);
    s.fail(tn, "torque", buf);
  }
  joint.spring.table = std::move(table);
}

void read_maccepa_spring(MapReader& s, JointParams& joint, bool from_preset) {
  model::MaccepaParams& m = joint.spring.maccepa;
  auto read = [&](const char* key, const Quantity& q, double& target) {
    if (s.has(key) || !from_preset || !(target > 0.0)) target = s.number(key, q);
  };
  read("spring_constant", {Dimension::plain, "N/m", Sign::positive}, m.spring_constant);
  read("lever", kLength, m.lever);
  read("pin_distance", kLength, m.pin_distance);
  read("drum_radius", kLength, m.drum_radius);
  if (!(m.pin_distance > m.lever))
    s.fail(s.node()["pin_distance"], "pin_distance",
           "expected pin_distance C > lever B (the spring must stay between pin and lever)");
  // A preset of another spring model has no pretension of its own to keep.
  if (s.has("pretension") || !from_preset || s.has("model"))
    joint.spring.pretension = s.number("pretension", kAngle0);
}

void read_motor(MapReader m, JointParams& joint, bool from_preset) {
  m.expect_keys({"model", "inertia", "kp", "kd", "torque_limit", "velocity_limit"});
  if (m.has("model") || !from_preset) {
    const std::string kind = m.word("model", {"velocity_source", "pt1", "pt2", "pt2_jtf"});
    joint.motor.kind = kind == "velocity_source" ? MotorKind::velocity_source
                       : kind == "pt1"           ? MotorKind::pt1
                       : kind == "pt2"           ? MotorKind::pt2
                                                 : MotorKind::pt2_jtf;
  }
  const MotorKind kind = joint.motor.kind;
  if (m.has("velocity_limit"))
    joint.motor.velocity_limit =
        m.number("velocity_limit", {Dimension::angular_velocity, "rad/s", Sign::positive});
  if (kind == MotorKind::velocity_source) {
    for (const char* key : {"inertia", "kp", "kd", "torque_limit"})
      m.forbid(key,
               "not used by motor model velocity_source (the motor is an ideal velocity source)");
    m.finish();
    return;
  }
  if (kind == MotorKind::pt1)
    m.forbid("kd", "not used by motor model pt1 (tau_m = kp (u - theta_dot))");
  // A key given in the file wins; a preset fills in the rest; otherwise the key is required.
  auto read = [&](const char* key, const Quantity& q, double& target) {
    if (m.has(key) || !from_preset || !(target > 0.0)) target = m.number(key, q);
  };
  read("inertia", kInertia, joint.motor.inertia);
  read("kp", {Dimension::plain, kind == MotorKind::pt1 ? "N m s/rad" : "N m/rad", Sign::positive},
       joint.motor.kp);
  if (kind != MotorKind::pt1)
    read("kd", {Dimension::plain, "N m s/rad", Sign::positive}, joint.motor.kd);
  if (m.has("torque_limit"))
    joint.motor.torque_limit = m.number("torque_limit", {Dimension::plain, "N m", Sign::positive});
  m.finish();
}

void read_adjustable(MapReader a, JointParams& joint) {
  a.expect_keys({"min", "max"});
  const SpringKind kind = joint.spring.kind;
  const Quantity q = kind == SpringKind::linear
                         ? Quantity{Dimension::plain, "N m/rad", Sign::positive}
                     : kind == SpringKind::maccepa ? kAngle0
                     : kind == SpringKind::table   ? Quantity{Dimension::plain, "", Sign::any}
                                                   : kAnyAngle;
  model::Range r{a.number("min", q), a.number("max", q)};
  if (kind == SpringKind::table && (r.min < joint.spring.table->settings().front() ||
                                    r.max > joint.spring.table->settings().back()))
    a.fail(a.get(r.min < joint.spring.table->settings().front() ? "min" : "max"),
           r.min < joint.spring.table->settings().front() ? "min" : "max",
           "expected a range within the table's settings");
  if (!(r.min < r.max)) a.fail(a.get("max"), "max", "expected max > min");
  joint.spring.adjustable = r;
  a.finish();
}

void read_friction(MapReader f, JointParams& joint) {
  f.expect_keys({"viscous", "coulomb"});
  joint.spring.friction.viscous =
      f.optional_number("viscous", {Dimension::plain, "N m s/rad", Sign::non_negative}).value_or(0);
  joint.spring.friction.coulomb =
      f.optional_number("coulomb", {Dimension::plain, "N m", Sign::non_negative}).value_or(0);
  f.finish();
}

void read_spring(MapReader s, JointParams& joint, bool from_preset) {
  std::vector<std::string> known{"model", "adjustable", "friction", "settings", "setting"};
  for (const auto& [kind, keys] : kSpringKeys) known.insert(known.end(), keys.begin(), keys.end());
  s.expect_keys(known);
  if (s.has("model") || !from_preset) {
    const std::string kind = s.word("model", {"linear", "qa_exponential", "table", "maccepa"});
    joint.spring.kind = kind == "linear"           ? SpringKind::linear
                        : kind == "qa_exponential" ? SpringKind::qa_exponential
                        : kind == "table"          ? SpringKind::table
                                                   : SpringKind::maccepa;
  }
  auto& sp = joint.spring;
  for (const auto& [kind, keys] : kSpringKeys)
    if (kind != sp.kind)
      for (const std::string& key : keys)
        s.forbid(key, "belongs to spring model " + std::string(model::to_string(kind)) + ", not " +
                          std::string(model::to_string(sp.kind)));
  if (sp.kind != SpringKind::table)
    for (const char* key : {"settings", "setting"}) s.forbid(key, "belongs to spring model table");
  if (sp.kind == SpringKind::linear) {
    if (s.has("stiffness") || !from_preset || !(sp.stiffness > 0))
      sp.stiffness = s.number("stiffness", {Dimension::plain, "N m/rad", Sign::positive});
  } else if (sp.kind == SpringKind::table) {
    read_table_spring(s, joint);
    if (!sp.table->adjustable())
      s.forbid("adjustable",
               "a single measured curve has no stiffness variable to adjust: give "
               "settings and one torque row per setting");
  } else if (sp.kind == SpringKind::maccepa) {
    read_maccepa_spring(s, joint, from_preset);
  } else {
    if (s.has("a") || !from_preset || !(sp.a > 0))
      sp.a = s.number("a", {Dimension::plain, "N m", Sign::positive});
    if (s.has("c") || !from_preset || !(sp.c > 0))
      sp.c = s.number("c", {Dimension::plain, "1/rad", Sign::positive});
    if (s.has("sigma") || !from_preset) sp.sigma = s.number("sigma", kAnyAngle);
  }
  if (s.has("adjustable")) read_adjustable(s.map("adjustable"), joint);
  if (s.has("friction")) read_friction(s.map("friction"), joint);
  if (sp.adjustable && (sp.preset() < sp.adjustable->min || sp.preset() > sp.adjustable->max)) {
    const char* key = sp.kind == SpringKind::linear    ? "stiffness"
                      : sp.kind == SpringKind::maccepa ? "pretension"
                      : sp.kind == SpringKind::table   ? "setting"
                                                       : "sigma";
    s.fail(s.has(key) ? s.get(key) : s.node(), key,
           "the preset must lie within adjustable [min, max]");
  }
  s.finish();
}

void read_deflection_limit(MapReader& joint_map, JointParams& joint) {
  const std::string key = "deflection_limit";
  const YAML::Node n = joint_map.get(key);
  DeflectionLimit& lim = joint.deflection_limit;
  if (n.IsScalar() && n.Scalar() == "none") {
    lim = DeflectionLimit{};
    return;
  }
  if (n.IsScalar() && n.Scalar() == "sigma") {
    if (joint.spring.kind != SpringKind::qa_exponential)
      joint_map.fail(n, key, "'sigma' (eq. 44) needs spring model qa_exponential");
    lim = DeflectionLimit{DeflectionLimit::Kind::equals_sigma, 0.0, {}};
    return;
  }
  if (n.IsScalar()) {
    lim = DeflectionLimit{DeflectionLimit::Kind::constant, joint_map.number_at(n, key, kAngle), {}};
    return;
  }
  MapReader t(joint_map.file(), n, joint_map.key_path(key));
  t.expect_keys({"table"});
  const YAML::Node rows = t.get("table");
  const std::string tkey = "table";
  if (!rows.IsSequence() || rows.size() < 2)
    t.fail(rows, tkey, "expected a list of at least two [stiffness, phi_max] pairs");
  const bool linear = joint.spring.kind == SpringKind::linear;
  const Quantity s_q = linear ? Quantity{Dimension::plain, "N m/rad", Sign::positive} : kAnyAngle;
  lim = DeflectionLimit{DeflectionLimit::Kind::table, 0.0, {}};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const YAML::Node row = rows[i];
    const std::string rkey = tkey + "[" + std::to_string(i) + "]";
    if (!row.IsSequence() || row.size() != 2)
      t.fail(row, rkey, "expected a pair [stiffness, phi_max], got " + detail::describe(row));
    const double s = t.number_at(row[0], rkey + "[0]", s_q);
    const double phi = t.number_at(row[1], rkey + "[1]", kAngle);
    if (!lim.table.empty() && !(s > lim.table.back().first))
      t.fail(row, rkey, "stiffness values must increase from row to row");
    lim.table.emplace_back(s, phi);
  }
  t.finish();
}

void read_link(MapReader l, JointParams& joint) {
  l.expect_keys({"gravity_torque", "damping", "range"});
  joint.link.gravity_torque =
      l.optional_number("gravity_torque", {Dimension::plain, "N m", Sign::non_negative})
          .value_or(0);
  joint.link.damping =
      l.optional_number("damping", {Dimension::plain, "N m s/rad", Sign::non_negative}).value_or(0);
  if (l.has("range")) {
    const YAML::Node n = l.get("range");
    if (!n.IsSequence() || n.size() != 2)
      l.fail(n, "range", "expected [min, max] of the link angle q, got " + detail::describe(n));
    const model::Range r{l.number_at(n[0], "range[0]", kAnyAngle),
                         l.number_at(n[1], "range[1]", kAnyAngle)};
    if (!(r.min < r.max)) l.fail(n, "range", "expected min < max");
    joint.link.range = r;
  }
  l.finish();
}

/// A joint's keys. In an arm (`in_arm`) the chain is the link: no link_inertia, no
/// link.gravity_torque (robot.gravity acts on the chain), and link_inertia 1 as
/// chain::ArmModel's actuations have.
JointParams read_joint(MapReader j, bool in_arm = false) {
  std::vector<std::string> keys = {"preset", "motor", "spring", "deflection_limit", "link"};
  if (!in_arm) keys.push_back("link_inertia");
  j.expect_keys(keys);
  JointParams joint;
  bool from_preset = false;
  if (j.has("preset")) {
    std::vector<std::string> names;
    for (auto n : model::preset_names()) names.emplace_back(n);
    joint = *model::preset_by_name(j.word("preset", names));
    from_preset = true;
  }
  if (in_arm)
    joint.link_inertia = 1.0;
  else if (j.has("link_inertia") || !from_preset)
    joint.link_inertia = j.number("link_inertia", kInertia);
  if (j.has("motor") || !from_preset) read_motor(j.map("motor"), joint, from_preset);
  if (j.has("spring") || !from_preset) read_spring(j.map("spring"), joint, from_preset);
  if (joint.deflection_limit.kind == DeflectionLimit::Kind::equals_sigma &&
      joint.spring.kind != SpringKind::qa_exponential && !j.has("deflection_limit"))
    joint.deflection_limit = DeflectionLimit{};  // a preset's φ ≤ σ means nothing for K_J
  if (j.has("deflection_limit")) read_deflection_limit(j, joint);
  if (j.has("link")) {
    if (in_arm)
      j.map("link").forbid("gravity_torque",
                           "in an arm gravity acts on the chain: give robot.gravity instead");
    read_link(j.map("link"), joint);
  }
  j.finish();
  return joint;
}

model::Range read_motor_velocity(MapReader& c, const std::string& key = "motor_velocity") {
  const YAML::Node n = c.get(key);
  const Quantity q{Dimension::angular_velocity, "rad/s", Sign::any};
  if (n.IsSequence()) {
    if (n.size() != 2) c.fail(n, key, "expected a bound v or a pair [min, max] [rad/s]");
    model::Range r{c.number_at(n[0], key + "[0]", q), c.number_at(n[1], key + "[1]", q)};
    if (!(r.min < r.max)) c.fail(n, key, "expected min < max");
    return r;
  }
  const double v = c.number_at(n, key, {Dimension::angular_velocity, "rad/s", Sign::positive});
  return {-v, v};
}

void read_simulation(MapReader s, sim::SimOptions& o, bool joint_is_linear) {
  s.expect_keys({"rel_tol", "abs_tol", "samples", "method", "multistep", "max_steps"});
  const Quantity tol{Dimension::plain, "", Sign::positive};
  if (s.has("rel_tol")) o.rel_tol = s.number("rel_tol", tol);
  if (s.has("abs_tol")) o.abs_tol = s.number("abs_tol", tol);
  if (s.has("samples")) o.samples = static_cast<int>(s.integer("samples", 2, 10'000'000));
  if (s.has("method")) {
    const std::string m = s.word("method", {"auto", "exact", "adaptive", "runge_kutta"});
    o.method = m == "exact"         ? sim::Method::exact
               : m == "adaptive"    ? sim::Method::adaptive
               : m == "runge_kutta" ? sim::Method::runge_kutta
                                    : sim::Method::automatic;
    if (o.method == sim::Method::exact && !joint_is_linear)
      s.fail(s.get("method"), "method",
             "'exact' needs a linear joint (linear spring, no torque limit, no Coulomb "
             "friction, constant stiffness)");
  }
  if (s.has("multistep"))
    o.multistep = s.word("multistep", {"adams", "bdf"}) == "bdf" ? sim::Multistep::bdf
                                                                 : sim::Multistep::adams;
  if (s.has("max_steps")) o.max_steps = s.integer("max_steps", 10, 1'000'000'000);
  s.finish();
}

void read_solver(MapReader s, ocp::SolverSettings& settings) {
  s.expect_keys({"method", "switches", "first_level", "intervals", "refinements", "nlp", "verbose",
                 "max_time"});
  if (s.has("method")) {
    std::vector<std::string> names;
    for (auto m :
         {ocp::SolverMethod::automatic, ocp::SolverMethod::pmp, ocp::SolverMethod::switching_time,
          ocp::SolverMethod::nelder_mead, ocp::SolverMethod::collocation})
      names.emplace_back(ocp::to_string(m));
    settings.method = *ocp::solver_method_from_string(s.word("method", names));
  }
  if (s.has("switches")) {
    const YAML::Node n = s.node()["switches"];
    if (n.IsScalar() && n.Scalar() == "auto") {
      s.get("switches");
      settings.switches.reset();
    } else {
      settings.switches = static_cast<int>(s.integer("switches", 0, 1000));
    }
  }
  if (s.has("first_level")) {
    const std::string level = s.word("first_level", {"auto", "lower", "upper"});
    settings.first_level.reset();
    if (level != "auto")
      settings.first_level = level == "lower" ? sim::Level::lower : sim::Level::upper;
  }
  if (s.has("intervals")) settings.intervals = static_cast<int>(s.integer("intervals", 2, 20000));
  if (s.has("refinements"))
    settings.refinements = static_cast<int>(s.integer("refinements", 0, 10));
  if (s.has("nlp")) {
    const std::string nlp = s.word("nlp", {"auto", "internal", "ipopt"});
    settings.nlp = nlp == "auto"       ? ocp::NlpSolver::automatic
                   : nlp == "internal" ? ocp::NlpSolver::internal
                                       : ocp::NlpSolver::ipopt;
  }
  if (s.has("verbose")) settings.verbose = s.word("verbose", {"true", "false"}) == "true";
  if (s.has("max_time")) {
    settings.max_time = s.number("max_time", kTime);
    if (settings.max_time > ocp::SolverSettings::kLongestMaxTime)
      s.fail(s.node()["max_time"], "max_time",
             "expected a budget of at most 1e6 s (a finite wall-clock limit), got " +
                 detail::describe(s.node()["max_time"]));
  }
  s.finish();
}

/// `objective: link_velocity` (eq. 4), `{link_velocity_at: {position: angle}}` (hitting) or
/// `{throw_distance: {radius, height, gravity}}` (throwing).
void read_objective(MapReader& top, ocp::Objective& objective) {
  const YAML::Node n = top.node()["objective"];
  if (n.IsScalar()) {
    top.word("objective", {"link_velocity"});
    return;
  }
  top.get("objective");
  if (!n.IsMap() || n.size() != 1)
    top.fail(n, "objective",
             "expected link_velocity, {link_velocity_at: {position: ...}} or {throw_distance: "
             "{radius: ..., height: ...}}, got " +
                 detail::describe(n));
  MapReader o(top.file(), n, top.key_path("objective"));
  o.expect_keys({"link_velocity_at", "throw_distance"});
  if (o.has("link_velocity_at")) {
    MapReader h = o.map("link_velocity_at");
    h.expect_keys({"position"});
    objective.kind = ocp::ObjectiveKind::link_velocity_at;
    objective.position = h.number("position", kAnyAngle);
    h.finish();
  } else {
    MapReader t = o.map("throw_distance");
    t.expect_keys({"radius", "height", "gravity"});
    objective.kind = ocp::ObjectiveKind::throw_distance;
    objective.ball.radius = t.number("radius", kLength);
    objective.ball.height = t.number("height", kLength);
    if (t.has("gravity"))
      objective.ball.gravity = t.number("gravity", {Dimension::plain, "m/s^2", Sign::positive});
    if (!(objective.ball.height > objective.ball.radius))
      t.fail(t.node()["height"], "height",
             "expected height > radius (the ball must start above the floor at every angle)");
    t.finish();
  }
  o.finish();
}

/// `initial_state: rest` (q = 0) or `{q: angle}`: at rest in static equilibrium there.
void read_initial_state(MapReader& top, JointParams& joint) {
  const YAML::Node n = top.get("initial_state");
  if (n.IsScalar() && n.Scalar() == "rest") {
    const auto& r = joint.link.range;
    if (r && !(r->min < 0.0 && r->max > 0.0))
      top.fail(n, "initial_state", "rest starts at q = 0, outside joint.link.range");
    return;
  }
  if (!n.IsMap())
    top.fail(n, "initial_state",
             "expected rest or {q: angle} (at rest in static equilibrium at q), got " +
                 detail::describe(n));
  MapReader s(top.file(), n, top.key_path("initial_state"));
  s.expect_keys({"q"});
  joint.initial_position = s.number("q", kAnyAngle);
  try {
    model::JointModel check(joint);
  } catch (const std::invalid_argument& e) {
    s.fail(s.get("q"), "q", std::string("the joint cannot rest at this angle: ") + e.what());
  }
  s.finish();
}

/// Refuses horizons of more natural periods than model::kMaxNaturalPeriods, with the numbers.
void check_time_scale(MapReader& h, const ocp::Problem& p) {
  const double periods = model::natural_periods(p.joint, p.final_time);
  if (!(periods > model::kMaxNaturalPeriods)) return;
  const double omega = model::stiffest_natural_frequency(p.joint);
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "t_f %s %.3g s is about %.2g natural periods of this joint (omega = %.3g rad/s at "
                "its stiffest setting); an optimal command switches about twice per period, "
                "beyond what the solvers resolve: expected at most %.0e periods (t_f <= %.3g s)",
                p.final_time_range ? "up to" : "=", p.final_time, periods, omega,
                model::kMaxNaturalPeriods,
                model::kMaxNaturalPeriods * 2.0 * std::numbers::pi / omega);
  h.fail(h.node()["final_time"], "final_time", buf);
}

/// Checks yaml-cpp cannot be trusted with: NUL bytes (binary files), and flow-collection nesting
/// deep enough to overflow its recursive parser's stack ("[[[[…"). Quotes and comments are
/// skipped so brackets inside strings do not count.
void check_raw_text(const std::string& text, const std::string& source) {
  if (text.find('\0') != std::string::npos)
    throw InputError(source, 0, "", "contains NUL bytes: not a YAML text file");
  int depth = 0, line = 1;
  char quote = 0;
  bool comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '\n') {
      ++line;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (ch == quote) quote = 0;
      continue;
    }
    if (ch == '\'' || ch == '"') {
      quote = ch;
    } else if (ch == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t')) {
      comment = true;
    } else if (ch == '[' || ch == '{') {
      if (++depth > kMaxNestingDepth)
        throw InputError(source, line, "",
                         "nesting deeper than " + std::to_string(kMaxNestingDepth) +
                             " levels; a problem file needs 4");
    } else if (ch == ']' || ch == '}') {
      depth = std::max(0, depth - 1);
    }
  }
}

}  // namespace

namespace detail {

YAML::Node parse_yaml(const std::string& text, const std::string& source,
                      const std::string& expected_keys) {
  check_raw_text(text, source);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "",
                     "not valid YAML: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull())
    throw InputError(source, 0, "", "empty file; expected the keys " + expected_keys);
  return root;
}

JointParams read_arm_joint(MapReader j) { return read_joint(std::move(j), true); }

model::Range read_command_bounds(MapReader& c, const std::string& key) {
  return read_motor_velocity(c, key);
}

void read_simulation_options(MapReader s, sim::SimOptions& o, bool linear) {
  read_simulation(std::move(s), o, linear);
}

}  // namespace detail

bool describes_arm(const std::string& text) {
  try {
    const YAML::Node root = YAML::Load(text);
    return root.IsMap() && root["robot"].IsDefined();
  } catch (const YAML::Exception&) {
    return false;  // parse_problem says what is wrong with it
  }
}

ocp::Problem parse_problem(const std::string& text, const std::string& source) {
  const YAML::Node root = detail::parse_yaml(text, source, "joint, control, horizon");
  MapReader top(source, root, "");
  if (top.has("robot")) {
    // Bad input first (exit 2, as for `check`), then what cannot be done with a good arm.
    const std::string folder =
        source == kStdinSource ? "." : std::filesystem::path(source).parent_path().string();
    (void)parse_arm_problem(text, source, folder.empty() ? "." : folder);
    throw UnsupportedProblem(
        source +
        ": a multi-joint arm (robot:): `vsaopt check`, `vsaopt simulate` and `vsaopt solve` "
        "take it; sweep and window take single joints only so far");
  }
  top.expect_keys({"name", "joint", "control", "horizon", "objective", "solver", "simulation",
                   "initial_state"});
  ocp::Problem p;
  p.source = source;
  if (top.has("name")) p.name = top.text("name");
  p.joint = read_joint(top.map("joint"));
  if (top.has("initial_state")) {
    read_initial_state(top, p.joint);
  } else if (const auto& r = p.joint.link.range; r && !(r->min < 0.0 && r->max > 0.0)) {
    MapReader link(source, root["joint"]["link"], "joint.link");
    link.fail(root["joint"]["link"]["range"], "range",
              "the motion starts at rest at q = 0 (initial_state: rest), outside this range");
  }
  {
    MapReader c = top.map("control");
    c.expect_keys({"motor_velocity"});
    p.motor_velocity = read_motor_velocity(c);
    if (const auto& lim = p.joint.motor.velocity_limit;
        lim && p.joint.motor.kind == MotorKind::velocity_source) {
      // θ̇ = u: the limit narrows the command's bounds.
      p.motor_velocity.min = std::max(p.motor_velocity.min, -*lim);
      p.motor_velocity.max = std::min(p.motor_velocity.max, *lim);
      if (!(p.motor_velocity.min < p.motor_velocity.max))
        c.fail(c.node()["motor_velocity"], "motor_velocity",
               "no command within joint.motor.velocity_limit (the velocity source's theta_dot "
               "is its command)");
    }
    c.finish();
  }
  {
    MapReader h = top.map("horizon");
    h.expect_keys({"final_time"});
    const YAML::Node tf = h.has("final_time") ? h.node()["final_time"] : YAML::Node();
    if (tf.IsSequence()) {
      h.get("final_time");
      if (tf.size() != 2) h.fail(tf, "final_time", "expected t_f or a range [t_min, t_max] [s]");
      const model::Range r{h.number_at(tf[0], "final_time[0]", kTime),
                           h.number_at(tf[1], "final_time[1]", kTime)};
      if (!(r.min < r.max)) h.fail(tf, "final_time", "expected t_min < t_max");
      p.final_time_range = r;
      p.final_time = r.max;
    } else {
      p.final_time = h.number("final_time", kTime);
    }
    check_time_scale(h, p);
    h.finish();
  }
  if (top.has("objective")) read_objective(top, p.objective);
  if (top.has("solver")) read_solver(top.map("solver"), p.solver);
  if (p.objective.kind == ocp::ObjectiveKind::link_velocity_at) {
    const double start = p.joint.initial_position, target = p.objective.position;
    const auto& range = p.joint.link.range;
    const YAML::Node at = root["objective"]["link_velocity_at"]["position"];
    MapReader h(source, root["objective"]["link_velocity_at"], "objective.link_velocity_at");
    if (std::abs(target - start) < 1e-9)
      h.fail(at, "position", "the link starts there: expected a position away from q(0)");
    if (range && !(target >= range->min && target <= range->max))
      h.fail(at, "position", "expected a position inside joint.link.range");
  }
  bool joint_is_linear = false;
  try {
    joint_is_linear = p.model().is_linear();
  } catch (const std::invalid_argument& e) {
    throw InputError(source, 0, "joint", e.what());  // the readers above should have caught it
  }
  if (top.has("simulation")) read_simulation(top.map("simulation"), p.simulation, joint_is_linear);
  top.finish();
  return p;
}

std::string read_problem_text(const std::string& path) {
  const bool from_stdin = path == "-";
  std::ifstream file;
  if (!from_stdin) {
    file.open(path, std::ios::binary);
    if (!file) throw InputError(path, 0, "", "cannot open the file for reading");
  }
  std::istream& in = from_stdin ? std::cin : file;
  const std::string source = from_stdin ? std::string(kStdinSource) : path;
  std::string text;
  char buffer[4096];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxProblemFileBytes)
      throw InputError(source, 0, "",
                       "file is larger than " + std::to_string(kMaxProblemFileBytes) +
                           " bytes; a problem file is a few hundred bytes");
  }
  return text;
}

std::string source_name(const std::string& path) {
  return path == "-" ? std::string(kStdinSource) : path;
}

ocp::Problem load_problem(const std::string& path) {
  return parse_problem(read_problem_text(path), source_name(path));
}

}  // namespace vsaopt::io
