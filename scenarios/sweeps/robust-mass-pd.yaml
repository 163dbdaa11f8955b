# robust-mass.yaml for PD + gravity (Kp = 20, Kd = 2 N m/rad, N m s/rad),
# from the PD scenario's start and target: +-20 % link masses and inertias
# in the plant, the controller's gravity model nominal, 1000 samples.
name: robust-mass-pd
base: ../pd-gravity.yaml
plants: both
grid:
  # judged at 1e-3 rad (the scenario's) and at 1e-2 rad: a +-20 % gravity
  # model error leaves a steady offset between the two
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
