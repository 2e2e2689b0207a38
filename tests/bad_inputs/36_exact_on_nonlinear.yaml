joint:
  preset: qa_joint
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
simulation:
  method: exact
