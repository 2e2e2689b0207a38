# Case G (Table 1): case F with a constant deflection limit (Sec. 5.2, Fig. 6 left).
name: case-g
joint:
  link_inertia: 1.0          # M [kg m^2]
  motor:
    model: velocity_source
  spring:
    model: linear
    stiffness: 100           # [N m/rad]
    adjustable:
      min: 25                # [N m/rad]
      max: 400               # [N m/rad]
  deflection_limit: 0.15     # [rad]
control:
  motor_velocity: 1.0        # [rad/s]
horizon:
  final_time: 1.2            # [s]
