# The paper's first simulation (Section IV, Fig. 3): set point move from
# q^i = (90, 100) deg to q^f = (150, 160) deg with the output-feedback
# cpaper's first simulation (Section IV, Fig. 3): set point move from
# q^i = (90, 100) deg to q^f = (150, 160) deg with the output-feedback
# compensator at L = 800. a, b and c1 are  are not given by the 0paper; these are
# tal: {q_deg: [170}
, atol: 1.0e-10}
