#!/bin/sh
# reproduce.sh: the paper's figures and tables (J. Lee, arXiv cond-mat/9502028, Sec. 4) in one
# command, from md runs and the haff closures.
#
# usage: data/paper/reproduce.sh BIN_DIR OUT_DIR [full|quick]
#   (or `cmake --build build --target reproduce` / `reproduce-quick`, which write into
#   build/reproduce)
#   full   (default) runs md's sweeps of data/md/sweeps (figs1-4, fig5, gaseous, gamma) into
#          OUT_DIR/md, in parallel over the cores (md sweep --jobs, default all), reusing the
#          points data/md/runs holds with the same scene (md sweep --reuse) and running the
#          others; REPRODUCE_FRESH=1 reuses nothing and runs every point (about 3-4 minutes
#          on 2 cores). JOBS sets --jobs.
#   quick  runs no md: it takes the points data/md/runs holds with the same scene and
#          leaves the others out (md sweep --reuse-only); at most a minute.
# Then: data/haff/calibrate.sh -> OUT_DIR/calibration (the shipped calibration regenerated
# from data/md and compared with data/haff's copies); haff fit --closure qi (x <= 3, N = 50)
# on OUT_DIR/md -> OUT_DIR/qi_fit.scene and qi_fit.txt;
# haff paper (the closures on every run, intervals.csv, t0_peak.csv, tmax.csv, scaling.csv,
# runs.csv, figure data); gnuplot data/paper/plot_paper.gp -> OUT_DIR/fig1.png ... fig6.png
# (skipped, with a note, when gnuplot is missing); haff cycle on the figs1-4 runs
# (cycle_accuracy.md, cycle_f20_x3/); in full mode the n50_f20_x3 bed in pictures (md run
# --dump, md snapshot: bed_f20_x3/). The times of the steps go to
# OUT_DIR/timing.txt.
set -eu
[ $# -ge 2 ] || { echo "usage: $0 BIN_DIR OUT_DIR [full|quick]" >&2; exit 2; }
BIN=$1
OUT=$2
MODE=${3:-full}
case "$MODE" in full|quick) ;; *) echo "reproduce.sh: mode '$MODE': expected full or quick" >&2; exit 2 ;; esac
SRC=$(cd "$(dirname "$0")/../.." && pwd)
for p in md haff; do
    [ -x "$BIN/$p" ] || { echo "reproduce.sh: $BIN/$p not found; build first" >&2; exit 2; }
done
mkdir -p "$OUT/md"
t0=$(date +%s)
: >"$OUT/timing.txt"
JOBS_OPT=""
[ -n "${JOBS:-}" ] && JOBS_OPT="--jobs $JOBS"
for s in figs1-4 fig5 gaseous gamma; do
    ts=$(date +%s)
    if [ "$MODE" = quick ]; then
        "$BIN/md" sweep "$SRC/data/md/sweeps/$s.sweep" -o "$OUT/md/$s" \
            --reuse "$SRC/data/md/runs/$s" --reuse-only
    elif [ "${REPRODUCE_FRESH:-0}" = 1 ]; then
        # shellcheck disable=SC2086
        "$BIN/md" sweep "$SRC/data/md/sweeps/$s.sweep" -o "$OUT/md/$s" $JOBS_OPT
    else
        # shellcheck disable=SC2086
        "$BIN/md" sweep "$SRC/data/md/sweeps/$s.sweep" -o "$OUT/md/$s" \
            --reuse "$SRC/data/md/runs/$s" $JOBS_OPT
    fi
    echo "md sweep $s: $(( $(date +%s) - ts )) s" >>"$OUT/timing.txt"
done
# the calibration haff ships (Haff's constants fitted to data/md, every closure's error against
# it) regenerated, and checked against the shipped copies in data/haff
ts=$(date +%s)
sh "$SRC/data/haff/calibrate.sh" "$BIN" "$OUT/calibration" >/dev/null
cal_state="matches the shipped data/haff copies"
for f in calibration_qi.scene calibration_haff.scene md_error.csv; do
    grep -v '^#' "$OUT/calibration/$f" >"$OUT/calibration/.new"
    grep -v '^#' "$SRC/data/haff/$f" >"$OUT/calibration/.shipped"
    cmp -s "$OUT/calibration/.new" "$OUT/calibration/.shipped" ||
        cal_state="differs from data/haff ($f): cmake --build build --target calibration"
    rm -f "$OUT/calibration/.new" "$OUT/calibration/.shipped"
done
echo "calibration: $(( $(date +%s) - ts )) s" >>"$OUT/timing.txt"
ts=$(date +%s)
"$BIN/haff" fit --closure qi --md "$OUT/md/figs1-4" --x-max 3 --save "$OUT/qi_fit.scene" \
    >"$OUT/qi_fit.txt"
