# A run that is fine but judged against an impossible threshold: the
# verification fails (exit 1).
name: failing-check
initial: {q_deg: [90, 100]}
target: {q_deg: [90, 100]}
controller: {type: none}
simulation: {t_end: 0.05}
checks: {max_model_disagreement: 1.0e-15}
