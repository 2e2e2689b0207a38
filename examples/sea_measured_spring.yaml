# A series-elastic actuator with a measured, progressive spring (issue 15): torque over deflection
# from a bench test, interpolated by a monotone cubic; a torque-limited PD motor with joint-torque
# feedback (case D's motor with the clip of eq. 38); a link that hangs under gravity with a little
# viscous damping. The table's range [-0.3, 0.3] rad is a deflection limit (extrapolation: error).
name: sea-measured-spring
joint:
  link_inertia: 0.05         # M [kg m^2]
  motor:
    model: pt2_jtf
    inertia: 0.05            # B [kg m^2]
    kp: 2000                 # K_P [N m/rad]
    kd: 40                   # K_D [N m s/rad]
    torque_limit: 10         # [N m]
  spring:
    model: table
    deflection: [-0.3, -0.2, -0.1, -0.05, 0, 0.05, 0.1, 0.2, 0.3]   # [rad]
    torque: [-14.0, -6.5, -2.3, -1.05, 0, 1.03, 2.28, 6.4, 14.2]    # [N m]
    extrapolation: error
  link:
    gravity_torque: 1.0      # m g l [N m]
    damping: 0.01            # [N m s/rad]
control:
  motor_velocity: 6          # [rad/s]
horizon:
  final_time: 0.6            # [s]
