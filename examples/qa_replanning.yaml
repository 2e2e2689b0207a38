# The QA-joint throw of qa_joint.yaml (one back-swing, 65 deg/s, sigma = 9 deg, phi <= sigma) as a
# controller replanning it would ask for: simulations at rtol 1e-6 give the switch time within
# 2e-7 of the optimum (docs/theory.md §7, "Search tolerance and optimality") in ~0.6 ms
# (docs/performance.md). Only the final state is written.
name: qa-replanning
joint:
  preset: qa_joint
control:
  motor_velocity: 65 deg/s
horizon:
  final_time: 0.38           # [s]
solver:
  method: switching_time
  switches: 1
simulation:
  rel_tol: 1.0e-6
  samples: 2
