#include "vsaopt/collocation/hermite_simpson.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace vsaopt::collocation {
namespace {

constexpr double kInfinity = 1e20;  // IPOPT reads |bound| ≥ 1e19 as none

/// A point is pushing against its branch if its event constraint is this close to active and
/// carries a multiplier this large (IPOPT keeps inequalities ~1e-9 inside at convergence).
constexpr double kActiveSlack = 1e-6;
constexpr double kSignificantMultiplier = 1e-8;

}  // namespace

HermiteSimpson::HermiteSimpson(const ocp::Problem& problem, const model::JointModel& model,
                               Mesh mesh, std::vector<model::Mode> modes, double smoothing,
                               StateBoundMargin margin)
    : HermiteSimpson(std::make_shared<JointTranscription>(problem, model, margin), std::move(mesh),
                     std::move(modes), smoothing) {}

HermiteSimpson::HermiteSimpson(std::shared_ptr<const Transcription> problem, Mesh mesh,
                               std::vector<model::Mode> modes, double smoothing)
    : problem_(std::move(problem)),
      model_(problem_->dynamics()),
      mesh_(std::move(mesh)),
      modes_(std::move(modes)),
      tau_(mesh_.point_fractions()),
      n_(model_.state_dim()),
      m_(model_.input_dim()),
      stride_(n_ + m_),
      points_(static_cast<int>(tau_.size())),
      free_final_time_(problem_->final_time_range().has_value()),
      final_time_(problem_->final_time()),
      u_lo_(m_),
      u_hi_(m_),
      initial_(problem_->initial_state()),
      deflection_rows_(problem_->deflection_rows()),
      curvature_states_(problem_->terminal_curvature_states()),
      linear_(model_.is_linear()),
      quadratic_(model_.is_linear_per_mode() && !free_final_time_ && curvature_states_.empty()),
      smoothing_(smoothing) {
  if (static_cast<int>(modes_.size()) != points_)
    throw std::invalid_argument("HermiteSimpson: one mode per collocation point expected");
  if (free_final_time_) final_time_range_ = *problem_->final_time_range();
  const std::vector<model::Range>& bounds = problem_->input_bounds();
  for (int j = 0; j < m_; ++j) {
    u_lo_[j] = bounds[static_cast<std::size_t>(j)].min;
    u_hi_[j] = bounds[static_cast<std::size_t>(j)].max;
  }
  state_lo_.setConstant(n_, points_, -kInfinity);
  state_hi_.setConstant(n_, points_, kInfinity);
  for (int p = 1; p < points_; ++p)
    problem_->state_bounds(p, points_, state_lo_.col(p), state_hi_.col(p));
  for (int p = 0; p < points_; ++p)
    for (int i = 0; i < model_.event_count(); ++i)
      if (const int s = model_.event_sign(i, modes_[static_cast<std::size_t>(p)]); s != 0)
        event_rows_.push_back({p, i, s});
  path_row0_ = 2 * n_ * mesh_.intervals();
  event_row0_ = path_row0_ + 2 * points_ * static_cast<int>(deflection_rows_.size());
  rows_ = event_row0_ + static_cast<int>(event_rows_.size());

  find_derivative_patterns();
  walk_jacobian(nullptr, [&](int r, int c, double) { jacobian_.push_back({r, c}); });

  for (int p = 0; p < points_; ++p) {
    const int base = p * stride_;
    if (!linear_)
      for (const SparseEntry& e : curvature_of(p).entries)
        hessian_.push_back({base + e.row, base + e.col});
    if (free_final_time_)
      for (int j = 0; j < stride_; ++j) hessian_.push_back({final_time_index(), base + j});
  }
  // A nonlinear objective (the throw's distance, a tip speed) at the last point's state.
  for (std::size_t a = 0; a < curvature_states_.size(); ++a)
    for (std::size_t b = 0; b <= a; ++b)
      hessian_.push_back(
          {x_index(points_ - 1, curvature_states_[a]), x_index(points_ - 1, curvature_states_[b])});
  // The smoothing term: IPOPT adds entries that repeat a position.
  for (int p = 0; p < points_; ++p)
    for (int j = 0; j < m_; ++j) {
      hessian_.push_back({u_index(p, j), u_index(p, j)});
      if (p + 1 < points_) hessian_.push_back({u_index(p + 1, j), u_index(p, j)});
    }
}

