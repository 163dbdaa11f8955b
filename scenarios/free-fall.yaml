# No torque: the linkage falls from q^i under gravity. Checks the plants
# against each other and the energy balance (W = 0, E conserved).
name: free-fall
initial: {q_deg: [90, 100]}
target: {q_deg: [90, 100]}
controller:
  type: none
simulation:
  t_end: 0.5
  output_dt: 0.001
