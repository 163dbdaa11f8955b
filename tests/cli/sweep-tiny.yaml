# Six short samples for the command-line tests (progress line, exit codes).
name: tiny
base:
  name: pd
  initial: {q_deg: [90, 100]}
  target: {q_deg: [120, 110]}
  controller: {type: pd_gravity, kp: [20, 20], kd: [2, 2]}
  simulation: {t_end: 0.05, output_dt: 0.01}
grid:
  - path: initial.q_deg[0]
    values: [80, 90, 100]
  - {path: "controller.kp[1]", values: [10, 20]}
