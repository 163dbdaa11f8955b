#!/usr/bin/python3
"""What a controller written in Python costs, and whether runs in Python
threads proceed in parallel (docs/benchmarks.md, "Python").

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--repeats 5] [--t-end 1.0]

Needs the Release build of the module (cmake --preset release builds it
into build/python). Prints medians of the repeats, all measured in this one
run:

1. the PD move (pd_gravity, the paper's q^i -> q^f) on each plant alone,
   with the built-in C++ law and with the same law as a fivebar.Controller
   subclass: wall time per simulated second and per controller call
   (calls counted in the Python controller; the built-in run makes the
   same calls, the trajectories agree to 1e-9 rad);
2. two runs of the built-in law one after the other, and the same two in
   two Python threads: the ratio shows whether the GIL is released while a
   run integrates (2.0 on two idle cores means fully parallel).
"""

import argparse
import platform
import statistics
import threading
import time

import numpy as np

import fivebar


def pd_move(t_end):
    return fivebar.Scenario(name="pd-move", initial={"q_deg": [90, 100]}, target={"q_deg": [150, 160]},
                            controller={"type": "pd_gravity", "kp": [20, 20], "kd": [2, 2]},
                            simulation={"t_end": t_end, "output_dt": 0.001})


class PythonPd(fivebar.Controller):
    name = "python_pd_gravity"
    reads_velocity = True
    time_invariant = True

    def __init__(self, scenario):
        self.s = scenario
        self.qd = scenario.target
        self.calls = 0

    def torque(self, t, xi, q, dq):
        self.calls += 1
        return -20.0 * (q - self.qd) - 2.0 * dq + self.s.gravity(q)


def timed(f):
    t0 = time.perf_counter()
    out = f()
    return time.perf_counter() - t0, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--t-end", type=float, default=1.0)
    a = ap.parse_args()
    s = pd_move(a.t_end)
    print(f"machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
          f"fivebar {fivebar.__version__}; {time.strftime('%Y-%m-%d')}; medians of {a.repeats}")
    print(f"{'plant':6} {'law':7} {'wall [s]':>10} {'per sim. s [s]':>15} {'calls':>9} {'per call [us]':>14}")
    for plant in ("dae", "ode"):
        builtin = [timed(lambda: fivebar.validate(s, plants=plant))[0] for _ in range(a.repeats)]
        py_times, calls = [], 0
        for _ in range(a.repeats):
            c = PythonPd(s)
            dt, r = timed(lambda: fivebar.validate(s, c, plants=plant))
            assert r.verdict == "pass", r.failed_checks
            py_times.append(dt)
            calls = c.calls
        wb, wp = statistics.median(builtin), statistics.median(py_times)
        print(f"{plant:6} {'C++':7} {wb:10.4f} {wb / a.t_end:15.4f} {calls:9d} {1e6 * wb / calls:14.2f}")
        print(f"{plant:6} {'Python':7} {wp:10.4f} {wp / a.t_end:15.4f} {calls:9d} {1e6 * wp / calls:14.2f}")
        print(f"{plant:6} Python overhead per call {1e6 * (wp - wb) / calls:.2f} us, run {wp / wb:.1f}x the C++ law's")

    def two_sequential():
        fivebar.validate(s)
        fivebar.validate(s)

    def two_threads():
        ts = [threading.Thread(target=fivebar.validate, args=(s,)) for _ in range(2)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    seq = statistics.median(timed(two_sequential)[0] for _ in range(a.repeats))
    par = statistics.median(timed(two_threads)[0] for _ in range(a.repeats))
    print(f"two validations (both plants, built-in law): sequential {seq:.4f} s, two threads {par:.4f} s, "
          f"speed-up {seq / par:.2f}")


if __name__ == "__main__":
    main()
