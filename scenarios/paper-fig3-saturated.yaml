# Saturated variant (|u_i| <= 5 N m) of the paper's first simulation (Section IV, Fig. 3): set point move from
# q^i = (90, 100) deg to q^f = (150, 160) deg with the output-feedback
# compensator at L = 800. a, b and c1 are not given by the paper; these are
# the project's documented defaults (docs/controller.md).
name: paper-fig3-saturated
initial: {q_deg: [90, 100], dq: [0, 0]}
target: {q_deg: [150, 160]}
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
# Outcome (docs/controller.md): the move does not converge; both plants stop
# at the parallel singularity, and `fivebar validate` exits 3 (aborted).
