#include "vsaopt/collocation/ipopt_adapter.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <mutex>

namespace vsaopt::collocation {
namespace {

using Ipopt::Index;
using Ipopt::Number;

Eigen::Map<const Vector> view(const Number* p, Index n) { return {p, n}; }

/// IPOPT's callback interface over an `Nlp`; copies the final iterate out.
class TnlpBridge final : public Ipopt::TNLP {
 public:
  TnlpBridge(const Nlp& nlp, const NlpPoint& start, const NlpSettings& settings)
      : nlp_(nlp), start_(start), warm_(settings.warm_start), settings_(settings) {}

  NlpPoint result;
  double result_objective = 0.0;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = nlp_.variable_count();
    m = nlp_.constraint_count();
    nnz_jac = static_cast<Index>(nlp_.jacobian_structure().size());
    nnz_h = static_cast<Index>(nlp_.hessian_structure().size());
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    Vector lo, hi;
    nlp_.variable_bounds(lo, hi);
    std::copy_n(lo.data(), n, x_l);
    std::copy_n(hi.data(), n, x_u);
    nlp_.constraint_bounds(lo, hi);
    std::copy_n(lo.data(), m, g_l);
    std::copy_n(hi.data(), m, g_u);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) std::copy_n(start_.z.data(), n, x);
    if (init_z) {
      if (!warm_ || start_.bound_lower.size() != n) return false;
      std::copy_n(start_.bound_lower.data(), n, z_l);
      std::copy_n(start_.bound_upper.data(), n, z_u);
    }
    if (init_lambda) {
      if (!warm_ || start_.multipliers.size() != m) return false;
      std::copy_n(start_.multipliers.data(), m, lambda);
    }
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    f = nlp_.objective(view(x, n));
    return std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    scratch_.resize(n);
    nlp_.objective_gradient(view(x, n), scratch_);
    std::copy_n(scratch_.data(), n, grad);
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    scratch_.resize(m);
    nlp_.constraints(view(x, n), scratch_);
    std::copy_n(scratch_.data(), m, g);
    return scratch_.allFinite();
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index, Index* rows, Index* cols,
                  Number* values) override {
    if (values == nullptr) {
      const auto& s = nlp_.jacobian_structure();
      for (std::size_t k = 0; k < s.size(); ++k) {
        rows[k] = s[k].row;
        cols[k] = s[k].col;
      }
      return true;
    }
    nlp_.jacobian_values(view(x, n), values);
    return true;
  }
  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda,
              bool, Index, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      const auto& s = nlp_.hessian_structure();
      for (std::size_t k = 0; k < s.size(); ++k) {
        rows[k] = s[k].row;
        cols[k] = s[k].col;
      }
      return true;
    }
    nlp_.hessian_values(view(x, n), obj_factor, view(lambda, m), values);
    return true;
  }

  /// After every iteration: progress, and a stop once the deadline has passed.
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj_value, Number inf_pr,
                             Number, Number, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    if (settings_.run.progress) {
      ocp::Progress p;
      p.evaluations = iter;
      p.best = -obj_value;
      p.best_feasible = inf_pr <= settings_.tolerance;
      p.remaining_s = settings_.run.deadline.remaining_s();
      settings_.run.progress(p);
    }
    timed_out = settings_.run.deadline.passed();
    return !timed_out;
  }
  bool timed_out = false;

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_l,
                         const Number* z_u, Index m, const Number*, const Number* lambda,
                         Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    result.z = view(x, n);
    result.bound_lower = view(z_l, n);
    result.bound_upper = view(z_u, n);
    result.multipliers = view(lambda, m);
    result_objective = obj;
  }

 private:
  const Nlp& nlp_;
  const NlpPoint& start_;
  bool warm_;
  const NlpSettings& settings_;
  Vector scratch_;
};

std::string describe(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "";
    case Ipopt::Solved_To_Acceptable_Level:
      return "IPOPT: solved to acceptable level only";
    case Ipopt::Infeasible_Problem_Detected:
      return "IPOPT: the constraints are infeasible";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "IPOPT: search direction too small";
    case Ipopt::Diverging_Iterates:
      return "IPOPT: diverging iterates";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "IPOPT: iteration limit reached";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "IPOPT: CPU-time limit reached";
    case Ipopt::User_Requested_Stop:
      return "IPOPT: stopped at the deadline";
    case Ipopt::Restoration_Failed:
      return "IPOPT: restoration phase failed";
    case Ipopt::Error_In_Step_Computation:
      return "IPOPT: error in step computation";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "IPOPT: not enough degrees of freedom";
    case Ipopt::Invalid_Number_Detected:
      return "IPOPT: a model evaluation returned NaN/Inf";
    default:
      return "IPOPT failed with return code " + std::to_string(static_cast<int>(s));
  }
}

