#include "vsaopt/design/design.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <nlopt.hpp>
#include <sstream>

#include "vsaopt/io/input_error.hpp"

namespace vsaopt::design {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string si_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);  // a bare number is SI to the loader
  return buf;
}

/// The file's value at a dotted key path, if it is a scalar.
std::optional<std::string> file_value(const std::string& text, const std::string& key) {
  YAML::Node node = YAML::Load(text);
  std::stringstream parts(key);
  for (std::string part; std::getline(parts, part, '.');) {
    if (!node.IsMap()) return std::nullopt;
    YAML::Node child = node[part];
    if (!child.IsDefined()) return std::nullopt;
    node.reset(child);
  }
  if (!node.IsScalar()) return std::nullopt;
  return node.Scalar();
}

/// The i-th point (1-based) of the Halton sequence in `dims` dimensions: deterministic and
/// space-filling, so that a study's samples are the same on every run and machine.
std::vector<double> halton(int i, std::size_t dims) {
  static constexpr int kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};
  std::vector<double> z(dims);
  for (std::size_t d = 0; d < dims; ++d) {
    const int base = kPrimes[d % 16];
    double f = 1.0, r = 0.0;
    for (int n = i; n > 0; n /= base) {
      f /= base;
      r += f * (n % base);
    }
    z[d] = r;
  }
  return z;
}

/// Bigger is better: feasible first, then the metric; among infeasible designs, fewer
/// unanswered points and then a smaller worst constraint excess.
struct Rank {
  bool feasible;
  double score;
  bool operator<(const Rank& o) const {
    return feasible != o.feasible ? !feasible : score < o.score;
  }
};

class Loop {
 public:
  Loop(const Study& s, const Options& o, const ProgressFn& p)
      : study_(s), options_(o), progress_(p) {}

  Result run() {
    result_.start = start_design(study_, result_.start_notes);
    const std::size_t d = study_.variables.size();
    int samples = options_.samples >= 0
                      ? options_.samples
                      : std::min(static_cast<int>(2 * d + 2), options_.max_evaluations / 3);
    record(evaluate(study_, result_.start, options_, true), "start", to_z(result_.start));
    if (result_.evaluations.empty()) {  // the start itself was cut short
      finish(false);
      return result_;
    }
    for (int i = 1; i <= samples && !stopped(); ++i) evaluate_z(halton(i, d), "sample");
    bool converged = false;
    std::vector<int> started;
    for (int run = 0; run < options_.local_searches && !stopped(); ++run) {
      const int from = best_not_started(started);
      if (from < 0) break;
      started.push_back(from);
      const std::vector<double> z0 = keys_[from];  // a copy: the evaluations grow
      converged = local_search(z0) || converged;
    }
    finish(converged);
    return result_;
  }

 private:
  bool stopped() const {
    return static_cast<int>(result_.evaluations.size()) >= options_.max_evaluations ||
           options_.deadline.passed() || interrupted_;
  }

  std::vector<double> to_x(const std::vector<double>& z) const {
    std::vector<double> x(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) {
      const Variable& v = study_.variables[i];
      x[i] = v.low + std::clamp(z[i], 0.0, 1.0) * (v.high - v.low);
    }
    return x;
  }

  std::vector<double> to_z(const std::vector<double>& x) const {
    std::vector<double> z(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      const Variable& v = study_.variables[i];
      z[i] = std::clamp((x[i] - v.low) / (v.high - v.low), 0.0, 1.0);
    }
    return z;
  }

  Rank rank(const Evaluation& e) const {
    if (e.feasible) return {true, e.metric};
    double excess = 0.0;
    for (std::size_t c = 0; c < study_.constraints.size(); ++c)
      excess = std::max(excess, relative_excess(c, e.constraint_values[c]));
    return {false, -1e6 * e.unanswered - (std::isfinite(excess) ? excess : 1e5)};
  }

