# The paper's semi-global claim measured over a region: the compensator
# (a = 2, b = 1, c1 = 1) from every start of a 41 x 41 grid over the box
# q^i +- 30 deg per joint, to the paper's target q^f = (150, 160) deg, for
# L in {5, 20, 100, 800}. The box: every start in it assembles, its corners
# keep the singularity margin >= 0.24 (`fivebar model --q-deg 60,130`), and
# it is the neighbourhood of the paper's own start. 6724 samples of 1 s on
# both plants (docs/sweeps.md, docs/benchmarks.md for the time it takes).
name: basin-L
base: ../paper-fig3.yaml
# the ODE plant's stepper chosen per sample from the loop's fastest pole
# (docs/ode.md, "Which stepper") instead of the base's rosenbrock4: dopri5
# at L = 5 and 20, where it costs half as much; rosenbrock4 at 100 and 800,
# as in the base
set:
  simulation.ode.stepper: auto
plants: both
grid:
  - path: controller.L
    values: [5, 20, 100, 800]
  - path: initial.q_deg[0]
    from: 60
    to: 120
    count: 41
  - path: initial.q_deg[1]
    from: 70
    to: 130
    count: 41
group_by: [controller.L]
