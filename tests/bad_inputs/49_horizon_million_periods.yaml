# horizon.final_time: 1.0e6 typed for 1.0e-1 on the QA-joint preset (issue 20): 1.5e6 natural
# periods, refused before any solve instead of running for minutes.
joint:
  preset: qa_joint
control:
  motor_velocity: 65 deg/s
horizon:
  final_time: 1.0e6
