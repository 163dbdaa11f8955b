"""fivebar: verify controllers of the planar five-bar robot on two plants.

Each run integrates the robot's full constrained model (a DAE, SUNDIALS IDA)
and its reduced model (an ODE, Boost.Odeint) side by side, checks the
constraint drift, the agreement of the two models and each one's energy
balance, and judges the controller against the scenario's requirements.

    import fivebar
    s = fivebar.load_scenario("scenarios/paper-fig3.yaml")
    r = fivebar.validate(s)                  # the scenario's own controller
    r.verdict, r.failed_checks, r.metrics    # 'pass', [], {...}
    r.dae.t, r.dae.q                         # numpy views of the rows
    r.write("runs/fig3")                     # summary.json, CSVs, report.html

Full guide: docs/python.md.
"""

import json as _json
import os as _os

import numpy as _np

from . import _core
from ._core import ControllerError, Mechanism, MechanismPlantRun, MechanismRun, PlantRun, Result, Scenario

__version__ = _core.__version__
__all__ = ["Controller", "ControllerError", "Mechanism", "MechanismPlantRun", "MechanismRun", "PlantRun", "Result", "Scenario",
           "load_mechanism", "load_scenario", "run_linkage_scenario", "run_mechanism", "validate"]


def load_scenario(path):
    """Reads a scenario file (YAML, schema in docs/scenarios.md).

    Raises ValueError naming the file, line and key of a bad entry, and
    TypeError when path is not a str or os.PathLike.
    """
    if not isinstance(path, (str, _os.PathLike)):
        raise TypeError(f"load_scenario: path must be a str or os.PathLike, got {type(path).__name__}")
    return _core._load_scenario(_os.fspath(path))


def _plain(value):
    # numpy arrays and scalars in a scenario dict, as JSON numbers
    if isinstance(value, _np.ndarray):
        return value.tolist()
    if isinstance(value, _np.generic):
        return value.item()
    raise TypeError(f"a scenario value must be a number, string, list or dict, got {type(value).__name__}")


def _scenario_json(spec, keys):
    # Scenario(spec, **keys): the scenario file's keys (docs/scenarios.md) as
    # JSON, which the file parser reads (YAML is a superset of JSON), so a
    # dict is checked exactly as a file is
    if spec is None:
        spec = {}
    if not isinstance(spec, dict):
        raise TypeError(f"Scenario: spec must be a dict, got {type(spec).__name__}")
    merged = {"name": "scenario"}  # a file must name itself; a dict may leave it
    merged.update(spec)
    merged.update(keys)
    try:
        return _json.dumps(merged, default=_plain, allow_nan=False)
    except ValueError as e:  # NaN or infinity
        raise ValueError(f"Scenario: {e} (scenario values must be finite)") from None


class Controller:
    """Base class of a controller written in Python.

    Override torque() (and, for a controller with a state xi, state_size,
    initial_state() and derivative()). Each plant integrates xi with its own
    solver: dxi/dt = derivative(t, xi, q, dq), u = torque(t, xi, q, dq).
    q and dq are the actuated angles [rad] and velocities [rad/s] as numpy
    arrays of 2; dq is zero unless reads_velocity is True. torque() returns
    the two motor torques [N m]. Both must be pure functions of their
    arguments: the solvers call them at trial points, and one instance
    serves both plants. An exception stops the run; validate() raises
    fivebar.ControllerError from it, with its traceback.
    """

    #: reported in the result and summary.json (controller type "user")
    name = "python"
    #: n, the size of xi
    state_size = 0
    #: whether torque() and derivative() read dq (state feedback)
    reads_velocity = False
    #: whether torque() and derivative() ignore t
    time_invariant = False

    def initial_state(self, q):
        """xi(0) from the first measured angles."""
        return _np.zeros(self.state_size)

    def derivative(self, t, xi, q, dq):
        """dxi/dt."""
        return _np.zeros(self.state_size)

    def torque(self, t, xi, q, dq):
        """u = (u1, u2) [N m]."""
        raise NotImplementedError(f"{type(self).__name__}.torque() is not defined")


def _timeout(caller, timeout):
    """None, or a wall-clock limit in seconds (a positive finite number)."""
    if timeout is None:
        return None
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)):
        raise TypeError(f"{caller}: timeout must be a number of seconds or None, got {type(timeout).__name__}")
    if not (timeout > 0.0 and timeout < float("inf")):
        raise ValueError(f"{caller}: timeout must be a positive number of seconds, got {timeout!r}")
    return float(timeout)


