#include "vsaopt/nlp/interior_point.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "vsaopt/nlp/filter.hpp"
#include "vsaopt/nlp/kkt_system.hpp"
#include "vsaopt/nlp/slack_form.hpp"

namespace vsaopt::nlp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The constants of Wächter & Biegler (2006), Table 1 there and IPOPT's defaults.
constexpr double kBoundPush = 1e-2;      // κ₁, κ₂: how far a cold start is pushed inside
constexpr double kWarmBoundPush = 1e-9;  // and a warm one (IPOPT's warm_start_bound_push)
constexpr double kMuInitial = 0.1;
constexpr double kMuWarm = 1e-6;
constexpr double kKappaEpsilon = 10.0;  // the barrier problem is solved when E_μ ≤ κ_ε μ
constexpr double kKappaMu = 0.2, kThetaMu = 1.5;
constexpr double kTauMin = 0.99;      // fraction to the boundary
constexpr double kKappaSigma = 1e10;  // bound multipliers stay within this factor of μ/s
constexpr double kDamping = 1e-5;     // κ_d: linear damping of variables with one bound
constexpr double kScaleMax = 100.0;   // s_max of the scaled optimality error
constexpr double kGammaTheta = 1e-5, kGammaPhi = 1e-8, kEta = 1e-8;
constexpr double kSwitchDelta = 1.0, kSwitchSTheta = 1.1, kSwitchSPhi = 2.3;
constexpr double kGammaAlpha = 0.05;
constexpr int kMaxSoc = 4;
constexpr int kMaxFilterResets = 5;  // IPOPT's max_filter_resets
constexpr double kKappaSoc = 0.99;
constexpr double kAcceptableTolerance = 1e-6;
constexpr int kAcceptableIterations = 15;
constexpr double kDivergence = 1e20;
// Inertia correction (W&B Algorithm IC).
constexpr double kDeltaW0 = 1e-4, kDeltaWMin = 1e-20, kDeltaWMax = 1e40;
constexpr double kGrowFirst = 100.0, kGrow = 8.0, kShrink = 1.0 / 3.0;
// A Newton solve with a larger relative residual is useless as a step (measured on the
// QA-joint: 0.5–1, the residual of d = 0): K is regularized further instead.
constexpr double kInaccurateSolve = 1e-6;

/// One solve's state and the steps of the algorithm on it.
class Solver {
 public:
  Solver(const Nlp& nlp, const NlpSettings& settings)
      : form_(nlp),
        nlp_(nlp),
        settings_(settings),
        n_(form_.primal()),
        m_(form_.rows()),
        kkt_(n_, m_, form_.kkt_entries()) {
    jacobian_.resize(nlp.jacobian_structure().size());
    hessian_.resize(nlp.hessian_structure().size());
    deadline_ = settings.run.deadline.earlier(sim::Deadline::after(settings.max_cpu_time_s));
  }

  NlpResult run(const NlpPoint& start);

 private:
  // --- evaluations at x ---
  bool evaluate_values(const Vector& x, double& f, Vector& c);
  bool evaluate_derivatives();
  double barrier(const Vector& x, double f) const;
  void barrier_gradient(Vector& out) const;
  double optimality_error(double mu) const;
  double theta(const Vector& c) const { return c.lpNorm<1>(); }

  // --- steps ---
  void initialize(const NlpPoint& start);
  bool compute_step();
  bool line_search(double tau);
  double fraction_to_boundary(const Vector& v, const Vector& dv, double tau, bool lower) const;
  bool locally_infeasible() const;
  bool unbounded_ray() const;
  void bound_steps(double mu);
  void move_multipliers(double alpha, double tau);
  void log_iteration(double mu, double alpha_du, double alpha_pr, char kind) const;
  NlpResult finish(ocp::Status status, std::string message);

  SlackForm form_;
  const Nlp& nlp_;
  const NlpSettings& settings_;
  int n_, m_;
  KktSystem kkt_;
  sim::Deadline deadline_;

