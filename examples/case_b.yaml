# Case B (Table 1): PT1 motor (tau_m = K_P (u - theta_dot), B theta_ddot = tau_m) + linear spring.
# Illustrative parameters: motor time constant B/K_P = 10 ms, omega = 10 rad/s.
name: case-b
joint:
  link_inertia: 1.0          # M [kg m^2]
  motor:
    model: pt1
    inertia: 0.5             # B [kg m^2]
    kp: 50                   # K_P [N m s/rad]
  spring:
    model: linear
    stiffness: 100           # K_J [N m/rad]
control:
  motor_velocity: 1.0        # [rad/s]
horizon:
  final_time: 1.2            # [s]
