#!/usr/bin/env python3
"""Kinetic closure (nothing fitted) against the md reference runs in data/md/runs.

For every run directory given (default: the N = 50 runs at f = 20, 50, 100), solve
`haff solve --closure kinetic --scene RUN/scene` and compare like for like:
  - y_exp (md: y_cm vibrated - y_cm at rest; theory: its own rest pile, haff/closures/closure_kinetic.h);
  - the bed's mass-weighted temperature (md: sum rho_i T_i / sum rho_i over its cells, pooled T;
    theory: int theta dm / M up to the 1e-4 mass fraction where its profile ends);
  - the bottom cell [0, cell_h) in the lab frame: area fraction phi and mass-weighted T
    (theory: averaged over the same cell from its dense profile).
md values are means over its 3 runs with the sem; the relative difference is theory/md - 1.
Usage: compare_md.py HAFF_BINARY [RUN_DIR ...] [--set key=value ...]
Standard library only. The table it prints is the one in the README.
"""
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def md_values(run):
    s = json.load(open(os.path.join(run, "summary.json")))
    prof = s["profile"]
    num = den = 0.0
    for r, t in zip(prof["rho"], prof["T"]):
        if t is not None and r:
            num += r * t
            den += r
    return {
        "y_exp": (s["y_exp"]["mean"], s["y_exp"]["sem"]),
        "T_bed": (num / den, float("nan")),
        "T_cell0": (s["bottom"]["T"]["mean"], s["bottom"]["T"]["sem"]),
        "phi_cell0": (s["bottom"]["rho"]["mean"], s["bottom"]["rho"]["sem"]),
        "cell": (s["bottom"]["y_lo"], s["bottom"]["y_hi"]),
        "x": s["derived"]["x_Af"],
    }


def theory(haff, scene, cell, extra):
    cmd = [haff, "solve", "--closure", "kinetic", "--scene", scene, "--tol", "1e-8",
           "--out-points", "4001", "--json"] + extra
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode not in (0, 3):
        raise RuntimeError(out.stderr.strip())
    d = json.loads(out.stdout)
    p = d["profile"]
    y, T, phi, pr = p["y"], p["T"], p["phi"], p["p"]
    p0 = pr[0]
    zeta = [1 - v / p0 for v in pr]
    # bed temperature: int theta dzeta (trapezoid in zeta over the profile)
    tb = sum(0.5 * (T[i] + T[i + 1]) * (zeta[i + 1] - zeta[i]) for i in range(len(y) - 1))
    tb /= zeta[-1] - zeta[0]
    # bottom cell [lo, hi): mass and mass-weighted T by the trapezoid rule in y
    lo, hi = cell
    m = mt = 0.0
    for i in range(len(y) - 1):
        a, b = max(y[i], lo), min(y[i + 1], hi)
        if b <= a:
            continue
        m += 0.5 * (phi[i] + phi[i + 1]) * (b - a)
        mt += 0.5 * (phi[i] * T[i] + phi[i + 1] * T[i + 1]) * (b - a)
    return {"y_exp": d["y_exp"], "T_bed": tb, "T_cell0": mt / m, "phi_cell0": m / (hi - lo),
            "converged": d["converged"]}


def main():
    args = sys.argv[1:]
    if not args:
        print(__doc__)
        return 2
    haff = args[0]
    runs, extra = [], []
    i = 1
    while i < len(args):
        if args[i] == "--set":
            extra += ["--set", args[i + 1]]
            i += 2
        else:
            runs.append(args[i])
            i += 1
    if not runs:
        base = os.path.join(ROOT, "data", "md", "runs")
        for f in (20, 50, 100):
            for x in ("1", "1.5", "2", "3", "4", "5", "7", "10", "15"):
                runs.append(os.path.join(base, "figs1-4", "n50_f%d_x%s" % (f, x)))
    keys = ("y_exp", "T_bed", "T_cell0", "phi_cell0")
    print("%-16s %5s | %-21s %-21s %-21s %-21s" % ("run", "x", *("%s md/th/diff" % k for k in keys)))
    worst = {k: [] for k in keys}
    for run in runs:
        name = os.path.basename(run.rstrip("/"))
        scene = os.path.join(run, "scene")
        md = md_values(run)
        th = theory(haff, scene, md["cell"], extra)
        cols = []
        for k in keys:
            mv = md[k][0]
            tv = th[k]
            rel = tv / mv - 1 if mv else float("nan")
            worst[k].append(rel)
            cols.append("%7.4g %7.4g %+5.0f%%" % (mv, tv, 100 * rel))
        print("%-16s %5g | %s" % (name, md["x"], "  ".join(cols)))
    print("# median |diff|: " + ", ".join(
        "%s %.0f%%" % (k, 100 * sorted(abs(v) for v in worst[k])[len(worst[k]) // 2]) for k in keys))
    return 0


if __name__ == "__main__":
    sys.exit(main())