  /// A constraint's excess relative to its bound's size (1 for a bound of 0): what COBYLA keeps
  /// ≤ 0, comparable between constraints of different units.
  double relative_excess(std::size_t c, double value) const {
    const Constraint& k = study_.constraints[c];
    const double scale = std::max(std::abs(k.bound), 1e-12);
    return std::isfinite(value) ? k.excess(value) / (k.bound == 0.0 ? 1.0 : scale) : 1.0;
  }

  int best_not_started(const std::vector<int>& started) const {
    int best = -1;
    for (int i = 0; i < static_cast<int>(result_.evaluations.size()); ++i) {
      if (std::find(started.begin(), started.end(), i) != started.end()) continue;
      // A design within the tolerance of a start already searched from adds nothing.
      bool near = false;
      for (int s : started)
        near = near || close(result_.evaluations[i].x, result_.evaluations[s].x);
      if (near) continue;
      if (best < 0 || rank(result_.evaluations[best]) < rank(result_.evaluations[i])) best = i;
    }
    return best;
  }

  bool close(const std::vector<double>& a, const std::vector<double>& b) const {
    const auto za = to_z(a), zb = to_z(b);
    for (std::size_t i = 0; i < za.size(); ++i)
      if (std::abs(za[i] - zb[i]) > 10 * options_.x_tolerance) return false;
    return true;
  }

  /// The evaluation at `z`, from the cache or new; nullptr when it was cut short.
  /// (Cached by z, not x: to_x(to_z(x)) need not give back x's last bit, and the start of
  /// every local search is an evaluated design.)
  const Evaluation* evaluate_z(const std::vector<double>& z, const char* phase) {
    const std::vector<double> key = clamped(z);
    if (const auto hit = seen_.find(key); hit != seen_.end())
      return &result_.evaluations[hit->second];
    return record(evaluate(study_, to_x(z), options_), phase, key);
  }

  static std::vector<double> clamped(std::vector<double> z) {
    for (double& v : z) v = std::clamp(v, 0.0, 1.0);
    return z;
  }

  const Evaluation* record(Evaluation e, const char* phase, const std::vector<double>& z) {
    if (e.interrupted) {  // the budget, a stop or lost workers cut its band short: no value
      interrupted_ = true;
      if (result_.message.empty()) result_.message = e.message;
      return nullptr;
    }
    e.number = static_cast<int>(result_.evaluations.size()) + 1;
    e.phase = phase;
    seen_[z] = result_.evaluations.size();
    keys_.push_back(z);
    result_.evaluations.push_back(std::move(e));
    const int i = static_cast<int>(result_.evaluations.size()) - 1;
    if (result_.evaluations[i].feasible &&
        (result_.best < 0 ||
         result_.evaluations[i].metric > result_.evaluations[result_.best].metric))
      result_.best = i;
    if (progress_) progress_(result_.evaluations[i], result_);
    return &result_.evaluations[i];
  }