void HermiteSimpson::find_derivative_patterns() {
  // Structural zeros of [f_x f_u] are exact zeros wherever they are evaluated, so two random
  // probes per branch find the pattern; a spurious zero at both probes has probability zero.
  std::mt19937 rng(20261212);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  model::Vector f(n_);
  model::Matrix J(n_, stride_);
  for (int p = 0; p < points_; ++p) {
    const model::Mode& mode = modes_[static_cast<std::size_t>(p)];
    const auto known = std::find(pattern_modes_.begin(), pattern_modes_.end(), mode);
    if (known != pattern_modes_.end()) {
      pattern_index_.push_back(static_cast<int>(known - pattern_modes_.begin()));
      continue;
    }
    Pattern pattern = Pattern::Constant(n_, stride_, false);
    for (int probe = 0; probe < 2; ++probe) {
      model::Vector x(n_), u(m_);
      for (int i = 0; i < n_; ++i) x[i] = 0.1 * d(rng);
      for (int j = 0; j < m_; ++j) u[j] = u_lo_[j] + (u_hi_[j] - u_lo_[j]) * (0.5 + 0.4 * d(rng));
      model_.jacobians(x, u, mode, J.leftCols(n_), J.rightCols(m_));
      pattern = pattern || (J.array() != 0.0);
    }
    pattern_index_.push_back(static_cast<int>(pattern_modes_.size()));
    pattern_modes_.push_back(mode);
    patterns_.push_back(std::move(pattern));
    curvatures_.push_back(linear_ ? Curvature{} : find_curvature(mode, rng));
  }
}

HermiteSimpson::Curvature HermiteSimpson::find_curvature(const model::Mode& mode,
                                                         std::mt19937& rng) const {
  // As for the Jacobian's pattern: a Jacobian entry that depends on a variable changes when the
  // variable does, at almost every probe. Probes at five scales of the state, 0.01 to 2 (rad,
  // rad/s), since a model can be curved only in part of its state space: a measured spring's
  // table is straight beyond its knots (its curvature found only by probes within them, a table
  // of ±0.03 rad by the smallest scales), a spring law straight near rest. An entry that changes
  // only by rounding is kept (a wasted direction, never a wrong Hessian).
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  model::Matrix J0(n_, stride_), J1(n_, stride_);
  Pattern depends = Pattern::Constant(stride_, stride_, false);  // (direction, column of J)
  for (const double scale : {0.01, 0.03, 0.1, 0.5, 2.0}) {
    Vector z(stride_);
    for (int i = 0; i < n_; ++i) z[i] = scale * d(rng);
    for (int j = 0; j < m_; ++j)
      z[n_ + j] = u_lo_[j] + (u_hi_[j] - u_lo_[j]) * (0.5 + 0.4 * d(rng));
    model_.jacobians(z.head(n_), z.tail(m_), mode, J0.leftCols(n_), J0.rightCols(m_));
    for (int a = 0; a < stride_; ++a) {
      Vector moved = z;
      moved[a] += a < n_ ? scale * (0.3 + 0.2 * d(rng))
                         : 0.05 * (u_hi_[a - n_] - u_lo_[a - n_]) * (1.0 + 0.5 * d(rng));
      model_.jacobians(moved.head(n_), moved.tail(m_), mode, J1.leftCols(n_), J1.rightCols(m_));
      depends.row(a) = depends.row(a) || (J1.array() != J0.array()).colwise().any();
    }
  }
  Curvature c;
  c.column_of.assign(static_cast<std::size_t>(stride_), -1);
  for (int a = 0; a < stride_; ++a)
    if (depends.row(a).any()) {
      c.column_of[static_cast<std::size_t>(a)] = static_cast<int>(c.directions.size());
      c.directions.push_back(a);
    }
  for (int i = 0; i < stride_; ++i)
    for (int j = 0; j <= i; ++j)
      if (depends(i, j) || depends(j, i)) c.entries.push_back({i, j});
  return c;
}

int HermiteSimpson::variable_count() const {
  return points_ * stride_ + (free_final_time_ ? 1 : 0);
}

double HermiteSimpson::final_time(const Vector& z) const {
  return free_final_time_ ? z[final_time_index()] : final_time_;
}

