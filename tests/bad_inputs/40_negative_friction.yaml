joint:
  preset: qa_joint
  spring:
    friction: {coulomb: -1}
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
