#include "vsaopt/sim/exact_propagator.hpp"

#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace vsaopt::sim {

ExactPropagator::ExactPropagator(const model::Dynamics& model) {
  if (!model.is_linear()) throw std::invalid_argument("exact propagation needs a linear model");
  const int n = model.state_dim();
  const int m = model.input_dim();
  a_.resize(n, n);
  b_.resize(n, m);
  const Vector zero_x = Vector::Zero(n);
  const Vector zero_u = Vector::Zero(m);
  model.jacobians(zero_x, zero_u, model.mode_at(zero_x, zero_u), a_, b_);
  augmented_ = Matrix::Zero(n + 2, n + 2);
  exponential_.resize(n + 2, n + 2);
}

void ExactPropagator::propagate(const ConstVectorRef& x, const ConstVectorRef& u0,
                                const ConstVectorRef& rate, double h, VectorRef out) {
  exponential_ = step_matrix(u0, rate, h);
  advance(exponential_, x, 0.0, out);
}

Matrix ExactPropagator::step_matrix(const ConstVectorRef& u0, const ConstVectorRef& rate,
                                    double h) {
  const Eigen::Index n = a_.rows();
  augmented_.topLeftCorner(n, n) = a_ * h;
  augmented_.block(0, n, n, 1) = b_ * u0 * h;
  augmented_.block(0, n + 1, n, 1) = b_ * rate * h;
  augmented_(n + 1, n) = h;
  return augmented_.exp();
}

void ExactPropagator::advance(const Matrix& step, const ConstVectorRef& x, double tau,
                              VectorRef out) const {
  const Eigen::Index n = a_.rows();
  // z = [x; 1; τ]; E z keeps the last two entries [1; τ + h].
  out = step.topLeftCorner(n, n) * x + step.block(0, n, n, 1) + step.block(0, n + 1, n, 1) * tau;
}

Matrix ExactPropagator::transition(double h) const { return (a_ * h).exp(); }

}  // namespace vsaopt::sim
