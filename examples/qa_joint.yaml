# The DLR QA-joint preset at constant stiffness sigma = 9 deg (Sec. 6.1, "throwing with striking
# out once"). See case_h.yaml for what the preset contains and which values are reconstructed.
name: qa-joint
joint:
  preset: qa_joint
control:
  motor_velocity: 65 deg/s
horizon:
  final_time: 0.5            # [s]
