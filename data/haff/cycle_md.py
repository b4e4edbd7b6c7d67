#!/usr/bin/env python3
"""The bed over one cycle (haff cycle) and the steady kinetic closure against md, nothing fitted.

For every N = 50, W = 1 run of data/md/runs/figs1-4 at f = 20, 50, 100 Hz and x = 1.5 to 15
(or the run directories given), run `haff cycle --md RUN --json` and print theory/md - 1 for
  - y_exp: the mass-weighted centre of mass averaged over the cycle above the rest pile (md:
    y_cm vibrated - y_cm at rest; theory: above its own rest pile, wall + H/2);
  - bed T: sum phi_k T_k / sum phi_k over the lab cells of cell_h, pooled T (md's definition;
    the theory's pooled T includes its velocity swing over the cycle, as md's does);
  - the bottom cell [0, cell_h) in the plate frame (y from the plate): area fraction and the
    internal temperature (each phase bin's mean velocity removed), the like-for-like view of a
    theory whose wall is the plate; and the lab frame's bottom phi and pooled T.
md values are means over its 3 runs. The cycle's own solve time is the summary's
solve_seconds. A second table: y_exp against md's area-weighted y_exp_area (each grain weighted by
its area: md's two weightings differ by the polydispersity a one-fluid theory leaves out), and
the phase-by-phase rms differences of haff cycle --phase. A third: the steady closure, the steady
closure given the cycle's net plate input (haff cycle's column 'same input', wall_flux =
plate_flux_net) and the cycle, each against md, which separates the plates' inputs from the time
dependence, with the energy entering the bed in each (md's: summary.json's plate_power, "-" for a
run of md that predates it).
Usage: cycle_md.py HAFF_BINARY [RUN_DIR ...] [--set key=value ...]
Standard library only; prints the tables of haff/README.md section 5.7.
"""
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
QUANT = [("y_exp", "y_exp"), ("bed_T", "bed T"), ("plate_phi_cell0", "plate phi0"),
         ("plate_T_internal_cell0", "plate T_int0"), ("lab_phi_cell0", "lab phi0"),
         ("lab_T_cell0", "lab T0")]

SPLIT_NAMES = [("y_exp", "y_exp"), ("bed_T", "bed T"), ("plate_T_internal_cell0", "plate T_int0")]
SPLIT = [k for k, _ in SPLIT_NAMES]


