# Six short samples of a sweep over a scenario on a linkage (the shipped
# slider-crank under PD plus its static load) for the command-line tests:
# threads against mpirun, extract and validate.
name: linkage-tiny
base: ../../scenarios/linkages/slider-crank-pd-gravity.yaml
set:
  simulation.t_end: 0.2
grid:
  - path: initial.q_deg[0]
    values: [130, 150, 170]
  - {path: "controller.kp[0]", values: [2, 4]}
