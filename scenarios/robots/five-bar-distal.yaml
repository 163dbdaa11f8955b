# The five-bar of five-bar.yaml with other actuation: motors at the base
# joint q1 and at the elbow q3, so that (q1, q3) are the independent
# coordinates and q2, q4 follow from the closure. Its motion is the same
# physics as five-bar.yaml's: a free swing from the same start must agree
# (tests/validation/mechanism_file_test.cpp), a check of the coordinate
# partitioning itself.
kind: linkage
gravity: 9.81
bodies:
  - {name: link1, mass: 0.1950, com: [0.3367, 0], inertia: 4.567e-3}
  - {name: link2, mass: 0.1950, com: [0.3367, 0], inertia: 4.567e-3}
  - {name: link3, mass: 0.2538, com: [0.2400, 0], inertia: 8.626e-3}
  - {name: link4, mass: 0.2538, com: [0.2400, 0], inertia: 8.626e-3}
joints:
  - {name: q1, parent: ground, child: link1, parent_point: [0, 0]}
  - {name: q2, parent: ground, child: link2, parent_point: [0.424, 0]}
  - {name: q3, parent: link1, child: link3, parent_point: [0.46, 0]}
  - {name: q4, parent: link2, child: link4, parent_point: [0.46, 0]}
closures:
  - {name: effector, body_a: link3, point_a: [0.46, 0], body_b: link4, point_b: [0.46, 0]}
actuated: [q1, q3]
configuration:   # q1 and q3 of the paper's q^i (q3 = -23.1335 deg); q2, q4 near it
  q_deg: [90, 100, -23.1335, 11]
