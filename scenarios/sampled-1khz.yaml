# The compensator at L = 20 implemented at 1 kHz with zero-order hold, its
# observer advanced by RK4 each period (docs/controller.md: the largest
# period that still converges at L = 20 is 1.32 ms).
name: sampled-1khz
initial: {q_deg: [90, 100]}
target: {q_deg: [150, 160]}
controller:
  type: output_feedback
  L: 20
  a: 2
  b: 1
  c1: 1.0
  period: 0.001
simulation:
  t_end: 1.0
  output_dt: 0.001
# The motion claim of the paper's Section IV, for the sampled loop (V2 is
# not required: sampling makes it rise between samples).
requirements:
  settle_within: 1.0
  settle_tolerance: 1.0e-3
  final_error: 1.0e-3
