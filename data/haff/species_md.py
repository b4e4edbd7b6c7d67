#!/usr/bin/env python3
"""md's two species classes (fields_species.csv: the smaller and the larger half of the grains
by radius, md/README.md Notes N2) on the N = 50 runs of data/md/runs/figs1-4 at x = 1.5, 3, 10:
what a one-fluid theory leaves out. Per run, from the lab frame's time-averaged cells:
  - T small/large: the ratio of the classes' area-weighted mean pooled T (per unit mass);
  - y_cm small, large: each class's area-weighted centre of mass (cell centres);
  - small share of the top: the small class's share of the grains' area in the cells above
    the height below which 90% of all the area lies.
Usage: species_md.py [RUN_DIR ...]. Standard library only; prints the numbers quoted in
haff/README.md section 5.7.
"""
import csv
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def load(run):
    lines = (l for l in open(os.path.join(run, "fields_species.csv")) if not l.startswith("#"))
    rows = list(csv.reader(lines))
    out = {}
    for r in rows[1:]:
        d = dict(zip(rows[0], r))
        if d["frame"] != "lab" or d["bin"] != "-1":
            continue
        rho = float(d["rho"]) if d["rho"] else 0.0
        T = float(d["T"]) if d["T"] else float("nan")
        out.setdefault(int(d["class"]), []).append((float(d["y_lo"]), float(d["y"]), rho, T))
    return out


def summary(run):
    sp = load(run)
    res = {}
    for s, cells in sp.items():
        a = sum(c[2] for c in cells)
        hot = [c for c in cells if c[3] == c[3]]
        res[s] = (sum(c[2] * c[3] for c in hot) / sum(c[2] for c in hot),
                  sum(c[2] * c[1] for c in cells) / a)
    area = {}
    for cells in sp.values():
        for c in cells:
            area[c[0]] = area.get(c[0], 0.0) + c[2]
    total, acc, ytop = sum(area.values()), 0.0, None
    for y in sorted(area):
        acc += area[y]
        if acc >= 0.9 * total:
            ytop = y
            break
    top = sum(area[y] for y in area if y >= ytop)
    small_top = sum(c[2] for c in sp[0] if c[0] >= ytop) / top
    return res[0][0] / res[1][0], res[0][1], res[1][1], small_top


def main(argv):
    runs = argv[1:] or [os.path.join(ROOT, "data/md/runs/figs1-4", "n50_f%d_x%s" % (f, x))
                        for f in (20, 50, 100) for x in ("1.5", "3", "10")]
    print("| run | T small/large | y_cm small | y_cm large | small share of the top |")
    print("|---|---:|---:|---:|---:|")
    for run in runs:
        r, ys, yl, st = summary(run)
        print("| %s | %.2f | %.3f | %.3f | %.0f%% |" % (os.path.basename(run), r, ys, yl, 100 * st))


if __name__ == "__main__":
    main(sys.argv)
