#!/bin/sh
# calibrate.sh: the calibration data haff ships, from the md runs of data/md/runs:
#   calibration_qi.scene, calibration_haff.scene  Haff's constants t, r, gamma, a fitted by
#       `haff fit --closure qi|haff` to the N = 50 runs of figs1-4 with x <= 3 (scene
#       fragments with their provenance; haff compare and haff paper use them by default)
#   md_error.csv  `haff compare` of every closure (qi and haff with those constants) on every
#       run of data/md/runs: the measured error that `haff solve --uncertainty` reports
# usage: data/haff/calibrate.sh BIN_DIR [OUT_DIR]   (OUT_DIR default: data/haff, the shipped
#        copies; `cmake --build build --target calibration` does that). haff embeds the
#        shipped copies at build time: rebuild after regenerating them.
set -eu
[ $# -ge 1 ] || { echo "usage: $0 BIN_DIR [OUT_DIR]" >&2; exit 2; }
BIN=$1
BIN=$(cd "$BIN" && pwd)
SRC=$(cd "$(dirname "$0")/../.." && pwd)
OUT=${2:-$SRC/data/haff}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
cd "$SRC" # md runs named by their paths in the repository (data/md/runs/...)
"$BIN/haff" fit --closure qi --md data/md/runs/figs1-4 --x-max 3 \
    --save "$OUT/calibration_qi.scene" >/dev/null
"$BIN/haff" fit --closure haff --md data/md/runs/figs1-4 --x-max 3 \
    --save "$OUT/calibration_haff.scene" >/dev/null
# compare with the fragments just written (not the embedded ones, which may be older)
for c in qi haff kinetic; do
    scene=""
    [ "$c" = kinetic ] || scene="--scene $OUT/calibration_$c.scene"
    # shellcheck disable=SC2086
    "$BIN/haff" compare --md data/md/runs --closure "$c" --uncalibrated $scene \
        -o "$OUT/md_error_$c.tmp" >/dev/null
done
{
    grep '^#' "$OUT/md_error_qi.tmp"
    echo "# closures qi and haff with the constants of calibration_qi.scene and calibration_haff.scene"
    grep -v '^#' "$OUT/md_error_qi.tmp" | head -n 1
    for c in qi haff kinetic; do grep -v '^#' "$OUT/md_error_$c.tmp" | tail -n +2; done
} >"$OUT/md_error.csv.new"
rm -f "$OUT"/md_error_*.tmp
mv "$OUT/md_error.csv.new" "$OUT/md_error.csv"
echo "calibrate.sh: wrote $OUT/calibration_qi.scene, calibration_haff.scene, md_error.csv"
