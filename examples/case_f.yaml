# Case F (Table 1): velocity source + variable stiffness: K_J(t) is a second input (Sec. 5.1).
name: case-f
joint:
  link_inertia: 1.0          # M [kg m^2]
  motor:
    model: velocity_source
  spring:
    model: linear
    stiffness: 100           # K_J preset / constant command [N m/rad]
    adjustable:              # K_J(t) in [min, max] becomes the second control input
      min: 25                # [N m/rad]  (omega = 5 rad/s)
      max: 400               # [N m/rad]  (omega = 20 rad/s)
control:
  motor_velocity: 1.0        # [rad/s]
horizon:
  final_time: 1.2            # [s]
