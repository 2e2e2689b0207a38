joint:
  link_inertia: 1
  motor: {model: velocity_source}
  spring:
    model: linear
    stiffness: 100
    adjustable: {min: 400, max: 25}
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