def runs_default():
    out = []
    for f in (20, 50, 100):
        for x in ("1.5", "2", "3", "5", "10", "15"):
            out.append(os.path.join(ROOT, "data/md/runs/figs1-4", "n50_f%d_x%s" % (f, x)))
    return out


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    haff, rest = argv[1], argv[2:]
    extra, runs = [], []
    i = 0
    while i < len(rest):
        if rest[i] == "--set":
            extra += ["--set", rest[i + 1]]
            i += 2
        else:
            runs.append(rest[i])
            i += 1
    runs = runs or runs_default()
    rows, errs = [], {k: [] for k, _ in QUANT}
    errs_s = {k: [] for k, _ in QUANT}
    for run in runs:
        p = subprocess.run([haff, "cycle", "--md", run, "--json", "--phase"] + extra,
                           capture_output=True, text=True)
        if p.returncode not in (0, 3):
            print("%s: haff cycle failed: %s" % (run, p.stderr.strip()), file=sys.stderr)
            continue
        s = json.loads(p.stdout)
        row = [os.path.basename(run), s["x"], s["f"], s["periods"], s["solve_seconds"],
               s["converged"]]
        for k, _ in QUANT:
            c = s["compare"][k]
            md = c["md"]["mean"]
            d = c["cycle"] / md - 1
            ds = c.get("steady", float("nan")) / md - 1
            errs[k].append(abs(d))
            errs_s[k].append(abs(ds))
            row.append((d, ds))
        md_sum = json.load(open(os.path.join(run, "summary.json")))
        ya = md_sum.get("y_exp_area", {}).get("mean", float("nan"))
        ph = s["phase"]
        row.append((s["y_exp"] / ya - 1, s["compare"]["y_exp"].get("steady", float("nan")) / ya - 1))
        row.append([ph["plate"]["phi_cell0"]["rms"], ph["plate"]["T_internal_cell0"]["rms"],
                    ph["lab"]["vy_cell0"]["rms"], ph["lab"]["y_cm"]["rms"]])
        split = []
        for k in SPLIT:
            c = s["compare"][k]
            md = c["md"]["mean"]
            split.append([c.get(w, float("nan")) / md - 1 for w in ("steady", "same_input", "cycle")])
        pw = s.get("md_plate_power", {}).get("mean", float("nan"))
        pws = s.get("md_plate_power", {}).get("sem", float("nan"))
        row.append(((pw, pws, s.get("steady_plate_flux", float("nan")),
                     s.get("plate_flux_net", float("nan"))), split))
        rows.append(row)
    print("| run | x | f | periods | s | " + " | ".join(n for _, n in QUANT) + " |")
    print("|---|---:|---:|---:|---:|" + "---:|" * len(QUANT))
    for r in rows:
        cells = ["%+.0f%% (%+.0f%%)" % (100 * d, 100 * ds) for d, ds in r[6:6 + len(QUANT)]]
        print("| %s | %g | %g | %d%s | %.2f | %s |" % (r[0], r[1], r[2], r[3],
              "" if r[5] else "*", r[4], " | ".join(cells)))
    print("| median abs | | | | | " + " | ".join(
        "%.0f%% (%.0f%%)" % (100 * statistics.median(errs[k]), 100 * statistics.median(errs_s[k]))
        for k, _ in QUANT) + " |")
    print("(cycle/md - 1, in parentheses the steady kinetic closure's; * not periodic to --tol)")
    print()
    print("| run | y_exp vs md's area-weighted | plate phi0 rms | plate T_int0 rms | lab vy0 rms | lab y_cm rms |")
    print("|---|---:|---:|---:|---:|---:|")
    cols = [[] for _ in range(4)]
    for r in rows:
        d, ds = r[6 + len(QUANT)]
        ph = r[7 + len(QUANT)]
        for i in range(4):
            cols[i].append(ph[i])
        print("| %s | %+.0f%% (%+.0f%%) | %s |" % (r[0], 100 * d, 100 * ds,
              " | ".join("%.0f%%" % (100 * v) for v in ph)))
    print("| median | | " + " | ".join("%.0f%%" % (100 * statistics.median(c)) for c in cols) + " |")
    print("(phase by phase over md's 20 bins, haff cycle --phase: phi and vy and y_cm as the rms "
          "difference over md's rms value, T_int as the rms of cycle/md - 1)")
    print()
    print("| run | input, md | steady | cycle | " + " | ".join(n for _, n in SPLIT_NAMES) + " |")
    print("|---|---:|---:|---:|" + "---:|" * len(SPLIT))
    med = [[[] for _ in range(3)] for _ in SPLIT]
    for r in rows:
        q, split = r[8 + len(QUANT)]
        for i, v in enumerate(split):
            for j in range(3):
                med[i][j].append(abs(v[j]))
        md_in = "%.4g +- %.2g" % (q[0], q[1]) if q[0] == q[0] else "-"
        print("| %s | %s | %.4g | %.4g | %s |" % (r[0], md_in, q[2], q[3], " | ".join(
            "%+.0f%% / %+.0f%% / %+.0f%%" % tuple(100 * x for x in v) for v in split)))
    print("| median abs | | | | " + " | ".join(
        " / ".join("%.0f%%" % (100 * statistics.median(m)) for m in mm) for mm in med) + " |")
    print("(input: the energy entering the bed per unit time and width, erg/(cm s): md's plate "
          "power into the grains (summary.json's plate_power, runs of md that record it; +- sem "
          "over runs), the steady closure's q(0), the cycle's (work - loss) f; then theory/md - 1: "
          "steady kinetic closure / the same given the cycle's net plate input / haff cycle)")


if __name__ == "__main__":
    main(sys.argv)
