# PD plus gravity compensation, the state-feedback law of the paper's
# reference [10], on the paper's move: the baseline the compensator is
# compared with.
name: pd-gravity
initial: {q_deg: [90, 100]}
target: {q_deg: [150, 160]}
controller:
  type: pd_gravity
  kp: [20, 20]   # N m/rad
  kd: [2, 2]     # N m s/rad
simulation:
  t_end: 3.0
  output_dt: 0.001
# What the baseline must do: settle (1e-3 rad) within 1.5 s and end within
# 1e-4 rad of the target (measured: 0.82 s and 2e-9 rad). A gravity
# compensation with a wrong g leaves a steady offset of ~1e-3 rad and more.
requirements:
  settle_within: 1.5
  settle_tolerance: 1.0e-3
  final_error: 1.0e-4
