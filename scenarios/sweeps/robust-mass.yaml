# Monte Carlo robustness of the compensator at L = 20 to model error: the
# plant's link masses and inertias drawn uniformly within +-20 % of Table I,
# each link on its own, 1000 samples; the controller keeps the nominal
# robot (controller.model). The same for PD + gravity: robust-mass-pd.yaml.
name: robust-mass
base: ../paper-fig3.yaml
plants: both
grid:
  - path: controller.L
    values: [20]
  # the same runs judged at the paper's 1e-3 rad and at 1e-2 rad: a +-20 %
  # gravity model error leaves a steady offset between the two
  - path: requirements.settle_tolerance
    values: [1.0e-3, 1.0e-2]
random:
  - path: robot.links[*].mass
    relative_uniform: 0.2
  - path: robot.links[*].inertia
    relative_uniform: 0.2
count: 1000
seed: 1
group_by: [requirements.settle_tolerance]