void HermiteSimpson::variable_bounds(Vector& lo, Vector& hi) const {
  lo.setConstant(variable_count(), -kInfinity);
  hi.setConstant(variable_count(), kInfinity);
  for (int p = 0; p < points_; ++p)
    for (int j = 0; j < m_; ++j) {
      lo[u_index(p, j)] = u_lo_[j];
      hi[u_index(p, j)] = u_hi_[j];
    }
  for (int p = 1; p < points_; ++p) {
    lo.segment(x_index(p, 0), n_) = state_lo_.col(p);
    hi.segment(x_index(p, 0), n_) = state_hi_.col(p);
  }
  for (int i = 0; i < n_; ++i) lo[x_index(0, i)] = hi[x_index(0, i)] = initial_[i];  // at rest
  if (free_final_time_) {
    lo[final_time_index()] = final_time_range_.min;
    hi[final_time_index()] = final_time_range_.max;
  }
}

void HermiteSimpson::constraint_bounds(Vector& lo, Vector& hi) const {
  lo.setZero(rows_);
  hi.setZero(rows_);
  for (int r = 0; r < points_ * static_cast<int>(deflection_rows_.size()); ++r) {
    lo[path_row0_ + 2 * r] = -kInfinity;     // φ − φ_max(s) ≤ 0
    hi[path_row0_ + 2 * r + 1] = kInfinity;  // φ + φ_max(s) ≥ 0
  }
  for (std::size_t r = 0; r < event_rows_.size(); ++r)
    hi[event_row0_ + static_cast<int>(r)] = kInfinity;  // sign · g ≥ 0
}

double HermiteSimpson::final_objective(const Vector& z) const {
  return problem_->terminal(z.segment(x_index(points_ - 1, 0), n_));
}

double HermiteSimpson::objective(const Vector& z) const {
  double smoothing = 0.0;
  for (int p = 0; p + 1 < points_; ++p)
    for (int j = 0; j < m_; ++j) {
      const double d = (z[u_index(p + 1, j)] - z[u_index(p, j)]) / (u_hi_[j] - u_lo_[j]);
      smoothing += d * d;
    }
  return -final_objective(z) + smoothing_ * smoothing;
}

void HermiteSimpson::objective_gradient(const Vector& z, Vector& gradient) const {
  gradient.setZero(variable_count());
  model::Vector terminal(n_);
  problem_->terminal(z.segment(x_index(points_ - 1, 0), n_), &terminal);
  gradient.segment(x_index(points_ - 1, 0), n_) = -terminal;
  for (int p = 0; p + 1 < points_; ++p)
    for (int j = 0; j < m_; ++j) {
      const double r = u_hi_[j] - u_lo_[j];
      const double d = 2.0 * smoothing_ * (z[u_index(p + 1, j)] - z[u_index(p, j)]) / (r * r);
      gradient[u_index(p + 1, j)] += d;
      gradient[u_index(p, j)] -= d;
    }
}

void HermiteSimpson::point_derivatives(const Vector& z, int p, model::VectorRef f,
                                       model::MatrixRef fx, model::MatrixRef fu) const {
  const auto x = z.segment(x_index(p, 0), n_);
  const auto u = z.segment(u_index(p, 0), m_);
  const model::Mode& mode = modes_[static_cast<std::size_t>(p)];
  model_.f_and_jacobians(x, u, mode, f, fx, fu);
}