  // The iterate and what is known at it.
  Vector x_, y_, zl_, zu_, z_;
  double f_ = 0.0;
  Vector c_, gx_, grad_z_, jty_, g_;
  std::vector<double> jacobian_, hessian_;
  // The step.
  Vector dx_, dy_, dzl_, dzu_, d_, rhs_;
  double mu_ = kMuInitial;
  double delta_w_last_ = 0.0, delta_w_ = 0.0;
  Filter filter_;
  double theta_max_ = kInf, theta_min_ = 0.0;
  int iteration_ = 0;
  double last_alpha_primal_ = 0.0, last_alpha_dual_ = 0.0;
  char last_step_kind_ = ' ';
  double last_residual_ = 0.0;       // of the Newton system after refinement, relative
  std::vector<char> lower_, upper_;  // which x have a finite bound
};

double Solver::barrier(const Vector& x, double f) const {
  double phi = f;
  const Vector& l = form_.lower();
  const Vector& u = form_.upper();
  for (int p = 0; p < n_; ++p) {
    // Rounding can put a point with a large bound on it: +∞ rejects such a trial point.
    if ((lower_[p] && !(x[p] > l[p])) || (upper_[p] && !(x[p] < u[p]))) return kInf;
    if (lower_[p]) phi -= mu_ * std::log(x[p] - l[p]);
    if (upper_[p]) phi -= mu_ * std::log(u[p] - x[p]);
    if (lower_[p] && !upper_[p]) phi += kDamping * mu_ * (x[p] - l[p]);
    if (upper_[p] && !lower_[p]) phi += kDamping * mu_ * (u[p] - x[p]);
  }
  return phi;
}

void Solver::barrier_gradient(Vector& out) const {
  out = gx_;
  const Vector& l = form_.lower();
  const Vector& u = form_.upper();
  for (int p = 0; p < n_; ++p) {
    if (lower_[p]) out[p] -= mu_ / (x_[p] - l[p]);
    if (upper_[p]) out[p] += mu_ / (u[p] - x_[p]);
    if (lower_[p] && !upper_[p]) out[p] += kDamping * mu_;
    if (upper_[p] && !lower_[p]) out[p] -= kDamping * mu_;
  }
}

bool Solver::evaluate_values(const Vector& x, double& f, Vector& c) {
  form_.variables(x, z_);
  f = form_.objective_scale() * nlp_.objective(z_);
  nlp_.constraints(z_, g_);
  if (!std::isfinite(f) || !g_.allFinite()) return false;
  form_.residuals(x, g_, c);
  return true;
}

bool Solver::evaluate_derivatives() {
  form_.variables(x_, z_);
  nlp_.objective_gradient(z_, grad_z_);
  nlp_.jacobian_values(z_, jacobian_.data());
  if (nlp_.has_hessian())
    nlp_.hessian_values(z_, form_.objective_scale(), form_.hessian_multipliers(y_),
                        hessian_.data());
  form_.gradient(grad_z_, gx_);
  form_.transpose_times(jacobian_, y_, jty_);
  if (!gx_.allFinite()) return false;
  for (double v : jacobian_)
    if (!std::isfinite(v)) return false;
  for (double v : hessian_)
    if (!std::isfinite(v)) return false;
  return true;
}

/// W&B eq. (5): the scaled KKT error of the barrier problem with parameter mu (0: the NLP's).
double Solver::optimality_error(double mu) const {
  const Vector& l = form_.lower();
  const Vector& u = form_.upper();
  double dual = 0.0, compl_ = 0.0, bound_sum = 0.0;
  int bounds = 0;
  for (int p = 0; p < n_; ++p) {
    double r = gx_[p] + jty_[p] - zl_[p] + zu_[p];
    dual = std::max(dual, std::abs(r));
    if (lower_[p]) {
      compl_ = std::max(compl_, std::abs((x_[p] - l[p]) * zl_[p] - mu));
      bound_sum += zl_[p];
      ++bounds;
    }
    if (upper_[p]) {
      compl_ = std::max(compl_, std::abs((u[p] - x_[p]) * zu_[p] - mu));
      bound_sum += zu_[p];
      ++bounds;
    }
  }
  const double s_d =
      std::max(kScaleMax, (y_.lpNorm<1>() + bound_sum) / std::max(1, m_ + bounds)) / kScaleMax;
  const double s_c = std::max(kScaleMax, bound_sum / std::max(1, bounds)) / kScaleMax;
  return std::max({dual / s_d, c_.lpNorm<Eigen::Infinity>(), compl_ / s_c});
}

