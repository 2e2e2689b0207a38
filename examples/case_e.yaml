# Case E (Table 1): case D with a constant elastic deflection limit |phi| <= phi_max (Sec. 4).
name: case-e
joint:
  link_inertia: 1.0          # M [kg m^2]
  motor:
    model: pt2_jtf
    inertia: 0.5             # B [kg m^2]
    kp: 1.0e4                # K_P [N m/rad]
    kd: 150                  # K_D [N m s/rad]
  spring:
    model: linear
    stiffness: 100           # K_J [N m/rad]
  deflection_limit: 0.15     # |phi| <= 0.15 rad
control:
  motor_velocity: 1.0        # [rad/s]
horizon:
  final_time: 1.2            # [s]
