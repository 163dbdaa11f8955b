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
