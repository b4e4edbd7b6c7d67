#!/bin/sh
# test_reproduce.sh: the quick reproduction (data/paper/reproduce.sh quick) from data/md:
#  - it exits 0 and writes every table, and the six figures as non-empty PNGs when gnuplot
#    is present;
#  - intervals.csv's gaseous rows for N = 50 equal this test's own first downward crossing of
#    N_p/N = 0.1 between neighbouring scan points of data/md/scan.csv (computed here with awk
#    from the np_over_n column, independently of haff paper);
#  - intervals.csv has the 14 rows of its kinds, scaling.csv the 4 fits with finite exponents,
#    runs.csv one row per run of figs1-4 and fig5 (50);
#  - the calibration data/haff ships (calibration_*.scene, md_error.csv) equals its
#    regeneration from data/md by data/haff/calibrate.sh (comment lines aside);
#  - a bad mode exits 2.
# usage: test_reproduce.sh BIN_DIR SCRATCH SOURCE_DIR
set -u
BIN=$1
OUT=$2/reproduce
SRC=$3
fails=0
pass=0
check() { # condition-exit-status message
    if [ "$1" -eq 0 ]; then pass=$((pass + 1)); else fails=$((fails + 1)); echo "FAIL: $2"; fi
}
rm -rf "$OUT"
sh "$SRC/data/paper/reproduce.sh" "$BIN" "$OUT" quick >"$2/reproduce.log" 2>&1
check $? "reproduce.sh quick exits 0 (log: $2/reproduce.log)"
for f in intervals.csv t0_peak.csv tmax.csv scaling.csv runs.csv qi_fit.scene fig1.dat fig6.dat; do
    [ -s "$OUT/$f" ]
    check $? "$f written"
done
if command -v gnuplot >/dev/null; then
    for k in 1 2 3 4 5 6; do
        png="$OUT/fig$k.png"
        magic=$(head -c 4 "$png" 2>/dev/null | od -An -c | tr -d ' \n')
        [ "$magic" = '211PNG' ] && [ "$(wc -c <"$png")" -gt 5000 ]
        check $? "fig$k.png is a non-empty PNG"
    done
fi
rows=$(grep -v '^#' "$OUT/intervals.csv" | sed 1d | wc -l)
[ "$rows" -eq 14 ]
check $? "intervals.csv: 14 rows (got $rows)"
for kind in gaseous tmax_snapshot tmax_pooled t0_peak; do
    grep -q "^$kind," "$OUT/intervals.csv"
    check $? "intervals.csv has kind $kind"
done
for f in 20 50 100; do
    want=$(awk -F, -v pre="np_f${f}_A" '
        NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
        index($1, pre) == 1 { k++; a[k] = $(col["A"]) + 0; np[k] = $(col["np_over_n"]) + 0 }
        END {
            for (i = 1; i <= k; i++) for (j = i + 1; j <= k; j++)
                if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t; t = np[i]; np[i] = np[j]; np[j] = t }
            for (i = 2; i <= k; i++) if (np[i - 1] >= 0.1 && np[i] < 0.1) { printf "%g %g", a[i - 1], a[i]; exit }
        }' "$SRC/data/md/scan.csv")
    got=$(awk -F, -v f="$f" '$1 == "gaseous" && $2 == f && $3 == 50 { printf "%g %g", $4, $5 }' "$OUT/intervals.csv")
    [ -n "$want" ] && [ "$want" = "$got" ]
    check $? "gaseous f = $f: interval '$got' = scan.csv's crossing '$want'"
done
n=$(grep -v '^#' "$OUT/scaling.csv" | sed 1d | awk -F, '$5 + 0 > 0.5 && $5 + 0 < 3' | wc -l)
[ "$n" -eq 4 ]
check $? "scaling.csv: 4 fits with alpha in (0.5, 3) (got $n)"
# the shipped calibration (data/haff) is what this code computes from data/md: a change that
# moves it must regenerate it (cmake --build build --target calibration)
for f in calibration_qi.scene calibration_haff.scene md_error.csv; do
    [ -s "$OUT/calibration/$f" ]
    check $? "calibration/$f written"
done
grep -q "calibration (OUT_DIR/calibration): matches the shipped data/haff copies" "$2/reproduce.log"
check $? "the shipped calibration and md_error.csv match their regeneration"
n=$(grep -v '^#' "$OUT/runs.csv" | sed 1d | wc -l)
[ "$n" -eq 50 ]
check $? "runs.csv: 50 runs (got $n)"
# haff paper: an --md without a usable run, and an output name that is a directory, are refused
# (exit 2) before any work: no output directory made, no file of the set written
mkdir -p "$2/empty_md"
rm -rf "$2/paper_none"
"$BIN/haff" paper --md "$2/empty_md" -o "$2/paper_none" >/dev/null 2>&1
[ $? -eq 2 ] && [ ! -e "$2/paper_none" ]
check $? "haff paper --md with no run: exit 2, no output directory"
rm -rf "$2/paper_dir" && mkdir -p "$2/paper_dir/scaling.csv"
"$BIN/haff" paper --md "$SRC/data/md/runs" -o "$2/paper_dir" >/dev/null 2>"$2/paper_dir.err"
[ $? -eq 2 ] && [ ! -e "$2/paper_dir/runs.csv" ] && grep -q "scaling.csv" "$2/paper_dir.err"
check $? "haff paper with an output name that is a directory: exit 2 before writing runs.csv"
sh "$SRC/data/paper/reproduce.sh" "$BIN" "$OUT" sideways >/dev/null 2>&1
[ $? -eq 2 ]
check $? "a bad mode exits 2"
echo "test_reproduce: $pass passed, $fails failed"
[ "$fails" -eq 0 ]
