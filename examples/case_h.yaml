# Case H (Table 1): the DLR QA-joint (Sec. 6): PT2 motor with joint torque feedback, the
# exponential spring (36), the motor torque limit (38), phi <= sigma (44), and sigma in [3, 15] deg
# as the stiffness input. Inertias, gains and the torque limit are RECONSTRUCTED (the paper gives
# none): M = 1.2 kg m^2, B = 0.3 kg m^2, K_P = 1e5 N m/rad, K_D = 350 N m s/rad, 80 N m.
name: case-h
joint:
  preset: qa_joint           # the values below restate the preset so the file is self-contained
  link_inertia: 1.2          # M [kg m^2] (reconstructed)
  motor:
    model: pt2_jtf
    inertia: 0.3             # B [kg m^2] (reconstructed)
    kp: 1.0e5                # K_P [N m/rad] (reconstructed)
    kd: 350                  # K_D [N m s/rad] (reconstructed)
    torque_limit: 80         # [N m] (reconstructed)
  spring:
    model: qa_exponential
    a: 40                    # [N m] (eq. 36)
    c: 15                    # [1/rad] (eq. 36)
    sigma: 9 deg             # preset (Sec. 6.2, "moderate")
    adjustable:
      min: 3 deg             # eq. (44)
      max: 15 deg
  deflection_limit: sigma    # phi <= sigma (eq. 44)
control:
  motor_velocity: 65 deg/s   # the speed-gain peak of Fig. 8
horizon:
  final_time: 0.5            # [s]
