# robust-mass.yaml for PD + gravity (Kp = 20, Kd = 2 N m/rad, N m s/rad),
# from the PD scenario's start and target: +-20 % link masses and inertias
# in the plant, the controller's gravity model nominal, 1000 samples.
name: robust-mass-pd
base: ../pd-gravity.yaml
plants: both
random:
  - path: robot.links[*].mass
    relative_uniform: 0.2
  - path: robot.links[*].inertia
    relative_uniform: 0.2
count: 1000
seed: 1
