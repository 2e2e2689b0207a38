# The arm of examples/two_link_throw.yaml written as a planar chain, without a URDF: each link
# along its x axis at q = 0, `com` the centre of mass's distance from its joint along the link,
# `inertia` the moment about z through the centre of mass (issue 16).
name: two-link-planar
robot:
  planar_chain:
    - {name: shoulder, length: 0.25, mass: 0.42, com: 0.135, inertia: 2.18e-3}
    - {name: elbow, length: 0.25, mass: 0.23, com: 0.098, inertia: 1.78e-3}
  gravity: [0, -9.81, 0]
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
  motor_velocity: 8 rad/s       # one bound for every joint
horizon:
  final_time: 0.5
objective:
  tip_speed: {point: [0.25, 0, 0], direction: [0, 1, 0]}   # the end of the forearm, along +y
