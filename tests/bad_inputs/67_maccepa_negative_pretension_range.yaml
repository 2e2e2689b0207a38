joint:
  link_inertia: 0.05
  motor:
    model: velocity_source
  spring:
    model: maccepa
    spring_constant: 771
    lever: 0.03
    pin_distance: 0.125
    drum_radius: 0.01
    pretension: 0.5
    adjustable: {min: -0.5, max: 1.5}
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
