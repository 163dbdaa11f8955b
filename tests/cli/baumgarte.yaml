# index1 with Baumgarte terms: valid alone, refused with --formulation ggl
name: baumgarte
initial: {q_deg: [90, 100]}
target: {q_deg: [150, 160]}
controller: {type: none}
simulation:
  t_end: 0.1
  dae: {formulation: index1, baumgarte_alpha: 10}
