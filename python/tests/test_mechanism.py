"""fivebar.load_mechanism and fivebar.run_mechanism against independent routes.

The four-bar of scenarios/robots/four-bar.yaml is checked with its own
geometry and mass data written out again here (crank 0.1 m about (0, 0),
coupler 0.35 m pinned at the crank's end, its angle relative to the crank,
rocker 0.25 m about (0.3, 0); uniform bars), not with the code's closure or
energy routines. Runs are short (0.2 to 0.3 s).
"""

import json
import math
import os
import pathlib
import signal
import threading
import time

import numpy as np
import pytest

import fivebar

ROBOTS = pathlib.Path(os.environ.get("FIVEBAR_SCENARIO_DIR", pathlib.Path(__file__).parents[2] / "scenarios")) / "robots"
FOUR_BAR = ROBOTS / "four-bar.yaml"

# the file's data: mass [kg], COM along the bar [m], inertia about the COM [kg m^2]
CRANK, COUPLER, ROCKER = (0.1, 0.05, 8.333e-5), (0.3, 0.175, 3.0625e-3), (0.2, 0.125, 1.0417e-3)
G = 9.81


def e(angle):
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def e_perp(angle):
    return np.stack([-np.sin(angle), np.cos(angle)], axis=-1)


def four_bar_points(q):
    """Crank tip A, the coupler's far end and the rocker's tip, (n, 2) each."""
    t2, t3, t4 = q[:, 0], q[:, 1], q[:, 2]
    a = 0.1 * e(t2)
    return a, a + 0.35 * e(t2 + t3), np.array([0.3, 0.0]) + 0.25 * e(t4)


def four_bar_energies(q, v):
    """T and V of the four-bar from its angles and rates, by rigid-body
    kinematics: the crank and the rocker turn about their fixed pivots, the
    coupler's COM moves with the crank's tip plus its own turn."""
    t2, t3, t4 = q[:, 0], q[:, 1], q[:, 2]
    w2, w3, w4 = v[:, 0], v[:, 0] + v[:, 1], v[:, 2]
    phi3 = t2 + t3
    (m1, c1, i1), (m2, c2, i2), (m3, c3, i3) = CRANK, COUPLER, ROCKER
    v_com2 = 0.1 * w2[:, None] * e_perp(t2) + c2 * w3[:, None] * e_perp(phi3)
    kinetic = 0.5 * (i1 + m1 * c1**2) * w2**2 + 0.5 * m2 * np.sum(v_com2**2, axis=1) + 0.5 * i2 * w3**2
    kinetic += 0.5 * (i3 + m3 * c3**2) * w4**2
    y1 = c1 * np.sin(t2)
    y2 = 0.1 * np.sin(t2) + c2 * np.sin(phi3)
    y3 = c3 * np.sin(t4)
    return kinetic, G * (m1 * y1 + m2 * y2 + m3 * y3)


@pytest.fixture(scope="module")
def passive():
    return fivebar.run_mechanism(fivebar.load_mechanism(FOUR_BAR), 0.3)


def test_a_mechanism_file_is_read_and_assembled():
    m = fivebar.load_mechanism(FOUR_BAR)
    assert (m.nq, m.nc, m.nu) == (3, 2, 1)
    assert m.coordinates == ["theta2", "theta3", "theta4"]
    # the configuration closes the loop by the file's own geometry
    a, coupler_end, rocker_end = four_bar_points(m.configuration[None, :])
    assert np.linalg.norm(coupler_end - rocker_end) < 1e-12
    assert m.configuration[0] == pytest.approx(np.radians(60), abs=1e-15)
    assert m.description["coordinates"][0]["role"] == "actuated"


def test_both_plants_keep_the_four_bar_closed_and_agree(passive):
    # closure: the DAE holds phi to its integration error (~rtol x the link
    # lengths, 1e-9 m at rtol 1e-8), the ODE assembles it by Newton at every
    # row; 1e-7 m leaves a factor of 100
    assert passive.verdict == "pass", passive.failed_checks
    assert passive.dae.status == passive.ode.status == "complete"
    for run in (passive.dae, passive.ode):
        assert run.q.shape == (301, 3) and run.v.shape == (301, 3) and run.u.shape == (301, 1)
        _, coupler_end, rocker_end = four_bar_points(run.q)
        assert np.max(np.linalg.norm(coupler_end - rocker_end, axis=1)) < 1e-7
    # the free swing moves the crank by far more than the plants' difference
    assert np.ptp(passive.dae.q[:, 0]) > 0.1
    assert np.max(np.abs(passive.dae.q - passive.ode.q)) < 1e-6


