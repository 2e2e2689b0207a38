#include "vsaopt/solve/simulate_command.hpp"

#include <chrono>
#include <optional>
#include <sstream>

#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/units.hpp"
#include "vsaopt/pmp/resonant_law.hpp"
#include "vsaopt/sim/control_schedule.hpp"

namespace vsaopt::solve {
namespace {

/// The first arc's level: `text` if given, else `fallback`.
sim::Level first_level_of(const std::string& text, sim::Level fallback, const std::string& name) {
  if (text.empty()) return fallback;
  if (text == "upper") return sim::Level::upper;
  if (text == "lower") return sim::Level::lower;
  throw io::InputError(name, 0, "", "expected upper or lower, got " + io::quoted(text));
}

/// The rest before the first arc [s], 0 for none.
double rest_of(const ocp::Problem& problem, const std::string& text, const std::string& name) {
  if (text.empty()) return 0.0;
  const double t_f = problem.final_time;
  const auto r = io::parse_quantity(text, io::Dimension::time);
  if (!r || !(*r >= 0.0 && *r < t_f))
    throw io::InputError(
        name, 0, "",
        "expected a time in [0, t_f = " + std::to_string(t_f) + " s), got " + io::quoted(text));
  if (*r > 0.0 && !(problem.motor_velocity.min <= 0.0 && 0.0 <= problem.motor_velocity.max))
    throw io::InputError(name, 0, "", "a rest at u = 0 needs 0 within control.motor_velocity");
  return *r;
}

/// The constant stiffness command of an adjustable spring (its preset without `text`); none for
/// a fixed spring.
std::optional<double> stiffness_of(const ocp::Problem& problem, const std::string& text,
                                   const std::string& name) {
  const model::SpringParams& spring = problem.joint.spring;
  if (!spring.adjustable) {
    if (!text.empty())
      throw io::InputError(name, 0, "",
                           "the joint's stiffness is not adjustable (no joint.spring.adjustable)");
    return std::nullopt;
  }
  if (text.empty()) return spring.preset();
  const bool linear = spring.kind == model::SpringKind::linear;
  const auto s = io::parse_quantity(text, linear ? io::Dimension::plain : io::Dimension::angle);
  const model::Range r = *spring.adjustable;
  if (!s || *s < r.min || *s > r.max)
    throw io::InputError(name, 0, "",
                         "expected a value within the adjustable range [" + std::to_string(r.min) +
                             ", " + std::to_string(r.max) + "] " + (linear ? "N m/rad" : "rad") +
                             ", got " + io::quoted(text));
  return *s;
}

/// "T1,T2,…" as times [s]; throws io::InputError (naming `name`) for an item that is not a time.
std::vector<double> parse_switch_times(const std::string& text, const std::string& name) {
  std::vector<double> times;
  if (text.empty()) return times;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto t = io::parse_quantity(item, io::Dimension::time);
    if (!t)
      throw io::InputError(
          name, 0, "",
          "expected times in seconds separated by commas (or 'resonant'), got " + io::quoted(item));
    times.push_back(*t);
  }
  return times;
}

}  // namespace

ocp::Solution simulate_command(const ocp::Problem& problem, const CommandText& command,
                               const CommandNames& names) {
  const model::JointModel model = problem.model();
  const double t_f = problem.final_time;
  std::vector<double> switches;
  sim::Level first = sim::Level::upper;
  if (command.switch_times == "resonant") {
    // Eq. (10) (corrected sign), with ω of the spring linearized at φ = 0.
    const pmp::BangBangLaw law =
        pmp::resonant_switching(model.natural_frequency(problem.joint.spring.preset()), t_f);
    switches = law.switch_times;
    first = law.first_level;
  } else {
    switches = parse_switch_times(command.switch_times, names.switch_times);
  }
  first = first_level_of(command.first_level, first, names.first_level);
  const double rest = rest_of(problem, command.rest_until, names.rest_until);
  for (std::size_t i = 0; i < switches.size(); ++i) {
    if (!(switches[i] > rest && switches[i] < t_f) || (i > 0 && !(switches[i] > switches[i - 1])))
      throw io::InputError(names.switch_times, 0, "",
                           "switch times must increase strictly and lie inside (" +
                               (rest > 0.0 ? names.rest_until : std::string("0")) +
                               ", t_f = " + std::to_string(t_f) + " s)");
  }
  const std::optional<double> stiffness = stiffness_of(problem, command.stiffness, names.stiffness);

  const auto control = sim::bang_bang(switches, first, problem.motor_velocity.min,
                                      problem.motor_velocity.max, t_f, stiffness, rest);
  const auto start = std::chrono::steady_clock::now();
  ocp::Solution sol = ocp::evaluate(problem, model, control);
  sol.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  sol.switch_times = switches;
  sol.first_level = first;
  sol.rest_until = rest;
  return sol;
}

ocp::ArmSolution simulate_arm_command(const ocp::ArmProblem& problem,
                                      const ocp::ArmCommand& command) {
  const chain::ArmModel arm = problem.model();
  const auto start = std::chrono::steady_clock::now();
  ocp::ArmSolution sol = ocp::evaluate_arm(
      problem, arm, ocp::arm_bang_bang(problem, arm, command, problem.final_time));
  sol.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  sol.command = command;
  return sol;
}

}  // namespace vsaopt::solve
