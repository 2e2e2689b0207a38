joint:
  link_inertia: 1.0
  motor:
    model: velocity_source
    velocity_limit: 2
  spring:
    model: linear
    stiffness: 100
control:
  motor_velocity: [3, 5]
horizon:
  final_time: 0.8