void Solver::initialize(const NlpPoint& start) {
  const Vector& l = form_.lower();
  const Vector& u = form_.upper();
  lower_.assign(static_cast<std::size_t>(n_), 0);
  upper_.assign(static_cast<std::size_t>(n_), 0);
  for (int p = 0; p < n_; ++p) {
    lower_[p] = std::isfinite(l[p]);
    upper_[p] = std::isfinite(u[p]);
  }
  const bool warm = settings_.warm_start && start.multipliers.size() == m_ &&
                    start.bound_lower.size() == nlp_.variable_count() &&
                    start.bound_upper.size() == nlp_.variable_count();
  Vector g(m_);
  form_.scale_at(start.z);
  nlp_.constraints(start.z, g);
  x_ = form_.primal_of(start.z, g);
  const double push = warm ? kWarmBoundPush : kBoundPush;
  for (int p = 0; p < n_; ++p) {
    // W&B eq. (17): κ₁ max(1, |bound|) inside, but at most κ₂ of the range.
    double pl = push * std::max(1.0, std::abs(l[p])), pu = push * std::max(1.0, std::abs(u[p]));
    if (lower_[p] && upper_[p]) {
      pl = std::min(pl, push * (u[p] - l[p]));
      pu = std::min(pu, push * (u[p] - l[p]));
    }
    if (!std::isfinite(x_[p])) x_[p] = lower_[p] ? l[p] + pl : (upper_[p] ? u[p] - pu : 0.0);
    if (lower_[p]) x_[p] = std::max(x_[p], l[p] + pl);
    if (upper_[p]) x_[p] = std::min(x_[p], u[p] - pu);
  }
  y_ = warm ? form_.scaled_multipliers(start.multipliers) : Vector::Zero(m_);
  zl_.setZero(n_);
  zu_.setZero(n_);
  for (int p = 0; p < n_; ++p) {
    if (lower_[p]) zl_[p] = 1.0;
    if (upper_[p]) zu_[p] = 1.0;
  }
  if (warm) {
    for (int j = 0; j < nlp_.variable_count(); ++j) {
      const int p = form_.primal_of_variable(j);
      if (p < 0) continue;
      const double d = form_.objective_scale();
      if (lower_[p]) zl_[p] = std::max(d * start.bound_lower[j], kWarmBoundPush);
      if (upper_[p]) zu_[p] = std::max(d * start.bound_upper[j], kWarmBoundPush);
    }
    // A slack's dual residual is −y − z_l + z_u = 0.
    for (int s = 0; s < form_.slacks(); ++s) {
      const int p = form_.free_variables() + s;
      const double yr = y_[form_.row_of_slack(s)];
      if (lower_[p]) zl_[p] = std::max(-yr, kWarmBoundPush);
      if (upper_[p]) zu_[p] = std::max(yr, kWarmBoundPush);
    }
  }
  mu_ = warm ? kMuWarm : kMuInitial;
}

