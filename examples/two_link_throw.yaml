# A planar two-link arm with series-elastic joints, read from a URDF (issue 16). The shoulder's
# spring is the softer one (proximal joints store energy first, the whip). Gravity acts in the
# arm's plane, along -y. Read it with `vsaopt check`, run a command with `vsaopt simulate`,
# solve it with `vsaopt solve` (docs/file-format.md, "Multi-joint arms").
name: two-link-throw
robot:
  urdf: two_link_throw.urdf     # relative to this file
  base_link: base
  tip_link: hand
  gravity: [0, -9.81, 0]        # [m/s^2], in the base frame
  joints:
    shoulder:
      motor: {model: pt2_jtf, inertia: 0.01, kp: 2000, kd: 40, torque_limit: 10}
      spring: {model: linear, stiffness: 40}
      deflection_limit: 0.4
    elbow:
      motor: {model: pt2_jtf, inertia: 0.005, kp: 2000, kd: 40, torque_limit: 5}
      spring: {model: linear, stiffness: 20}
      deflection_limit: 0.4
control:
  motor_velocity: {shoulder: 8 rad/s, elbow: 8 rad/s}
horizon:
  final_time: 0.5
objective:
  tip_speed: {point: [0, 0, 0], direction: [0, 1, 0]}   # the hand's origin, along +y