  /// One COBYLA run from the scaled design `z0`; true when it stopped by the tolerance.
  bool local_search(const std::vector<double>& z0) {
    const std::size_t d = study_.variables.size();
    nlopt::opt opt(nlopt::LN_COBYLA, static_cast<unsigned>(d));
    opt.set_lower_bounds(std::vector<double>(d, 0.0));
    opt.set_upper_bounds(std::vector<double>(d, 1.0));
    opt.set_xtol_abs(options_.x_tolerance);
    opt.set_initial_step(0.125);  // an eighth of each range: the samples are that far apart
    // No maxeval: NLopt would count the calls served from the cache (the start of every local
    // search is one); stopped() ends a search when the study's evaluations are spent.
    // COBYLA calls the objective and then each constraint at the same point: one evaluation
    // serves all of them (cached).
    auto at = [this](const std::vector<double>& z) -> const Evaluation& {
      if (stopped() && !seen_.count(clamped(z))) throw nlopt::forced_stop();
      const Evaluation* e = evaluate_z(z, "local");
      if (!e) throw nlopt::forced_stop();
      return *e;
    };
    struct Context {
      Loop* loop;
      decltype(at)* eval;
      std::size_t constraint;  // study constraint index, or its size for "every point answered"
    };
    Context objective{this, &at, 0};
    opt.set_max_objective(
        [](const std::vector<double>& z, std::vector<double>&, void* data) {
          auto* c = static_cast<Context*>(data);
          const Evaluation& e = (*c->eval)(z);
          // A design without a metric (no band point answered) gets the worst metric seen:
          // finite, so COBYLA's linear model stays usable, and never better than a real one.
          return std::isfinite(e.metric) ? e.metric : c->loop->worst_metric();
        },
        &objective);
    std::vector<Context> constraints;
    for (std::size_t k = 0; k <= study_.constraints.size(); ++k)
      constraints.push_back({this, &at, k});
    for (Context& c : constraints)
      opt.add_inequality_constraint(
          [](const std::vector<double>& z, std::vector<double>&, void* data) {
            auto* ctx = static_cast<Context*>(data);
            const Evaluation& e = (*ctx->eval)(z);
            if (ctx->constraint == ctx->loop->study_.constraints.size())
              return static_cast<double>(e.unanswered) / std::max<std::size_t>(e.band.size(), 1);
            return ctx->loop->relative_excess(ctx->constraint,
                                              e.constraint_values[ctx->constraint]);
          },
          &c, 0.0);
    std::vector<double> z = z0;
    double value = 0.0;
    try {
      const nlopt::result r = opt.optimize(z, value);
      if (r == nlopt::XTOL_REACHED || r == nlopt::FTOL_REACHED || r == nlopt::SUCCESS) return true;
      result_.message = "COBYLA stopped with NLopt result " + std::to_string(static_cast<int>(r));
      return false;
    } catch (const nlopt::forced_stop&) {
      return false;
    } catch (const nlopt::roundoff_limited&) {
      return true;  // no further progress possible at this precision: as good as converged
    } catch (const std::exception& e) {
      result_.message = std::string("COBYLA stopped: ") + e.what();
      return false;
    }
  }

  double worst_metric() const {
    double worst = std::numeric_limits<double>::infinity();
    for (const Evaluation& e : result_.evaluations)
      if (std::isfinite(e.metric)) worst = std::min(worst, e.metric);
    return std::isfinite(worst) ? worst : 0.0;
  }

  void finish(bool converged) {
    const bool full = static_cast<int>(result_.evaluations.size()) >= options_.max_evaluations;
    if (options_.deadline.cancelled()) {
      result_.status = "cancelled";
    } else if (options_.deadline.passed()) {
      result_.status = "time_limit";
    } else if (interrupted_) {
      result_.status = "stopped";  // a band no rank could finish (the message says why)
    } else if (result_.best < 0) {
      result_.status = "infeasible";
    } else if (converged) {
      result_.status = "converged";
    } else {
      result_.status = full ? "max_evaluations" : "stopped";
    }
    if (result_.best < 0 && result_.message.empty())
      result_.message = "no design evaluated kept every constraint with every band point answered";
  }

  const Study& study_;
  const Options& options_;
  const ProgressFn& progress_;
  Result result_;
  std::map<std::vector<double>, std::size_t> seen_;  ///< scaled design → its evaluation
  std::vector<std::vector<double>> keys_;            ///< each evaluation's scaled design
  bool interrupted_ = false;
};

}  // namespace

std::vector<double> start_design(const Study& study, std::vector<std::string>& notes) {
  std::vector<double> x;
  for (const Variable& v : study.variables) {
    const double middle = 0.5 * (v.low + v.high);
    const auto text = file_value(study.problem_text, v.key);
    const auto value = text ? io::parse_any_quantity(*text) : std::nullopt;
    if (!value) {
      notes.push_back(v.key + ": not a number in the file; the start is the middle of its range");
      x.push_back(middle);
    } else if (value->first < v.low || value->first > v.high) {
      notes.push_back(v.key + ": the file's value is outside the range; the start is its middle");
      x.push_back(middle);
    } else {
      x.push_back(value->first);
    }
  }
  return x;
}

