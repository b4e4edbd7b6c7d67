#!/bin/sh
# generate.sh: regenerate the MD reference data of data/md/ from its sweep files.
#
# usage (from the repository root, after building):  data/md/generate.sh [MD_BINARY] [--tables]
#   --tables: only rebuild scan.csv and np_crossings.txt from the existing runs
# Environment: JOBS (md sweep --jobs; default all cores); under MPI run the sweeps yourself
# (`mpirun -np R build/bin/md sweep data/md/sweeps/S.sweep -o data/md/runs/S`), then --tables.
#
# Each data/md/sweeps/S.sweep is one `md sweep` into data/md/runs/S/ (a directory per point
# with its scene, fields.csv, summary.csv and summary.json, and sweep.csv). A rerun skips the
# points already complete, so an interrupted generation continues where it stopped.
# data/md/scan.csv joins the five sweep.csv tables; np_crossings.txt is where N_p/N crosses 0.1.
set -eu

MD=${1:-build/bin/md}
D=data/md
[ -x "$MD" ] || { echo "generate.sh: $MD not found; build first" >&2; exit 1; }
export GV_NO_PROGRESS=${GV_NO_PROGRESS:-1}
SWEEPS="default figs1-4 fig5 gaseous gamma"
JOBS_OPT=""
[ -n "${JOBS:-}" ] && JOBS_OPT="--jobs $JOBS"

mkdir -p "$D/runs"
if [ "${2:-}" != "--tables" ]; then
    for s in $SWEEPS; do
        # shellcheck disable=SC2086
        "$MD" sweep "$D/sweeps/$s.sweep" -o "$D/runs/$s" $JOBS_OPT
    done
fi

# scan.csv: the header once, then every sweep's rows in sweep order
first=1
for s in $SWEEPS; do
    if [ $first = 1 ]; then
        grep -v '^#' "$D/runs/$s/sweep.csv" >"$D/scan.csv.tmp"
        first=0
    else
        grep -v '^#' "$D/runs/$s/sweep.csv" | sed 1d >>"$D/scan.csv.tmp"
    fi
done
mv "$D/scan.csv.tmp" "$D/scan.csv"

# crossing LABEL PREFIX WITH_A PAPER: first downward crossing of N_p/N = 0.1 among the scan.csv
# rows whose name starts with PREFIX, by linear interpolation between neighbouring rows; prints
# LABEL, A at the crossing (if WITH_A = 1), Gamma at the crossing and the paper's interval
crossing() {
    awk -F, -v label="$1" -v pre="$2" -v with_a="$3" -v paper="$4" '
        NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
        index($1, pre) == 1 { k++; a[k] = $(col["A"]); np[k] = $(col["np_over_n"]) }
        END {
            for (i = 2; i <= k; i++)
                if (np[i - 1] >= 0.1 && np[i] < 0.1) {
                    ac = a[i - 1] + (0.1 - np[i - 1]) * (a[i] - a[i - 1]) / (np[i] - np[i - 1]);
                    split(pre, w, "_f"); f = w[2] + 0; # PREFIX is np..._f<f>_...
                    gc = 4 * 3.14159265358979 ^ 2 * ac * f * f / 981;
                    if (with_a) printf "%d %.4g %.3g %s\n", label, ac, gc, paper;
                    else printf "%d %.3g %s\n", label, gc, paper;
                    exit
                }
            printf "%d none %s (no crossing in the scan)\n", label, paper
        }' "$D/scan.csv"
}
{
    echo "# N_p/N = 0.1 crossing (linear interpolation in A between scan points), N = 50, W = 1"
    echo "# f  A_cross  Gamma_cross  paper_interval"
    crossing 20 np_f20_A 1 "[0.06,0.08]"
    crossing 50 np_f50_A 1 "[0.01,0.02]"
    crossing 100 np_f100_A 1 "[0.003,0.004]"
    echo "# N = 100, 150 at f = 100 (scans np100_f100_G*, np150_f100_G*, Gamma steps of 0.5):"
    echo "# crossing in Gamma (linear interpolation)"
    echo "# N  Gamma_cross  paper_interval"
    crossing 100 np100_f100_G 0 "[2.41,3.22]"
    crossing 150 np150_f100_G 0 "[4.03,5.64]"
} >"$D/np_crossings.txt"
cat "$D/np_crossings.txt"