void HermiteSimpson::constraints(const Vector& z, Vector& g) const {
  g.resize(rows_);
  const double tf = final_time(z);
  model::Matrix f(n_, points_);
  for (int p = 0; p < points_; ++p) {
    model_.f(z.segment(x_index(p, 0), n_), z.segment(u_index(p, 0), m_),
             modes_[static_cast<std::size_t>(p)], f.col(p));
  }
  for (int k = 0; k < mesh_.intervals(); ++k) {
    const int a = 2 * k, m = a + 1, b = a + 2;
    const double h = tf * mesh_.fractions[static_cast<std::size_t>(k)];
    const auto xa = z.segment(x_index(a, 0), n_), xm = z.segment(x_index(m, 0), n_),
               xb = z.segment(x_index(b, 0), n_);
    g.segment(2 * n_ * k, n_) = xb - xa - h / 6.0 * (f.col(a) + 4.0 * f.col(m) + f.col(b));
    g.segment(2 * n_ * k + n_, n_) = xm - 0.5 * (xa + xb) - h / 8.0 * (f.col(a) - f.col(b));
  }
  const int rows = static_cast<int>(deflection_rows_.size());
  for (int p = 0; p < points_; ++p)
    for (int d = 0; d < rows; ++d) {
      const DeflectionRow& row = deflection_rows_[static_cast<std::size_t>(d)];
      const double phi = z[x_index(p, row.theta)] - z[x_index(p, row.q)];
      // Not at p = 0: the start is fixed (at rest, perhaps holding gravity), and a margin
      // there could exclude it.
      const double limit = row.limit.at(stiffness_of(row, z, p)) - (p > 0 ? row.margin : 0.0);
      g[path_row0_ + 2 * (p * rows + d)] = phi - limit;
      g[path_row0_ + 2 * (p * rows + d) + 1] = phi + limit;
    }
  model::Vector ev(model_.event_count());
  for (std::size_t r = 0; r < event_rows_.size(); ++r) {
    const EventRow& e = event_rows_[r];
    model_.events(z.segment(x_index(e.point, 0), n_), z.segment(u_index(e.point, 0), m_),
                  modes_[static_cast<std::size_t>(e.point)], ev);
    g[event_row0_ + static_cast<int>(r)] = e.sign * ev[e.event];
  }
}

/// Emits the Jacobian's entries (row, column, value) in one fixed order, so structure and values
/// cannot drift apart; with z == nullptr the values are meaningless (structure pass).
template <class Emit>
void HermiteSimpson::walk_jacobian(const Vector* z, Emit&& emit) const {
  const double tf = z ? final_time(*z) : final_time_;
  std::vector<model::Matrix> jac(static_cast<std::size_t>(points_),
                                 model::Matrix::Zero(n_, stride_));
  model::Matrix f = model::Matrix::Zero(n_, points_);
  if (z) {
    for (int p = 0; p < points_; ++p) {
      model::Matrix& J = jac[static_cast<std::size_t>(p)];
      point_derivatives(*z, p, f.col(p), J.leftCols(n_), J.rightCols(m_));
    }
  }
  const int tf_col = final_time_index();
  for (int k = 0; k < mesh_.intervals(); ++k) {
    const int a = 2 * k, m = a + 1, b = a + 2;
    const double w = mesh_.fractions[static_cast<std::size_t>(k)];
    const double h = tf * w;
    const model::Matrix &Ja = jac[static_cast<std::size_t>(a)],
                        &Jm = jac[static_cast<std::size_t>(m)],
                        &Jb = jac[static_cast<std::size_t>(b)];
    const Pattern &Pa = pattern_of(a), &Pm = pattern_of(m), &Pb = pattern_of(b);
    for (int i = 0; i < n_; ++i) {  // Simpson rows
      const int r = 2 * n_ * k + i;
      for (int c = 0; c < stride_; ++c)
        if (Pa(i, c) || c == i)
          emit(r, a * stride_ + c, -h / 6.0 * Ja(i, c) - (c == i ? 1.0 : 0.0));
      for (int c = 0; c < stride_; ++c)
        if (Pm(i, c)) emit(r, m * stride_ + c, -4.0 * h / 6.0 * Jm(i, c));
      for (int c = 0; c < stride_; ++c)
        if (Pb(i, c) || c == i)
          emit(r, b * stride_ + c, -h / 6.0 * Jb(i, c) + (c == i ? 1.0 : 0.0));
      if (tf_col >= 0) emit(r, tf_col, -w / 6.0 * (f(i, a) + 4.0 * f(i, m) + f(i, b)));
    }
    for (int i = 0; i < n_; ++i) {  // Hermite rows
      const int r = 2 * n_ * k + n_ + i;
      for (int c = 0; c < stride_; ++c)
        if (Pa(i, c) || c == i)
          emit(r, a * stride_ + c, -h / 8.0 * Ja(i, c) - (c == i ? 0.5 : 0.0));
      emit(r, m * stride_ + i, 1.0);
      for (int c = 0; c < stride_; ++c)
        if (Pb(i, c) || c == i) emit(r, b * stride_ + c, h / 8.0 * Jb(i, c) - (c == i ? 0.5 : 0.0));
      if (tf_col >= 0) emit(r, tf_col, -w / 8.0 * (f(i, a) - f(i, b)));
    }
  }
  const int rows = static_cast<int>(deflection_rows_.size());
  for (int p = 0; p < points_; ++p)
    for (int d = 0; d < rows; ++d) {
      const DeflectionRow& row = deflection_rows_[static_cast<std::size_t>(d)];
      const bool adjustable = row.stiffness_input >= 0;
      const double slope = z && adjustable ? row.limit.slope(stiffness_of(row, *z, p)) : 0.0;
      for (int side = 0; side < 2; ++side) {  // φ ∓ φ_max(s)
        const int r = path_row0_ + 2 * (p * rows + d) + side;
        emit(r, x_index(p, row.theta), 1.0);
        emit(r, x_index(p, row.q), -1.0);
        if (adjustable) emit(r, u_index(p, row.stiffness_input), side == 0 ? -slope : slope);
      }
    }
  const int ne = model_.event_count();
  model::Matrix gx = model::Matrix::Zero(ne, n_), gu = model::Matrix::Zero(ne, m_);
  for (std::size_t q = 0; q < event_rows_.size(); ++q) {
    const EventRow& e = event_rows_[q];
    if (z)
      model_.event_jacobians(z->segment(x_index(e.point, 0), n_),
                             z->segment(u_index(e.point, 0), m_),
                             modes_[static_cast<std::size_t>(e.point)], gx, gu);
    const int r = event_row0_ + static_cast<int>(q);
    for (int c = 0; c < n_; ++c) emit(r, x_index(e.point, c), e.sign * gx(e.event, c));
    for (int c = 0; c < m_; ++c) emit(r, u_index(e.point, c), e.sign * gu(e.event, c));
  }
}