def test_the_energy_columns_are_the_rigid_body_energies_and_are_conserved(passive):
    for run in (passive.dae, passive.ode):
        kinetic, potential = four_bar_energies(run.q, run.v)
        scale = np.max(np.abs(potential - potential[0])) + np.max(kinetic)
        # same state, two formulas: to round-off (the file's inertias are
        # the ones written here)
        assert np.max(np.abs(run.kinetic - kinetic)) < 1e-12 * scale
        code_potential = run.energy - run.kinetic
        assert np.max(np.abs((code_potential - code_potential[0]) - (potential - potential[0]))) < 1e-12 * scale
        # passive and undamped: T + V holds to integration error (1e3 rtol of the scale, the run's own limit)
        total = kinetic + potential
        assert np.max(np.abs(total - total[0])) < 1e3 * 1e-8 * scale
        assert np.all(run.u == 0.0) and np.all(run.work == 0.0)


def test_a_pd_run_applies_the_documented_law_and_balances_its_work():
    kp, kd, target = 0.5, 0.05, np.pi / 2
    r = fivebar.run_mechanism(FOUR_BAR, 0.3, kp=[kp], kd=[kd], target=[target])
    assert r.actuated == ["theta2"]
    for run in (r.dae, r.ode):
        u = kp * (target - run.q[:, 0]) - kd * run.v[:, 0]
        assert np.max(np.abs(run.u[:, 0] - u)) < 1e-12 * np.max(np.abs(u))
        # W is the integral of u v_2 (the only input): by Simpson's rule on
        # the 1 ms rows, at every other row. The rule's error (h^4 terms) and
        # the plants' (rtol 1e-8) come to 1.3e-8 of W here (the trapezoidal
        # rule's h^2 error would be 2e-5): 1e-7 of W
        power = run.u[:, 0] * run.v[:, 0]
        h = run.t[1] - run.t[0]
        w = np.concatenate([[0.0], np.cumsum(h / 3 * (power[0:-2:2] + 4 * power[1:-1:2] + power[2::2]))])
        assert np.max(np.abs(run.work[::2] - w)) < 1e-7 * np.max(np.abs(w))
        assert np.max(np.abs(w)) > 1e-3
    assert r.verdict == "pass", r.failed_checks


def test_a_stiff_law_runs_on_the_stepper_named():
    # kd = 1000 on the four-bar's crank: a pole that holds dopri5 (the
    # default for a PD law) near 1e-5 s steps; it spends a 20000-step budget
    # before t = 0.25 s (tests/validation/linkage_scenario_test.cpp), where
    # rosenbrock4 finishes the move and the run passes
    kw = dict(kp=[100.0], kd=[1000.0], target=[np.radians(70.0)], gravity=True, max_steps=20000)
    stiff = fivebar.run_mechanism(FOUR_BAR, 0.5, stepper="rosenbrock4", **kw)
    assert stiff.ode.status == "complete" and stiff.verdict == "pass", stiff.failed_checks
    assert stiff.summary["run"]["ode_stepper"] == "rosenbrock4"
    plain = fivebar.run_mechanism(FOUR_BAR, 0.5, **kw)
    assert plain.ode.status == "step_limit"
    assert plain.summary["run"]["ode_stepper"] == "dopri5"
    with pytest.raises(ValueError, match="stepper: unknown ODE stepper 'auto': expected dopri5 or rosenbrock4"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, stepper="auto", **kw)
    with pytest.raises(TypeError, match="stepper must be a str or None"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, stepper=4, **kw)


