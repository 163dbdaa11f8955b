# basin-L's question at L = 20 asked of the five-bar written as a general
# linkage (robots/five-bar.yaml through linkages/five-bar-compensator.yaml):
# the paper's compensator from a 7 x 7 grid of starts over the same box,
# q^i +- 30 deg per joint (q1 in [60, 120], q2 in [70, 130] deg), to
# q^f = (150, 160) deg, on the general DAE and reduced-ODE plants. Its
# outcomes are the closed-form five-bar's over the same starts (docs/sweeps.md,
# "Sweeps over a linkage"). 49 samples of 1 s.
name: five-bar-linkage-basin
base: ../linkages/five-bar-compensator.yaml
# the reduced ODE stops at the singularity measure 0.01, the closed-form
# five-bar's threshold (Table I's robot), instead of the file's default 1e-6
set:
  robot.singularity_threshold: 0.01
grid:
  - path: initial.q_deg[0]
    from: 60
    to: 120
    count: 7
  - path: initial.q_deg[1]
    from: 70
    to: 130
    count: 7
