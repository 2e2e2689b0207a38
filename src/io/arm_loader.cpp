#include "vsaopt/io/arm_loader.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "problem_parts.hpp"
#include "vsaopt/chain/urdf_chain.hpp"
#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/problem_loader.hpp"

namespace vsaopt::io {
namespace {

using detail::MapReader;
using detail::Quantity;
using detail::Sign;

using detail::kInertia;
using detail::kLength;
using detail::kTime;
const Quantity kOffset{Dimension::plain, "m", Sign::any};
const Quantity kMass{Dimension::plain, "kg", Sign::positive};
const Quantity kAcceleration{Dimension::plain, "m/s^2", Sign::any};

/// Fails unless exactly one of keys `a` and `b` is present (`expected` names the forms).
void exactly_one_of(const MapReader& m, const std::string& a, const std::string& b,
                    const std::string& expected) {
  if (!m.has(a) && !m.has(b)) m.fail_missing(a, expected);
  if (m.has(a) && m.has(b)) m.fail(m.node()[b], b, "expected " + a + " or " + b + ", not both");
}

/// A list of three numbers under `key` (a point, a direction, gravity).
Eigen::Vector3d read_vector3(MapReader& m, const std::string& key, const Quantity& q) {
  const YAML::Node n = m.get(key);
  if (!n.IsSequence() || n.size() != 3)
    m.fail(n, key, "expected three numbers [x, y, z] [" + q.unit + "], got " + detail::describe(n));
  return {m.number_at(n[0], key + "[0]", q), m.number_at(n[1], key + "[1]", q),
          m.number_at(n[2], key + "[2]", q)};
}

chain::RigidChain read_planar_chain(MapReader& robot, const Eigen::Vector3d& gravity) {
  const YAML::Node list = robot.get("planar_chain");
  if (!list.IsSequence() || list.size() == 0)
    robot.fail(list, "planar_chain",
               "expected a list of links {name, length, mass, com, inertia}, got " +
                   detail::describe(list));
  std::vector<chain::PlanarLink> links;
  for (std::size_t i = 0; i < list.size(); ++i) {
    MapReader l(robot.file(), list[i],
                robot.key_path("planar_chain") + "[" + std::to_string(i) + "]");
    l.expect_keys({"name", "length", "mass", "com", "inertia"});
    chain::PlanarLink link;
    link.name = l.text("name");
    for (const chain::PlanarLink& before : links)
      if (before.name == link.name)
        l.fail(l.node()["name"], "name", "a second link named '" + link.name + "'");
    link.length = l.number("length", kLength);
    link.mass = l.number("mass", kMass);
    link.com = l.number("com", kOffset);
    link.inertia = l.number("inertia", kInertia);
    l.finish();
    links.push_back(link);
  }
  return chain::planar_chain(links, gravity);
}

chain::RigidChain read_urdf_chain(MapReader& robot, const std::string& folder,
                                  const Eigen::Vector3d& gravity) {
  const YAML::Node at = robot.node()["urdf"];
  const std::string name = robot.text("urdf");
  const std::filesystem::path path = std::filesystem::path(name).is_absolute()
                                         ? std::filesystem::path(name)
                                         : std::filesystem::path(folder) / name;
  std::ifstream file(path, std::ios::binary);
  if (!file) robot.fail(at, "urdf", "cannot read the URDF file " + path.string());
  std::stringstream text;
  text << file.rdbuf();
  const std::string base = robot.text("base_link"), tip = robot.text("tip_link");
  try {
    return chain::chain_from_urdf(text.str(), base, tip, gravity);
  } catch (const chain::UrdfError& e) {
    robot.fail(at, "urdf", path.string() + ": " + e.what());
  }
}

/// robot.joints: each joint of the chain by name, nothing else.
std::vector<chain::ArmJoint> read_joints(MapReader& robot, const chain::RigidChain& c,
                                         bool use_urdf_limits) {
  MapReader joints = robot.map("joints");
  joints.expect_keys(c.joint_names());
  std::vector<chain::ArmJoint> out;
  for (const chain::Body& b : c.bodies) {
    if (!joints.has(b.joint))
      joints.fail_missing(
          b.joint, "the actuation of the chain's joint '" + b.joint + "' (motor, spring, ...)");
    MapReader j = joints.map(b.joint);
    const bool has_range = j.has("link") && j.node()["link"]["range"].IsDefined();
    chain::ArmJoint joint = detail::read_arm_joint(j);
    if (use_urdf_limits && b.limits && !has_range) joint.link.range = b.limits;
    out.push_back(joint);
  }
  joints.finish();
  return out;
}

std::vector<model::Range> read_control(MapReader c, const chain::RigidChain& chain) {
  c.expect_keys({"motor_velocity"});
  std::vector<model::Range> bounds;
  const YAML::Node n = c.node()["motor_velocity"];
  if (n.IsMap()) {
    MapReader per = c.map("motor_velocity");
    per.expect_keys(chain.joint_names());
    for (const chain::Body& b : chain.bodies) {
      if (!per.has(b.joint))
        per.fail_missing(b.joint, "the bound on joint '" + b.joint + "''s command [rad/s]");
      bounds.push_back(detail::read_command_bounds(per, b.joint));
    }
    per.finish();
  } else {
    bounds.assign(static_cast<std::size_t>(chain.dof()),
                  detail::read_command_bounds(c, "motor_velocity"));
  }
  c.finish();
  return bounds;
}

ocp::ArmObjective read_objective(MapReader& top, const chain::RigidChain& chain) {
  ocp::ArmObjective o;
  if (!top.has("objective")) return o;  // the speed of the tip link's origin
  MapReader m = top.map("objective");
  m.expect_keys({"tip_speed", "joint_velocity"});
  exactly_one_of(m, "tip_speed", "joint_velocity",
                 "one of tip_speed: {point, direction} or joint_velocity: NAME");
  if (m.has("joint_velocity")) {
    const std::vector<std::string> names = chain.joint_names();
    const std::string name = m.word("joint_velocity", names);
    o.kind = ocp::ArmObjectiveKind::joint_velocity;
    o.joint = static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
  } else {
    MapReader t = m.map("tip_speed");
    t.expect_keys({"point", "direction"});
    if (t.has("point")) o.point = read_vector3(t, "point", kOffset);
    if (t.has("direction")) {
      const Eigen::Vector3d d = read_vector3(t, "direction", {Dimension::plain, "", Sign::any});
      if (!(d.norm() > 0.0))
        t.fail(t.node()["direction"], "direction", "expected a non-zero direction");
      o.direction = d.normalized();
    }
    t.finish();
  }
  m.finish();
  return o;
}

/// solver: {method: auto | switching_time | collocation, switches: N | {NAME: N, …} | auto,
/// shooting_intervals, max_time}.
ocp::ArmSolver read_arm_solver(MapReader s, const chain::RigidChain& chain) {
  s.expect_keys({"method", "switches", "shooting_intervals", "max_time"});
  ocp::ArmSolver out;
  if (s.has("method"))
    out.method = *ocp::solver_method_from_string(
        s.word("method", {"auto", "switching_time", "collocation"}));
  if (s.has("switches")) {
    const YAML::Node n = s.node()["switches"];
    if (n.IsMap()) {
      MapReader per = s.map("switches");
      per.expect_keys(chain.joint_names());
      for (const chain::Body& b : chain.bodies) {
        if (!per.has(b.joint))
          per.fail_missing(b.joint, "joint '" + b.joint + "''s number of switches");
        out.switches.push_back(static_cast<int>(per.integer(b.joint, 0, 100)));
      }
      per.finish();
    } else if (n.IsScalar() && n.Scalar() == "auto") {
      (void)s.word("switches", {"auto"});
    } else {
      out.switches.assign(static_cast<std::size_t>(chain.dof()),
                          static_cast<int>(s.integer("switches", 0, 100)));
    }
  }
  if (s.has("shooting_intervals"))
    out.shooting_intervals = static_cast<int>(s.integer("shooting_intervals", 0, 400));
  if (s.has("max_time")) {
    out.max_time = s.number("max_time", kTime);
    if (out.max_time > ocp::SolverSettings::kLongestMaxTime)
      s.fail(s.node()["max_time"], "max_time",
             "expected a budget of at most 1e6 s (a finite wall-clock limit), got " +
                 detail::describe(s.node()["max_time"]));
  }
  s.finish();
  return out;
}

}  // namespace

ocp::ArmProblem parse_arm_problem(const std::string& text, const std::string& source,
                                  const std::string& folder) {
  const YAML::Node root = detail::parse_yaml(text, source, "robot, control, horizon");
  MapReader top(source, root, "");
  top.expect_keys({"name", "robot", "control", "horizon", "objective", "simulation", "solver"});
  ocp::ArmProblem p;
  p.source = source;
  if (top.has("name")) p.name = top.text("name");
  MapReader robot = top.map("robot");
  robot.expect_keys(
      {"urdf", "base_link", "tip_link", "gravity", "use_urdf_limits", "planar_chain", "joints"});
  const Eigen::Vector3d gravity = robot.has("gravity")
                                      ? read_vector3(robot, "gravity", kAcceleration)
                                      : Eigen::Vector3d::Zero();
  exactly_one_of(robot, "urdf", "planar_chain",
                 "one of urdf (with base_link and tip_link) or planar_chain");
  if (robot.has("planar_chain")) {
    robot.forbid("base_link", "a planar chain starts at its first link's joint");
    robot.forbid("tip_link", "a planar chain ends at its last link");
    robot.forbid("use_urdf_limits", "a planar chain has no URDF");
    p.arm.chain = read_planar_chain(robot, gravity);
  } else {
    p.arm.chain = read_urdf_chain(robot, folder, gravity);
  }
  const bool use_limits =
      robot.has("use_urdf_limits") && robot.word("use_urdf_limits", {"true", "false"}) == "true";
  p.arm.joints = read_joints(robot, p.arm.chain, use_limits);
  robot.finish();
  try {
    (void)p.model();  // the start at rest must be one the springs can hold
  } catch (const std::invalid_argument& e) {
    throw InputError(source, detail::line_of(root["robot"]["joints"]), "robot.joints", e.what());
  }
  p.motor_velocity = read_control(top.map("control"), p.arm.chain);
  // A velocity source's θ̇ is its command: its velocity limit narrows the command's bounds, as
  // for a single joint.
  for (std::size_t i = 0; i < p.motor_velocity.size(); ++i) {
    const model::MotorParams& m = p.arm.joints[i].motor;
    if (m.kind != model::MotorKind::velocity_source || !m.velocity_limit) continue;
    model::Range& u = p.motor_velocity[i];
    u.min = std::max(u.min, -*m.velocity_limit);
    u.max = std::min(u.max, *m.velocity_limit);
    if (!(u.min < u.max))
      throw InputError(source, detail::line_of(root["control"]), "control.motor_velocity",
                       "no command of joint '" + p.arm.chain.bodies[i].joint +
                           "' within its motor.velocity_limit");
  }
  {
    MapReader h = top.map("horizon");
    h.expect_keys({"final_time"});
    p.final_time = h.number("final_time", kTime);
    h.finish();
  }
  p.objective = read_objective(top, p.arm.chain);
  if (top.has("simulation"))
    detail::read_simulation_options(top.map("simulation"), p.simulation, false);
  if (top.has("solver")) p.solver = read_arm_solver(top.map("solver"), p.arm.chain);
  top.finish();
  return p;
}

std::string problem_folder(const std::string& path) {
  const std::string folder =
      path == "-" ? std::string(".") : std::filesystem::path(path).parent_path().string();
  return folder.empty() ? "." : folder;
}

ocp::ArmProblem load_arm_problem(const std::string& path) {
  return parse_arm_problem(read_problem_text(path), source_name(path), problem_folder(path));
}

}  // namespace vsaopt::io
