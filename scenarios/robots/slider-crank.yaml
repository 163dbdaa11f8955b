# A slider-crank: crank 0.05 m, connecting rod 0.2 m, a slider on the
# ground's x axis (a prismatic tree joint) pulled back by a spring, a
# flywheel on the crank and a constant 0.2 N m drive on it. Checked against the closed-form
# slider position x = r cos(theta) + sqrt(l^2 - r^2 sin^2(theta)) and the
# energy balance (tests/validation/mechanism_file_test.cpp).
kind: linkage
gravity: 9.81
bodies:
  - {name: crank,  mass: 0.2, com: [0.025, 0], inertia: 2.0e-3}   # with its flywheel
  - {name: rod,    mass: 0.5, com: [0.1, 0],   inertia: 1.7e-3}
  - {name: slider, mass: 1.0, com: [0, 0],     inertia: 1.0e-3}
joints:
  - {name: theta, parent: ground, child: crank, parent_point: [0, 0]}
  - {name: phi,   parent: crank,  child: rod,   parent_point: [0.05, 0]}   # relative to the crank
  - {name: x, type: prismatic, parent: ground, child: slider, parent_point: [0, 0], axis: [1, 0]}
closures:
  - {name: wrist_pin, body_a: rod, point_a: [0.2, 0], body_b: slider, point_b: [0, 0]}
springs:
  - {name: return_spring, body_a: slider, point_a: [0, 0], body_b: ground, point_b: [0.4, 0], stiffness: 200, rest_length: 0.1}
torques:
  - {joint: theta, value: 0.2}
actuated: [theta]
configuration:   # theta 150 deg; phi in degrees, x in metres (q_deg converts revolute joints only)
  q_deg: [150, -157, 0.15]