void HermiteSimpson::jacobian_values(const Vector& z, double* values) const {
  std::size_t k = 0;
  walk_jacobian(&z, [&](int, int, double v) { values[k++] = v; });
}

void HermiteSimpson::hessian_values(const Vector& z, double objective_factor,
                                    const Vector& multipliers, double* values) const {
  // The path and event constraints are linear in z (the table limit is piecewise linear), so
  // besides the objective's smoothing term only the dynamics contribute: L ⊃ −t_f Σ_j W_jᵀ f(z_j),
  // with W_j collecting each point's Simpson (α) and Hermite (β) multipliers.
  const double tf = final_time(z);
  model::Matrix W = model::Matrix::Zero(n_, points_);
  for (int k = 0; k < mesh_.intervals(); ++k) {
    const double w = mesh_.fractions[static_cast<std::size_t>(k)];
    const auto alpha = multipliers.segment(2 * n_ * k, n_);
    const auto beta = multipliers.segment(2 * n_ * k + n_, n_);
    W.col(2 * k) += w * (alpha / 6.0 + beta / 8.0);
    W.col(2 * k + 1) += w * (4.0 / 6.0) * alpha;
    W.col(2 * k + 2) += w * (alpha / 6.0 - beta / 8.0);
  }
  model::Matrix J(n_, stride_);
  // G(z_j) = [f_x f_u]ᵀ W_j, the gradient of W_jᵀ f.
  auto gradient_of_weighted_f = [&](const Vector& zz, int p) {
    const auto x = zz.segment(x_index(p, 0), n_);
    const auto u = zz.segment(u_index(p, 0), m_);
    model_.jacobians(x, u, modes_[static_cast<std::size_t>(p)], J.leftCols(n_), J.rightCols(m_));
    return model::Vector(J.transpose() * W.col(p));
  };
  std::size_t k = 0;
  Vector zp = z;
  model::Matrix H(stride_, stride_);  // column c: ∂G/∂ of the curvature's direction c
  for (int p = 0; p < points_; ++p) {
    const int base = p * stride_;
    if (!linear_) {
      const Curvature& curvature = curvature_of(p);
      for (std::size_t c = 0; c < curvature.directions.size(); ++c) {
        const int j = base + curvature.directions[c];
        // Central differences of the analytic gradient: error ~1e-9 relative at this step,
        // far below what IPOPT's Newton steps need (the KKT test uses exact first derivatives).
        const double step = 1e-6 * std::max(1.0, std::abs(z[j]));
        zp[j] = z[j] + step;
        const model::Vector gp = gradient_of_weighted_f(zp, p);
        zp[j] = z[j] - step;
        const model::Vector gm = gradient_of_weighted_f(zp, p);
        zp[j] = z[j];
        H.col(static_cast<Eigen::Index>(c)) = (gp - gm) / (2.0 * step);
      }
      // An entry between two differenced directions is the mean of its two estimates (the
      // symmetric part); between one and a straight direction, the differenced column's.
      for (const SparseEntry& e : curvature.entries) {
        const int ci = curvature.column_of[static_cast<std::size_t>(e.row)];
        const int cj = curvature.column_of[static_cast<std::size_t>(e.col)];
        const double h = ci >= 0 && cj >= 0 ? 0.5 * (H(e.row, cj) + H(e.col, ci))
                         : cj >= 0          ? H(e.row, cj)
                                            : H(e.col, ci);
        values[k++] = -tf * h;
      }
    }
    if (free_final_time_) {
      const model::Vector g = gradient_of_weighted_f(z, p);
      for (int j = 0; j < stride_; ++j) values[k++] = -g[j];
    }
  }
  if (const int c = static_cast<int>(curvature_states_.size()); c > 0) {
    // −∇²J in the states J is not linear in (the landing distance's q, q̇; a tip speed's q, q̇
    // of every joint), by central differences of its exact gradient.
    const model::Vector x = z.segment(x_index(points_ - 1, 0), n_);
    model::Matrix Hj(c, c);
    model::Vector gp(n_), gm(n_), xp = x;
    for (int b = 0; b < c; ++b) {
      const int i = curvature_states_[static_cast<std::size_t>(b)];
      const double step = 1e-6 * std::max(1.0, std::abs(x[i]));
      xp[i] = x[i] + step;
      problem_->terminal(xp, &gp);
      xp[i] = x[i] - step;
      problem_->terminal(xp, &gm);
      xp[i] = x[i];
      for (int a = 0; a < c; ++a)
        Hj(a, b) = (gp[curvature_states_[static_cast<std::size_t>(a)]] -
                    gm[curvature_states_[static_cast<std::size_t>(a)]]) /
                   (2.0 * step);
    }
    for (int a = 0; a < c; ++a)
      for (int b = 0; b <= a; ++b) values[k++] = -objective_factor * 0.5 * (Hj(a, b) + Hj(b, a));
  }
  for (int p = 0; p < points_; ++p)
    for (int j = 0; j < m_; ++j) {
      const double r = u_hi_[j] - u_lo_[j];
      const double c = 2.0 * smoothing_ / (r * r) * objective_factor;
      values[k++] = c * ((p > 0) + (p + 1 < points_));
      if (p + 1 < points_) values[k++] = -c;
    }
}

