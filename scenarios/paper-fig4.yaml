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
