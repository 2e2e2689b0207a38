joint:
  link_inertia: 1.0
  motor:
    model: pt2
    inertia: 0.5
    kp: 1.0e4
    kd: 150
    velocity_limit: 0
  spring:
    model: linear
    stiffness: 100
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
