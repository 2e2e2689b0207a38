#include "vsaopt/design/design_outputs.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

namespace vsaopt::design {
namespace {

using nlohmann::json;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json parameters(const Study& study, const std::vector<double>& x) {
  json p = json::object();
  for (std::size_t i = 0; i < x.size(); ++i) p[study.variables[i].key] = x[i];
  return p;
}

json band(const std::vector<BandPoint>& points) {
  json out = json::array();
  for (const BandPoint& b : points)
    out.push_back({{"value", b.value},
                   {"value_si", number(b.value_si)},
                   {"status", ocp::to_string(b.status)},
                   {"output", number(b.metric_output)},
                   {"message", b.message}});
  return out;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

std::string quoted_field(std::string s) {
  for (char& c : s)
    if (c == '"' || c == '\n') c = '\'';
  return "\"" + s + "\"";
}

}  // namespace

std::string output_unit(const std::string& output) {
  if (output == "objective" || output.find("_dot") != std::string::npos) return "rad/s";
  if (output == "final_time") return "s";
  if (output == "max_abs_deflection" || output == "phi" || output == "theta" || output == "q")
    return "rad";
  if (output == "tau_j") return "N m";
  return "";
}

std::string design_json(const Study& study, const Options& options, const Result& result) {
  json j;
  j["problem"] = study.source;
  j["metric"] = study.metric.label();
  j["metric_unit"] = output_unit(study.metric.output);
  j["outer"] = "start, Halton samples, then NLopt COBYLA (up to " +
               std::to_string(options.local_searches) + " runs)";
  j["status"] = result.status;
  j["message"] = result.message;
  j["variables"] = json::array();
  for (const Variable& v : study.variables)
    j["variables"].push_back({{"key", v.key},
                              {"low", v.low},
                              {"high", v.high},
                              {"unit", std::string(io::si_unit(v.dimension))}});
  j["over"] = {{"key", study.over.key}, {"values", study.over.values}};
  j["constraints"] = json::array();
  for (const Constraint& c : study.constraints) j["constraints"].push_back(c.label());
  j["max_evaluations"] = options.max_evaluations;
  const Evaluation* start = result.evaluations.empty() ? nullptr : &result.evaluations.front();
  j["start"] = {{"parameters", parameters(study, result.start)},
                {"metric", start ? number(start->metric) : json(nullptr)},
                {"feasible", start && start->feasible},
                {"notes", result.start_notes}};
  if (result.best >= 0) {
    const Evaluation& b = result.evaluations[result.best];
    j["best"] = {{"parameters", parameters(study, b.x)},
                 {"metric", b.metric},
                 {"evaluation", b.number},
                 {"band", band(b.band)}};
  } else {
    j["best"] = nullptr;
  }
  j["evaluations"] = json::array();
  for (const Evaluation& e : result.evaluations) {
    json constraints = json::object();
    for (std::size_t c = 0; c < study.constraints.size(); ++c)
      constraints[study.constraints[c].label()] = number(e.constraint_values[c]);
    j["evaluations"].push_back({{"number", e.number},
                                {"phase", e.phase},
                                {"parameters", parameters(study, e.x)},
                                {"metric", number(e.metric)},
                                {"feasible", e.feasible},
                                {"unanswered", e.unanswered},
                                {"constraints", constraints},
                                {"time_s", e.time_s},
                                {"message", e.message}});
  }
  j["units"] = {{"parameters", "SI (the variables' unit)"},
                {"metric", output_unit(study.metric.output)},
                {"time_s", "s"}};
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string design_csv(const Study& study, const Result& result) {
  std::ostringstream out;
  out << "evaluation,phase";
  for (const Variable& v : study.variables) out << ',' << v.key;
  out << ",metric,feasible,unanswered";
  for (const Constraint& c : study.constraints) out << ',' << quoted_field(c.label());
  out << ",time_s,message\n";
  for (const Evaluation& e : result.evaluations) {
    out << e.number << ',' << e.phase;
    for (double x : e.x) out << ',' << num(x);
    out << ',' << num(e.metric) << ',' << (e.feasible ? 1 : 0) << ',' << e.unanswered;
    for (double c : e.constraint_values) out << ',' << num(c);
    out << ',' << num(e.time_s) << ',' << quoted_field(e.message) << '\n';
  }
  return out.str();
}

std::string band_csv(const Study& study, const Result& result) {
  std::ostringstream out;
  const std::string& m = study.metric.output;
  out << study.over.key << ",start_" << m << ",start_status,best_" << m << ",best_status\n";
  if (result.evaluations.empty()) return out.str();
  const Evaluation& start = result.evaluations.front();
  const Evaluation& best = result.best >= 0 ? result.evaluations[result.best] : start;
  for (std::size_t p = 0; p < start.band.size() && p < best.band.size(); ++p)
    out << num(start.band[p].value_si) << ',' << num(start.band[p].metric_output) << ','
        << ocp::to_string(start.band[p].status) << ',' << num(best.band[p].metric_output) << ','
        << ocp::to_string(best.band[p].status) << '\n';
  return out.str();
}

}  // namespace vsaopt::design
