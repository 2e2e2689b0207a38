joint:
  link_inertia: 0.05
  motor:
    model: velocity_source
  spring:
    model: linear
    stiffness: 100
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
initial_state: 30 deg