/// The Newton step at the current iterate, with W&B Algorithm IC's regularization: δ_w = 0
/// first, then from 1e-4 (or a third of the last one) ×100 the first time and ×8 after, until
/// K has n positive and m negative pivots (then dx descends on the barrier problem where J's
/// null space meets it); δ_c where a pivot is exactly zero.
bool Solver::compute_step() {
  const Vector& l = form_.lower();
  const Vector& u = form_.upper();
  kkt_.clear();
  if (nlp_.has_hessian()) {
    for (std::size_t k = 0; k < hessian_.size(); ++k)
      if (const int e = form_.hessian_entry(k); e >= 0) kkt_.add(e, hessian_[k]);
  }
  for (std::size_t k = 0; k < jacobian_.size(); ++k)
    if (const int e = form_.jacobian_entry(k); e >= 0)
      kkt_.add(e, form_.jacobian_scale(k) * jacobian_[k]);
  for (int s = 0; s < form_.slacks(); ++s) kkt_.add(form_.slack_entry(s), -1.0);
  for (int p = 0; p < n_; ++p) {
    double sigma = 0.0;
    if (lower_[p]) sigma += zl_[p] / (x_[p] - l[p]);
    if (upper_[p]) sigma += zu_[p] / (u[p] - x_[p]);
    kkt_.add_diagonal(p, sigma);
  }
  double delta_c = 0.0;
  delta_w_ = 0.0;
  Vector grad_phi;
  for (;;) {
    if (kkt_.factorize(delta_w_, delta_c)) {
      barrier_gradient(grad_phi);
      rhs_.head(n_) = -(grad_phi + jty_);
      rhs_.tail(m_) = -c_;
      last_residual_ = kkt_.solve(rhs_, d_);
      dx_ = d_.head(n_);
      dy_ = d_.tail(m_);
      const Inertia in = kkt_.inertia();
      // Inaccurate: even K + ε's own solve is poor (pivot growth), or K itself is singular
      // along the step (then the step only follows the ε regularization, ~1/ε long).
      const bool accurate = last_residual_ <= kInaccurateSolve &&
                            !(kkt_.regularized() && kkt_.unregularized_residual() > 0.5);
      if (in.positive == n_ && in.negative == m_ && accurate) {
        if (delta_w_ > 0) delta_w_last_ = delta_w_;
        bound_steps(mu_);
        return true;
      }
      // A solve the factor cannot make accurate (pivot growth on a nearly singular K): K
      // is regularized as for a wrong inertia, δ_c too (IPOPT does the same when its linear
      // solver reports an inaccurate solve and pivoting cannot help).
      if (!accurate && delta_c == 0.0) delta_c = 1e-8 * std::pow(mu_, 0.25);
    } else if (delta_c == 0.0) {
      delta_c = 1e-8 * std::pow(mu_, 0.25);  // an exactly zero pivot: K is singular
      continue;
    }
    if (delta_w_ == 0.0)
      delta_w_ = delta_w_last_ == 0.0 ? kDeltaW0 : std::max(kDeltaWMin, kShrink * delta_w_last_);
    else
      delta_w_ *= delta_w_last_ == 0.0 ? kGrowFirst : kGrow;
    if (delta_w_ > kDeltaWMax) return false;
  }
}

/// The largest α ≤ 1 with v + α dv ≥ (1 − τ) v for the components that have a bound (W&B eq. 15).
double Solver::fraction_to_boundary(const Vector& v, const Vector& dv, double tau,
                                    bool primal) const {
  const Vector& l = form_.lower();
  const Vector& u = form_.upper();
  double alpha = 1.0;
  for (int p = 0; p < n_; ++p) {
    if (primal) {
      if (lower_[p] && dv[p] < 0) alpha = std::min(alpha, -tau * (v[p] - l[p]) / dv[p]);
      if (upper_[p] && dv[p] > 0) alpha = std::min(alpha, tau * (u[p] - v[p]) / dv[p]);
    } else if (dv[p] < 0 && v[p] > 0) {
      alpha = std::min(alpha, -tau * v[p] / dv[p]);
    }
  }
  return alpha;
}

