# Andrews' squeezing mechanism: problem `andrews` of the Test Set for IVP
# Solvers (Mazzia, Magherini, Iavernaro, Univ. Bari, release 2.4; formerly
# the CWI test set of Lioen and de Swart), in the test set's coordinates
# (beta, Theta, gamma, Phi, delta, Omega, epsilon), its data and its
# consistent start. Seven bodies, a spring, a constant drive torque, no
# gravity; one degree of freedom (beta). Both plants reach the test set's
# reference state at t = 0.03 s (docs/mechanisms.md).
kind: linkage
gravity: 0
bodies:
  - {name: body1, mass: 0.04325, com: [0.00092, 0], inertia: 2.194e-06}
  - {name: body2, mass: 0.00365, com: [-0.0115, 0], inertia: 4.41e-07}
  - {name: body3, mass: 0.02373, com: [0.01874, 0.01043], inertia: 5.255e-06}
  - {name: body4, mass: 0.00706, com: [0, -0.00579], inertia: 5.667e-07}
  - {name: body5, mass: 0.0705, com: [0.02308, 0.00916], inertia: 1.169e-05}
  - {name: body6, mass: 0.00706, com: [0.00579, 0], inertia: 5.667e-07}
  - {name: body7, mass: 0.05498, com: [0.01228, 0.00449], inertia: 1.912e-05}
joints:
  - {name: beta,    parent: ground, child: body1, parent_point: [0, 0]}
  - {name: Theta,   parent: body1,  child: body2, parent_point: [0.007, 0]}
  - {name: gamma,   parent: ground, child: body3, parent_point: [-0.03635, 0.03273]}
  - {name: Phi,     parent: body5,  child: body4, parent_point: [0.04, 0]}
  - {name: delta,   parent: ground, child: body5, parent_point: [-0.06934, -0.00227]}
  - {name: Omega,   parent: body7,  child: body6, parent_point: [0, -0.04]}
  - {name: epsilon, parent: ground, child: body7, parent_point: [-0.06934, -0.00227]}
closures:   # the point E where bodies 2, 3, 4 and 6 meet
  - {name: E_3, body_a: body2, point_a: [-0.028, 0], body_b: body3, point_b: [0, -0.035]}
  - {name: E_4, body_a: body2, point_a: [-0.028, 0], body_b: body4, point_b: [0, -0.02]}
  - {name: E_6, body_a: body2, point_a: [-0.028, 0], body_b: body6, point_b: [0.02, 0]}
springs:
  - {name: spring, body_a: ground, point_a: [0.014, 0.072], body_b: body3, point_b: [0.02, -0.018], stiffness: 4530, rest_length: 0.07785}
torques:
  - {joint: beta, value: 0.033}
free: [beta]
configuration:   # the test set's start, to 30 digits (double precision keeps 17)
  q: [-0.0617138900142764496358948458001, 0, 0.455279819163070380255912382449,
      0.222668390165885884674473185609, 0.487364979543842550225598953530,
      -0.222668390165885884674473185609, 1.23054744454982119249735015568]
