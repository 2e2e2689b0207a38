joint:
  link_inertia: 1.0
  motor:
    model: velocity_source
  spring:
    model: linear
    stiffness: 100
horizon:
  final_time: 0.8