ocp::Status map_status(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      return ocp::Status::converged;
    case Ipopt::Infeasible_Problem_Detected:
      return ocp::Status::infeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return ocp::Status::max_iterations;
    case Ipopt::Maximum_CpuTime_Exceeded:
    case Ipopt::User_Requested_Stop:  // only the deadline asks IPOPT to stop
      return ocp::Status::time_limit;
    default:
      return ocp::Status::failed;
  }
}

}  // namespace

NlpResult solve_with_ipopt(const Nlp& nlp, const NlpPoint& start, const NlpSettings& settings) {
  // Debian's IPOPT uses the sequential MUMPS, whose fake-MPI layer keeps global state; running
  // two factorizations at once from parallel sweeps is not safe, so solves take turns.
  // The wait counts towards the deadline: a sweep point does not wait through other points'
  // budgets past its own.
  static std::timed_mutex one_at_a_time;
  std::unique_lock lock(one_at_a_time, std::defer_lock);
  NlpResult out;
  out.solver = "IPOPT";
  // Waiting in short slices sees a cancel flag as well as the deadline's time.
  while (!lock.try_lock_for(std::chrono::milliseconds(20))) {
    if (settings.run.deadline.passed()) {
      out.status = ocp::Status::time_limit;
      out.message = "IPOPT: not started, the deadline passed waiting for another solve";
      return out;
    }
  }
  try {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    auto& o = *app->Options();
    o.SetIntegerValue("print_level", settings.print_level);
    o.SetStringValue("sb", "yes");  // no banner
    if (settings.print_level >= 5) o.SetStringValue("print_timing_statistics", "yes");
    o.SetNumericValue("tol", settings.tolerance);
    o.SetIntegerValue("max_iter", settings.max_iterations);
    o.SetNumericValue("max_cpu_time",
                      std::min(settings.max_cpu_time_s, settings.run.deadline.remaining_s() + 1.0));
    o.SetStringValue("mu_strategy", "adaptive");
    // QAMD ordering. Measured (docs/performance.md): case E, 200 intervals, 286 ms against 473 ms
    // with MUMPS' automatic choice; the QA-joint with σ free (~450 intervals) 8 s against 13 s.
    // PORD was faster on case E (257 ms) but took 50 s on the larger QA problem.
    o.SetIntegerValue("mumps_pivot_order", 6);
    o.SetStringValue("hessian_approximation", nlp.has_hessian() ? "exact" : "limited-memory");
    if (settings.warm_start) {
      o.SetStringValue("warm_start_init_point", "yes");
      o.SetNumericValue("warm_start_bound_push", 1e-9);
      o.SetNumericValue("warm_start_mult_bound_push", 1e-9);
      o.SetNumericValue("mu_init", 1e-6);
    }
    // No options file: an ipopt.opt in the working directory must not change results silently.
    if (app->Initialize("") != Ipopt::Solve_Succeeded) {
      out.message = "IPOPT could not be initialized";
      return out;
    }
    Ipopt::SmartPtr<TnlpBridge> bridge = new TnlpBridge(nlp, start, settings);
    const Ipopt::ApplicationReturnStatus rc = app->OptimizeTNLP(bridge);
    out.status = map_status(rc);
    out.message = describe(rc);
    out.point = bridge->result;
    out.objective = bridge->result_objective;
    if (const auto stats = app->Statistics(); Ipopt::IsValid(stats))
      out.iterations = stats->IterationCount();
    if (out.point.z.size() != nlp.variable_count()) {
      out.status = ocp::Status::failed;
      if (out.message.empty()) out.message = "IPOPT returned no iterate";
    }
  } catch (const std::exception& e) {
    out.status = ocp::Status::failed;
    out.message = std::string("IPOPT: ") + e.what();
  } catch (...) {
    out.status = ocp::Status::failed;
    out.message = "IPOPT threw an unknown exception";
  }
  return out;
}

}  // namespace vsaopt::collocation
