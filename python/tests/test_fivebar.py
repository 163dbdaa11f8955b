"""The Python module against its C++ core and against independent routes.

Run by ctest (python.pytest) with PYTHONPATH on the build tree's package.
Runs are short (0.3 to 0.5 s of simulated time): the debug build's
libraries are not optimised.
"""

import gc
import json
import os
import pathlib

import numpy as np
import pytest

import fivebar

SCENARIOS = pathlib.Path(os.environ.get("FIVEBAR_SCENARIO_DIR", pathlib.Path(__file__).parents[2] / "scenarios"))


def pd_scenario(t_end=0.4, **controller):
    spec = {"type": "pd_gravity", "kp": [20, 20], "kd": [2, 2]}
    spec.update(controller)
    return fivebar.Scenario(
        name="py-pd",
        initial={"q_deg": [90, 100]},
        target={"q_deg": [150, 160]},
        controller=spec,
        simulation={"t_end": t_end, "output_dt": 0.001},
    )


class PythonPdGravity(fivebar.Controller):
    """u = -Kp (q - qd) - Kd dq + g(q): the built-in pd_gravity, in Python."""

    name = "python_pd_gravity"
    reads_velocity = True
    time_invariant = True

    def __init__(self, scenario, kp=20.0, kd=2.0):
        self.scenario = scenario
        self.qd = scenario.target
        self.kp = kp
        self.kd = kd
        self.calls = 0

    def torque(self, t, xi, q, dq):
        self.calls += 1
        return -self.kp * (q - self.qd) - self.kd * dq + self.scenario.gravity(q)


@pytest.fixture(scope="module")
def builtin_pd():
    return fivebar.validate(pd_scenario())


def test_a_python_pd_follows_the_builtin_pd_gravity_to_1e_9_rad(builtin_pd):
    # The same law in the same arithmetic order (C++: -Kp e - Kd dq + g):
    # the plants see torques equal to the last bits, so the step sequences
    # match and the trajectories agree far below the solvers' rtol 1e-8;
    # 1e-9 rad is the bound asked of the binding.
    s = pd_scenario()
    controller = PythonPdGravity(s)
    r = fivebar.validate(s, controller)
    assert r.verdict == "pass", r.failed_checks
    assert controller.calls > 0
    assert r.scenario.controller_type == "user"
    assert r.summary["scenario"]["controller"] == {"type": "user", "name": "python_pd_gravity"}
    for plant in ("dae", "ode"):
        mine, ref = getattr(r, plant), getattr(builtin_pd, plant)
        assert mine.q.shape == ref.q.shape
        np.testing.assert_array_equal(mine.t, ref.t)
        assert np.max(np.abs(mine.q - ref.q)) <= 1e-9, plant


def test_g_of_q_is_the_torque_that_holds_the_arm_still():
    # Independent route for Scenario.gravity: a constant torque g(q0) must
    # keep the robot at rest at q0 on the constrained plant (a limiting case
    # of the dynamics, not the formula again). Over 0.3 s, an error dg in
    # the torque would move the arm by ~dg t^2 / (2 m_eff); rtol 1e-8 bounds
    # the drift at rest by ~1e-8 rad.
    s = fivebar.Scenario(initial={"q_deg": [90, 100]}, target={"q_deg": [90, 100]},
                         controller={"type": "constant", "torque": [0, 0]}, simulation={"t_end": 0.3})
    g = s.gravity(s.q0)

    class Hold(fivebar.Controller):
        name = "hold"

        def torque(self, t, xi, q, dq):
            return g

    r = fivebar.validate(s, Hold(), plants="dae")
    assert np.max(np.abs(r.dae.q[:, :2] - s.q0)) < 1e-7
    free = fivebar.validate(s, plants="dae")  # zero torque: it falls
    assert np.max(np.abs(free.dae.q[:, :2] - s.q0)) > 1e-2


def test_result_arrays_are_read_only_views_of_the_rows_with_their_shapes(builtin_pd):
    dae, ode = builtin_pd.dae, builtin_pd.ode
    n = dae.row_count
    assert n == 401
    shapes = {"t": (n,), "q": (n, 4), "dq": (n, 4), "u": (n, 2), "lam": (n, 2), "phi": (n, 2), "dphi": (n, 2),
              "energy": (n,), "work": (n,), "margin": (n,)}
    for name, shape in shapes.items():
        a = getattr(dae, name)
        assert a.shape == shape, name
        assert a.dtype == np.float64
        assert not a.flags.owndata and a.base is not None, f"{name} is a copy"
        assert not a.flags.writeable, name
    # one buffer: the columns interleave inside the result's rows
    assert np.may_share_memory(dae.t, dae.q)
    assert not np.may_share_memory(dae.q, ode.q)
    np.testing.assert_allclose(dae.t, np.arange(n) * 0.001, rtol=0, atol=1e-12)
    with pytest.raises(ValueError):
        dae.q[0, 0] = 1.0
    # the ODE plant evaluates no multipliers and no drift: empty columns
    for name in ("lam", "phi", "dphi"):
        assert getattr(ode, name).shape == (n, 0), name


