#include "vsaopt/chain/rigid_body_dynamics.hpp"

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/AutoDiff>
#include <vector>

namespace vsaopt::chain {
namespace {

/// Derivatives in the 2n directions (q, q̇): of a compile-time size for the arms of up to
/// kFixedChain joints (unrolled, on the stack: a two-link arm's f and Jacobians went from 22.6 µs
/// with heap-allocated derivatives to 2.8 µs, bench_arm), of run-time size beyond.
constexpr int kFixedChain = 4;
template <int N>
using FixedAutoDiff = Eigen::AutoDiffScalar<Eigen::Matrix<double, 2 * N, 1>>;
using AutoDiff = Eigen::AutoDiffScalar<Eigen::VectorXd>;
template <typename S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <typename S>
using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;

/// Rot(a, q) = I + sin q [a]× + (1 − cos q) [a]×² (Rodrigues), a unit: in the scalar type, so
/// that AutoDiff carries ∂/∂q through it.
template <typename S>
Mat3<S> rotation_about(const Eigen::Vector3d& axis, const S& angle) {
  using std::cos;
  using std::sin;
  Mat3<S> cross;
  cross << S(0.0), S(-axis.z()), S(axis.y()), S(axis.z()), S(0.0), S(-axis.x()), S(-axis.y()),
      S(axis.x()), S(0.0);
  return Mat3<S>::Identity() + sin(angle) * cross + (S(1.0) - cos(angle)) * (cross * cross);
}

/// The rotation of body i's frame in its parent's (R_i) at q_i.
template <typename S>
Mat3<S> body_rotation(const Body& b, const S& q) {
  return b.joint_origin.linear().cast<S>() * rotation_about<S>(b.axis, q);
}

/// Throws std::invalid_argument, naming `what`, unless all three vectors have the chain's size.
void check_sizes(const char* what, const RigidChain& chain, Eigen::Index a, Eigen::Index b,
                 Eigen::Index c) {
  const auto n = static_cast<Eigen::Index>(chain.dof());
  if (a != n || b != n || c != n)
    throw std::invalid_argument(std::string("chain::") + what + ": vectors of " +
                                std::to_string(n) + " joints expected");
}

/// One value per body, on the stack for chains of up to kFixedChain joints: the recursions run
/// millions of times per solve, and their heap scratch cost as much as their arithmetic (the
/// two-link throw's simulation went from 14.8 to 11.4 ms, f from 0.65 to 0.51 µs, bench_arm).
template <typename T>
class PerBody {
 public:
  explicit PerBody(int n) {
    if (n > kFixedChain) heap_.resize(static_cast<std::size_t>(n));
    data_ = n > kFixedChain ? heap_.data() : fixed_.data();
  }
  PerBody(const PerBody&) = delete;
  PerBody& operator=(const PerBody&) = delete;
  T& operator[](int i) { return data_[i]; }
  const T& operator[](int i) const { return data_[i]; }

