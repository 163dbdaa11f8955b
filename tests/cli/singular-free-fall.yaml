# No torque and no requirements: the linkage falls into the parallel
# singularity within a second; both plants stop there and, with nothing
# failed up to the stop, the run is `aborted` (exit 3).
name: singular-free-fall
initial: {q_deg: [90, 100]}
target: {q_deg: [90, 100]}
controller: {type: none}
simulation:
  t_end: 3.0
  output_dt: 0.001
