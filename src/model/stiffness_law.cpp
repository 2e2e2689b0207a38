#include "vsaopt/model/stiffness_law.hpp"

#include <algorithm>
#include <stdexcept>

namespace vsaopt::model {

StiffnessLawJoint::StiffnessLawJoint(const JointModel& base, double time_constant)
    : base_(base), time_constant_(time_constant), n_(base.state_dim()) {
  const SpringParams& s = base.params().spring;
  if (s.kind != SpringKind::qa_exponential || !s.adjustable)
    throw std::invalid_argument("the stiffness law (47) needs an adjustable QA spring");
  if (!(time_constant >= 0.0)) throw std::invalid_argument("time constant must be >= 0");
  sigma_min_ = s.adjustable->min;
  sigma_max_ = s.adjustable->max;
  std::vector<std::string> names = base.layout().names();
  names.push_back("sigma");
  layout_ = StateLayout(std::move(names));
}

double StiffnessLawJoint::law(const ConstVectorRef& z, const Mode& mode) const {
  switch (mode.branch[2]) {
    case -1:
      return sigma_min_;
    case 1:
      return sigma_max_;
    default:
      return base_.deflection(z.head(n_));
  }
}

double StiffnessLawJoint::stiffness(const ConstVectorRef& z, const Mode& mode) const {
  return time_constant_ > 0.0 ? z[n_] : law(z, mode);
}

Vector StiffnessLawJoint::base_input(const ConstVectorRef& z, const ConstVectorRef& u,
                                     const Mode& mode) const {
  Vector ub(2);
  ub[0] = u[0];
  ub[1] = stiffness(z, mode);
  return ub;
}

void StiffnessLawJoint::f(const ConstVectorRef& z, const ConstVectorRef& u, const Mode& mode,
                          VectorRef zdot) const {
  base_.f(z.head(n_), base_input(z, u, mode), mode, zdot.head(n_));
  zdot[n_] = time_constant_ > 0.0 ? (law(z, mode) - z[n_]) / time_constant_ : 0.0;
}

void StiffnessLawJoint::jacobians(const ConstVectorRef& z, const ConstVectorRef& u,
                                  const Mode& mode, MatrixRef fz, MatrixRef fu) const {
  Matrix fx(n_, n_), fub(n_, 2);
  base_.jacobians(z.head(n_), base_input(z, u, mode), mode, fx, fub);
  fz.setZero();
  fu.setZero();
  fz.topLeftCorner(n_, n_) = fx;
  fu.topRows(n_) = fub.col(0);
  // ∂σ*/∂x: (e_θ − e_q) while σ* follows φ, zero on a clamp.
  Eigen::RowVectorXd dlaw = Eigen::RowVectorXd::Zero(n_);
  if (mode.branch[2] == 0) {
    dlaw[base_.theta_index()] = 1.0;
    dlaw[base_.q_index()] = -1.0;
  }
  if (time_constant_ > 0.0) {
    fz.block(0, n_, n_, 1) = fub.col(1);
    fz.block(n_, 0, 1, n_) = dlaw / time_constant_;
    fz(n_, n_) = -1.0 / time_constant_;
  } else {
    fz.topLeftCorner(n_, n_) += fub.col(1) * dlaw;
  }
}

void StiffnessLawJoint::events(const ConstVectorRef& z, const ConstVectorRef& u, const Mode& mode,
                               VectorRef g) const {
  const int e = base_.event_count();
  if (e > 0) base_.events(z.head(n_), base_input(z, u, mode), mode, g.head(e));
  const double phi = base_.deflection(z.head(n_));
  g[e] = phi - sigma_min_;
  g[e + 1] = phi - sigma_max_;
}

Mode StiffnessLawJoint::mode_at(const ConstVectorRef& z, const ConstVectorRef& u) const {
  const double phi = base_.deflection(z.head(n_));
  Mode m;
  m.branch[2] = static_cast<std::int8_t>(phi <= sigma_min_ ? -1 : (phi >= sigma_max_ ? 1 : 0));
  Mode base_mode = base_.mode_at(z.head(n_), base_input(z, u, m));
  base_mode.branch[2] = m.branch[2];
  return base_mode;
}

void StiffnessLawJoint::on_event(int i, int direction, Mode& mode) const {
  const int e = base_.event_count();
  if (i < e) {
    base_.on_event(i, direction, mode);
  } else if (i == e) {  // φ crosses σ_min
    mode.branch[2] = static_cast<std::int8_t>(direction > 0 ? 0 : -1);
  } else {  // φ crosses σ_max
    mode.branch[2] = static_cast<std::int8_t>(direction > 0 ? 1 : 0);
  }
}

}  // namespace vsaopt::model
