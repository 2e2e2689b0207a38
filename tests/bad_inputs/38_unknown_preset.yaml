joint:
  preset: dlr_hand_arm
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
