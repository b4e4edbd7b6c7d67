#!/usr/bin/env bash
# bench_scaleout.sh: what the scale-out costs and gains, through the commands users run.
#
# usage: md/bench_scaleout.sh [MD_BINARY] [REPEATS]      (default build/bin/md, 3)
#
#  1. sweep throughput: a sweep of 6 points of the paper's protocol (N = 50, W = 1, f = 50,
#     x = 1 ... 6, 3 runs each: 1.15e6 steps per run) with --jobs 1 and --jobs 2, and under
#     `mpirun -np 2 --jobs 1` when md is built with MPI and mpirun is present; points per
#     minute, median over REPEATS fresh sweeps, and the ratio to --jobs 1 of the same run;
#  2. checkpoint cost of `md run` (default scene, 3 runs, --jobs 1): checkpoint_seconds = 0
#     (none) against 60 (the default: nothing is written during these 1.5 s runs but the
#     finished runs' results) and 0.05 (a checkpoint every 50 ms); the cost of one checkpoint
#     follows from the difference and the number written, and the fraction of the default
#     interval from that cost (`md bench --checkpoint` times one checkpoint at N = 1e5).
# Timings are wall-clock medians on a shared machine; compare ratios within one run.
set -euo pipefail
MD=${1:-build/bin/md}
R=${2:-3}
[ -x "$MD" ] || { echo "bench_scaleout.sh: $MD not found; build first" >&2; exit 1; }
export GV_NO_PROGRESS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

now() { date +%s.%N; }
calc() { awk "BEGIN { printf \"%.6f\", $1 }"; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

cat >"$tmp/bench.sweep" <<'EOF'
# 6 points of the paper's protocol at N = 50, W = 1, f = 50 Hz
f = 50
x = 1, 2, 3, 4, 5, 6
name = x{x}
EOF

sweep_time() { # extra args...; prints seconds of one fresh sweep
    rm -rf "$tmp/out"
    local t0 t1
    t0=$(now)
    "$@" >/dev/null
    t1=$(now)
    calc "$t1 - $t0"
}

echo "# md sweep throughput: 6 points x 3 runs of the paper's protocol (N = 50), median of $R"
printf "%-28s %10s %14s %8s\n" "mode" "seconds" "points/min" "speedup"
base=""
modes=("--jobs 1" "--jobs 2")
have_mpi=0
if command -v mpirun >/dev/null && "$MD" sweep --help | grep -q mpirun && ldd "$MD" | grep -q libmpi; then
    have_mpi=1
    modes+=("mpirun -np 2 --jobs 1")
fi
for m in "${modes[@]}"; do
    ts=()
    for ((k = 0; k < R; k++)); do
        if [[ $m == mpirun* ]]; then
            ts+=("$(sweep_time mpirun -np 2 --oversubscribe "$MD" sweep "$tmp/bench.sweep" -o "$tmp/out" --jobs 1 --quiet)")
        else
            # shellcheck disable=SC2086
            ts+=("$(sweep_time "$MD" sweep "$tmp/bench.sweep" -o "$tmp/out" $m --quiet)")
        fi
    done
    t=$(printf '%s\n' "${ts[@]}" | median)
    [ -z "$base" ] && base=$t
    printf "%-28s %10.3f %14.2f %8.2f\n" "$m" "$t" "$(calc "6 * 60 / $t")" "$(calc "$base / $t")"
done
[ $have_mpi = 1 ] || echo "# (no MPI build or no mpirun: the mpirun row is not measured)"

echo
echo "# md run checkpoint cost (default scene, 3 runs, --jobs 1), median of $R"
printf "%-24s %10s %12s\n" "checkpoint_seconds" "seconds" "ratio"
cbase=""
for c in 0 60 0.05; do
    ts=()
    for ((k = 0; k < R; k++)); do
        rm -rf "$tmp/run"
        t0=$(now)
        "$MD" run --jobs 1 --set checkpoint_seconds=$c -o "$tmp/run" --quiet
        t1=$(now)
        ts+=("$(calc "$t1 - $t0")")
    done
    t=$(printf '%s\n' "${ts[@]}" | median)
    [ -z "$cbase" ] && cbase=$t
    printf "%-24s %10.3f %12.4f\n" "$c" "$t" "$(calc "$t / $cbase")"
    [ "$c" = 0.05 ] && echo "# at 0.05 s about $(awk "BEGIN { printf \"%d\", $cbase / 0.05 }") checkpoints were written: $(awk "BEGIN { printf \"%.2f\", ($t - $cbase) / ($cbase / 0.05) * 1000 }") ms each"
done
