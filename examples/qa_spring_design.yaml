# A design study (issue 18): the QA-joint's exponential spring, tau = a sinh(c phi) about its
# preset, with the deflection limited to sigma (eq. 44) as in the paper. Which a [N m] and
# c [1/rad] give the best mean speed gain over the motor velocities 40-120 deg/s?
#
#   vsaopt design examples/qa_spring_design.yaml \
#     --vary joint.spring.a=20:80 --vary joint.spring.c=5:25 \
#     --over control.motor_velocity=40deg/s:120deg/s:10deg/s \
#     --metric mean:speed_gain --out out/design
#
# The start design is the preset's spring (a = 40 N m, c = 15 1/rad), written out here so that
# the study starts from it.
name: qa-spring-design
joint:
  preset: qa_joint
  spring:
    a: 40
    c: 15
control:
  motor_velocity: 65 deg/s
horizon:
  final_time: 0.5            # [s]
