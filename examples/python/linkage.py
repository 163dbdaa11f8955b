"""A planar linkage from its mechanism file, under a controller written in
Python, on both general plants; then the same move with the built-in PD
law plus its static load, written as a run directory with its report.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/linkage.py [--t-end 2.0] [--out runs/linkage]
"""
import argparse

import matplotlib
matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt
import numpy as np

import fivebar

ap = argparse.ArgumentParser()
ap.add_argument("--t-end", type=float, default=2.0)
ap.add_argument("--out", default="runs/linkage")
args = ap.parse_args()

# The four-bar of scenarios/robots/four-bar.yaml: crank theta2 actuated,
# coupler theta3 and rocker theta4 follow from the loop closure.
m = fivebar.load_mechanism("scenarios/robots/four-bar.yaml")
print(m, "coordinates", m.coordinates)
target = np.radians(120.0)  # the crank's set point


# 1. Your own law: u = f(t, q, v) of every coordinate and rate. A PD on the
# crank whose pull is capped at 0.5 rad of error; without gravity
# compensation the linkage's weight holds it off its target (compare 2).
def crank_law(t, q, v):
    error = np.clip(target - q[0], -0.5, 0.5)  # at most 0.5 rad of pull
    return [0.8 * error - 0.08 * v[0]]


r = fivebar.run_mechanism(m, args.t_end, controller=crank_law)
print(r, "failed:", [c["name"] for c in r.failed_checks])
print("DAE closure drift", max(r.dae.closure), "m; crank at the end", np.degrees(r.dae.q[-1, 0]), "deg")

fig, ax = plt.subplots()
for plant, style in ((r.dae, "-"), (r.ode, "--")):
    for i, name in enumerate(r.coordinates):
        ax.plot(plant.t, np.degrees(plant.q[:, i]), style, label=f"{name} ({plant.plant})")
ax.set_xlabel("t [s]")
ax.set_ylabel("angle [deg]")
ax.legend()
fig.savefig(args.out + "-angles.png", dpi=100)

# 2. The built-in PD with the static load (gravity held): the crank settles
# on its target; summary.json, the CSVs, linkage.json and report.html.
r2 = fivebar.run_mechanism(m, args.t_end, kp=[0.8], kd=[0.08], target=[target], gravity=True, out=args.out, force=True)
print(r2, "metrics", r2.summary["metrics"]["dae"])
