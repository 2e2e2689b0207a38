#include "vsaopt/sim/simulate.hpp"

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <stdexcept>

#include "simulate_internal.hpp"

namespace vsaopt::sim {
namespace detail {

SampleRecorder::SampleRecorder(Trajectory& t, std::vector<double> grid, int n, int m, int q)
    : traj(t) {
  const auto rows = static_cast<Eigen::Index>(grid.size());
  traj.t = std::move(grid);
  traj.x.resize(rows, n);
  traj.u.resize(rows, m);
  traj.quadrature.resize(rows, q);
}

void SampleRecorder::record(int j, const Vector& x, const Vector& u, const Vector* quad) {
  traj.x.row(j) = x.transpose();
  traj.u.row(j) = u.transpose();
  if (quad != nullptr) traj.quadrature.row(j) = quad->transpose();
}

std::string out_of_time(const Deadline& deadline, double t) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "stopped at t = %.6g s: the time budget (%.3g s) ran out", t,
                deadline.budget_s());
  return buf;
}

}  // namespace detail

Method fastest_adaptive_method(const model::Dynamics& model, double t_f) {
  const int n = model.state_dim();
  const Vector x = Vector::Zero(n), u = Vector::Zero(model.input_dim());
  model::Matrix fx(n, n), fu(n, model.input_dim());
  model.jacobians(x, u, model.mode_at(x, u), fx, fu);
  const Eigen::VectorXcd eig = fx.eigenvalues();
  const double radius = eig.size() ? eig.cwiseAbs().maxCoeff() : 0.0;
  constexpr double kStabilityLimit = 3.3;  // Dormand–Prince 5(4) on the negative real axis
  constexpr double kMostSteps = 1e4;
  return radius * t_f / kStabilityLimit > kMostSteps ? Method::adaptive : Method::runge_kutta;
}

SimResult simulate(const model::Dynamics& model, const Vector& x0, const ControlSchedule& control,
                   const SimOptions& options) {
  if (x0.size() != model.state_dim())
    throw std::invalid_argument("initial state has the wrong dimension");
  if (control.input_dim() != model.input_dim())
    throw std::invalid_argument("control has " + std::to_string(control.input_dim()) +
                                " components, the model takes " +
                                std::to_string(model.input_dim()));
  if (options.samples < 2) throw std::invalid_argument("samples must be at least 2");
  if (!(options.rel_tol > 0.0 && options.abs_tol > 0.0))
    throw std::invalid_argument("integration tolerances must be positive");
  const bool has_quadrature = options.quadrature.size > 0;
  Method method = options.method;
  if (method == Method::automatic)
    method = has_quadrature      ? Method::adaptive
             : model.is_linear() ? Method::exact
                                 : fastest_adaptive_method(model, control.final_time());
  if (method == Method::exact && !model.is_linear())
    throw std::invalid_argument("exact propagation needs a linear model");
  if (method != Method::adaptive && has_quadrature)
    throw std::invalid_argument("quadratures need the adaptive method");
  SimResult result;
  if (options.deadline.passed()) {  // the back ends look at the clock only every so often
    result.timed_out = true;
    result.message = detail::out_of_time(options.deadline, 0.0);
    return result;
  }
  switch (method) {
    case Method::exact:
      result = detail::simulate_exact(model, x0, control, options);
      break;
    case Method::runge_kutta:
      result = detail::simulate_runge_kutta(model, x0, control, options);
      break;
    default:
      result = detail::simulate_adaptive(model, x0, control, options);
  }
  result.method_used = method;
  return result;
}

}  // namespace vsaopt::sim
