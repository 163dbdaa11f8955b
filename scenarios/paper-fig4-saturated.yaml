# Saturated variant (|u_i| <= 5 N m) of the paper's second simulation (Section IV, Fig. 4): set point move from
# q^f = (150, 160) deg back to q^i = (90, 100) deg with the output-feedback
# compensator at L = 800. a, b and c1 are not given by the paper; these are
# the project's documented defaults (docs/controller.md).
name: paper-fig4-saturated
initial: {q_deg: [150, 160], dq: [0, 0]}
target: {q_deg: [90, 100]}
controller:
  type: output_feedback
  L: 800
  a: 2
  b: 1
  c1: 1.0
  torque_limit: [5, 5]   # N m per joint
simulation:
  t_end: 1.0
  output_dt: 0.001
  dae: {formulation: ggl, rtol: 1.0e-8, atol: 1.0e-10}
  ode: {stepper: rosenbrock4, rtol: 1.0e-8, atol: 1.0e-10}
# The paper's claim (Section IV): "the robot completes the motion in one
# second and achieves the desired configuration within reasonable
# tolerances", read here as: every actuated joint within 1e-3 rad (0.057
# deg) of the target for good before t = 1 s, and at the end.
requirements:
  settle_within: 1.0
  settle_tolerance: 1.0e-3
  final_error: 1.0e-3
# Outcome (docs/controller.md): the move does not settle within 1 s: the
# torques switch between the limits and the linkage overshoots, q1 turning
# at 54 deg (t = 0.38 s) and 132 deg (0.85 s), q2 at 26 deg (0.48 s) and
# 129 deg (0.99 s). The simulation verdict passes (both models
# agree, no drift); the controller verdict fails (the paper's claim does
# not hold under saturation), so `fivebar validate` exits 1.
