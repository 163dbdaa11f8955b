# The compensator at L = 20 sampled at 1 kHz (scenarios/sampled-1khz.yaml)
# over measurement noise levels and 0 to 3 sample periods of input delay,
# 20 noise seeds per cell (each sample draws its own noise sequence).
name: noise-delay
base: ../sampled-1khz.yaml
plants: both
grid:
  - path: controller.delay
    values: [0, 1, 2, 3]
  - path: controller.noise_std
    values: [0, 1.0e-5, 1.0e-4, 1.0e-3]
count: 20
seed: 1
group_by: [controller.delay, controller.noise_std]
