joint:
  link_inertia: 1.0
  motor:
    model: velocity_source
  spring:
    model: linear
    stiffness: 100
  link:
    range: [10 deg, 90 deg]
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