/// W&B Algorithm A, steps: backtracking on the filter, with second-order corrections
/// when the full step increases the infeasibility. On success the iterate has moved.
bool Solver::line_search(double tau) {
  const double theta0 = theta(c_);
  const double phi0 = barrier(x_, f_);
  Vector grad_phi;
  barrier_gradient(grad_phi);
  const double dphi = grad_phi.dot(dx_);
  const double alpha_max = fraction_to_boundary(x_, dx_, tau, true);
  double alpha_min = kGammaTheta;
  if (dphi < 0) {
    alpha_min = std::min(alpha_min, kGammaPhi * theta0 / -dphi);
    if (theta0 <= theta_min_)
      alpha_min = std::min(
          alpha_min, kSwitchDelta * std::pow(theta0, kSwitchSTheta) / std::pow(-dphi, kSwitchSPhi));
  }
  // Never 0 (θ₀ = 0 without rows, or pow under/overflow): a step shorter than rounding moves
  // nothing, and halving towards it would not end.
  const double null_step =
      std::numeric_limits<double>::epsilon() * (1.0 + x_.lpNorm<Eigen::Infinity>());
  alpha_min = std::max(kGammaAlpha * alpha_min,
                       null_step / std::max(dx_.lpNorm<Eigen::Infinity>(), null_step));
  Vector x_trial(n_), c_trial(m_), dx_soc, c_soc;
  double f_trial = 0.0;
  // Is (θ, φ) at the trial point acceptable for a step of length alpha? f_type says whether the
  // step was judged by the objective (Armijo) rather than by the filter's margins.
  auto acceptable = [&](double alpha, double theta_t, double phi_t, bool& f_type) {
    if (!filter_.acceptable(theta_t, phi_t)) return false;
    const bool switching = dphi < 0 && alpha * std::pow(-dphi, kSwitchSPhi) >
                                           kSwitchDelta * std::pow(theta0, kSwitchSTheta);
    f_type = theta0 <= theta_min_ && switching;
    if (f_type) return phi_t <= phi0 + kEta * alpha * dphi;
    return theta_t <= (1 - kGammaTheta) * theta0 || phi_t <= phi0 - kGammaPhi * theta0;
  };
  auto accept = [&](double alpha, const Vector& x_new, double f_new, const Vector& c_new,
                    bool f_type) {
    if (!f_type) filter_.add((1 - kGammaTheta) * theta0, phi0 - kGammaPhi * theta0);
    move_multipliers(alpha, tau);
    x_ = x_new;
    f_ = f_new;
    c_ = c_new;
  };
  double alpha = alpha_max;
  for (int trial = 0; alpha >= alpha_min && !deadline_.passed(); ++trial, alpha *= 0.5) {
    x_trial = x_ + alpha * dx_;
    bool f_type = false;
    if (!evaluate_values(x_trial, f_trial, c_trial)) continue;
    const double theta_t = theta(c_trial), phi_t = barrier(x_trial, f_trial);
    if (acceptable(alpha, theta_t, phi_t, f_type)) {
      accept(alpha, x_trial, f_trial, c_trial, f_type);
      last_step_kind_ = f_type ? 'f' : 'h';
      return true;
    }
    if (trial > 0 || theta_t < theta0) continue;
    // Second-order correction (W&B §2.4): the step that also removes c's curvature.
    c_soc = alpha * c_ + c_trial;
    double theta_old = theta0, theta_soc = theta_t;
    for (int k = 0; k < kMaxSoc; ++k) {
      rhs_.head(n_) = -(grad_phi + jty_);
      rhs_.tail(m_) = -c_soc;
      kkt_.solve(rhs_, d_);
      dx_soc = d_.head(n_);
      const double alpha_soc = fraction_to_boundary(x_, dx_soc, tau, true);
      x_trial = x_ + alpha_soc * dx_soc;
      if (!evaluate_values(x_trial, f_trial, c_trial)) break;
      theta_soc = theta(c_trial);
      const double phi_soc = barrier(x_trial, f_trial);
      if (acceptable(alpha, theta_soc, phi_soc, f_type)) {
        // The corrected direction is a whole primal–dual step: its dy and dz (IPOPT).
        dx_ = dx_soc;
        dy_ = d_.tail(m_);
        bound_steps(mu_);
        accept(alpha_soc, x_trial, f_trial, c_trial, f_type);
        last_step_kind_ = 's';
        return true;
      }
      if (theta_soc > kKappaSoc * theta_old) break;
      theta_old = theta_soc;
      c_soc = alpha_soc * c_soc + c_trial;
    }
  }
  return false;
}

