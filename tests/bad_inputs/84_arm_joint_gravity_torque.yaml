# In an arm gravity acts on the chain: a joint's link.gravity_torque is refused.
robot:
  planar_chain:
    - {name: shoulder, length: 0.25, mass: 0.42, com: 0.135, inertia: 2.18e-3}
  joints:
    shoulder:
      motor: {model: velocity_source}
      spring: {model: linear, stiffness: 40}
      link: {gravity_torque: 1}
control: {motor_velocity: 8}
horizon: {final_time: 0.5}
