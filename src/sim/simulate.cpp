#include "vsaopt/sim/simulate.hpp"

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

}  // namespace detail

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
    method = model.is_linear() && !has_quadrature ? Method::exact : Method::adaptive;
  if (method == Method::exact && !model.is_linear())
    throw std::invalid_argument("exact propagation needs a linear model");
  if (method == Method::exact && has_quadrature)
    throw std::invalid_argument("quadratures need the adaptive method");
  SimResult result = method == Method::exact
                         ? detail::simulate_exact(model, x0, control, options)
                         : detail::simulate_adaptive(model, x0, control, options);
  result.method_used = method;
  return result;
}

}  // namespace vsaopt::sim