/// A stationary point of the violation ½‖c‖² over the bounds, with c well above the tolerance:
/// the constraints cannot be met near here (W&B §3.3: what their restoration phase detects).
bool Solver::locally_infeasible() const {
  const double violation = c_.lpNorm<Eigen::Infinity>();
  if (violation <= std::max(1e-4, 1e3 * settings_.tolerance)) return false;
  Vector grad;
  form_.transpose_times(jacobian_, c_, grad);
  const Vector& l = form_.lower();
  const Vector& u = form_.upper();
  double projected = 0.0;
  for (int p = 0; p < n_; ++p) {
    const double scale = 1.0 + std::abs(x_[p]);
    const bool at_lower = lower_[p] && x_[p] - l[p] <= 1e-6 * scale;
    const bool at_upper = upper_[p] && u[p] - x_[p] <= 1e-6 * scale;
    if ((at_lower && grad[p] > 0) || (at_upper && grad[p] < 0)) continue;
    projected = std::max(projected, std::abs(grad[p]));
  }
  return projected <= 1e-6 * violation * std::max(1.0, violation);
}

/// y along the primal step length, the bound multipliers along their own (W&B eq. 14).
void Solver::move_multipliers(double alpha, double tau) {
  const double alpha_z = std::min(fraction_to_boundary(zl_, dzl_, tau, false),
                                  fraction_to_boundary(zu_, dzu_, tau, false));
  y_ += alpha * dy_;
  zl_ += alpha_z * dzl_;
  zu_ += alpha_z * dzu_;
  last_alpha_primal_ = alpha;
  last_alpha_dual_ = alpha_z;
}

/// The bound multipliers' steps for the primal step dx_ at barrier parameter mu (W&B eq. 12).
void Solver::bound_steps(double mu) {
  const Vector& l = form_.lower();
  const Vector& u = form_.upper();
  for (int p = 0; p < n_; ++p) {
    dzl_[p] = lower_[p] ? (mu - zl_[p] * dx_[p]) / (x_[p] - l[p]) - zl_[p] : 0.0;
    dzu_[p] = upper_[p] ? (mu + zu_[p] * dx_[p]) / (u[p] - x_[p]) - zu_[p] : 0.0;
  }
}

/// The step is a ray of unboundedness: no bound blocks it, it keeps c (J v = 0) and the
/// curvature (W v = 0) unchanged, and F falls along it. On a QP that proves F unbounded below
/// (elsewhere W v = 0 at one point proves nothing, so only QPs are checked); it is checked only
/// where K is singular along the step (nothing else stops such a ray).
bool Solver::unbounded_ray() const {
  const double size = dx_.lpNorm<Eigen::Infinity>();
  if (!(size > 0.0) || !std::isfinite(size)) return false;
  const Vector v = dx_ / size;
  for (int p = 0; p < n_; ++p)
    if ((v[p] < -1e-12 && lower_[p]) || (v[p] > 1e-12 && upper_[p])) return false;
  if (gx_.dot(v) >= -1e-10) return false;
  Vector jv = Vector::Zero(m_);
  const auto& js = nlp_.jacobian_structure();
  for (std::size_t k = 0; k < js.size(); ++k)
    if (const int col = form_.primal_of_variable(js[k].col); col >= 0)
      jv[js[k].row] += form_.jacobian_scale(k) * jacobian_[k] * v[col];
  for (int sl = 0; sl < form_.slacks(); ++sl)
    jv[form_.row_of_slack(sl)] -= v[form_.free_variables() + sl];
  if (jv.lpNorm<Eigen::Infinity>() > 1e-10) return false;
  Vector wv = Vector::Zero(n_);
  const auto& hs = nlp_.hessian_structure();
  for (std::size_t k = 0; nlp_.has_hessian() && k < hs.size(); ++k) {
    const int a = form_.primal_of_variable(hs[k].row), b = form_.primal_of_variable(hs[k].col);
    if (a < 0 || b < 0) continue;
    wv[a] += hessian_[k] * v[b];
    if (a != b) wv[b] += hessian_[k] * v[a];
  }
  return wv.lpNorm<Eigen::Infinity>() <= 1e-10;
}

