# Hammering (issue 15): the link of case A's velocity-source joint must hit a nail at q = 0.5 rad
# as fast as possible; the hit ends the motion, at any instant up to 1.2 s. The answer reaches
# the position exactly at t_f and not before.
name: hammer-hit
joint:
  link_inertia: 1.0          # M [kg m^2]
  motor:
    model: velocity_source
  spring:
    model: linear
    stiffness: 100           # K_J [N m/rad]
control:
  motor_velocity: 1.0        # [rad/s]
horizon:
  final_time: [0.1, 1.2]     # [s]
objective:
  link_velocity_at: {position: 0.5}
