# The paper's compensator (L = 20) on the five-bar written as a general
# linkage (robots/five-bar.yaml, Table I's robot): the paper's move from
# (90, 100) to (150, 160) deg, run on the general DAE and reduced-ODE plants
# instead of the five-bar's closed forms. What the law must do: settle
# within 1e-3 rad inside 1 s and end within 1e-4 rad (measured 0.452 s and
# 4.5e-8 rad, the same as the five-bar's own plants give).
name: five-bar-compensator
robot: {kind: linkage, file: ../robots/five-bar.yaml}
initial: {q_deg: [90, 100]}
target: {q_deg: [150, 160]}
controller: {type: output_feedback, L: 20}
simulation: {t_end: 1.0, output_dt: 0.001}
requirements:
  settle_within: 1.0
  final_error: 1.0e-4