sim::Trajectory HermiteSimpson::trajectory(const Vector& z) const {
  sim::Trajectory tr;
  const double tf = final_time(z);
  tr.x.resize(points_, n_);
  tr.u.resize(points_, m_);
  for (int p = 0; p < points_; ++p) {
    tr.t.push_back(tf * tau_[static_cast<std::size_t>(p)]);
    tr.x.row(p) = z.segment(x_index(p, 0), n_).transpose();
    tr.u.row(p) = z.segment(u_index(p, 0), m_).transpose();
  }
  return tr;
}

model::Matrix HermiteSimpson::costates(const Vector& multipliers) const {
  const int N = mesh_.intervals();
  auto alpha = [&](int k) { return multipliers.segment(2 * n_ * k, n_).transpose(); };
  model::Matrix lambda(points_, n_);
  const auto& w = mesh_.fractions;
  for (int k = 0; k < N; ++k) lambda.row(2 * k + 1) = alpha(k);
  for (int k = 1; k < N; ++k) {  // node k between midpoints k−½ and k+½
    const double hl = w[static_cast<std::size_t>(k - 1)], hr = w[static_cast<std::size_t>(k)];
    lambda.row(2 * k) = (hr * alpha(k - 1) + hl * alpha(k)) / (hl + hr);
  }
  if (N == 1) {
    lambda.row(0) = lambda.row(2) = alpha(0);
    return lambda;
  }
  // Linear extrapolation over the half intervals at both ends.
  const double h0 = w.front(), h1 = w[1];
  lambda.row(0) = alpha(0) + (alpha(0) - alpha(1)) * (0.5 * h0) / (0.5 * (h0 + h1));
  const double hn = w.back(), hm = w[w.size() - 2];
  lambda.row(2 * N) = alpha(N - 1) + (alpha(N - 1) - alpha(N - 2)) * (0.5 * hn) / (0.5 * (hn + hm));
  return lambda;
}

