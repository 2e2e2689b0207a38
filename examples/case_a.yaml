# Case A (Table 1): velocity-source motor + series elastic actuator (linear spring).
# The paper gives no numbers for cases A-G; these are illustrative: omega = sqrt(K_J/M) = 10 rad/s.
name: case-a
joint:
  link_inertia: 1.0          # M [kg m^2]
  motor:
    model: velocity_source   # theta_dot = u
  spring:
    model: linear
    stiffness: 100           # K_J [N m/rad]
control:
  motor_velocity: 1.0        # |u| <= 1 rad/s
horizon:
  final_time: 1.2            # t_f [s], about two half periods (pi/omega = 0.314 s)
objective: link_velocity
solver:
  method: auto
  switches: auto