def validate(scenario, controller=None, *, plants="both", timeout=None):
    """Runs the scenario and judges it; returns a Result.

    controller: None (the scenario's own controller, integrated with the GIL
    released, so runs in several threads proceed in parallel) or a
    fivebar.Controller instance (called with the GIL held). plants: "both"
    (validation: DAE and ODE in lockstep, compared), "dae" or "ode".
    timeout: a wall-clock limit [s] (None: none); past it both plants stop
    at their next step, status "timeout", as `fivebar validate --timeout`.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"validate: scenario must be a fivebar.Scenario, got {type(scenario).__name__}")
    if controller is not None and not isinstance(controller, Controller):
        raise TypeError(f"validate: controller must be a fivebar.Controller or None, got {type(controller).__name__}")
    if not isinstance(plants, str):
        raise TypeError(f"validate: plants must be a str, got {type(plants).__name__}")
    if plants not in ("both", "dae", "ode"):
        raise ValueError(f"validate: plants must be 'both', 'dae' or 'ode', got {plants!r}")
    return _core._validate(scenario, controller, plants, _timeout("validate", timeout))


def _write(self, out_dir, *, force=False, report=True):
    """Writes summary.json, dae.csv, ode.csv and (report=True) report.html
    into out_dir, all together or not at all. A directory holding a run is
    refused (FileExistsError) unless force."""
    if not isinstance(out_dir, (str, _os.PathLike)):
        raise TypeError(f"write: out_dir must be a str or os.PathLike, got {type(out_dir).__name__}")
    self._write(_os.fspath(out_dir), bool(force), bool(report))


Result.write = _write
del _write


def run_linkage_scenario(path, *, out=None, force=False, report=True):
    """Runs a scenario on a linkage (a scenario file whose robot is
    {kind: linkage, ...}: docs/mechanisms.md, "Scenarios on a linkage") as
    `fivebar validate` does, and returns a fivebar.MechanismRun; with out,
    writes its run directory (as run_mechanism). Raises ValueError naming
    the file, line and key of a bad entry."""
    if not isinstance(path, (str, _os.PathLike)):
        raise TypeError(f"run_linkage_scenario: path must be a str or os.PathLike, got {type(path).__name__}")
    if out is not None and not isinstance(out, (str, _os.PathLike)):
        raise TypeError(f"run_linkage_scenario: out must be a str, os.PathLike or None, got {type(out).__name__}")
    return _core._run_linkage_scenario(_os.fspath(path), "" if out is None else _os.fspath(out), bool(force), bool(report))


def load_mechanism(path):
    """Reads a mechanism file (YAML, `kind: linkage`, docs/mechanisms.md)
    and assembles it at its configuration; returns a fivebar.Mechanism.

    Raises ValueError naming the file, line and key of a bad entry (or a
    closure that cannot be assembled), TypeError when path is not a str or
    os.PathLike.
    """
    if not isinstance(path, (str, _os.PathLike)):
        raise TypeError(f"load_mechanism: path must be a str or os.PathLike, got {type(path).__name__}")
    return _core._load_mechanism(_os.fspath(path))


def _gains(name, value):
    # kp, kd, target: None or a sequence of finite numbers (one per actuator; the run checks the count)
    if value is None:
        return None
    try:
        values = [float(x) for x in _np.atleast_1d(_np.asarray(value, dtype=float))]
    except (TypeError, ValueError):
        raise TypeError(f"run_mechanism: {name} must be a sequence of numbers, got {value!r}") from None
    return values


def run_mechanism(mechanism, t_end, *, output_dt=1e-3, rtol=1e-8, max_steps=200000, formulation="ggl", kp=None, kd=None,
                  target=None, gravity=False, compensator=None, requirements=None, controller_model=None, controller=None,
                  out=None, force=False, report=True, plants="both", timeout=None, stepper=None):
    """Runs a mechanism on both general plants (IDA on the constrained DAE,
    odeint on the reduced ODE) from rest at its configuration to t_end [s],
    and judges the run as `fivebar mechanism` does; returns a
    fivebar.MechanismRun.

    mechanism: a fivebar.Mechanism or the path of a mechanism file.
    formulation: the DAE plant's form, "ggl", "index1" or "index3"
    (docs/mechanisms.md). stepper: the ODE plant's, "dopri5" or
    "rosenbrock4" (None: rosenbrock4 under the compensator, dopri5
    otherwise; name rosenbrock4 for a stiff law of your own). Passive (u = 0) unless kp, kd and target are
    given: the joint PD law u = kp (target - q_a) - kd v_a on the actuated
    coordinates, one value
    per actuator, targets in radians (metres for a prismatic joint);
    gravity=True adds the static load at q (gravity, springs and constant
    torques), which makes the target an equilibrium (fully actuated
    mechanisms only).
    compensator: instead of the PD law, the paper's output-feedback
    compensator (a fully actuated mechanism; docs/mechanisms.md): a dict of
    its gains L, a, b, c1 (each optional; {} for the defaults L = 20, a = 2,
    b = 1, c1 = 1), with target its set point. It reads the actuated
    coordinates alone; its observer's state is in each plant's xi, named by
    the run's law_states.
    controller_model: with gravity=True or the compensator, a model of the
    law's own (a fivebar.Mechanism or a path) with the mechanism's joints,
    closures and actuators and other parameters: the static load or the
    compensator is computed on it while both plants run the mechanism, so
    a model error is the difference (docs/mechanisms.md, controller.model).
    requirements: a dict of what the law must achieve on the DAE plant
    (settle_within [s], final_error [rad or m], both needing a target, and
    max_input [N m or N]), judged into run.controller_verdict; a failed one
    fails the run.
    controller: instead of the PD law, either a callable u = controller(t, q, v)
    of time [s] and every coordinate and rate (numpy arrays of nq, in the
    file's joint order), returning nu inputs; both plants call it at their
    trial states, so it must be a pure function of its arguments; or an
    object with a state of its own: state_size (an int), optional
    state_names, and the methods initial_state(q, v) -> xi,
    derivative(t, xi, q, v) -> xi' and input(t, xi, q, v) -> u (numpy
    arrays in, sequences of numbers out), whose xi both plants integrate
    with the mechanism (each plant's xi in the result). It runs with the GIL
    held. An exception in it, or a wrong return value, stops the run and
    raises fivebar.ControllerError (the exception as its cause).
    out: a directory to write summary.json, dae.csv, ode.csv, linkage.json
    and (report=True) report.html into, all together or not at all; a
    directory holding a run raises FileExistsError unless force. Without a
    controller the GIL is released while the plants integrate, and Ctrl-C
    stops both at their next step (KeyboardInterrupt; with out, the rows so
    far are written, summary.json saying "interrupted").
    timeout: a wall-clock limit [s] (None: none); past it both plants stop
    at their next step, status "timeout" (`fivebar mechanism --timeout`).
    max_steps bounds each plant's accepted steps.
    plants: "both" (default), or "dae" or "ode" to run that plant alone (as
    a sweep's plants: does): the other plant's status is "not_run" and its
    rows are empty, the checks that need it are "not_checked", and the
    requirements are judged on the plant that ran; with out, the other
    plant's CSV holds its header alone.
    Raises ValueError naming a bad option.
    """
    if isinstance(mechanism, (str, _os.PathLike)):
        mechanism = load_mechanism(mechanism)
    if not isinstance(mechanism, Mechanism):
        raise TypeError(f"run_mechanism: mechanism must be a fivebar.Mechanism or a path, got {type(mechanism).__name__}")
    for name, value in (("t_end", t_end), ("output_dt", output_dt), ("rtol", rtol)):
        if isinstance(value, bool) or not isinstance(value, (int, float, _np.floating, _np.integer)):
            raise TypeError(f"run_mechanism: {name} must be a number, got {type(value).__name__}")
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, _np.integer)):
        raise TypeError(f"run_mechanism: max_steps must be an int, got {type(max_steps).__name__}")
    if isinstance(controller_model, (str, _os.PathLike)):
        controller_model = load_mechanism(controller_model)
    if controller_model is not None and not isinstance(controller_model, Mechanism):
        raise TypeError("run_mechanism: controller_model must be a fivebar.Mechanism, a path or None, "
                        f"got {type(controller_model).__name__}")
    if compensator is not None and not isinstance(compensator, dict):
        raise TypeError(f"run_mechanism: compensator must be a dict of gains (L, a, b, c1), got {type(compensator).__name__}")
    if requirements is not None and not isinstance(requirements, dict):
        raise TypeError(f"run_mechanism: requirements must be a dict, got {type(requirements).__name__}")
    if controller is not None and not callable(controller) and not hasattr(controller, "state_size"):
        raise TypeError("run_mechanism: controller must be callable u = f(t, q, v) or an object with state_size, "
                        f"initial_state, derivative and input, got {type(controller).__name__}")
    if not isinstance(formulation, str):
        raise TypeError(f"run_mechanism: formulation must be a str, got {type(formulation).__name__}")
    if stepper is not None and not isinstance(stepper, str):
        raise TypeError(f"run_mechanism: stepper must be a str or None, got {type(stepper).__name__}")
    if out is not None and not isinstance(out, (str, _os.PathLike)):
        raise TypeError(f"run_mechanism: out must be a str, os.PathLike or None, got {type(out).__name__}")
    return _core._run_mechanism(mechanism, float(t_end), float(output_dt), float(rtol), int(max_steps), formulation,
                                _gains("kp", kp),
                                _gains("kd", kd), _gains("target", target), bool(gravity),
                                None if compensator is None else {str(k): float(v) for k, v in compensator.items()},
                                None if requirements is None else {str(k): float(v) for k, v in requirements.items()},
                                controller_model, controller,
                                "" if out is None else _os.fspath(out),
                                bool(force), bool(report), str(plants), _timeout("run_mechanism", timeout),
                                "" if stepper is None else stepper)
