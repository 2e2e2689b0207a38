// The project's interior-point solver (nlp/) on its own: small NLPs with known answers (HS71,
// a nonconvex one whose Newton matrix needs inertia correction, infeasible and unbounded
// ones), its KKT conditions checked independently at the answer, the KKT system's inertia, and
// on collocation NLPs of every example problem against IPOPT on the same NLP.

#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <thread>

#include "vsaopt/collocation/hermite_simpson.hpp"
#include "vsaopt/collocation/ipopt_adapter.hpp"
#include "vsaopt/io/problem_loader.hpp"
#include "vsaopt/nlp/interior_point.hpp"
#include "vsaopt/nlp/kkt_system.hpp"

namespace vsaopt {
namespace {

using collocation::NlpPoint;
using collocation::NlpResult;
using collocation::NlpSettings;
using collocation::SparseEntry;
using collocation::Vector;
using Matrix = Eigen::MatrixXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A small NLP given by functions, with dense derivatives (every entry structurally present).
class SmallNlp final : public collocation::Nlp {
 public:
  int n = 0, m = 0;
  bool quadratic = false;
  Vector z_lo, z_hi, g_lo, g_hi;
  std::function<double(const Vector&)> f;
  std::function<Vector(const Vector&)> grad, g;
  std::function<Matrix(const Vector&)> jac;
  /// ∇²(σ f + Σ y_i g_i), dense.
  std::function<Matrix(const Vector&, double, const Vector&)> hess;

  void finalize() {
    for (int r = 0; r < m; ++r)
      for (int c = 0; c < n; ++c) jac_s_.push_back({r, c});
    for (int r = 0; r < n; ++r)
      for (int c = 0; c <= r; ++c) hess_s_.push_back({r, c});
  }
  int variable_count() const override { return n; }
  int constraint_count() const override { return m; }
  void variable_bounds(Vector& lo, Vector& hi) const override {
    lo = z_lo;
    hi = z_hi;
  }
  void constraint_bounds(Vector& lo, Vector& hi) const override {
    lo = g_lo;
    hi = g_hi;
  }
  double objective(const Vector& z) const override { return f(z); }
  void objective_gradient(const Vector& z, Vector& out) const override { out = grad(z); }
  void constraints(const Vector& z, Vector& out) const override { out = m ? g(z) : Vector(0); }
  const std::vector<SparseEntry>& jacobian_structure() const override { return jac_s_; }
  void jacobian_values(const Vector& z, double* v) const override {
    const Matrix j = m ? jac(z) : Matrix(0, n);
    for (std::size_t k = 0; k < jac_s_.size(); ++k) v[k] = j(jac_s_[k].row, jac_s_[k].col);
  }
  bool has_hessian() const override { return true; }
  bool is_quadratic() const override { return quadratic; }
  const std::vector<SparseEntry>& hessian_structure() const override { return hess_s_; }
  void hessian_values(const Vector& z, double sigma, const Vector& y, double* v) const override {
    const Matrix h = hess(z, sigma, y);
    for (std::size_t k = 0; k < hess_s_.size(); ++k) v[k] = h(hess_s_[k].row, hess_s_[k].col);
  }

