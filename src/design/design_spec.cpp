#include "vsaopt/design/design_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>

#include "vsaopt/io/input_error.hpp"
#include "vsaopt/io/outputs.hpp"
#include "vsaopt/io/units.hpp"
#include "vsaopt/sweep/sweep.hpp"

namespace vsaopt::design {
namespace {

std::string trim(const std::string& s) { return std::string(io::trim_blanks(s)); }

std::optional<Aggregate> aggregate_named(const std::string& name) {
  if (name == "mean") return Aggregate::mean;
  if (name == "min") return Aggregate::min;
  if (name == "max") return Aggregate::max;
  return std::nullopt;
}

const char* name_of(Aggregate a) {
  return a == Aggregate::mean ? "mean" : a == Aggregate::min ? "min" : "max";
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

const std::vector<std::string> kScalarOutputs{"objective", "speed_gain", "max_abs_deflection",
                                              "final_time"};

}  // namespace

Variable parse_variable(const std::string& spec) {
  const auto eq = spec.find('=');
  const auto colon = spec.find(':', eq == std::string::npos ? 0 : eq);
  auto bad = [&](const std::string& why) {
    return io::InputError("--vary", 0, "", io::quoted(spec) + ": " + why);
  };
  if (eq == std::string::npos || eq == 0 || colon == std::string::npos)
    throw bad("expected KEY=LOW:HIGH, e.g. joint.spring.a=20:80 or joint.spring.sigma=3deg:15deg");
  Variable v;
  v.key = trim(spec.substr(0, eq));
  std::string low_text = trim(spec.substr(eq + 1, colon - eq - 1));
  std::string high_text = trim(spec.substr(colon + 1));
  // A unit on one bound only applies to both ("3:15deg"), as in a sweep's range.
  auto unit_of = [](const std::string& t) {
    char* end = nullptr;
    std::strtod(t.c_str(), &end);
    return trim(std::string(end));
  };
  if (unit_of(low_text).empty() && !unit_of(high_text).empty())
    low_text += " " + unit_of(high_text);
  if (unit_of(high_text).empty() && !unit_of(low_text).empty())
    high_text += " " + unit_of(low_text);
  const auto low = io::parse_any_quantity(low_text);
  const auto high = io::parse_any_quantity(high_text);
  if (!low || !high) throw bad("LOW and HIGH are numbers, with a unit vsaopt knows or none");
  if (low->second != high->second && low->second != io::Dimension::plain &&
      high->second != io::Dimension::plain)
    throw bad("LOW and HIGH in units of one kind");
  v.low = low->first;
  v.high = high->first;
  v.dimension = low->second != io::Dimension::plain ? low->second : high->second;
  if (!(v.low < v.high)) throw bad("expected LOW < HIGH");
  return v;
}

std::string Metric::label() const { return std::string(name_of(aggregate)) + ":" + output; }

Metric parse_metric(const std::string& spec) {
  const auto colon = spec.find(':');
  const auto a = colon == std::string::npos ? std::nullopt : aggregate_named(spec.substr(0, colon));
  const std::string out = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (!a || (out != "objective" && out != "speed_gain"))
    throw io::InputError("--metric", 0, "",
                         io::quoted(spec) +
                             ": expected mean, min or max, a colon and objective or speed_gain "
                             "(e.g. mean:speed_gain)");
  return {*a, out};
}

std::string Constraint::label() const {
  return std::string(name_of(aggregate)) + ":" + output + (at_most ? "<=" : ">=") +
         number_text(bound);
}

Constraint parse_constraint(const std::string& spec) {
  auto bad = [&] {
    return io::InputError("--constraint", 0, "",
                          io::quoted(spec) +
                              ": expected AGG:OUTPUT<=BOUND or AGG:OUTPUT>=BOUND, AGG one of mean, "
                              "min, max (e.g. max:max_abs_deflection<=0.2)");
  };
  const auto colon = spec.find(':');
  auto op = spec.find("<=");
  const bool at_most = op != std::string::npos;
  if (!at_most) op = spec.find(">=");
  if (colon == std::string::npos || op == std::string::npos || op < colon) throw bad();
  const auto a = aggregate_named(trim(spec.substr(0, colon)));
  const std::string output = trim(spec.substr(colon + 1, op - colon - 1));
  const auto bound = io::parse_any_quantity(spec.substr(op + 2));
  if (!a || output.empty() || !bound) throw bad();
  return {*a, output, at_most, bound->first};
}

bool is_trajectory_output(const std::string& output) {
  return std::find(kScalarOutputs.begin(), kScalarOutputs.end(), output) == kScalarOutputs.end();
}

std::vector<std::string> output_names(const ocp::Problem& problem) {
  std::vector<std::string> names = kScalarOutputs;
  for (const std::string& c : io::trajectory_table(problem.model(), ocp::Solution{}).names)
    if (c != "t") names.push_back(c);
  return names;
}

void check_output(const ocp::Problem& problem, const std::string& output, const std::string& flag) {
  const std::vector<std::string> names = output_names(problem);
  if (std::find(names.begin(), names.end(), output) != names.end()) return;
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  throw io::InputError(flag, 0, "", "no output " + io::quoted(output) + "; outputs: " + list);
}

namespace {

double scalar_output(const ocp::Solution& solution, double speed_gain, const std::string& output) {
  if (output == "objective") return solution.objective;
  if (output == "speed_gain") return speed_gain;
  if (output == "max_abs_deflection") return solution.max_abs_deflection;
  return solution.final_time;  // the last of kScalarOutputs
}

}  // namespace

double row_output(const sweep::Row& row, const std::string& output) {
  if (!is_trajectory_output(output)) return scalar_output(row.solution, row.speed_gain, output);
  const auto peak = row.peaks.find(output);
  return peak == row.peaks.end() ? std::numeric_limits<double>::quiet_NaN() : peak->second;
}

double aggregate(Aggregate a, const std::vector<double>& values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  switch (a) {
    case Aggregate::mean:
      return std::accumulate(values.begin(), values.end(), 0.0) / values.size();
    case Aggregate::min:
      return *std::min_element(values.begin(), values.end());
    case Aggregate::max:
      return *std::max_element(values.begin(), values.end());
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace vsaopt::design
