#include "vsaopt/sim/joint_work.hpp"

namespace vsaopt::sim {

Quadrature joint_work_quadrature(const model::JointModel& model) {
  Quadrature q;
  q.size = 3;
  q.integrand = [&model](const Vector& x, const Vector& u, const Vector& rate,
                         const model::Mode& mode, model::VectorRef out) {
    const model::JointPower p = model.power(x, u, rate, mode);
    out[0] = p.input;
    out[1] = p.dissipated;
    out[2] = p.stiffness;
  };
  return q;
}

}  // namespace vsaopt::sim
