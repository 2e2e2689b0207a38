# A multi-joint arm file with a bad solver section.
robot:
  planar_chain:
    - {name: shoulder, length: 0.25, mass: 0.42, com: 0.135, inertia: 2.18e-3}
    - {name: elbow, length: 0.25, mass: 0.23, com: 0.098, inertia: 1.78e-3}
  joints:
    shoulder: {motor: {model: velocity_source}, spring: {model: linear, stiffness: 40}}
    elbow: {motor: {model: velocity_source}, spring: {model: linear, stiffness: 20}}
control: {motor_velocity: 8}
horizon: {final_time: 0.5}
solver: {method: nelder_mead}