def test_one_plant_alone_gives_its_rows_of_the_both_plant_run(tmp_path):
    # neither plant reads the other: the rows of a plant run alone are its
    # rows of the both-plant run, to the bit
    kw = dict(kp=[0.5], kd=[0.05], target=[np.pi / 2])
    both = fivebar.run_mechanism(FOUR_BAR, 0.2, **kw)
    for plants, ran, missing in (("dae", "dae", "ode"), ("ode", "ode", "dae")):
        r = fivebar.run_mechanism(FOUR_BAR, 0.2, plants=plants, **kw)
        assert getattr(r, missing).status == "not_run"
        assert len(getattr(r, missing).t) == 0
        assert getattr(r, ran).status == "complete"
        assert np.array_equal(getattr(r, ran).q, getattr(both, ran).q)
        assert np.array_equal(getattr(r, ran).u, getattr(both, ran).u)
        unchecked = {c["name"] for c in r.summary["checks"] if c["status"] == "not_checked"}
        needs = {"max_model_disagreement_q"} | ({"energy_balance_ode"} if ran == "dae" else
                                                {"max_constraint_drift_position", "max_constraint_drift_velocity",
                                                 "energy_balance_dae"})
        assert unchecked == needs
        assert r.verdict == "pass"
        # written with its report: the other plant's CSV holds its header alone
        fivebar.run_mechanism(FOUR_BAR, 0.2, plants=plants, out=tmp_path / plants, **kw)
        assert (tmp_path / plants / f"{missing}.csv").read_text().count("\n") == 1
        assert (tmp_path / plants / f"{ran}.csv").read_text().count("\n") == len(getattr(both, ran).t) + 1
        assert "not run" in (tmp_path / plants / "report.html").read_text()
    with pytest.raises(ValueError, match="plants must be 'both', 'dae' or 'ode'"):
        fivebar.run_mechanism(FOUR_BAR, 0.2, plants="odd")


def test_gravity_adds_the_static_load_and_is_recorded():
    # the five-bar of scenarios/robots/five-bar.yaml, fully actuated: with the
    # static load the PD law settles on its target (C++ tests measure 1e-12
    # rad), without it gravity holds the arm off by g / kp
    target = np.radians([150.0, 160.0])
    errors = {}
    for gravity in (True, False):
        r = fivebar.run_mechanism(ROBOTS / "five-bar.yaml", 2.0, kp=[30, 30], kd=[3, 3], target=target, gravity=gravity)
        assert r.summary["input"]["law"] == ("pd_gravity" if gravity else "pd")
        errors[gravity] = np.max(np.abs(r.dae.q[-1, :2] - target))
    assert errors[True] < 1e-6 < 1e-3 < errors[False]
    with pytest.raises(ValueError, match="gravity=True needs the PD law"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, gravity=True)


def test_a_python_controller_drives_both_plants_as_the_builtin_law_does():
    # the joint PD law written in Python: the same arithmetic at the same
    # states, so the same rows to the bit on both plants
    kp, kd, target = 0.5, 0.05, np.pi / 2
    builtin = fivebar.run_mechanism(FOUR_BAR, 0.3, kp=[kp], kd=[kd], target=[target])
    calls = []

    def pd(t, q, v):
        calls.append(t)
        assert q.shape == (3,) and v.shape == (3,)
        return [kp * (target - q[0]) - kd * v[0]]

    mine = fivebar.run_mechanism(FOUR_BAR, 0.3, controller=pd)
    assert len(calls) > 300  # both plants, trial states included
    for a, b in ((builtin.dae, mine.dae), (builtin.ode, mine.ode)):
        assert np.array_equal(a.q, b.q) and np.array_equal(a.u, b.u)
    assert mine.verdict == "pass" and mine.summary["input"] == {"law": "user"}


def test_a_failing_python_controller_stops_the_run_with_its_exception():
    def late_failure(t, q, v):
        if t > 0.05:
            raise RuntimeError(f"boom at t = {t}")
        return [0.0]

    with pytest.raises(fivebar.ControllerError, match="the Python controller raised") as info:
        fivebar.run_mechanism(FOUR_BAR, 0.3, controller=late_failure)
    assert isinstance(info.value.__cause__, RuntimeError) and "boom" in str(info.value.__cause__)
    with pytest.raises(fivebar.ControllerError, match=r"returned \[1.0, 2.0\]: expected a sequence of 1 finite numbers"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, controller=lambda t, q, v: [1.0, 2.0])
    with pytest.raises(fivebar.ControllerError, match="not finite"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, controller=lambda t, q, v: [float("nan")])
    with pytest.raises(ValueError, match="either controller, or kp"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, controller=lambda t, q, v: [0.0], kp=[1], kd=[1], target=[0])
    with pytest.raises(TypeError, match="controller must be callable"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, controller=3)