void Solver::log_iteration(double mu, double alpha_du, double alpha_pr, char kind) const {
  if (settings_.print_level < 5) return;
  if (iteration_ % 10 == 0)
    std::printf(
        "iter    objective    inf_pr   inf_du lg(mu) lg(rg) alpha_du alpha_pr ls  kkt_res\n");
  double dual = 0.0;
  for (int p = 0; p < n_; ++p) dual = std::max(dual, std::abs(gx_[p] + jty_[p] - zl_[p] + zu_[p]));
  std::printf("%4d %14.7e %8.2e %8.2e %6.1f %6.1f %8.2e %8.2e %c %8.2e\n", iteration_, f_,
              c_.lpNorm<Eigen::Infinity>(), dual, std::log10(mu),
              delta_w_ > 0 ? std::log10(delta_w_) : -99.0, alpha_du, alpha_pr, kind,
              last_residual_);
}

NlpResult Solver::finish(ocp::Status status, std::string message) {
  NlpResult out;
  out.status = status;
  out.message = std::move(message);
  out.iterations = iteration_;
  form_.variables(x_, out.point.z);
  // The iteration ran on bounds relaxed by 1e-8 (SlackForm); the answer keeps the NLP's own
  // (IPOPT's honor_original_bounds).
  Vector z_lo, z_hi;
  nlp_.variable_bounds(z_lo, z_hi);
  out.point.z = out.point.z.cwiseMax(z_lo).cwiseMin(z_hi);
  out.point.multipliers = form_.unscaled_multipliers(y_);
  nlp_.objective_gradient(out.point.z, grad_z_);
  form_.bound_multipliers(zl_, zu_, grad_z_, jacobian_, y_, out.point.bound_lower,
                          out.point.bound_upper);
  out.objective = nlp_.objective(out.point.z);
  return out;
}

