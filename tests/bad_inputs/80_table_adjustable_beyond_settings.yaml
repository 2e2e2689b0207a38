joint:
  link_inertia: 0.05
  motor:
    model: velocity_source
  spring:
    model: table
    deflection: [-0.3, 0, 0.3]
    settings: [0, 1, 2]
    torque: [[-5, 0, 5], [-10, 0, 10], [-20, 0, 20]]
    adjustable: {min: 0, max: 2.5}
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