def test_out_writes_the_run_directory_with_its_report(tmp_path):
    out = tmp_path / "four-bar"
    r = fivebar.run_mechanism(FOUR_BAR, 0.2, out=out)
    for name in ("summary.json", "dae.csv", "ode.csv", "linkage.json", "report.html"):
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary == r.summary
    assert summary["kind"] == "mechanism" and summary["run"]["files"]["dae.csv"]["rows"] == 201
    assert [c["name"] for c in r.checks] == [c["name"] for c in summary["checks"]]
    dae = np.loadtxt(out / "dae.csv", delimiter=",", skiprows=1)
    assert np.array_equal(dae[:, 1:4], r.dae.q)  # 17 digits: the file holds the rows exactly
    with pytest.raises(FileExistsError):
        fivebar.run_mechanism(FOUR_BAR, 0.2, out=out)
    again = fivebar.run_mechanism(FOUR_BAR, 0.1, out=out, force=True, report=False, formulation="index3")
    assert not (out / "report.html").exists()
    assert json.loads((out / "summary.json").read_text())["run"]["formulation"] == again.summary["run"]["formulation"] == "index3"


def test_bad_arguments_raise_errors_naming_them(tmp_path):
    m = fivebar.load_mechanism(FOUR_BAR)
    with pytest.raises(ValueError, match="t_end"):
        fivebar.run_mechanism(m, -1.0)
    with pytest.raises(ValueError, match="rtol"):
        fivebar.run_mechanism(m, 0.1, rtol=0.5)
    with pytest.raises(ValueError, match=r"kp \(--kp\) needs 1 values"):
        fivebar.run_mechanism(m, 0.1, kp=[1, 2], kd=[1], target=[0])
    with pytest.raises(ValueError, match="kd"):
        fivebar.run_mechanism(m, 0.1, kp=[1])
    with pytest.raises(TypeError, match="kp"):
        fivebar.run_mechanism(m, 0.1, kp=["one"], kd=[1], target=[0])
    with pytest.raises(ValueError, match="unknown DAE formulation 'index2'"):
        fivebar.run_mechanism(m, 0.1, formulation="index2")
    with pytest.raises(TypeError, match="mechanism"):
        fivebar.run_mechanism(42, 0.1)
    with pytest.raises(TypeError, match="t_end"):
        fivebar.run_mechanism(m, "1")
    with pytest.raises(ValueError, match="nonexistent.yaml"):
        fivebar.load_mechanism(tmp_path / "nonexistent.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text(FOUR_BAR.read_text().replace("mass: 0.3", "mass: -0.3"))
    with pytest.raises(ValueError, match=r"bad.yaml:\d+"):
        fivebar.load_mechanism(bad)


def test_the_linkage_example_runs(tmp_path):
    # examples/python/linkage.py, for 0.3 s: both parts run and write their files
    import subprocess
    import sys

    repo = pathlib.Path(__file__).parents[2]
    out = subprocess.run([sys.executable, str(repo / "examples" / "python" / "linkage.py"), "--t-end", "0.3", "--out",
                          str(tmp_path / "run")], cwd=repo, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("<fivebar.MechanismRun 'scenarios/robots/four-bar.yaml': pass>") == 2
    for f in ("run-angles.png", "run/report.html", "run/summary.json", "run/linkage.json"):
        assert (tmp_path / f).stat().st_size > 0, f


def test_the_compensators_observer_is_its_own_linear_ode_driven_by_the_measured_angle():
    # The observer (27) is linear, driven by z1 = q_a - target alone:
    #   z1hat' = z2hat + L a (z1 - z1hat),  z2hat' = v + L^2 b (z1 - z1hat),
    #   v = L^2 d1^2 z1hat - (L^2 + L d2 + c1)(z2hat + L d1 z1hat).
    # Re-integrated here by RK4 in 10 substeps per 1 ms row of the ODE plant
    # (the observer's fastest pole, near -(L^2 + L d2 + c1) = -1446 1/s, needs
    # them), z1 between rows by cubic Hermite interpolation of the rows' q and
    # v (an input error of order dt^4 |q''''|), it gives the plant's xi to
    # 1e-3 of xi's scale; and the loop settles.
    L, a, b, c1 = 20.0, 2.0, 1.0, 1.0
    d1 = 2.0 + a * a / 4.0
    d2 = (b + a * d1) ** 2 + d1 + 0.25
    start = fivebar.load_mechanism(FOUR_BAR).configuration[0]
    target = start + np.radians(10.0)
    run = fivebar.run_mechanism(FOUR_BAR, 1.5, compensator={"L": L}, target=[target])
    assert run.verdict == "pass"
    assert run.law_states == ["z1hat_theta2", "z2hat_theta2"]
    assert run.summary["input"]["law"] == "compensator" and run.summary["input"]["L"] == L
    ode = run.ode
    t, z1, xi, rates = ode.t, ode.q[:, 0] - target, ode.xi, ode.v[:, 0]
    assert xi.shape == (ode.row_count, 2)

    def rate(x, z):
        v = L * L * d1 * d1 * x[0] - (L * L + L * d2 + c1) * (x[1] + L * d1 * x[0])
        return np.array([x[1] + L * a * (z - x[0]), v + L * L * b * (z - x[0])])

    x = xi[0].copy()
    assert x[0] == pytest.approx(z1[0]) and x[1] == 0.0  # z1hat(0) = z1(0), z2hat(0) = 0
    worst, substeps = 0.0, 10
    for k in range(len(t) - 1):
        dt = t[k + 1] - t[k]

        def z(s):  # cubic Hermite on [t_k, t_k+1], s in [0, 1]
            h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
            return h00 * z1[k] + h10 * dt * rates[k] + h01 * z1[k + 1] + h11 * dt * rates[k + 1]

        h = dt / substeps
        for j in range(substeps):
            s0, mid, s1 = j / substeps, (j + 0.5) / substeps, (j + 1.0) / substeps
            k1 = rate(x, z(s0))
            k2 = rate(x + 0.5 * h * k1, z(mid))
            k3 = rate(x + 0.5 * h * k2, z(mid))
            k4 = rate(x + h * k3, z(s1))
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        worst = max(worst, np.max(np.abs(x - xi[k + 1])))
    print(f"observer re-integrated: largest difference {worst:.2e} of xi's scale {np.max(np.abs(xi)):.2e}")
    assert worst < 1e-3 * np.max(np.abs(xi))
    assert run.summary["metrics"]["ode"]["final_error"] < 1e-4
    # z2hat estimates the crank's rate once the observer has converged
    late = t >= 1.0
    assert np.max(np.abs(xi[late, 1] - rates[late])) < 1e-2 * np.max(np.abs(rates))


def test_the_compensator_is_refused_where_it_cannot_run():
    with pytest.raises(ValueError, match="no gain 'K'"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, compensator={"K": 1.0}, target=[1.0])
    with pytest.raises(ValueError, match="needs its set point"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, compensator={})
    with pytest.raises(ValueError, match="not with kp"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, compensator={}, kp=[1.0], target=[1.0])
    with pytest.raises(ValueError, match="fully actuated"):
        fivebar.run_mechanism(ROBOTS / "andrews.yaml", 0.01, compensator={}, target=[0.0])
    with pytest.raises(TypeError, match="dict of gains"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, compensator=20.0, target=[1.0])
    # a passive run's law has no state: rows x 0
    assert fivebar.run_mechanism(FOUR_BAR, 0.01).dae.xi.shape == (11, 0)


def test_requirements_give_the_controller_verdict_from_the_dae_rows():
    # max_input at the DAE rows' own peak |u| (counted here) passes, below it
    # fails the controller verdict and the run; a bad key is refused by name
    run = fivebar.run_mechanism(FOUR_BAR, 0.5, kp=[0.5], kd=[0.05], target=[1.2])
    assert run.controller_verdict == "none"
    peak = float(np.max(np.abs(run.dae.u)))
    ok = fivebar.run_mechanism(FOUR_BAR, 0.5, kp=[0.5], kd=[0.05], target=[1.2], requirements={"max_input": peak})
    low = fivebar.run_mechanism(FOUR_BAR, 0.5, kp=[0.5], kd=[0.05], target=[1.2], requirements={"max_input": 0.99 * peak})
    assert (ok.controller_verdict, ok.verdict) == ("pass", "pass")
    assert (low.controller_verdict, low.verdict) == ("fail", "fail")
    assert [c["name"] for c in low.failed_checks] == ["max_input"] and low.failed_checks[0]["kind"] == "controller"
    with pytest.raises(ValueError, match="requirements has no 'settle'"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, requirements={"settle": 1.0})
    with pytest.raises(ValueError, match="need a target"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, requirements={"settle_within": 1.0})


class _IntegralPd:
    """PD with integral action on the crank: xi' = target - q_a, u = kp e + ki xi - kd v."""

    state_size = 1
    state_names = ["integral"]

    def __init__(self, kp, ki, kd, target):
        self.kp, self.ki, self.kd, self.target = kp, ki, kd, target

    def initial_state(self, q, v):
        return [0.0]

    def derivative(self, t, xi, q, v):
        return [self.target - q[0]]

    def input(self, t, xi, q, v):
        return [self.kp * (self.target - q[0]) + self.ki * xi[0] - self.kd * v[0]]


def test_a_python_controller_with_a_state_of_its_own_integrates_it_on_both_plants():
    # Integral action against gravity: PD alone ends 0.33 rad off the target
    # (kp e balances the static load); with the integral the error vanishes,
    # and at the end ki xi carries the whole static load, which a PD run
    # with gravity=True reads from the model (calc_static_load, checked by
    # virtual work elsewhere): within 1e-5 N m (the residual pull kp |e| is
    # 4e-7 N m of a 0.115 N m load). Each plant's xi is the integral of the
    # error over its own rows, by Simpson's rule (its h^4 error is negligible
    # here): the rows' q carry the plant's global error, a few rtol |q|, so
    # over T = 4 s the two integrals may part by T 10 rtol max |q| (4.8e-7;
    # 1.2e-8 measured on the DAE, 2.5e-11 on the ODE).
    target = 1.2
    run = fivebar.run_mechanism(FOUR_BAR, 4.0, controller=_IntegralPd(0.5, 1.0, 0.05, target))
    pd = fivebar.run_mechanism(FOUR_BAR, 4.0, controller=_IntegralPd(0.5, 0.0, 0.05, target))
    load = fivebar.run_mechanism(FOUR_BAR, 4.0, kp=[0.5], kd=[0.05], target=[target], gravity=True).dae.u[-1, 0]
    assert run.verdict == "pass" and run.law_states == ["integral"] and run.summary["input"]["law"] == "user"
    assert abs(pd.dae.q[-1, 0] - target) > 0.1
    for p in (run.dae, run.ode):
        e = target - p.q[:, 0]
        h = p.t[1] - p.t[0]
        assert len(e) % 2 == 1
        simpson = h / 3 * (e[0] + e[-1] + 4 * e[1:-1:2].sum() + 2 * e[2:-1:2].sum())
        assert p.xi[-1, 0] == pytest.approx(simpson, abs=4.0 * 10 * 1e-8 * np.abs(p.q[:, 0]).max())
        assert abs(e[-1]) < 1e-5
        assert abs(1.0 * p.xi[-1, 0] - load) < 1e-5


def test_a_stateful_python_controller_that_misbehaves_stops_the_run_by_name():
    class Wrong(_IntegralPd):
        def derivative(self, t, xi, q, v):
            return [1.0, 2.0]

    with pytest.raises(fivebar.ControllerError, match="derivative returned .*one per state entry"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, controller=Wrong(0.5, 1.0, 0.05, 1.2))

    class Raises(_IntegralPd):
        def initial_state(self, q, v):
            raise RuntimeError("no start")

    with pytest.raises(fivebar.ControllerError, match="initial_state raised") as info:
        fivebar.run_mechanism(FOUR_BAR, 0.1, controller=Raises(0.5, 1.0, 0.05, 1.2))
    assert "no start" in str(info.value.__cause__)

    class NoInput:
        state_size = 1

        def initial_state(self, q, v):
            return [0.0]

        def derivative(self, t, xi, q, v):
            return [0.0]

    with pytest.raises(TypeError, match="needs a method input"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, controller=NoInput())
    bad = _IntegralPd(0.5, 1.0, 0.05, 1.2)
    bad.state_size = -1
    with pytest.raises(ValueError, match="state_size must be an int"):
        fivebar.run_mechanism(FOUR_BAR, 0.1, controller=bad)


def test_a_linkage_scenario_runs_from_python_as_the_command_runs_it(tmp_path):
    # the shipped slider-crank scenario: the run directory's dae.csv is the
    # one run_mechanism writes for the same options, byte for byte
    scenario = ROBOTS.parent / "linkages" / "slider-crank-pd-gravity.yaml"
    run = fivebar.run_linkage_scenario(scenario, out=tmp_path / "a", report=False)
    assert (run.verdict, run.controller_verdict) == ("pass", "pass")
    same = fivebar.run_mechanism(ROBOTS / "slider-crank.yaml", 3.0, kp=[2.0], kd=[0.2], target=[np.radians(120.0)], gravity=True,
                                 requirements={"final_error": 1e-6, "max_input": 5.0}, out=tmp_path / "b", report=False)
    assert (tmp_path / "a" / "dae.csv").read_bytes() == (tmp_path / "b" / "dae.csv").read_bytes()
    assert same.summary["checks"] == run.summary["checks"]
    with pytest.raises(ValueError, match="robot.file"):
        bad = tmp_path / "bad.yaml"
        bad.write_text("name: x\nrobot: {kind: linkage, file: nowhere.yaml}\nsimulation: {t_end: 1}\n")
        fivebar.run_linkage_scenario(bad)


def test_a_controller_model_of_its_own_keeps_the_static_load_nominal(tmp_path):
    # a uniform 0.5 m bar on an actuated pivot, 1.3 kg in the plants, 1 kg in
    # the controller's model: PD plus the model's static load stops where
    # kp (target - q) makes up the missing (1.3 - 1) g (l / 2) cos q (solved
    # here by bisection); with the plant's own bar as the model it ends on
    # target. Bound: 100 rtol rad, the plants' accuracy at rtol 1e-8.
    bar = ("kind: linkage\ngravity: 9.81\nbodies:\n  - {{name: bar, mass: {m}, com: [0.25, 0], inertia: 0.0208333}}\n"
           "joints:\n  - {{name: theta, parent: ground, child: bar, parent_point: [0, 0]}}\nactuated: [theta]\n"
           "configuration: {{q: [0]}}\n")
    for m in (1.0, 1.3):
        (tmp_path / f"bar-{m}.yaml").write_text(bar.format(m=m))
    target, kp = np.radians(45.0), 20.0
    lo, hi = 0.0, target  # kp (target - q) - missing cos q: positive at 0, negative at the target
    missing = 0.3 * G * 0.25
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if kp * (target - mid) - missing * np.cos(mid) > 0 else (lo, mid)
    offset = target - 0.5 * (lo + hi)
    plant = tmp_path / "bar-1.3.yaml"
    nominal = fivebar.run_mechanism(plant, 3.0, kp=[kp], kd=[2.0], target=[target], gravity=True,
                                    controller_model=tmp_path / "bar-1.0.yaml")
    assert nominal.summary["input"]["own_model"] is True
    assert abs((target - nominal.dae.q[-1, 0]) - offset) < 1e-6
    exact = fivebar.run_mechanism(plant, 3.0, kp=[kp], kd=[2.0], target=[target], gravity=True, controller_model=plant)
    assert abs(target - exact.dae.q[-1, 0]) < 1e-6 < offset
    with pytest.raises(TypeError, match="controller_model must be a fivebar.Mechanism"):
        fivebar.run_mechanism(plant, 0.1, controller_model=3)
    with pytest.raises(ValueError, match="only a model-based law"):
        fivebar.run_mechanism(plant, 0.1, kp=[kp], kd=[2.0], target=[target], controller_model=plant)


def test_ctrl_c_stops_a_long_run_at_the_next_step_and_keeps_its_files(tmp_path):
    # SIGINT from a timer while both plants integrate with the GIL released
    # (a law of fivebar's own): KeyboardInterrupt well before the run's
    # natural end (some 5 s of wall time), and with out= the run directory
    # holds the rows so far, summary.json saying interrupted
    out = tmp_path / "run"
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            fivebar.run_mechanism(FOUR_BAR, 2000.0, output_dt=0.01, kp=[0.5], kd=[0.05], target=[math.pi / 2],
                                  max_steps=10**8, out=str(out))
    finally:
        timer.cancel()
    assert time.monotonic() - start < 3.0
    s = json.loads((out / "summary.json").read_text())
    for plant in ("dae", "ode"):
        assert s["plants"][plant]["status"] == "interrupted", s["plants"][plant]
        rows = len((out / (plant + ".csv")).read_text().splitlines()) - 1
        assert rows == s["run"]["files"][plant + ".csv"]["rows"] > 1
    assert not (out / "report.html").exists()


def test_the_dae_rows_carry_the_closure_multipliers_as_dae_csv_does(tmp_path):
    # one column per row of phi in the DAE's rows and in dae.csv, none for
    # the ODE; the values are the file's to its 17 digits
    r = fivebar.run_mechanism(FOUR_BAR, 0.05, kp=[0.5], kd=[0.05], target=[math.pi / 2], out=str(tmp_path / "run"))
    m = fivebar.load_mechanism(FOUR_BAR)
    assert r.dae.lam.shape == (r.dae.row_count, m.nc) and m.nc == 2
    assert r.ode.lam.shape == (r.ode.row_count, 0)
    assert np.all(np.isfinite(r.dae.lam)) and np.max(np.abs(r.dae.lam)) > 0.0
    lines = (tmp_path / "run" / "dae.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[-2:] == ["lambda1", "lambda2"]
    written = np.array([[float(x) for x in line.split(",")[-2:]] for line in lines[1:]])
    np.testing.assert_array_equal(written, r.dae.lam)
    assert (tmp_path / "run" / "ode.csv").read_text().splitlines()[0].split(",")[-1] == "velocity_closure"


def test_a_timeout_stops_both_plants_with_their_rows_so_far():
    # a wall-clock limit far below the run's length: both plants stop as
    # timeout, each with rows, the verdict aborted; a bad limit is refused
    r = fivebar.run_mechanism(FOUR_BAR, 2000.0, output_dt=0.01, kp=[0.5], kd=[0.05], target=[math.pi / 2],
                              max_steps=10**8, timeout=0.2)
    assert (r.dae.status, r.ode.status) == ("timeout", "timeout")
    assert r.verdict == "aborted"
    assert 0 < r.dae.row_count < 200001 and 0 < r.ode.row_count < 200001
    for bad, error in ((0.0, ValueError), (float("nan"), ValueError), ("1", TypeError), (True, TypeError)):
        with pytest.raises(error, match="timeout"):
            fivebar.run_mechanism(FOUR_BAR, 0.1, timeout=bad)
    s = fivebar.Scenario(initial={"q_deg": [90, 100]}, target={"q_deg": [150, 160]},
                         controller={"type": "pd_gravity"}, simulation={"t_end": 2000.0})
    v = fivebar.validate(s, timeout=0.2)
    assert v.dae.status == "timeout" or v.ode.status == "timeout", (v.dae.status, v.ode.status)
    with pytest.raises(ValueError, match="timeout"):
        fivebar.validate(s, timeout=-1.0)


def test_the_rows_closure_residuals_are_the_four_bars_loop_gap_and_its_rate(passive):
    # phi is pin B's gap, the coupler's end less the rocker's tip, and
    # Phi_q v its rate, both written out by rigid-body kinematics; the same
    # q and v in double arithmetic: round-off of the 0.35 m links (1e-15 m,
    # and that times the rates of a few rad/s)
    for run in (passive.dae, passive.ode):
        n = run.row_count
        assert run.phi.shape == run.dphi.shape == (n, 2)
        _, coupler_end, rocker_end = four_bar_points(run.q)
        np.testing.assert_allclose(run.phi, coupler_end - rocker_end, rtol=0, atol=1e-15)
        t2, t3, t4 = run.q[:, 0], run.q[:, 1], run.q[:, 2]
        w2, w3, w4 = run.v[:, 0], run.v[:, 0] + run.v[:, 1], run.v[:, 2]
        rate = 0.1 * w2[:, None] * e_perp(t2) + 0.35 * w3[:, None] * e_perp(t2 + t3) - 0.25 * w4[:, None] * e_perp(t4)
        np.testing.assert_allclose(run.dphi, rate, rtol=0, atol=1e-13)
        np.testing.assert_array_equal(run.closure, np.max(np.abs(run.phi), axis=1))
        np.testing.assert_array_equal(run.velocity_closure, np.max(np.abs(run.dphi), axis=1))
        assert np.all((run.margin > 0.0) & (run.margin <= 1.0))
        # views over the run's rows, as a PlantRun's
        for name in ("t", "q", "v", "u", "energy", "kinetic", "work", "margin", "phi", "dphi", "lam"):
            a = getattr(run, name)
            assert not a.flags.owndata and not a.flags.writeable, name
        assert np.may_share_memory(run.t, run.q)
    # a residual, not a column of zeros
    assert np.max(np.abs(passive.dae.phi)) > 0.0
