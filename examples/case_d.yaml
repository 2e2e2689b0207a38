# Case D (Table 1): PT2 motor with joint torque feedback (B theta_ddot = tau_m - tau_J) (PD position control of theta towards the integrated command theta_d),
# Illustrative: K_P is 100x K_J (footnote 2 of the paper).
name: case-d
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
control:
  motor_velocity: 1.0        # [rad/s]
horizon:
  final_time: 1.2            # [s]
