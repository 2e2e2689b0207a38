# A URDF that is not there.
robot:
  urdf: no_such_robot.urdf
  base_link: base
  tip_link: hand
  joints: {}
control: {motor_velocity: 8}
horizon: {final_time: 0.5}
