# A crank-rocker four-bar in a vertical plane: ground pivots 0.3 m apart,
# crank 0.1 m, coupler 0.35 m, rocker 0.25 m (Grashof: 0.1 + 0.35 <= 0.3 +
# 0.25, so the crank turns fully). Uniform bars (inertia m l^2 / 12).
# Checked against the closed-form position analysis of a four-bar and its
# energy (tests/validation/mechanism_file_test.cpp).
kind: linkage
gravity: 9.81
bodies:
  - {name: crank,   mass: 0.1, com: [0.05, 0],  inertia: 8.333e-5}
  - {name: coupler, mass: 0.3, com: [0.175, 0], inertia: 3.0625e-3}
  - {name: rocker,  mass: 0.2, com: [0.125, 0], inertia: 1.0417e-3}
joints:
  - {name: theta2, parent: ground, child: crank,   parent_point: [0, 0]}
  - {name: theta3, parent: crank,  child: coupler, parent_point: [0.1, 0]}   # relative to the crank
  - {name: theta4, parent: ground, child: rocker,  parent_point: [0.3, 0]}
closures:
  - {name: pin_B, body_a: coupler, point_a: [0.35, 0], body_b: rocker, point_b: [0.25, 0]}
actuated: [theta2]
configuration:   # crank at 60 deg, the open branch (the coupler above the line from A to the rocker's pivot)
  q_deg: [60, -34, 75]
