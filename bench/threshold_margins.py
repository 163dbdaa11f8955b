#!/usr/bin/python3
"""Measured noise against the default limits of the simulation checks.

Runs every shipped scenario through `fivebar validate` once per solver
configuration (DAE formulation, ODE stepper, rtol with atol = rtol / 100)
and prints, per check, the measured value (the noise of a correct run), the
default limit in force and their ratio. docs/validation.md quotes the
tables; the defaults are set so that the ratio on the noisiest shipped
scenario stays at most ~30.

    bench/threshold_margins.py [--fivebar build/fivebar] [--config ggl,rosenbrock4,1e-8 ...]

Standard library only (the machine's /usr/bin/python3 has no numpy).
"""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
CHECKS = [
    ("max_constraint_drift_position", "drift |phi|"),
    ("max_constraint_drift_velocity", "drift |Phi_q dq'|"),
    ("max_model_disagreement_q", "DAE vs ODE"),
    ("energy_balance_dae", "energy DAE"),
    ("energy_balance_ode", "energy ODE"),
]


def run(fivebar, scenario, config, out):
    formulation, stepper, rtol = config
    cmd = [fivebar, "validate", str(scenario), "--out", str(out), "--force", "--formulation", formulation,
           "--stepper", stepper, "--rtol", rtol]
    done = subprocess.run(cmd, capture_output=True, text=True)
    summary = out / "summary.json"
    if not summary.exists():
        return None, done.returncode
    return json.loads(summary.read_text()), done.returncode


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fivebar", default=str(ROOT / "build" / "fivebar"))
    ap.add_argument("--config", action="append",
                    help="formulation,stepper,rtol (repeatable; default: the four of docs/validation.md)")
    args = ap.parse_args()
    configs = [tuple(c.split(",")) for c in args.config] if args.config else [
        ("ggl", "rosenbrock4", "1e-8"), ("ggl", "rosenbrock4", "1e-6"), ("ggl", "rosenbrock4", "1e-10"),
        ("index1", "dopri5", "1e-8")]
    scenarios = sorted((ROOT / "scenarios").glob("*.yaml"))
    with tempfile.TemporaryDirectory() as tmp:
        for config in configs:
            print(f"\n### {config[0]} / {config[1]}, rtol {config[2]}\n")
            print("| scenario | exit | " + " | ".join(label for _, label in CHECKS) + " |")
            print("|---|---|" + "---|" * len(CHECKS))
            worst = {}
            limits = {}
            for sc in scenarios:
                summary, rc = run(args.fivebar, sc, config, pathlib.Path(tmp) / sc.stem)
                if summary is None:
                    print(f"| {sc.stem} | {rc} | no summary |")
                    continue
                by_name = {c["name"]: c for c in summary["checks"]}
                cells = []
                for name, _ in CHECKS:
                    c = by_name.get(name)
                    if c is None or c["value"] is None:
                        cells.append("-")
                        continue
                    v, lim = c["value"], c["limit"]
                    limits[name] = lim
                    worst[name] = max(worst.get(name, 0.0), v)
                    cells.append(f"{v:.2g} ({lim / v:.3g}x)" if v > 0 else "0")
                print(f"| {sc.stem} | {rc} | " + " | ".join(cells) + " |")
            print("| **limit / worst** | | " + " | ".join(
                f"{limits[n]:.2g} / {worst[n]:.2g} = {limits[n] / worst[n]:.3g}x" if worst.get(n) else "-"
                for n, _ in CHECKS) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