def test_a_view_keeps_its_result_alive():
    q = fivebar.validate(pd_scenario(t_end=0.05), plants="ode").ode.q
    gc.collect()
    # the result went out of scope; the view still reads its rows
    np.testing.assert_allclose(q[0, :2], np.radians([90, 100]), rtol=0, atol=1e-15)
    assert q.shape == (51, 4)


def test_the_controller_state_is_a_copy_with_one_column_per_component():
    s = pd_scenario(t_end=0.05, type="pd_filtered", filter_tau=0.01)
    r = fivebar.validate(s, plants="dae")
    assert r.state_names == ["w_1", "w_2"]
    assert r.dae.xi.shape == (51, 2)
    np.testing.assert_allclose(r.dae.xi[0], np.radians([90, 100]), rtol=0, atol=1e-15)  # w(0) = y(0)


def test_verdict_checks_and_metrics(builtin_pd):
    r = builtin_pd
    assert (r.verdict, r.simulation_verdict) == ("pass", "pass")
    assert r.failed_checks == []
    names = {c["name"] for c in r.checks}
    assert {"max_constraint_drift_position", "max_model_disagreement_q", "energy_balance_dae"} <= names
    for c in r.checks:
        assert set(c) >= {"name", "value", "limit", "unit", "status", "plant"}
    m = r.metrics
    assert m["max_constraint_drift_position"] == r.summary["metrics"]["max_constraint_drift_position"]
    # the DAE's drift is the largest |phi| of its rows (phi is written per row)
    assert m["max_constraint_drift_position"] >= np.max(np.abs(r.dae.phi))


def test_a_failing_check_is_listed_with_its_value_limit_unit_and_plant():
    s = pd_scenario()
    r0 = fivebar.validate(s)
    # a requirement the PD cannot meet in 0.4 s (it settles in ~0.8 s)
    s2 = fivebar.Scenario(name="too-fast", initial={"q_deg": [90, 100]}, target={"q_deg": [150, 160]},
                          controller={"type": "pd_gravity"}, simulation={"t_end": 0.4},
                          requirements={"final_error": 1e-6})
    r = fivebar.validate(s2)
    assert r0.verdict == "pass"
    assert r.verdict == "fail" and r.controller_verdict == "fail"
    [f] = r.failed_checks
    assert f["name"] == "final_error" and f["unit"] == "rad" and f["limit"] == 1e-6
    assert f["value"] > 1e-6 and f["plant"] == "dae"


def test_an_exception_in_a_python_controller_stops_the_run_with_its_traceback():
    class Breaks(fivebar.Controller):
        name = "breaks"

        def torque(self, t, xi, q, dq):
            if t > 0.02:
                raise ZeroDivisionError("the user's law divided by zero")
            return [0.0, 0.0]

    for plants in ("dae", "ode", "both"):
        with pytest.raises(fivebar.ControllerError, match="'breaks' raised in torque") as info:
            fivebar.validate(pd_scenario(t_end=0.1), Breaks(), plants=plants)
        assert isinstance(info.value.__cause__, ZeroDivisionError)
        assert "the user's law divided by zero" in str(info.value.__cause__)
        assert info.value.__cause__.__traceback__ is not None


def test_a_wrong_return_value_is_a_controller_error_naming_the_method():
    class ThreeTorques(fivebar.Controller):
        def torque(self, t, xi, q, dq):
            return [1.0, 2.0, 3.0]

    with pytest.raises(fivebar.ControllerError, match=r"torque\(\) returned \[1.0, 2.0, 3.0\]: expected a sequence of 2"):
        fivebar.validate(pd_scenario(t_end=0.01), ThreeTorques())


def test_a_python_controller_with_a_state_is_integrated_by_both_plants():
    # xi' = -xi / tau from xi(0) = 1, torque zero except holding gravity:
    # xi(t) = exp(-t / tau) is the independent route
    s = pd_scenario(t_end=0.1)
    tau = 0.05

    class Decay(fivebar.Controller):
        name = "decay"
        state_size = 1

        def initial_state(self, q):
            return [1.0]

        def derivative(self, t, xi, q, dq):
            return -xi / tau

        def torque(self, t, xi, q, dq):
            return s.gravity(q)

    r = fivebar.validate(s, Decay())
    for plant in (r.dae, r.ode):
        # rtol 1e-8 on both plants; the state is integrated with the robot
        np.testing.assert_allclose(plant.xi[:, 0], np.exp(-plant.t / tau), rtol=1e-6, atol=1e-9)


