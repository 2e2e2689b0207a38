joint:
  preset: qa_joint
  spring:
    adjustable: {min: 10 deg, max: 15 deg}
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