 private:
  std::array<T, kFixedChain> fixed_{};
  std::vector<T> heap_;
  T* data_ = nullptr;
};

/// R_i of every body at q: computed once and shared by every recursion at the same q (the mass
/// matrix's n columns and the bias torque).
template <typename S, class Angles>
void body_rotations(const RigidChain& chain, const Angles& q, PerBody<Mat3<S>>& rotation) {
  for (int i = 0; i < chain.dof(); ++i)
    rotation[i] = body_rotation<S>(chain.bodies[static_cast<std::size_t>(i)], S(q[i]));
}

/// The recursive Newton–Euler algorithm at the rotations R_i of some q: τ = M q̈ + C q̇ (+ g)
/// into `tau`. `q_dot`, `q_ddot` and `tau` are any indexable vectors of n entries (Eigen
/// expressions such as Zero() or Unit() allocate nothing).
template <typename S, class Velocities, class Accelerations, class Torques>
void newton_euler(const RigidChain& chain, const PerBody<Mat3<S>>& rotation,
                  const Velocities& q_dot, const Accelerations& q_ddot, bool with_gravity,
                  Torques& tau) {
  const int n = chain.dof();
  PerBody<Vec3<S>> force(n), moment(n);
  // Forward: velocities and accelerations in each body's frame. The base accelerates at −g,
  // which puts gravity on every body without a term of its own.
  Vec3<S> omega = Vec3<S>::Zero(), omega_dot = Vec3<S>::Zero();
  Vec3<S> accel = with_gravity ? Vec3<S>((-chain.gravity).cast<S>()) : Vec3<S>::Zero();
  for (int i = 0; i < n; ++i) {
    const Body& b = chain.bodies[static_cast<std::size_t>(i)];
    const Vec3<S> a = b.axis.cast<S>(), p = b.joint_origin.translation().cast<S>();
    const Mat3<S> to_body = rotation[i].transpose();
    const S v_i = S(q_dot[i]), a_i = S(q_ddot[i]);
    // The origin's acceleration, from the parent's motion at the joint's position p.
    accel = to_body * (accel + omega_dot.cross(p) + omega.cross(omega.cross(p)));
    const Vec3<S> carried = to_body * omega;  // the parent's rotation, in this frame
    omega = carried + a * v_i;
    omega_dot = to_body * omega_dot + a * a_i + carried.cross(a * v_i);
    const Vec3<S> c = b.com.cast<S>();
    const Mat3<S> inertia = b.inertia.cast<S>();
    const Vec3<S> accel_com = accel + omega_dot.cross(c) + omega.cross(omega.cross(c));
    force[i] = S(b.mass) * accel_com;                                // Newton
    moment[i] = inertia * omega_dot + omega.cross(inertia * omega);  // Euler, about the com
  }
  // Backward: each body's joint carries its own force and moment and the ones of the bodies
  // beyond it, moved to its origin.
  Vec3<S> f_next = Vec3<S>::Zero(), n_next = Vec3<S>::Zero();
  for (int i = n - 1; i >= 0; --i) {
    const Body& b = chain.bodies[static_cast<std::size_t>(i)];
    Vec3<S> f = force[i], m = moment[i] + b.com.cast<S>().cross(force[i]);
    if (i + 1 < n) {
      const Body& next = chain.bodies[static_cast<std::size_t>(i) + 1];
      const Vec3<S> f_in = rotation[i + 1] * f_next;
      f += f_in;
      m += rotation[i + 1] * n_next + next.joint_origin.translation().cast<S>().cross(f_in);
    }
    tau[i] = b.axis.cast<S>().dot(m);
    f_next = f;
    n_next = m;
  }
}

/// M(q) from its rotations: column j the torques of q̈ = e_j at rest without gravity.
template <class MassMatrix>
void mass_matrix_at(const RigidChain& chain, const PerBody<Eigen::Matrix3d>& rotation,
                    MassMatrix& m) {
  const int n = chain.dof();
  const auto rest = Vector::Zero(n);
  for (int j = 0; j < n; ++j) {
    auto column = m.col(j);
    newton_euler<double>(chain, rotation, rest, Vector::Unit(n, j), false, column);
  }
  m = (0.5 * (m + m.transpose())).eval();  // symmetric to rounding; exactly so for the Cholesky
}

/// q̈ = M(q)⁻¹ (τ − C q̇ − g) with matrices of at most MaxN rows (Eigen::Dynamic: any), and the
/// Cholesky factor of M for the derivatives.
template <int MaxN>
struct Accelerations {
  using MatrixN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxN, MaxN>;
  using VectorN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxN, 1>;
  VectorN q_ddot;
  Eigen::LLT<MatrixN> mass;
};

template <int MaxN>
Accelerations<MaxN> accelerations(const RigidChain& chain, const Vector& q, const Vector& q_dot,
                                  const Vector& tau) {
  const int n = chain.dof();
  PerBody<Eigen::Matrix3d> rotation(n);
  body_rotations<double>(chain, q, rotation);
  typename Accelerations<MaxN>::MatrixN m(n, n);
  mass_matrix_at(chain, rotation, m);
  typename Accelerations<MaxN>::VectorN bias(n);
  newton_euler<double>(chain, rotation, q_dot, Vector::Zero(n), true, bias);
  Accelerations<MaxN> out;
  out.mass.compute(m);
  out.q_ddot = out.mass.solve(tau - bias);
  return out;
}

}  // namespace

template <typename S>
VecX<S> inverse_dynamics(const RigidChain& chain, const VecX<S>& q, const VecX<S>& q_dot,
                         const VecX<S>& q_ddot, bool with_gravity) {
  check_sizes("inverse_dynamics", chain, q.size(), q_dot.size(), q_ddot.size());
  PerBody<Mat3<S>> rotation(chain.dof());
  body_rotations<S>(chain, q, rotation);
  VecX<S> tau(chain.dof());
  newton_euler<S>(chain, rotation, q_dot, q_ddot, with_gravity, tau);
  return tau;
}

template VecX<double> inverse_dynamics<double>(const RigidChain&, const VecX<double>&,
                                               const VecX<double>&, const VecX<double>&, bool);
template VecX<AutoDiff> inverse_dynamics<AutoDiff>(const RigidChain&, const VecX<AutoDiff>&,
                                                   const VecX<AutoDiff>&, const VecX<AutoDiff>&,
                                                   bool);
template VecX<FixedAutoDiff<1>> inverse_dynamics<FixedAutoDiff<1>>(const RigidChain&,
                                                                   const VecX<FixedAutoDiff<1>>&,
                                                                   const VecX<FixedAutoDiff<1>>&,
                                                                   const VecX<FixedAutoDiff<1>>&,
                                                                   bool);
template VecX<FixedAutoDiff<2>> inverse_dynamics<FixedAutoDiff<2>>(const RigidChain&,
                                                                   const VecX<FixedAutoDiff<2>>&,
                                                                   const VecX<FixedAutoDiff<2>>&,
                                                                   const VecX<FixedAutoDiff<2>>&,
                                                                   bool);
template VecX<FixedAutoDiff<3>> inverse_dynamics<FixedAutoDiff<3>>(const RigidChain&,
                                                                   const VecX<FixedAutoDiff<3>>&,
                                                                   const VecX<FixedAutoDiff<3>>&,
                                                                   const VecX<FixedAutoDiff<3>>&,
                                                                   bool);
template VecX<FixedAutoDiff<4>> inverse_dynamics<FixedAutoDiff<4>>(const RigidChain&,
                                                                   const VecX<FixedAutoDiff<4>>&,
                                                                   const VecX<FixedAutoDiff<4>>&,
                                                                   const VecX<FixedAutoDiff<4>>&,
                                                                   bool);

Matrix mass_matrix(const RigidChain& chain, const Vector& q) {
  check_sizes("mass_matrix", chain, q.size(), q.size(), q.size());
  PerBody<Eigen::Matrix3d> rotation(chain.dof());
  body_rotations<double>(chain, q, rotation);
  Matrix m(chain.dof(), chain.dof());
  mass_matrix_at(chain, rotation, m);
  return m;
}

Vector bias_torque(const RigidChain& chain, const Vector& q, const Vector& q_dot) {
  return inverse_dynamics<double>(chain, q, q_dot, Vector::Zero(chain.dof()));
}

namespace {

/// inverse_dynamics_derivatives in the AutoDiff type `A`.
template <typename A>
InverseDynamicsDerivatives derivatives_with(const RigidChain& chain, const Vector& q,
                                            const Vector& q_dot, const Vector& q_ddot) {
  using Seeds = typename A::DerType;
  const int n = chain.dof();
  // Seeds: the 2n derivative directions (q, then q̇); q̈ is held fixed.
  VecX<A> qa(n), va(n), aa(n);
  for (int i = 0; i < n; ++i) {
    qa[i] = A(q[i], 2 * n, i);
    va[i] = A(q_dot[i], 2 * n, n + i);
    aa[i] = A(q_ddot[i], Seeds::Zero(2 * n));
  }
  const VecX<A> tau = inverse_dynamics<A>(chain, qa, va, aa);
  InverseDynamicsDerivatives out;
  out.tau.resize(n);
  out.d_q.resize(n, n);
  out.d_q_dot.resize(n, n);
  for (int i = 0; i < n; ++i) {
    out.tau[i] = tau[i].value();
    // A torque that does not depend on the seeds keeps an empty derivative vector.
    if (tau[i].derivatives().size() != 2 * n) {
      out.d_q.row(i).setZero();
      out.d_q_dot.row(i).setZero();
      continue;
    }
    out.d_q.row(i) = tau[i].derivatives().head(n).transpose();
    out.d_q_dot.row(i) = tau[i].derivatives().tail(n).transpose();
  }
  return out;
}

}  // namespace

InverseDynamicsDerivatives inverse_dynamics_derivatives(const RigidChain& chain, const Vector& q,
                                                        const Vector& q_dot, const Vector& q_ddot) {
  static_assert(kFixedChain == 4, "one case per fixed size");
  switch (chain.dof()) {
    case 1:
      return derivatives_with<FixedAutoDiff<1>>(chain, q, q_dot, q_ddot);
    case 2:
      return derivatives_with<FixedAutoDiff<2>>(chain, q, q_dot, q_ddot);
    case 3:
      return derivatives_with<FixedAutoDiff<3>>(chain, q, q_dot, q_ddot);
    case 4:
      return derivatives_with<FixedAutoDiff<4>>(chain, q, q_dot, q_ddot);
    default:
      return derivatives_with<AutoDiff>(chain, q, q_dot, q_ddot);
  }
}

namespace {

template <int MaxN>
ForwardDynamics forward_dynamics_with(const RigidChain& chain, const Vector& q, const Vector& q_dot,
                                      const Vector& tau, bool with_derivatives) {
  const Accelerations<MaxN> a = accelerations<MaxN>(chain, q, q_dot, tau);
  ForwardDynamics out;
  out.q_ddot = a.q_ddot;
  if (!with_derivatives) return out;
  const InverseDynamicsDerivatives id = inverse_dynamics_derivatives(chain, q, q_dot, out.q_ddot);
  out.d_q = -a.mass.solve(id.d_q);
  out.d_q_dot = -a.mass.solve(id.d_q_dot);
  out.d_tau = a.mass.solve(Matrix::Identity(chain.dof(), chain.dof()));
  return out;
}

}  // namespace

ForwardDynamics forward_dynamics(const RigidChain& chain, const Vector& q, const Vector& q_dot,
                                 const Vector& tau, bool with_derivatives) {
  check_sizes("forward_dynamics", chain, q.size(), q_dot.size(), tau.size());
  return chain.dof() <= kFixedChain
             ? forward_dynamics_with<kFixedChain>(chain, q, q_dot, tau, with_derivatives)
             : forward_dynamics_with<Eigen::Dynamic>(chain, q, q_dot, tau, with_derivatives);
}

double kinetic_energy(const RigidChain& chain, const Vector& q, const Vector& q_dot) {
  return 0.5 * q_dot.dot(mass_matrix(chain, q) * q_dot);
}

double gravity_potential(const RigidChain& chain, const Vector& q) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double v = 0.0;
  for (int i = 0; i < chain.dof(); ++i) {
    const Body& b = chain.bodies[static_cast<std::size_t>(i)];
    pose = pose * b.joint_origin * Eigen::AngleAxisd(q[i], b.axis);
    v -= b.mass * chain.gravity.dot(pose * b.com);
  }
  return v;
}