NlpResult Solver::run(const NlpPoint& start) {
  if (start.z.size() != nlp_.variable_count()) {
    NlpResult out;
    out.message = "interior point: the start has the wrong number of variables";
    return out;
  }
  initialize(start);
  if (!evaluate_values(x_, f_, c_) || !evaluate_derivatives()) {
    NlpResult out;
    out.message = "interior point: a model evaluation at the start returned NaN/Inf";
    return out;
  }
  const double theta_start = theta(c_);
  theta_max_ = 1e4 * std::max(1.0, theta_start);
  theta_min_ = 1e-4 * std::max(1.0, theta_start);
  filter_.reset(theta_max_);
  dx_.resize(n_);
  dy_.resize(m_);
  dzl_.resize(n_);
  dzu_.resize(n_);
  rhs_.resize(n_ + m_);
  const double mu_min = settings_.tolerance / 100;
  int acceptable_count = 0, filter_resets = 0, tiny_at_floor = 0;
  const Vector& l = form_.lower();
  const Vector& u = form_.upper();
  last_step_kind_ = ' ';
  for (iteration_ = 0;; ++iteration_) {
    const double error = optimality_error(0.0);
    log_iteration(mu_, last_alpha_dual_, last_alpha_primal_, last_step_kind_);
    if (settings_.run.progress) {
      ocp::Progress progress;
      progress.evaluations = iteration_;
      progress.best = -f_ / form_.objective_scale();
      progress.best_feasible = form_.unscaled_violation(c_) <= settings_.tolerance;
      progress.remaining_s = settings_.run.deadline.remaining_s();
      settings_.run.progress(progress);
    }
    if (error <= settings_.tolerance) return finish(ocp::Status::converged, "");
    acceptable_count = error <= kAcceptableTolerance ? acceptable_count + 1 : 0;
    if (acceptable_count >= kAcceptableIterations)
      return finish(ocp::Status::converged, "interior point: solved to acceptable level only");
    if (deadline_.passed())
      return finish(ocp::Status::time_limit, "interior point: stopped at the deadline");
    if (iteration_ >= settings_.max_iterations)
      return finish(ocp::Status::max_iterations, "interior point: iteration limit reached");
    if (x_.lpNorm<Eigen::Infinity>() > kDivergence)
      return finish(ocp::Status::failed,
                    "interior point: diverging iterates (is the problem unbounded?)");
    // The barrier problem is solved well enough: a smaller μ (W&B eq. 7), maybe several times.
    while (mu_ > mu_min && optimality_error(mu_) <= kKappaEpsilon * mu_) {
      mu_ = std::max(mu_min, std::min(kKappaMu * mu_, std::pow(mu_, kThetaMu)));
      filter_.reset(theta_max_);
    }
    if (!compute_step())
      return finish(ocp::Status::failed,
                    "interior point: no regularization gave the Newton "
                    "matrix the right inertia or curvature");
    if (nlp_.is_quadratic() && kkt_.regularized() && unbounded_ray())
      return finish(ocp::Status::failed,
                    "interior point: unbounded, the objective falls without "
                    "limit along a feasible ray");
    const double tau = std::max(kTauMin, 1.0 - mu_);
    // A step below rounding at a (nearly) feasible point: nothing left to gain at this μ.
    const bool tiny = (dx_.cwiseAbs().array() / (1.0 + x_.cwiseAbs().array())).maxCoeff() <
                          10 * std::numeric_limits<double>::epsilon() &&
                      c_.lpNorm<Eigen::Infinity>() <= settings_.tolerance;
    if (tiny && mu_ <= mu_min && ++tiny_at_floor > 1) {
      // Twice at the smallest μ: the search direction is too small to move (IPOPT stops too).
      return optimality_error(0.0) <= kAcceptableTolerance
                 ? finish(ocp::Status::converged,
                          "interior point: solved to acceptable level only (steps below rounding)")
                 : finish(ocp::Status::failed, "interior point: search direction too small");
    }
    if (tiny) {
      // Take the step and let μ fall (W&B §3.9).
      const double alpha = fraction_to_boundary(x_, dx_, tau, true);
      x_ += alpha * dx_;
      move_multipliers(alpha, tau);
      if (!evaluate_values(x_, f_, c_))
        return finish(ocp::Status::failed, "interior point: a model evaluation returned NaN/Inf");
      if (mu_ > mu_min) {
        mu_ = std::max(mu_min, std::min(kKappaMu * mu_, std::pow(mu_, kThetaMu)));
        filter_.reset(theta_max_);
      }
      last_step_kind_ = 't';
    } else {
      bool moved = line_search(tau);
      if (!moved && !filter_.empty() && filter_resets < kMaxFilterResets) {
        ++filter_resets;  // a stale filter may block every step (IPOPT's max_filter_resets)
        filter_.reset(theta_max_);
        moved = line_search(tau);
      }
      if (!moved && locally_infeasible())
        return finish(ocp::Status::infeasible,
                      "interior point: the constraints cannot be met (the violation is at a "
                      "stationary point of its own)");
      if (!moved) return finish(ocp::Status::failed, "interior point: the line search failed");
    }
    // Bound multipliers stay within a factor κ_Σ of μ / (distance to the bound) (W&B eq. 16).
    for (int p = 0; p < n_; ++p) {
      if (lower_[p]) {
        const double s = x_[p] - l[p];
        zl_[p] = std::clamp(zl_[p], mu_ / (kKappaSigma * s), kKappaSigma * mu_ / s);
      }
      if (upper_[p]) {
        const double s = u[p] - x_[p];
        zu_[p] = std::clamp(zu_[p], mu_ / (kKappaSigma * s), kKappaSigma * mu_ / s);
      }
    }
    if (!evaluate_derivatives())
      return finish(ocp::Status::failed, "interior point: a model derivative returned NaN/Inf");
  }
}

}  // namespace

NlpResult solve_interior_point(const Nlp& nlp, const NlpPoint& start, const NlpSettings& settings) {
  NlpResult out;
  try {
    Solver solver(nlp, settings);
    out = solver.run(start);
  } catch (const std::exception& e) {
    out.status = ocp::Status::failed;
    out.message = std::string("interior point: ") + e.what();
  }
  out.solver = "internal";
  return out;
}

}  // namespace vsaopt::nlp
