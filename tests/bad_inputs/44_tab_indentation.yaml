joint:
	link_inertia: 1
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