Eigen::Isometry3d tip_pose(const RigidChain& chain, const Vector& q) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int i = 0; i < chain.dof(); ++i) {
    const Body& b = chain.bodies[static_cast<std::size_t>(i)];
    pose = pose * b.joint_origin * Eigen::AngleAxisd(q[i], b.axis);
  }
  return pose * chain.tip_offset;
}

Eigen::Matrix<double, 3, Eigen::Dynamic> joint_origins(const RigidChain& chain, const Vector& q) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> out(3, chain.dof());
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int i = 0; i < chain.dof(); ++i) {
    const Body& b = chain.bodies[static_cast<std::size_t>(i)];
    pose = pose * b.joint_origin;
    out.col(i) = pose.translation();  // the joint's own rotation leaves its origin in place
    pose = pose * Eigen::AngleAxisd(q[i], b.axis);
  }
  return out;
}

PointMotion tip_point_motion(const RigidChain& chain, const Vector& q, const Vector& q_dot,
                             const Eigen::Vector3d& point) {
  const int n = chain.dof();
  PointMotion out;
  out.position = tip_pose(chain, q) * point;
  out.jacobian.resize(3, n);
  // Column i: the joint's axis a_i in the base frame crossed with the arm r_i from its origin.
  Eigen::Matrix<double, 3, Eigen::Dynamic> axes(3, n);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int i = 0; i < n; ++i) {
    const Body& b = chain.bodies[static_cast<std::size_t>(i)];
    pose = pose * b.joint_origin * Eigen::AngleAxisd(q[i], b.axis);
    axes.col(i) = pose.linear() * b.axis;
    out.jacobian.col(i) = axes.col(i).cross(out.position - pose.translation());
  }
  out.velocity = out.jacobian * q_dot;
  out.velocity_d_q.resize(3, n);
  Eigen::Vector3d before = Eigen::Vector3d::Zero();  // Σ_{i<k} q̇_i a_i
  Eigen::Vector3d beyond = out.velocity;             // Σ_{i≥k} q̇_i J_i
  for (int k = 0; k < n; ++k) {
    out.velocity_d_q.col(k) = before.cross(out.jacobian.col(k)) + axes.col(k).cross(beyond);
    before += q_dot[k] * axes.col(k);
    beyond -= q_dot[k] * out.jacobian.col(k);
  }
  return out;
}

}  // namespace vsaopt::chain
