joint:
  link_inertia: 0.05
  motor:
    model: velocity_source
  spring:
    model: table
    deflection: [-0.3, 0, 0.3]
    torque: [1, 2, 10]
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
