#include "vsaopt/io/arm_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/units.hpp"

namespace vsaopt::io {
namespace {

/// "NAME=VALUE;NAME=VALUE" into a map, every NAME a joint of the arm.
std::map<std::string, std::string> per_joint(const std::string& text, const std::string& flag,
                                             const chain::RigidChain& chain) {
  std::map<std::string, std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ';')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string name = item.substr(0, eq);
    const std::vector<std::string> names = chain.joint_names();
    if (eq == std::string::npos || std::find(names.begin(), names.end(), name) == names.end())
      throw InputError(
          flag, 0, "",
          "expected NAME=VALUE;NAME=VALUE with NAME a joint of the arm, got " + io::quoted(item));
    out[name] = item.substr(eq + 1);
  }
  return out;
}

/// Where part of a command came from, for its messages: the flag or file, and the entry in it.
struct Origin {
  std::string source, key;
};

/// A time in a message, to the digits that tell it from a neighbouring one [s].
std::string seconds(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g s", t);
  return buf;
}

/// Joint `joint`'s part of a command: switch times that increase inside (0, t_f) and the first
/// level "upper" or "lower" (empty: upper), each checked against where it came from.
void add_joint_command(ocp::ArmCommand& c, const ocp::ArmProblem& p, const std::string& joint,
                       const std::vector<double>& tau, const std::string& level,
                       const Origin& times, const Origin& first) {
  for (std::size_t k = 0; k < tau.size(); ++k)
    if (!(tau[k] > 0.0 && tau[k] < p.final_time) || (k > 0 && !(tau[k] > tau[k - 1])))
      throw InputError(
          times.source, 0, times.key.empty() ? "" : times.key + "[" + std::to_string(k) + "]",
          "joint " + io::quoted(joint) + ": expected increasing times inside (0, t_f = " +
              seconds(p.final_time) + "), got " + seconds(tau[k]));
  if (!level.empty() && level != "upper" && level != "lower")
    throw InputError(
        first.source, 0, first.key,
        "joint " + io::quoted(joint) + ": expected upper or lower, got " + io::quoted(level));
  c.switch_times.push_back(tau);
  c.first.push_back(level == "lower" ? sim::Level::lower : sim::Level::upper);
}

}  // namespace

ocp::ArmCommand arm_command_from_text(const ocp::ArmProblem& p, const std::string& switch_times,
                                      const std::string& first_level,
                                      const ArmCommandNames& names) {
  const chain::RigidChain& chain = p.arm.chain;
  const auto times = per_joint(switch_times, names.switch_times, chain);
  const bool one_level = first_level.empty() || first_level == "upper" || first_level == "lower";
  const auto levels = one_level ? std::map<std::string, std::string>{}
                                : per_joint(first_level, names.first_level, chain);
  ocp::ArmCommand c;
  for (const chain::Body& b : chain.bodies) {
    std::vector<double> tau;
    if (const auto it = times.find(b.joint); it != times.end()) {
      std::stringstream in(it->second);
      std::string item;
      while (std::getline(in, item, ',')) {
        const auto t = parse_quantity(item, Dimension::time);
        if (!t)
          throw InputError(names.switch_times, 0, "",
                           "joint '" + b.joint + "': expected a time, got " + io::quoted(item));
        tau.push_back(*t);
      }
    }
    std::string level = one_level ? first_level : "";
    if (const auto it = levels.find(b.joint); it != levels.end()) level = it->second;
    add_joint_command(c, p, b.joint, tau, level, {names.switch_times, ""}, {names.first_level, ""});
  }
  return c;
}

ocp::ArmCommand arm_command_from_file(const ocp::ArmProblem& p, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot read the command file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // not JSON, or a number beyond a double
    throw InputError(path, 0, "", "expected JSON (a summary.json), got: " + std::string(e.what()));
  }
  if (!j.is_object() || !j.contains("joints") || !j["joints"].is_array() || j["joints"].empty())
    throw InputError(path, 0, "joints",
                     "expected a list of joints with switch_times and first_level (the "
                     "summary.json of an arm)");
  if (j.contains("status") && j["status"] == "failed")
    throw InputError(path, 0, "status", "a failed answer holds no command");
  if (j.contains("command") && j["command"] == "sampled")
    throw InputError(path, 0, "command",
                     "a collocation answer's command is sampled (trajectory.csv's u "
                     "columns) and its switch_times only a reading; pass them with "
                     "--switch-times to simulate that reading");
  if (j.contains("final_time")) {
    if (!j["final_time"].is_number())
      throw InputError(path, 0, "final_time", "expected the command's horizon in s");
    const double t_f = j["final_time"].get<double>();
    if (std::abs(t_f - p.final_time) > 1e-12 * std::max(1.0, p.final_time))
      throw InputError(path, 0, "final_time",
                       "the command is for t_f = " + seconds(t_f) + ", the problem's is " +
                           seconds(p.final_time));
  }
  const std::vector<std::string> names = p.arm.chain.joint_names();
  struct Given {
    std::vector<double> tau;
    std::string level, key;
  };
  std::map<std::string, Given> given;
  for (std::size_t k = 0; k < j["joints"].size(); ++k) {
    const nlohmann::json& joint = j["joints"][k];
    const std::string key = "joints[" + std::to_string(k) + "]";
    if (!joint.is_object() || !joint.contains("name") || !joint["name"].is_string())
      throw InputError(path, 0, key + ".name", "expected the joint's name");
    const std::string name = joint["name"].get<std::string>();
    if (std::find(names.begin(), names.end(), name) == names.end())
      throw InputError(path, 0, key + ".name", io::quoted(name) + " is not a joint of the arm");
    if (given.count(name))
      throw InputError(path, 0, key + ".name", "joint '" + name + "' is listed twice");
    if (!joint.contains("switch_times") && !joint.contains("first_level"))
      throw InputError(path, 0, key,
                       "joint '" + name + "' holds no command (switch_times, first_level)");
    std::vector<double> tau;
    if (joint.contains("switch_times")) {
      const nlohmann::json& times = joint["switch_times"];
      if (!times.is_array() ||
          !std::all_of(times.begin(), times.end(), [](const auto& t) { return t.is_number(); }))
        throw InputError(path, 0, key + ".switch_times", "expected a list of times in s");
      for (const auto& t : times) tau.push_back(t.get<double>());
    }
    std::string level;
    if (joint.contains("first_level")) {
      if (!joint["first_level"].is_string())
        throw InputError(path, 0, key + ".first_level", "expected upper or lower");
      level = joint["first_level"].get<std::string>();
    }
    given[name] = {tau, level, key};
  }
  ocp::ArmCommand c;
  for (const std::string& name : names) {
    const Given& g = given[name];  // a joint left out: no switches, upper first
    add_joint_command(c, p, name, g.tau, g.level,
                      {path, g.key.empty() ? "" : g.key + ".switch_times"},
                      {path, g.key.empty() ? "" : g.key + ".first_level"});
  }
  return c;
}

}  // namespace vsaopt::io