echo "haff fit: $(( $(date +%s) - ts )) s" >>"$OUT/timing.txt"
sed -n '1,6p' "$OUT/qi_fit.txt"
ts=$(date +%s)
"$BIN/haff" paper --md "$OUT/md" --qi-fit "$OUT/qi_fit.scene" -o "$OUT"
echo "haff paper: $(( $(date +%s) - ts )) s" >>"$OUT/timing.txt"
if command -v gnuplot >/dev/null; then
    ts=$(date +%s)
    gnuplot -e "dir='$OUT'" "$SRC/data/paper/plot_paper.gp"
    echo "gnuplot: $(( $(date +%s) - ts )) s" >>"$OUT/timing.txt"
    figs="fig1.png ... fig6.png"
else
    echo "reproduce.sh: gnuplot not found: no figures (the data files are written)" >&2
    figs="no figures (no gnuplot)"
fi
# the bed over one cycle (haff cycle) against md by x and f, beside the steady kinetic closure
# (data/haff/cycle_md.py: OUT_DIR/cycle_accuracy.md), and one bed phase by phase
# (OUT_DIR/cycle_f20_x3: its tables, and with gnuplot cycle.png and phase.png)
ts=$(date +%s)
runs=""
for f in 20 50 100; do
    for x in 1.5 2 3 5 10 15; do
        [ -f "$OUT/md/figs1-4/n50_f${f}_x$x/summary.json" ] && runs="$runs $OUT/md/figs1-4/n50_f${f}_x$x"
    done
done
if command -v python3 >/dev/null && [ -n "$runs" ]; then
    # shellcheck disable=SC2086
    python3 "$SRC/data/haff/cycle_md.py" "$BIN/haff" $runs >"$OUT/cycle_accuracy.md"
    cyc_state="cycle_accuracy.md"
else
    cyc_state="no cycle_accuracy.md (python3 or the figs1-4 runs missing)"
fi
if [ -f "$OUT/md/figs1-4/n50_f20_x3/summary.json" ]; then
    plot=""
    command -v gnuplot >/dev/null && plot="--plot"
    "$BIN/haff" cycle --md "$OUT/md/figs1-4/n50_f20_x3" --phase -o "$OUT/cycle_f20_x3" $plot \
        >"$OUT/cycle_f20_x3.txt"
fi
echo "haff cycle: $(( $(date +%s) - ts )) s" >>"$OUT/timing.txt"
# the same bed in pictures (full mode, with gnuplot): one run of its scene with run 0's particle
# frames (md run --dump: the 20 phases of the window's first cycle), one frame and that cycle
# drawn by md snapshot (OUT_DIR/bed_f20_x3/snapshot.png, cycle.gif; md/README.md, "Particle
# frames and pictures")
bed_state="no bed_f20_x3/ (quick mode or no gnuplot)"
if [ "$MODE" = full ] && command -v gnuplot >/dev/null; then
    ts=$(date +%s)
    "$BIN/md" run "$SRC/data/md/runs/figs1-4/n50_f20_x3/scene" --set runs=1 \
        --set checkpoint_seconds=0 --dump 1000 -o "$OUT/bed_f20_x3" --quiet
    "$BIN/md" snapshot "$OUT/bed_f20_x3/dump.xyz" --frame 5 -o "$OUT/bed_f20_x3/snapshot.png"
    "$BIN/md" snapshot "$OUT/bed_f20_x3/dump.xyz" --cycle -o "$OUT/bed_f20_x3/cycle.gif"
    echo "md run --dump, md snapshot: $(( $(date +%s) - ts )) s" >>"$OUT/timing.txt"
    bed_state="bed_f20_x3/ (snapshot.png, cycle.gif)"
fi
echo "total ($MODE): $(( $(date +%s) - t0 )) s" >>"$OUT/timing.txt"
echo
echo "intervals.csv (A in cm; paper: Sec. 4.1-4.2):"
grep -v '^#' "$OUT/intervals.csv"
echo
echo "scaling.csv (y_exp = C x^alpha N^-beta):"
grep -v '^#' "$OUT/scaling.csv" | cut -d, -f1-9
echo
echo "calibration (OUT_DIR/calibration): $cal_state"
echo
echo "the bed over one cycle against md ($cyc_state):"
[ -f "$OUT/cycle_accuracy.md" ] && grep -E '^\| (run|median)' "$OUT/cycle_accuracy.md"
echo
cat "$OUT/timing.txt"
echo "reproduce.sh: wrote $OUT: $figs, intervals.csv, t0_peak.csv, tmax.csv, scaling.csv, runs.csv, qi_fit.scene, cycle_accuracy.md, cycle_f20_x3/, $bed_state"
