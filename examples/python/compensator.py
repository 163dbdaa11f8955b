"""The paper's compensator on both plants, plotted, then a controller of
your own on the same move.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/compensator.py [--t-end 1.0] [--out runs/py]
"""
import argparse

import matplotlib
matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt
import numpy as np

import fivebar

ap = argparse.ArgumentParser()
ap.add_argument("--t-end", type=float, default=1.0)
ap.add_argument("--out", default="runs/python-example")
args = ap.parse_args()

# 1. The paper's Fig. 3 run: its scenario file, the compensator at L = 800.
s = fivebar.load_scenario("scenarios/paper-fig3.yaml")
s.t_end = args.t_end
r = fivebar.validate(s)  # both plants in lockstep; the GIL is released meanwhile
print(r, "failed:", [c["name"] for c in r.failed_checks])
print("drift", r.metrics["max_constraint_drift_position"], "m;",
      "DAE vs ODE", r.metrics["max_model_disagreement_q"], "rad")
r.write(args.out + "/fig3", force=True)  # summary.json, dae.csv, ode.csv, report.html

fig, ax = plt.subplots()
for plant, style in ((r.dae, "-"), (r.ode, "--")):
    ax.plot(plant.t, np.degrees(plant.q[:, 0]), style, label=f"q1 {plant.plant}")
    ax.plot(plant.t, np.degrees(plant.q[:, 1]), style, label=f"q2 {plant.plant}")
ax.set_xlabel("t [s]")
ax.set_ylabel("angle [deg]")
ax.legend()
fig.savefig(args.out + "/fig3-q.png", dpi=100)


# 2. Your own controller: PD plus gravity compensation, written in Python.
class MyPd(fivebar.Controller):
    name = "my_pd"
    reads_velocity = True  # dq is measured (state feedback)
    time_invariant = True

    def __init__(self, scenario, kp=20.0, kd=2.0):
        self.scenario, self.kp, self.kd = scenario, kp, kd

    def torque(self, t, xi, q, dq):
        e = q - self.scenario.target
        return -self.kp * e - self.kd * dq + self.scenario.gravity(q)


mine = fivebar.Scenario(name="my-pd", initial={"q_deg": [90, 100]}, target={"q_deg": [150, 160]},
                        simulation={"t_end": args.t_end}, requirements={"settle_within": 1.5})
r2 = fivebar.validate(mine, MyPd(mine))
print(r2, "final error", r2.metrics["final_error"], "rad")
r2.write(args.out + "/my-pd", force=True)
