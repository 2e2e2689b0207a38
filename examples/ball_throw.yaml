# Throwing a ball as far as possible (issue 15): the QA-joint at sigma = 9 deg with a ball held
# at 0.3 m on the link, the joint's axis 1 m above the floor; released at the best instant in
# [0.2, 0.6] s. q = 0 points down; the ball lands at the x the summary's release block reports.
name: ball-throw
joint:
  preset: qa_joint
control:
  motor_velocity: 65 deg/s
horizon:
  final_time: [0.2, 0.6]     # [s], release free in this range
objective:
  throw_distance: {radius: 0.3, height: 1.0, gravity: 9.81}
