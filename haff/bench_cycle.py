#!/usr/bin/python3
"""bench_cycle.py: the cost of `haff cycle`'s periodic state, as the user runs it.

Usage: /usr/bin/python3 haff/bench_cycle.py [HAFF] [--repeats R] [--quick]

Prints Markdown tables (haff/README.md, section 5.7):
  1. the methods on data/md/runs/figs1-4/n50_f20_x3 (anderson, periods, newton; analytic and
     difference-quotient Jacobians; block-tridiagonal and band LU): periods, IDA steps,
     residual evaluations, Jacobians, median time of R runs and its ratio to the default
     (anderson, analytic, block);
  2. work against precision on the same bed: y_exp, the plate-frame bottom cell's internal T
     and the bed T against a fine reference (200 cells, rtol 1e-10, tol 1e-7), with the time;
  3. every bed of figs1-4 with x >= 1.5 at the defaults and at 25 cells, rtol 1e-5, tol 1e-4;
  4. a 60-point sweep in x (0.5 to 15 cm/s at f = 50 Hz, N = 50), whole process, at three
     settings.
Times are `solve_seconds` of summary.json (the periodic state and its observed period), the
sweep's the whole process's wall time; medians of R repeats (default 3) taken in turn. Only the
standard library is used. --quick: R = 1 and tables 1 and 2 only.
"""
import json
import os
import re
import statistics
import subprocess
import sys
import time

BED = "data/md/runs/figs1-4/n50_f20_x3"


def run_json(haff, args):
    out = subprocess.run([haff, "cycle", "--json"] + args, capture_output=True, text=True)
    if out.returncode not in (0, 3):
        sys.exit("haff cycle %s failed (%d): %s" % (" ".join(args), out.returncode, out.stderr))
    return json.loads(out.stdout)


def median_runs(haff, args, repeats):
    runs = [run_json(haff, args) for _ in range(repeats)]
    return runs[0], statistics.median(r["solve_seconds"] for r in runs)


def bed_quantities(d):
    c = d["compare"]
    return d["y_exp"], c["plate_T_internal_cell0"]["cycle"], c["bed_T"]["cycle"]


