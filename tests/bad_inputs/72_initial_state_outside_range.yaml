joint:
  link_inertia: 1.0
  motor:
    model: velocity_source
  spring:
    model: linear
    stiffness: 100
  link:
    range: [-30 deg, 30 deg]
    gravity_torque: 5
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
initial_state: {q: 45 deg}