def test_bad_arguments_raise_value_or_type_errors_naming_the_argument():
    s = pd_scenario(t_end=0.01)
    with pytest.raises(TypeError, match="validate: scenario must be a fivebar.Scenario, got dict"):
        fivebar.validate({"name": "x"})
    with pytest.raises(TypeError, match="validate: controller must be a fivebar.Controller or None, got function"):
        fivebar.validate(s, lambda t: 0)
    with pytest.raises(ValueError, match="validate: plants must be 'both', 'dae' or 'ode', got 'all'"):
        fivebar.validate(s, plants="all")
    with pytest.raises(TypeError, match="load_scenario: path must be a str or os.PathLike, got int"):
        fivebar.load_scenario(3)
    with pytest.raises(ValueError, match=r"nowhere\.yaml"):
        fivebar.load_scenario("nowhere.yaml")
    with pytest.raises(ValueError, match=r"^Scenario: initial\.q_deg"):
        fivebar.Scenario(initial={"q_deg": [90]}, target={"q_deg": [150, 160]})
    with pytest.raises(ValueError, match="controller.kp"):
        pd_scenario(kp=[-1, 20])
    with pytest.raises(ValueError, match="finite"):
        fivebar.Scenario(initial={"q_deg": [float("nan"), 100]}, target={"q_deg": [150, 160]})
    with pytest.raises(TypeError, match="a scenario value must be a number, string, list or dict, got object"):
        fivebar.Scenario(initial={"q_deg": object()}, target={"q_deg": [150, 160]})
    with pytest.raises(TypeError, match="Scenario: spec must be a dict, got list"):
        fivebar.Scenario([1, 2])

    class BadSize(fivebar.Controller):
        state_size = -1

        def torque(self, t, xi, q, dq):
            return [0, 0]

    with pytest.raises(ValueError, match="controller.state_size must be an int in"):
        fivebar.validate(s, BadSize())


def test_a_scenario_from_a_dict_equals_the_same_file():
    from_file = fivebar.load_scenario(SCENARIOS / "pd-gravity.yaml")
    as_dict = {"name": "pd-gravity", "initial": {"q_deg": np.array([90.0, 100.0])}, "target": {"q_deg": [150, 160]},
               "controller": {"type": "pd_gravity", "kp": [20, 20], "kd": [2, 2]},
               "simulation": {"t_end": 3.0, "output_dt": 0.001}}
    from_dict = fivebar.Scenario(as_dict)
    for key in ("q0", "dq0", "target"):
        np.testing.assert_array_equal(getattr(from_dict, key), getattr(from_file, key))
    assert (from_dict.t_end, from_dict.output_dt, from_dict.rtol) == (from_file.t_end, from_file.output_dt, from_file.rtol)
    from_dict.t_end = 0.2
    from_dict.rtol = 1e-6
    assert from_dict.rtol == (1e-6, 1e-6)


def test_write_gives_the_files_and_report_and_refuses_a_second_run(tmp_path, builtin_pd):
    out = tmp_path / "run"
    builtin_pd.write(out)
    for name in ("summary.json", "dae.csv", "ode.csv", "report.html"):
        assert (out / name).stat().st_size > 0, name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["verdict"] == "pass"
    assert summary["run"]["files"]["dae.csv"]["rows"] == builtin_pd.dae.row_count
    with pytest.raises(FileExistsError):
        builtin_pd.write(out, report=False)
    builtin_pd.write(out, force=True, report=False)
    with pytest.raises(TypeError, match="write: out_dir must be a str or os.PathLike"):
        builtin_pd.write(None)


def test_rtol_moves_the_derived_limits():
    s = pd_scenario(t_end=0.2)
    s.rtol = 1e-6
    r = fivebar.validate(s, plants="both")
    drift = next(c for c in r.checks if c["name"] == "max_constraint_drift_position")
    # the default drift limit is 10 x the DAE's rtol (docs/validation.md)
    assert drift["limit"] == pytest.approx(1e-5, rel=1e-12)
    assert r.verdict == "pass"


REPO = pathlib.Path(__file__).parents[2]


def test_the_documented_example_runs_and_is_the_one_shown(tmp_path):
    # docs/python.md shows examples/python/compensator.py whole: the two must
    # not drift apart, and the script must run (here for 0.2 s of the move)
    import subprocess
    import sys

    script = REPO / "examples" / "python" / "compensator.py"
    doc = (REPO / "docs" / "python.md").read_text()
    shown = doc.split("<!-- example: examples/python/compensator.py -->\n```python\n", 1)[1].split("```\n", 1)[0]
    assert shown == script.read_text()
    out = subprocess.run([sys.executable, str(script), "--t-end", "0.2", "--out", str(tmp_path)], cwd=REPO,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert "<fivebar.Result 'paper-fig3': pass" in out.stdout
    assert "<fivebar.Result 'my-pd'" in out.stdout
    for f in ("fig3/report.html", "fig3-q.png", "my-pd/summary.json"):
        assert (tmp_path / f).stat().st_size > 0, f