 private:
  std::vector<SparseEntry> jac_s_, hess_s_;
};

/// Hock–Schittkowski 71 (IPOPT's own example): min z0 z3 (z0 + z1 + z2) + z2 s.t.
/// z0 z1 z2 z3 ≥ 25, Σ z² = 40, 1 ≤ z ≤ 5; f* = 17.0140173 at (1, 4.7430, 3.8211, 1.3794).
SmallNlp hs71() {
  SmallNlp p;
  p.n = 4;
  p.m = 2;
  p.z_lo = Vector::Constant(4, 1.0);
  p.z_hi = Vector::Constant(4, 5.0);
  p.g_lo = Vector{{25.0, 40.0}};
  p.g_hi = Vector{{kInf, 40.0}};
  p.f = [](const Vector& z) { return z[0] * z[3] * (z[0] + z[1] + z[2]) + z[2]; };
  p.grad = [](const Vector& z) {
    return Vector{{z[3] * (2 * z[0] + z[1] + z[2]), z[0] * z[3], z[0] * z[3] + 1,
                   z[0] * (z[0] + z[1] + z[2])}};
  };
  p.g = [](const Vector& z) { return Vector{{z.prod(), z.squaredNorm()}}; };
  p.jac = [](const Vector& z) {
    Matrix j(2, 4);
    j.row(0) << z[1] * z[2] * z[3], z[0] * z[2] * z[3], z[0] * z[1] * z[3], z[0] * z[1] * z[2];
    j.row(1) = 2 * z.transpose();
    return j;
  };
  p.hess = [](const Vector& z, double s, const Vector& y) {
    Matrix h = Matrix::Zero(4, 4);
    h(0, 0) = s * 2 * z[3];
    h(1, 0) = h(0, 1) = s * z[3];
    h(2, 0) = h(0, 2) = s * z[3];
    h(3, 0) = h(0, 3) = s * (2 * z[0] + z[1] + z[2]);
    h(3, 1) = h(1, 3) = s * z[0];
    h(3, 2) = h(2, 3) = s * z[0];
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        if (a == b) continue;
        double prod = 1;
        for (int c = 0; c < 4; ++c)
          if (c != a && c != b) prod *= z[c];
        h(a, b) += y[0] * prod;
      }
    h.diagonal().array() += 2 * y[1];
    return h;
  };
  p.finalize();
  return p;
}

/// The KKT conditions at a result, checked from the NLP's own functions (IPOPT's sign:
/// ∇f + Jᵀy − z_l + z_u = 0; y ≤ 0 on an active lower row bound, ≥ 0 on an upper one).
struct KktResiduals {
  double stationarity = 0, feasibility = 0, complementarity = 0, sign = 0;
};
KktResiduals kkt_residuals(const SmallNlp& p, const NlpResult& r) {
  const Vector& z = r.point.z;
  const Vector& y = r.point.multipliers;
  KktResiduals k;
  const Vector st = p.grad(z) + (p.m ? Vector(p.jac(z).transpose() * y) : Vector::Zero(p.n)) -
                    r.point.bound_lower + r.point.bound_upper;
  k.stationarity = st.lpNorm<Eigen::Infinity>();
  const Vector g = p.m ? p.g(z) : Vector(0);
  for (int i = 0; i < p.n; ++i) {
    k.feasibility = std::max({k.feasibility, p.z_lo[i] - z[i], z[i] - p.z_hi[i]});
    if (std::isfinite(p.z_lo[i]))
      k.complementarity = std::max(k.complementarity, (z[i] - p.z_lo[i]) * r.point.bound_lower[i]);
    if (std::isfinite(p.z_hi[i]))
      k.complementarity = std::max(k.complementarity, (p.z_hi[i] - z[i]) * r.point.bound_upper[i]);
  }
  for (int i = 0; i < p.m; ++i) {
    k.feasibility = std::max({k.feasibility, p.g_lo[i] - g[i], g[i] - p.g_hi[i]});
    if (p.g_lo[i] != p.g_hi[i]) {
      // y = z_u − z_l of the row's slack: y < 0 only at the lower bound, y > 0 at the upper.
      if (std::isfinite(p.g_lo[i]))
        k.complementarity = std::max(k.complementarity, (g[i] - p.g_lo[i]) * std::max(0.0, -y[i]));
      if (std::isfinite(p.g_hi[i]))
        k.complementarity = std::max(k.complementarity, (p.g_hi[i] - g[i]) * std::max(0.0, y[i]));
      if (!std::isfinite(p.g_lo[i])) k.sign = std::max(k.sign, -y[i]);
      if (!std::isfinite(p.g_hi[i])) k.sign = std::max(k.sign, y[i]);
    }
  }
  return k;
}

NlpPoint cold(const Vector& z) { return NlpPoint{z, {}, {}, {}}; }

TEST(InteriorPoint, SolvesHs71AndItsKktConditionsHoldAtTheAnswer) {
  const SmallNlp p = hs71();
  const NlpResult r = nlp::solve_interior_point(p, cold(Vector{{1, 5, 5, 1}}), {});
  ASSERT_EQ(r.status, ocp::Status::converged) << r.message;
  // Both solvers work on bounds relaxed by 1e-8 max(1, |bound|) (g ≥ 25 by 2.5e-7) and the
  // answer is put back inside z's own bounds (z0 = 1 exactly): that moves f and g by a few 1e-8
  // (measured: f − published −1.4e-8, stationarity 3e-8, feasibility 2e-8). IPOPT reports f at
  // its point before that projection: 1.5e-7 below ours, at the same z to 4e-14.
  EXPECT_NEAR(r.objective, 17.0140173, 1e-7);  // the published value, rounded to 9 digits
  const NlpResult ipopt = collocation::solve_with_ipopt(p, cold(Vector{{1, 5, 5, 1}}), {});
  ASSERT_EQ(ipopt.status, ocp::Status::converged);
  EXPECT_NEAR(r.objective, ipopt.objective, 1e-6);
  EXPECT_LT((r.point.z - ipopt.point.z).lpNorm<Eigen::Infinity>(), 1e-10);
  EXPECT_EQ(r.point.z[0], 1.0);
  const KktResiduals k = kkt_residuals(p, r);
  EXPECT_LT(k.stationarity, 1e-7);
  EXPECT_LT(k.feasibility, 1e-7);
  EXPECT_LT(k.complementarity, 1e-10);  // μ_min = tol/100
  EXPECT_LE(k.sign, 0.0);
  EXPECT_LT(r.iterations, 30);
}

// The same problem with F × 1e4 and its first row × 1e3: gradients far above 100, so both are
// scaled inside (SlackForm); the answer and the multipliers come out in the NLP's own scale:
// the same z, y₀ × 1e4/1e3 and y₁ × 1e4, bound multipliers × 1e4 (to 1e-6 relative: the
// relaxation of 1e-8 max(1, |bound|) acts in the NLP's units either way).
TEST(InteriorPoint, ScalingLeavesTheAnswerAndItsMultipliersInTheNlpsOwnUnits) {
  const SmallNlp plain = hs71();
  SmallNlp scaled = hs71();
  scaled.f = [f = plain.f](const Vector& z) { return 1e4 * f(z); };
  scaled.grad = [g = plain.grad](const Vector& z) { return Vector(1e4 * g(z)); };
  scaled.g = [g = plain.g](const Vector& z) {
    Vector v = g(z);
    v[0] *= 1e3;
    return v;
  };
  scaled.g_lo[0] *= 1e3;
  scaled.jac = [j = plain.jac](const Vector& z) {
    Matrix m = j(z);
    m.row(0) *= 1e3;
    return m;
  };
  scaled.hess = [h = plain.hess](const Vector& z, double s, const Vector& y) {
    return h(z, 1e4 * s, Vector{{1e3 * y[0], y[1]}});
  };
  const Vector start{{1, 5, 5, 1}};
  const NlpResult a = nlp::solve_interior_point(plain, cold(start), {});
  const NlpResult b = nlp::solve_interior_point(scaled, cold(start), {});
  ASSERT_EQ(a.status, ocp::Status::converged) << a.message;
  ASSERT_EQ(b.status, ocp::Status::converged) << b.message;
  EXPECT_LT((a.point.z - b.point.z).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_NEAR(b.point.multipliers[0], 10.0 * a.point.multipliers[0],
              1e-6 * std::abs(10.0 * a.point.multipliers[0]));
  EXPECT_NEAR(b.point.multipliers[1], 1e4 * a.point.multipliers[1],
              1e-6 * std::abs(1e4 * a.point.multipliers[1]));
  EXPECT_NEAR(b.point.bound_lower[0], 1e4 * a.point.bound_lower[0],
              1e-6 * std::abs(1e4 * a.point.bound_lower[0]));
  const KktResiduals k = kkt_residuals(scaled, b);
  EXPECT_LT(k.stationarity, 1e-7 * 1e4);  // HS71's bound, in units 1e4 larger
  EXPECT_LE(k.sign, 0.0);
}

// From the optimum with its multipliers, a warm start stays there: a few iterations, the same
// point and multipliers.
TEST(InteriorPoint, AWarmStartAtTheOptimumStaysThere) {
  const SmallNlp p = hs71();
  const NlpResult cold_run = nlp::solve_interior_point(p, cold(Vector{{1, 5, 5, 1}}), {});
  ASSERT_EQ(cold_run.status, ocp::Status::converged);
  NlpSettings warm;
  warm.warm_start = true;
  const NlpResult w = nlp::solve_interior_point(p, cold_run.point, warm);
  ASSERT_EQ(w.status, ocp::Status::converged) << w.message;
  EXPECT_LE(w.iterations, 10);
  EXPECT_LT((w.point.z - cold_run.point.z).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_LT((w.point.multipliers - cold_run.point.multipliers).lpNorm<Eigen::Infinity>(),
            1e-6 * cold_run.point.multipliers.lpNorm<Eigen::Infinity>());
}

// min −z² on [−1, 2] from z = 0.5: Newton's step on the barrier problem heads for the maximum
// at 0 unless the Hessian (−2) is regularized until K has the inertia of a minimum.
TEST(InteriorPoint, RegularizesANonconvexHessianAndReachesTheMinimum) {
  SmallNlp p;
  p.n = 1;
  p.z_lo = Vector::Constant(1, -1.0);
  p.z_hi = Vector::Constant(1, 2.0);
  p.g_lo = p.g_hi = Vector(0);
  p.f = [](const Vector& z) { return -z[0] * z[0]; };
  p.grad = [](const Vector& z) { return Vector::Constant(1, -2 * z[0]); };
  p.hess = [](const Vector&, double s, const Vector&) { return Matrix::Constant(1, 1, -2 * s); };
  p.finalize();
  const NlpResult r = nlp::solve_interior_point(p, cold(Vector::Constant(1, 0.5)), {});
  ASSERT_EQ(r.status, ocp::Status::converged) << r.message;
  EXPECT_NEAR(r.point.z[0], 2.0, 1e-8);
  EXPECT_NEAR(r.point.bound_upper[0], 4.0, 1e-6);  // = −f'(2)
}

TEST(InteriorPoint, KktSystemCountsTheInertiaAndSolvesToRoundingLevel) {
  // K = [h 1; 1 0] has one positive and one negative eigenvalue for every h; [−3 0; 0 −δ]-like
  // matrices are caught by the counts. Here: a 2×2 Hessian with one negative eigenvalue.
  const std::vector<SparseEntry> entries{{0, 0}, {1, 0}, {1, 1}, {2, 0}, {2, 1}};
  nlp::KktSystem k(2, 1, entries);
  auto fill = [&](double h11) {
    k.clear();
    k.add(0, 1.0);  // W(0,0)
    k.add(1, 0.5);  // W(1,0)
    k.add(2, h11);  // W(1,1)
    k.add(3, 1.0);  // J(0,0)
    k.add(4, 1.0);  // J(0,1)
  };
  fill(-2.0);  // W indefinite; on J's null space (1, −1): 1 − 1 − 2 < 0 → wrong inertia
  ASSERT_TRUE(k.factorize(0.0, 0.0));
  EXPECT_EQ(k.inertia().positive, 1);
  EXPECT_EQ(k.inertia().negative, 2);
  ASSERT_TRUE(k.factorize(5.0, 0.0));  // W + 5 I is positive definite
  EXPECT_EQ(k.inertia().positive, 2);
  EXPECT_EQ(k.inertia().negative, 1);
  const Vector rhs{{1.0, -2.0, 0.5}};
  Vector d;
  EXPECT_LT(k.solve(rhs, d), 1e-15);
  Matrix dense(3, 3);
  dense << 6.0, 0.5, 1.0, 0.5, 3.0, 1.0, 1.0, 1.0, 0.0;  // the same K, δ_w = 5, no ε
  EXPECT_LT((dense * d - rhs).lpNorm<Eigen::Infinity>(), 1e-14);
}

TEST(InteriorPoint, ReportsInfeasibleConstraints) {
  SmallNlp p;  // z0 + z1 = 3 with 0 ≤ z ≤ 1
  p.n = 2;
  p.m = 1;
  p.z_lo = Vector::Zero(2);
  p.z_hi = Vector::Ones(2);
  p.g_lo = p.g_hi = Vector::Constant(1, 3.0);
  p.f = [](const Vector& z) { return z.squaredNorm(); };
  p.grad = [](const Vector& z) { return Vector(2 * z); };
  p.g = [](const Vector& z) { return Vector::Constant(1, z.sum()); };
  p.jac = [](const Vector&) { return Matrix::Ones(1, 2); };
  p.hess = [](const Vector&, double s, const Vector&) {
    return Matrix(2 * s * Matrix::Identity(2, 2));
  };
  p.finalize();
  const NlpResult r = nlp::solve_interior_point(p, cold(Vector{{0.5, 0.5}}), {});
  EXPECT_EQ(r.status, ocp::Status::infeasible) << r.message;
  EXPECT_LT(r.iterations, 200);
}

TEST(InteriorPoint, ReportsAnUnboundedProblemAsFailedAndSaysSo) {
  SmallNlp p;  // min −z0 with z0 = z1 and no bounds: an LP
  p.quadratic = true;
  p.n = 2;
  p.m = 1;
  p.z_lo = Vector::Constant(2, -kInf);
  p.z_hi = Vector::Constant(2, kInf);
  p.g_lo = p.g_hi = Vector::Zero(1);
  p.f = [](const Vector& z) { return -z[0]; };
  p.grad = [](const Vector&) { return Vector{{-1.0, 0.0}}; };
  p.g = [](const Vector& z) { return Vector::Constant(1, z[0] - z[1]); };
  p.jac = [](const Vector&) { return Matrix{{1.0, -1.0}}; };
  p.hess = [](const Vector&, double, const Vector&) { return Matrix(Matrix::Zero(2, 2)); };
  p.finalize();
  const NlpResult r = nlp::solve_interior_point(p, cold(Vector::Zero(2)), {});
  EXPECT_EQ(r.status, ocp::Status::failed);
  EXPECT_NE(r.message.find("unbounded"), std::string::npos) << r.message;
  EXPECT_LT(r.iterations, 50);
}

TEST(InteriorPoint, StopsAtThePassedDeadline) {
  const SmallNlp p = hs71();
  NlpSettings s;
  s.run.deadline = sim::Deadline::after(0.0);
  const NlpResult r = nlp::solve_interior_point(p, cold(Vector{{1, 5, 5, 1}}), s);
  EXPECT_EQ(r.status, ocp::Status::time_limit) << r.message;
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.point.z.size(), 4);
}

ocp::Problem example(const std::string& name) {
  return io::load_problem(std::string(VSAOPT_SOURCE_DIR) + "/examples/" + name + ".yaml");
}

/// The first NLP collocation solves for a problem: a uniform mesh, every point on the branch of
/// the state at rest.
collocation::HermiteSimpson first_nlp(const ocp::Problem& p, const model::JointModel& m, int N) {
  return collocation::HermiteSimpson(p, m, collocation::uniform_mesh(N),
                                     collocation::rest_modes(p, m, N), 1e-5);
}

// Issue 14: the same NLP, the same answer. Every example's first collocation NLP (40
// intervals: cases A–H, the QA-joint, σ free, torque clips). On a QP (convex: one optimum) the
// objectives agree to 1e-6 relative (both stop at a scaled KKT error of 1e-9 on bounds relaxed
// by 1e-8). The others are nonconvex and the two solvers may end in different local optima
// (case H at 40 intervals: ours −4.9946, IPOPT's −4.9857): there ours must be one, IPOPT warm-
// started at it finding nothing better than 1e-6 relative. On QPs the multipliers agree too.
TEST(InteriorPoint, AgreesWithIpoptOnTheFirstCollocationNlpOfEveryExample) {
  int quadratic = 0;
  for (const char* name : {"case_a", "case_b", "case_c", "case_d", "case_e", "case_f", "case_g",
                           "case_h", "qa_joint", "qa_replanning"}) {
    const ocp::Problem p = example(name);
    const model::JointModel m = p.model();
    const collocation::HermiteSimpson h = first_nlp(p, m, 40);
    const NlpPoint start = cold(h.rest_guess());
    const NlpResult ours = nlp::solve_interior_point(h, start, {});
    ASSERT_EQ(ours.status, ocp::Status::converged) << name << ": " << ours.message;
    const double scale = 1e-6 * std::abs(ours.objective);
    if (h.is_quadratic()) {
      ++quadratic;
      const NlpResult ipopt = collocation::solve_with_ipopt(h, start, {});
      ASSERT_EQ(ipopt.status, ocp::Status::converged) << name << ": " << ipopt.message;
      EXPECT_LT(std::abs(ours.objective - ipopt.objective), scale)
          << name << ": " << ours.objective << " vs IPOPT " << ipopt.objective;
      const double y_scale = ipopt.point.multipliers.lpNorm<Eigen::Infinity>();
      // The multipliers, which collocation turns into costates: 1e-15 relative on A–D, 9e-8 on
      // case E, whose active deflection limit feels the leftover complementarity (~μ_min).
      EXPECT_LT((ours.point.multipliers - ipopt.point.multipliers).lpNorm<Eigen::Infinity>(),
                1e-6 * y_scale)
          << name;
    } else {
      NlpSettings warm;
      warm.warm_start = true;
      const NlpResult polish = collocation::solve_with_ipopt(h, ours.point, warm);
      ASSERT_EQ(polish.status, ocp::Status::converged) << name << ": " << polish.message;
      EXPECT_GT(polish.objective, ours.objective - scale)
          << name << ": IPOPT from our point " << polish.objective << " vs ours " << ours.objective;
    }
  }
  EXPECT_GE(quadratic, 5);  // cases A–E at least
}

// It keeps no global state: two solves at once give bit-identical answers to one alone.
TEST(InteriorPoint, ParallelSolvesEqualSerialOnes) {
  const ocp::Problem p = example("case_e");
  const model::JointModel m = p.model();
  const collocation::HermiteSimpson h = first_nlp(p, m, 60);
  const NlpPoint start = cold(h.rest_guess());
  const NlpResult serial = nlp::solve_interior_point(h, start, {});
  ASSERT_EQ(serial.status, ocp::Status::converged) << serial.message;
  NlpResult a, b;
  std::thread ta([&] { a = nlp::solve_interior_point(h, start, {}); });
  std::thread tb([&] { b = nlp::solve_interior_point(h, start, {}); });
  ta.join();
  tb.join();
  EXPECT_EQ(a.objective, serial.objective);
  EXPECT_EQ(b.objective, serial.objective);
  EXPECT_EQ(a.point.z, serial.point.z);
  EXPECT_EQ(b.point.z, serial.point.z);
  EXPECT_EQ(a.point.multipliers, serial.point.multipliers);
  EXPECT_EQ(b.point.multipliers, serial.point.multipliers);
  EXPECT_EQ(a.iterations, serial.iterations);
}

}  // namespace
}  // namespace vsaopt
