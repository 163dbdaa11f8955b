# The paper's five-bar (Table I of Le, Kang, Suh, Kyung: "A Linear Output
# Feedback Controller for a 2-DOF Parallel Robot") as a general linkage:
# the same robot as the built-in closed forms, in the same coordinates q'
# (docs/model.md), so the two agree term by term (docs/mechanisms.md).
kind: linkage
gravity: 9.81
bodies:   # frames at the proximal joint, x along the link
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
actuated: [q1, q2]
configuration:   # the paper's q^i; q3, q4 near the working branch (P above the elbows)
  q_deg: [90, 100, -23, 11]
