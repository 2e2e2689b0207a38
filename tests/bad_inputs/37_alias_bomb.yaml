a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]
b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]
c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]
d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]
joint:
  link_inertia: 1.0
  motor:
    model: velocity_source
  spring:
    model: linear
    stiffness: 100
control:
  motor_velocity: 1.0
horizon:
  final_time: 0.8