std::vector<double> HermiteSimpson::interval_errors(const Vector& z) const {
  const double tf = final_time(z);
  model::Vector scale = model::Vector::Ones(n_);
  for (int p = 0; p < points_; ++p)
    scale = scale.cwiseMax(z.segment(x_index(p, 0), n_).cwiseAbs() + model::Vector::Ones(n_));
  model::Vector fa(n_), fb(n_), f(n_);
  std::vector<double> errors;
  for (int k = 0; k < mesh_.intervals(); ++k) {
    const int a = 2 * k, m = a + 1, b = a + 2;
    const double h = tf * mesh_.fractions[static_cast<std::size_t>(k)];
    const auto xa = z.segment(x_index(a, 0), n_), xb = z.segment(x_index(b, 0), n_);
    const auto ua = z.segment(u_index(a, 0), m_), um = z.segment(u_index(m, 0), m_),
               ub = z.segment(u_index(b, 0), m_);
    model_.f(xa, ua, modes_[static_cast<std::size_t>(a)], fa);
    model_.f(xb, ub, modes_[static_cast<std::size_t>(b)], fb);
    double worst = 0.0;
    for (const double s : {0.25, 0.75}) {
      // Cubic Hermite basis on s ∈ [0, 1] and its derivatives; Lagrange basis on 0, ½, 1.
      const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s,
                   h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
      const double d00 = 6 * s * s - 6 * s, d10 = 3 * s * s - 4 * s + 1, d01 = -d00,
                   d11 = 3 * s * s - 2 * s;
      const model::Vector x = h00 * xa + h * h10 * fa + h01 * xb + h * h11 * fb;
      const model::Vector x_dot = (d00 * xa + d01 * xb) / h + d10 * fa + d11 * fb;
      // Clamped as command_of clamps what a simulation of the command integrates.
      const model::Vector u =
          ((2 * (s - 0.5) * (s - 1)) * ua + (-4 * s * (s - 1)) * um + (2 * s * (s - 0.5)) * ub)
              .cwiseMax(u_lo_)
              .cwiseMin(u_hi_);
      model_.f(x, u, model_.mode_at(x, u), f);
      worst = std::max(worst, ((x_dot - f).cwiseAbs().cwiseQuotient(scale)).maxCoeff());
    }
    errors.push_back(h * worst);
  }
  return errors;
}

model::Matrix HermiteSimpson::switching_functions(const Vector& z,
                                                  const model::Matrix& costates) const {
  model::Matrix s(points_, m_);
  model::Vector f(n_);
  model::Matrix fx(n_, n_), fu(n_, m_);
  for (int p = 0; p < points_; ++p) {
    point_derivatives(z, p, f, fx, fu);
    s.row(p) = costates.row(p) * fu;
  }
  return s;
}

std::vector<model::Mode> HermiteSimpson::updated_modes(const Vector& z,
                                                       const Vector& multipliers) const {
  std::vector<model::Mode> modes = modes_;
  Vector g;
  constraints(z, g);
  for (std::size_t q = 0; q < event_rows_.size(); ++q) {
    const EventRow& e = event_rows_[q];
    const int r = event_row0_ + static_cast<int>(q);
    if (g[r] < kActiveSlack && std::abs(multipliers[r]) > kSignificantMultiplier)
      model_.on_event(e.event, -e.sign, modes[static_cast<std::size_t>(e.point)]);
  }
  return modes;
}

std::vector<model::Mode> rest_modes(const Transcription& problem, int intervals) {
  return std::vector<model::Mode>(
      static_cast<std::size_t>(2 * intervals + 1),
      problem.dynamics().mode_at(problem.initial_state(), problem.rest_input()));
}

std::vector<model::Mode> rest_modes(const ocp::Problem& problem, const model::JointModel& model,
                                    int intervals) {
  return rest_modes(JointTranscription(problem, model), intervals);
}

Vector HermiteSimpson::rest_guess() const {
  Vector z = Vector::Zero(variable_count());
  const model::Vector u = problem_->rest_input();
  for (int p = 0; p < points_; ++p) {
    z.segment(x_index(p, 0), n_) = initial_;
    z.segment(u_index(p, 0), m_) = u;
  }
  if (free_final_time_) z[final_time_index()] = final_time_range_.max;
  return z;
}

}  // namespace vsaopt::collocation