std::vector<sweep::Point> band_points(const Study& study, const std::vector<double>& x) {
  std::vector<std::pair<std::string, std::string>> settings;
  for (std::size_t i = 0; i < x.size(); ++i)
    settings.emplace_back(study.variables[i].key, si_text(x[i]));
  const sweep::SetText set = sweep::with_settings_text(study.problem_text, study.source, settings);
  std::vector<sweep::Point> points =
      sweep::expand(set.text, set.labelled(study.source), {study.over});
  for (sweep::Point& p : points) {
    if (study.point_max_time > 0.0) p.problem.solver.max_time = study.point_max_time;
    // From the study's own text: what another rank rebuilds.
    p.settings.insert(p.settings.begin(), settings.begin(), settings.end());
  }
  return points;
}

std::vector<std::string> peak_outputs(const Study& study) {
  std::vector<std::string> names;
  auto add = [&](const std::string& output) {
    if (is_trajectory_output(output) &&
        std::find(names.begin(), names.end(), output) == names.end())
      names.push_back(output);
  };
  add(study.metric.output);
  for (const Constraint& c : study.constraints) add(c.output);
  return names;
}

Evaluation evaluate(const Study& study, const std::vector<double>& x, const Options& options,
                    bool throw_bad_input) {
  const auto started = std::chrono::steady_clock::now();
  Evaluation e;
  e.x = x;
  std::vector<sweep::Point> points;
  try {
    points = band_points(study, x);
  } catch (const io::InputError& error) {
    if (throw_bad_input) throw;
    e.message = error.what();
    e.unanswered = static_cast<int>(study.over.values.size());
    e.metric = kNaN;
    e.constraint_values.assign(study.constraints.size(), kNaN);
    return e;
  }
  const std::vector<std::string> peaks = peak_outputs(study);
  const std::vector<sweep::Row> rows =
      options.solve_band ? options.solve_band(points, options.deadline, peaks)
                         : sweep::run(points, {}, options.deadline, options.threads, {}, peaks);
  auto output = [&](std::size_t p, const std::string& name) { return row_output(rows[p], name); };
  std::vector<double> metric_values;
  std::vector<std::vector<double>> constraint_values(study.constraints.size());
  for (std::size_t p = 0; p < rows.size(); ++p) {
    if (rows[p].interrupted && !e.interrupted) e.message = rows[p].solution.message;
    e.interrupted = e.interrupted || rows[p].interrupted;
    BandPoint b;
    b.value = rows[p].values.front();
    const auto si = io::parse_any_quantity(b.value);
    b.value_si = si ? si->first : kNaN;
    b.status = rows[p].solution.status;
    b.message = rows[p].solution.message;
    if (ocp::answered(b.status)) {
      b.metric_output = output(p, study.metric.output);
      metric_values.push_back(b.metric_output);
      for (std::size_t c = 0; c < study.constraints.size(); ++c) {
        b.constraint_outputs.push_back(output(p, study.constraints[c].output));
        constraint_values[c].push_back(b.constraint_outputs.back());
      }
    } else {
      ++e.unanswered;
      b.metric_output = kNaN;
      b.constraint_outputs.assign(study.constraints.size(), kNaN);
    }
    e.band.push_back(std::move(b));
  }
  e.metric = aggregate(study.metric.aggregate, metric_values);
  e.feasible = e.unanswered == 0 && std::isfinite(e.metric);
  for (std::size_t c = 0; c < study.constraints.size(); ++c) {
    e.constraint_values.push_back(aggregate(study.constraints[c].aggregate, constraint_values[c]));
    e.feasible = e.feasible && std::isfinite(e.constraint_values[c]) &&
                 study.constraints[c].excess(e.constraint_values[c]) <= 0.0;
  }
  e.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return e;
}

Result optimize(const Study& study, const Options& options, const ProgressFn& progress) {
  return Loop(study, options, progress).run();
}

}  // namespace vsaopt::design
