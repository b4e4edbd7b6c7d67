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
#  3. strong scaling of one run (SCALING_N, default "10000 30000 100000 300000 1000000";
#     W = N / 50, the paper's bed height): `md bench --threads 1,2` for each N and integrator
#     (both counts timed interleaved on one relaxed system, REPEATS windows of
#     max(2e7, 50 N) particle-steps), the speedup, steps per rebuild, and memory per
#     particle (the arrays and lists as allocated; the process's peak RSS per particle).
#     Relaxation: SCALING_RELAX steps (default 40000) up to N = 1e5, SCALING_RELAX_BIG
#     (default 10000) above (the bed is then still settling: compare the thread counts
#     within a row). ONLY=3 runs this part alone.
# Timings are wall-clock medians on a shared machine; compare ratios within one run.
set -euo pipefail
MD=${1:-build/bin/md}
R=${2:-3}
[ -x "$MD" ] || { echo "bench_scaleout.sh: $MD not found; build first" >&2; exit 1; }
export GV_NO_PROGRESS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ONLY=${ONLY:-}
SCALING_N=${SCALING_N:-"10000 30000 100000 300000 1000000"}
SCALING_RELAX=${SCALING_RELAX:-40000}
SCALING_RELAX_BIG=${SCALING_RELAX_BIG:-10000}

now() { date +%s.%N; }
calc() { awk "BEGIN { printf \"%.6f\", $1 }"; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

if [ -z "$ONLY" ]; then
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
fi

if [ -z "$ONLY" ] || [ "$ONLY" = 3 ]; then
    echo
    echo "# strong scaling of one run: md bench --threads 1,2 (interleaved windows, medians of $R), W = N / 50"
    printf "%8s %6s %7s %8s %10s %10s %8s %9s %9s %9s\n" N W integ relax ns_t1 ns_t2 speedup \
        st/rebld B/part rss_B/part
    for n in $SCALING_N; do
        w=$((n / 50))
        relax=$SCALING_RELAX
        [ "$n" -gt 100000 ] && relax=$SCALING_RELAX_BIG
        ps=$((50 * n))
        [ "$ps" -lt 20000000 ] && ps=20000000
        for integ in gear verlet; do
            out=$("$MD" bench --n "$n" --width "$w" --integrator "$integ" --threads 1,2 \
                --repeats "$R" --particle-steps "$ps" --relax-steps "$relax")
            field() { echo "$out" | grep " threads=$1 " | sed "s/.*$2=\([^ ]*\).*/\1/"; }
            t1=$(field 1 ns_per_particle_step)
            t2=$(field 2 ns_per_particle_step)
            printf "%8s %6s %7s %8s %10s %10s %8.3f %9s %9s %9.0f\n" "$n" "$w" "$integ" "$relax" \
                "$t1" "$t2" "$(calc "$t1 / $t2")" "$(field 1 steps_per_rebuild)" \
                "$(field 1 bytes_per_particle)" "$(calc "$(field 1 peak_rss_MB) * 1048576 / $n")"
        done
    done
fi