def table_methods(haff, repeats):
    print("| method | Jacobian | linear solver | periods | KINSOL iterations | IDA steps "
          "| residual evaluations | Jacobians | time | / default | change | y_exp (cm) |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    rows = []
    for method, jac, lin in (("anderson", "analytic", "block"), ("anderson", "analytic", "band"),
                             ("anderson", "dq", "block"), ("anderson", "dq", "band"),
                             ("periods", "analytic", "block"), ("newton", "analytic", "block")):
        d, t = median_runs(haff, ["--md", BED, "--method", method, "--jacobian", jac,
                                  "--linear", lin], repeats)
        rows.append((method, jac, lin, d, t))
    t0 = rows[0][4]
    for method, jac, lin, d, t in rows:
        print("| %s | %s | %s | %d | %s | %d | %d | %d | %.3f s | %.2f | %.1e | %.6f |"
              % (method, jac, lin, d["periods"], d["kinsol_iters"] or "-", d["ida_steps"],
                 d["residual_evals"], d["jacobian_evals"], t, t / t0, d["change"], d["y_exp"]))


def table_precision(haff, repeats):
    ref = run_json(haff, ["--md", BED, "--cells", "200", "--rtol", "1e-10", "--tol", "1e-7"])
    ry, rt, rb = bed_quantities(ref)
    print("| cells | rtol | tol | y_exp error | plate T_int0 error | bed T error | periods "
          "| IDA steps | time |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for cells, rtol, tol in [(12, "1e-5", "1e-4"), (16, "1e-5", "1e-4"), (25, "1e-5", "1e-4"),
                             (25, "1e-6", "1e-5"), (25, "1e-8", "1e-6"), (50, "1e-5", "1e-4"),
                             (50, "1e-6", "1e-5"), (50, "1e-8", "1e-6"), (100, "1e-5", "1e-4"),
                             (100, "1e-8", "1e-6")]:
        d, t = median_runs(haff, ["--md", BED, "--cells", str(cells), "--rtol", rtol, "--tol",
                                  tol], repeats)
        y, ti, b = bed_quantities(d)
        print("| %d | %s | %s | %+.1e | %+.1e | %+.1e | %d%s | %d | %.3f s |"
              % (cells, rtol, tol, y / ry - 1, ti / rt - 1, b / rb - 1, d["periods"],
                 "" if d["converged"] else "*", d["ida_steps"], t))
    print("(reference: 200 cells, rtol 1e-10, tol 1e-7: y_exp = %.8f cm, %d periods, %.1f s; "
          "* not periodic to tol)" % (ry, ref["periods"], ref["solve_seconds"]))


def table_beds(haff, repeats):
    fast = ["--cells", "25", "--rtol", "1e-5", "--tol", "1e-4"]
    print("| bed | periods | time | periods (25 cells, rtol 1e-5, tol 1e-4) | time | y_exp "
          "difference |")
    print("|---|---:|---:|---:|---:|---:|")
    tot = [0.0, 0.0]
    for f in (20, 50, 100):
        for x in ("1.5", "2", "3", "5", "10", "15"):
            bed = "data/md/runs/figs1-4/n50_f%d_x%s" % (f, x)
            d, t = median_runs(haff, ["--md", bed], repeats)
            e, te = median_runs(haff, ["--md", bed] + fast, repeats)
            tot[0] += t
            tot[1] += te
            print("| %s | %d%s | %.3f s | %d%s | %.3f s | %+.1e |"
                  % (os.path.basename(bed), d["periods"], "" if d["converged"] else "*", t,
                     e["periods"], "" if e["converged"] else "*", te, e["y_exp"] / d["y_exp"] - 1))
    print("| all 18 | | %.2f s | | %.2f s | |" % tuple(tot))


def table_sweep(haff, repeats):
    print("| settings | time (60 points) | points not periodic |")
    print("|---|---:|---:|")
    base = [haff, "cycle", "--N", "50", "--f", "50", "--A", "0.01", "--x-to", "15", "--points",
            "60"]
    for extra in (["--cells", "16", "--rtol", "1e-6", "--tol", "1e-4"],
                  ["--cells", "25", "--rtol", "1e-5", "--tol", "1e-4"], []):
        ts, nc = [], 0
        for _ in range(repeats):
            t0 = time.monotonic()
            out = subprocess.run(base + extra, capture_output=True, text=True)
            ts.append(time.monotonic() - t0)
            if out.returncode not in (0, 3):
                sys.exit("sweep failed: " + out.stderr)
            nc = sum(1 for line in out.stdout.splitlines() if re.search(r"\d\* ", line))
        print("| %s | %.2f s | %d |" % (" ".join(extra) or "defaults (50 cells, rtol 1e-8, "
                                         "tol 1e-6)", statistics.median(ts), nc))


def main():
    args = sys.argv[1:]
    haff = "build/bin/haff"
    repeats = 3
    quick = "--quick" in args
    if quick:
        args.remove("--quick")
        repeats = 1
    if "--repeats" in args:
        i = args.index("--repeats")
        repeats = int(args[i + 1])
        del args[i:i + 2]
    if args:
        haff = args[0]
    print("haff cycle benchmark: %s, %d repeat(s), load average %.2f\n"
          % (haff, repeats, os.getloadavg()[0]))
    table_methods(haff, repeats)
    print()
    table_precision(haff, repeats)
    if quick:
        return
    print()
    table_beds(haff, repeats)
    print()
    table_sweep(haff, repeats)
    print("\nload average at the end %.2f" % os.getloadavg()[0])


if __name__ == "__main__":
    main()
