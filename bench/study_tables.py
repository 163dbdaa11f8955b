#!/usr/bin/python3
"""The tables of docs/benchmarks.md, "The work-precision study" and "Growth",
from the files `fivebar-work-precision` wrote.

    bench/study_tables.py [--results bench/results]

Prints three Markdown tables: the rtol 1e-8 slice (every column of the
study), every tolerance (error / wall time), and the growth runs. Standard
library only (the machine's /usr/bin/python3 has no numpy).
"""

import argparse
import csv
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent


def number(text, fmt):
    return format(float(text), fmt) if text else "-"


def rtol_label(t):
    mantissa, exponent = f"{t:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def milliseconds(v):
    return f"{v:.0f} ms" if v >= 1000 else f"{v:.3g} ms"


def slice_table(rows, rtol):
    out = ["| scenario | configuration | error [rad] | wall [ms per sim. s] | steps | residual / RHS evals | Jacobians | peak abs(phi) [m] |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if float(r["rtol"]) != rtol:
            continue
        if r["status"] != "complete":
            out.append(f"| {r['scenario']} | {r['config']} | {r['status']} | - | - | - | - | - |")
            continue
        out.append(f"| {r['scenario']} | {r['config']} | {number(r['error_q_max'], '.3g')} | {number(r['wall_ms_per_sim_s'], '.3g')} | "
                   f"{r['steps']} | {r['rhs_evals']} | {r['jacobian_evals']} | {number(r['peak_drift_position'], '.2g')} |")
    return out


def all_table(rows):
    rtols = sorted({float(r["rtol"]) for r in rows}, reverse=True)
    cells = {}
    order = []
    for r in rows:
        key = (r["scenario"], r["config"])
        if key not in cells:
            cells[key] = {}
            order.append(key)
        if r["status"] == "complete":
            cells[key][float(r["rtol"])] = f"{number(r['error_q_max'], '.2g')} / {number(r['wall_ms_per_sim_s'], '.2g')}"
        else:
            cells[key][float(r["rtol"])] = r["status"]
    out = ["| scenario | configuration | " + " | ".join(rtol_label(t) for t in rtols) + " |", "|---|---|" + "---|" * len(rtols)]
    for key in order:
        out.append(f"| {key[0]} | {key[1]} | " + " | ".join(cells[key].get(t, "-") for t in rtols) + " |")
    return out


def growth_table(rows):
    studies = {"t_end": ("PD move, t_end 1, 10, 100 s", "t_end"), "L": ("paper's move, L = 20, 100, 800", "L")}
    out = ["| study | configuration | 1 s / L = 20 | 10 s / L = 100 | 100 s / L = 800 |", "|---|---|---|---|---|"]
    by = {}
    for r in rows:
        by.setdefault((r["study"], r["config"]), []).append(r)
    for (study, config), rs in by.items():
        label, column = studies[study]
        rs.sort(key=lambda r: float(r[column]))
        out.append(f"| {label} | {config} | " + " | ".join(
            milliseconds(float(r["wall_ms"])) if r["status"] == "complete" else r["status"] for r in rs) + " |")
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", default=str(ROOT / "bench" / "results"))
    args = parser.parse_args()
    results = pathlib.Path(args.results)
    rows = list(csv.DictReader((results / "work-precision.csv").open()))
    print("\n".join(slice_table(rows, 1e-8)))
    print()
    print("\n".join(all_table(rows)))
    growth = results / "growth.csv"
    if growth.exists():
        print()
        print("\n".join(growth_table(list(csv.DictReader(growth.open())))))


if __name__ == "__main__":
    main()
