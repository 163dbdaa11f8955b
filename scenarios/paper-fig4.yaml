# The paper's second simulation (Section IV, Fig. 4): set point move from
# q^f = (150, 160) deg back to q^i = (90, 100) deg with the output-feedback
# compensator at L = 800. a, b and c1 are not given by the paper; these are
# the project's documented defaults (docs/controller.md).
name: paper-fig4
initial: {q_deg: [150, 160], dq: [0, 0]}
target: {q_deg: [90, 100]}
controller:
  type: output_feedback
  L: 800
  a: 2
  b: 1
  c1: 1.0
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
  premise: {v2_nonincreasing: true}   # Theorem 1's V2 never rises between rows
