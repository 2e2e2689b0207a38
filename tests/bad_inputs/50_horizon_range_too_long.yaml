# A free release instant whose upper end is 1.6e5 periods of a linear PD-motor joint (case D's
# parameters): the PMP answer of such a horizon loses its sign to underflow (issue 20).
joint:
  link_inertia: 1.0
  motor:
    model: pt2_jtf
    inertia: 0.5
    kp: 1.0e4
    kd: 150
  spring:
    model: linear
    stiffness: 100
control:
  motor_velocity: 1.0
horizon:
  final_time: [1.0, 1.0e5]
