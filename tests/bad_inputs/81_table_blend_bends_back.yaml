joint:
  link_inertia: 0.05
  motor:
    model: velocity_source
  spring:
    model: table
    deflection: [-0.3, -0.1, 0, 0.1, 0.3]
    settings: [0, 0.1, 1, 1.05]
    torque: [[-1, -0.5, 0, 0.5, 1], [-100, -99, 0, 99, 100], [-1, -0.5, 0, 0.5, 1], [-100, -99, 0, 99, 100]]
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
