# A mechanism written inline in the scenario (the keys of a mechanism file
# under robot): a uniform 0.5 m, 1 kg bar on an actuated pivot, held by PD
# plus its static load at 45 deg above the horizontal. No loop: nc = 0, so
# both plants integrate the same two states. At rest on target the input is
# the static load m g (l / 2) cos(45 deg) = 1.734 N m, which
# tests/validation/linkage_scenario_test.cpp checks.
name: pendulum-inline
robot:
  kind: linkage
  gravity: 9.81
  bodies:
    - {name: bar, mass: 1.0, com: [0.25, 0], inertia: 0.0208333}   # m l^2 / 12
  joints:
    - {name: theta, parent: ground, child: bar, parent_point: [0, 0]}
  actuated: [theta]
  configuration: {q_deg: [0]}
target: {q_deg: [45]}
controller: {type: pd_gravity, kp: [20], kd: [2]}
simulation: {t_end: 3.0, output_dt: 0.001}
requirements:
  settle_within: 2.0
  final_error: 1.0e-6
