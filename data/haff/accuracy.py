#!/usr/bin/env python3
"""accuracy.py: what to trust where. Summarises data/haff/md_error.csv (haff compare of every
closure on every md run of data/md, qi and haff with the shipped calibration) as one markdown
table: per closure, drive frequency f (rows) and range of x (columns), the median of |theory/md - 1| of y_exp,
of md's bottom-cell T (T_cell0) and area fraction (phi_cell0) over the fluidised md runs
(y_exp above twice its sem), with the number of runs.
usage: python3 data/haff/accuracy.py [data/haff/md_error.csv]"""
import csv
import statistics
import sys

path = sys.argv[1] if len(sys.argv) > 1 else "data/haff/md_error.csv"
with open(path) as fh:
    rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))

def num(r, k):
    try:
        return float(r[k])
    except (ValueError, KeyError):
        return float("nan")

BINS = [(0, 1.5, "x <= 1.5"), (1.5, 4, "1.5 < x <= 4"), (4, 1e9, "x > 4")]
out = {}
for r in rows:
    md_y, sem = num(r, "md_y_exp"), num(r, "md_y_exp_sem")
    if not md_y > 2 * (sem if sem == sem else 0):
        continue  # a solid pile: no expansion to compare
    x, f = num(r, "x"), num(r, "f")
    b = next(lab for lo, hi, lab in BINS if lo < x <= hi)
    errs = []
    for t, m in (("y_exp", "md_y_exp"), ("T_cell0", "md_T_cell0"), ("phi_cell0", "md_phi_cell0")):
        e = num(r, t) / num(r, m) - 1
        errs.append(abs(e) if e == e else None)
    out.setdefault((r["closure"], f, b), []).append(errs)

print("| closure | f (Hz) | " + " | ".join(lab for _, _, lab in BINS) + " |")
print("|---|---:|" + "---:|" * len(BINS))
for cl in ("kinetic", "qi", "haff"):
    for f in sorted({k[1] for k in out if k[0] == cl}):
        cells = []
        for _, _, lab in BINS:
            v = out.get((cl, f, lab), [])
            med = []
            for q in range(3):
                vals = [e[q] for e in v if e[q] is not None]
                med.append("%.0f" % (100 * statistics.median(vals)) if vals else "-")
            cells.append(" / ".join(med) + " (%d)" % len(v) if v else "-")
        print("| %s | %g | %s |" % (cl, f, " | ".join(cells)))
print()
print("Each cell: median |theory/md - 1| in % of y_exp / T_cell0 / phi_cell0 (number of "
      "fluidised md runs).")
