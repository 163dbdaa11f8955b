# PD plus the static load on the slider-crank (robots/slider-crank.yaml):
# the crank from 150 to 120 deg against gravity, the slider's spring and the
# constant torque. The static load makes the target an equilibrium, so the
# error must vanish (final error <= 1e-6 rad) and the input stay below
# 5 N m.
name: slider-crank-pd-gravity
robot: {kind: linkage, file: ../robots/slider-crank.yaml}
target: {q_deg: [120]}
controller: {type: pd_gravity, kp: [2.0], kd: [0.2]}
simulation: {t_end: 3.0, output_dt: 0.001}
requirements:
  final_error: 1.0e-6
  max_input: 5.0
