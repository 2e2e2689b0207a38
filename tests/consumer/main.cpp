// Simulates case A at t_f = π/ω with u = +v: the link must reach 2v (q̇ = v(1 − cos ωt)).
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vsaopt/model/joint_model.hpp>
#include <vsaopt/sim/simulate.hpp>

int main() {
  vsaopt::model::JointParams p;
  p.link_inertia = 1.0;
  p.spring.stiffness = 100.0;
  const vsaopt::model::JointModel m(p);
  const auto c =
      vsaopt::sim::bang_bang({}, vsaopt::sim::Level::upper, -1.0, 1.0, std::numbers::pi / 10);
  const auto r = vsaopt::sim::simulate(m, vsaopt::model::Vector::Zero(3), c);
  std::printf("q_dot(t_f) = %.12f rad/s\n", r.x_final[2]);
  return r.ok && std::abs(r.x_final[2] - 2.0) < 1e-12 ? 0 : 1;
}
