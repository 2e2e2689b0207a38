#pragma once
// Seeded random arms for the tests of the arm's solvers (issue 16): planar chains of two or three
// links of a thrower's size, each joint's motor any of the four kinds, its spring linear or the
// QA joint's, tuned to the link it drives so that every arm swings within a throw's horizon.

#include <random>
#include <stdexcept>

#include "vsaopt/chain/rigid_body_dynamics.hpp"
#include "vsaopt/model/presets.hpp"
#include "vsaopt/ocp/arm_problem.hpp"

namespace vsaopt::testing {

/// One arm, before the check that its springs hold its start.
inline ocp::ArmProblem draw_arm(std::mt19937& rng, bool with_limits, int links_wanted) {
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<>(a, b)(rng); };
  auto pick = [&](int n) { return std::uniform_int_distribution<>(0, n - 1)(rng); };
  ocp::ArmProblem p;
  p.name = "random-arm";
  p.source = "test";
  const int dof = links_wanted > 0 ? links_wanted : 2 + pick(2);
  std::vector<chain::PlanarLink> links;
  for (int i = 0; i < dof; ++i) {
    const double length = uniform(0.2, 0.35), mass = uniform(0.2, 0.6);
    links.push_back({"j" + std::to_string(i), length, mass, uniform(0.3, 0.6) * length,
                     mass * length * length / 12.0});
  }
  const bool gravity = pick(2) == 1;
  p.arm.chain = chain::planar_chain(links, Eigen::Vector3d(0.0, gravity ? -9.81 : 0.0, 0.0));
  const chain::Matrix m = chain::mass_matrix(p.arm.chain, chain::Vector::Zero(dof));
  for (int i = 0; i < dof; ++i) {
    const double inertia = m(i, i), omega = uniform(12.0, 30.0);  // rad/s at the link
    model::JointParams j;
    j.motor.kind = static_cast<model::MotorKind>(pick(4));
    if (j.motor.kind != model::MotorKind::velocity_source) {
      j.motor.inertia = uniform(0.2, 0.5) * inertia;
      const bool pt1 = j.motor.kind == model::MotorKind::pt1;
      j.motor.kp = (pt1 ? 50.0 : 2.0e4) * j.motor.inertia;  // 20 ms lag; ω_m ≈ 140 rad/s
      j.motor.kd = pt1 ? 0.0 : 300.0 * j.motor.inertia;
    }
    if (pick(3) == 0) {
      j.spring = model::qa_joint_preset().spring;  // progressive; its stiffness is its own
    } else {
      j.spring.kind = model::SpringKind::linear;
      j.spring.stiffness = inertia * omega * omega;
    }
    if (with_limits && pick(3) != 0) {
      j.deflection_limit.kind = model::DeflectionLimit::Kind::constant;
      j.deflection_limit.value = uniform(0.15, 0.5);
    }
    p.arm.joints.push_back(j);
    const double v = uniform(4.0, 10.0);
    p.motor_velocity.push_back({-v, v});
  }
  p.final_time = uniform(0.3, 0.6);
  p.objective.point = Eigen::Vector3d(links.back().length, 0.0, 0.0);
  if (pick(2) == 1) p.objective.direction = Eigen::Vector3d(0.0, 1.0, 0.0);
  return p;
}

/// One arm (of `links` links; 0: two or three); an arm whose springs cannot hold its start
/// against gravity is drawn again.
inline ocp::ArmProblem random_arm(std::mt19937& rng, bool with_limits = true, int links = 0) {
  for (;;) {
    ocp::ArmProblem p = draw_arm(rng, with_limits, links);
    try {
      (void)p.model();
      return p;
    } catch (const std::invalid_argument&) {
    }
  }
}

/// The same arm with a joint range around each joint's start (±0.05–0.5 rad) and a velocity limit
/// on each motor with a velocity state (0.5–1.5 times its command's bound): bounds for the
/// derivative checks of their peaks, kept or not.
inline ocp::ArmProblem with_state_bounds(ocp::ArmProblem p, std::mt19937& rng) {
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<>(a, b)(rng); };
  const chain::ArmModel arm = p.model();
  for (int i = 0; i < arm.dof(); ++i) {
    model::JointParams& j = p.arm.joints[static_cast<std::size_t>(i)];
    const double q0 = arm.initial_state()[arm.q_index(i)], reach = uniform(0.05, 0.5);
    j.link.range = model::Range{q0 - reach, q0 + reach};
    if (arm.joint(i).theta_dot_index() >= 0)
      j.motor.velocity_limit =
          uniform(0.5, 1.5) * p.motor_velocity[static_cast<std::size_t>(i)].max;
  }
  return p;
}

}  // namespace vsaopt::testing
