# A MACCEPA joint (Van Ham et al. 2007; issue 15): a lever B on the link, a spring kappa from its
# tip to a pin at C on the motor's arm, pretensioned by a drum of radius r turned to p. The
# pretension is the second input: the stiffness at rest kappa B C r p / (C - B) goes from 0 at
# p = 0 to 0.46 N m/rad at p = 1.5 rad. A light link, driven by a velocity-source motor.
name: maccepa-throw
joint:
  link_inertia: 2.0e-3       # M [kg m^2]
  motor:
    model: velocity_source
  spring:
    model: maccepa
    spring_constant: 771     # kappa [N/m]
    lever: 0.03              # B [m]
    pin_distance: 0.125      # C [m]
    drum_radius: 0.01        # r [m]
    pretension: 0.5          # p [rad], the preset
    adjustable: {min: 0, max: 1.5}
  deflection_limit: 60 deg   # the lever's travel
control:
  motor_velocity: 5          # [rad/s]
horizon:
  final_time: 0.5            # [s]
