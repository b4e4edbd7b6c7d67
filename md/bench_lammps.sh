#!/bin/sh
# bench_lammps.sh: throughput of `md` against LAMMPS (pair gran/hooke/history) on the same
# scene, side by side in one run, one core each, one after the other.
#
# usage: md/bench_lammps.sh [MD_BINARY] [LMP_BINARY]
#   defaults: build/bin/md and lmp from PATH. Environment: CASES ("N:W N:W ..."; default
#   "50:1 1000:20 5000:100"; empty: no one-core table), PSTEPS (timed particle-steps per case, default 2e7),
#   RELAX (relaxation steps, default 40000), REPEATS (md repeats, default 3), ROUNDS
#   (alternating rounds of both codes, medians reported, default 3), MPI_CASES ("N:W ...",
#   default "100000:2000"; empty: none): the two-core table, LAMMPS on two MPI ranks
#   (`mpirun -np 2 lmp`, and once on one rank) against md on two threads and on one
#   (`md bench --threads 1,2`: both counts timed interleaved on one relaxed system), ROUNDS
#   alternating rounds, PSTEPS_MPI particle-steps per window (default 5e7).
#
# Both codes: paper contact parameters (kn 5e6, kt 1e4, gamma_n 1e3, gamma_t 0, mu 0.2,
# damping on), dt 5e-6, g 981, radii ~ Gaussian(0.1, 0.02) redrawn outside mean +- 2 sd,
# density 0.5 with sphere mass (read_data: density x 4/3 pi r^3), no rotation (LAMMPS: fix nve,
# translational only), 2D (fix enforce2d), bottom plate vibrating with A = 0.05 cm,
# f = 50 Hz (fix wall/gran ... wiggle y 0.05 0.02), neighbour skin 0.05 cm, checked every
# step. Each code relaxes RELAX steps with fixed plates, vibrates one period, then the timed
# window runs PSTEPS/N steps. LAMMPS's time is its "Loop time" of the timed run; md's the
# median of REPEATS windows. The one-core table is meant to run under `taskset -c K` (one
# core for both codes); the two-core table needs two free cores.
#
# LAMMPS runs twice: "short", a box ending at y = 20 cm without a top plate (no particle comes
# near it at A = 0.05, f = 50), and "paper", with the paper's top plate 1e4 cm above the bottom
# one. LAMMPS bins the whole box, so the paper's box costs it ~1e5 mostly empty bins per
# neighbour build; md never touches its far plate. The ratios use the short box (the
# comparison least favourable to md).
#
# Exit 0 with a message when lmp is not installed.
set -eu

MD=${1:-build/bin/md}
LMP=${2:-lmp}
CASES=${CASES-"50:1 1000:20 5000:100"}
PSTEPS=${PSTEPS:-20000000}
RELAX=${RELAX:-40000}
REPEATS=${REPEATS:-3}
ROUNDS=${ROUNDS:-3}
MPI_CASES=${MPI_CASES-"100000:2000"}
PSTEPS_MPI=${PSTEPS_MPI:-50000000}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

if ! command -v "$LMP" >/dev/null 2>&1; then
    echo "bench_lammps.sh: '$LMP' not found; LAMMPS comparison skipped"
    exit 0
fi
if [ ! -x "$MD" ]; then
    echo "bench_lammps.sh: md binary '$MD' not found (build first)" >&2
    exit 1
fi

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# lammps_ns YHI TOP [RANKS]: ns per particle-step of LAMMPS for the case in $N, $STEPS, with
# the box ending at y = YHI and the top plate at TOP (NULL: none), on RANKS MPI ranks
# (default: one process, no mpirun); start from $TMP/data.bench
lammps_ns() {
    sed "s/^-0.2 20 ylo yhi/-0.2 $1 ylo yhi/" "$TMP/data.bench" >"$TMP/data.run"
    cat >"$TMP/in.bench" <<EOF
units cgs
dimension 2
atom_style sphere
boundary p f p
comm_modify vel yes
read_data $TMP/data.run
pair_style gran/hooke/history 5e6 1e4 1e3 0 0.2 1
pair_coeff * *
neighbor 0.05 bin
neigh_modify delay 0 every 1 check yes
fix integrate all nve
fix grav all gravity 981 vector 0 -1 0
fix flat all enforce2d
timestep 5e-6
thermo 100000000
fix plates all wall/gran hooke/history 5e6 1e4 1e3 0 0.2 1 yplane 0 $2
run $RELAX
unfix plates
fix plates all wall/gran hooke/history 5e6 1e4 1e3 0 0.2 1 yplane 0 $2 wiggle y 0.05 0.02
run 4000
run $STEPS
EOF
    if [ "${3:-0}" -gt 0 ]; then
        set -- mpirun -np "$3" "$LMP"
    else
        set -- "$LMP"
    fi
    if ! "$@" -in "$TMP/in.bench" -log none -screen "$TMP/lmp.out" >/dev/null 2>&1; then
        echo "bench_lammps.sh: LAMMPS failed for N = $N; its output:" >&2
        tail -20 "$TMP/lmp.out" >&2
        return 1
    fi
    LOOP=$(grep '^Loop time' "$TMP/lmp.out" | tail -1 | awk '{print $4}')
    awk -v t="$LOOP" -v s="$STEPS" -v n="$N" 'BEGIN { printf "%.4g", 1e9 * t / (s * n) }'
}

# lammps_data: the start of LAMMPS for $N, $W in $TMP/data.bench: a square lattice of spacing
# 0.3 (> largest diameter 0.28) above the plate, diameters 2 x Gaussian(0.1, 0.02) redrawn
# outside mean +- 2 sd (Box-Muller in awk)
lammps_data() {
    awk -v n="$N" -v w="$W" 'BEGIN {
        srand(4711); nx = int(w / 0.3); dx = w / nx;
        print "LAMMPS data file: md bench start"; print "";
        print n " atoms"; print "1 atom types"; print "";
        print "0 " w " xlo xhi"; print "-0.2 20 ylo yhi"; print "-0.5 0.5 zlo zhi"; print "";
        print "Atoms # sphere"; print "";
        for (i = 0; i < n; i++) {
            do { r = 0.1 + 0.02 * sqrt(-2 * log(1 - rand())) * cos(6.283185307179586 * rand()) }
            while (r < 0.06 || r > 0.14);
            printf "%d 1 %.10g 0.5 %.10g %.10g 0\n", i + 1, 2 * r, (i % nx + 0.5) * dx,
                0.2 + 0.3 * int(i / nx);
        }
    }' >"$TMP/data.bench"
}

# median of the arguments
median() {
    printf "%s\n" "$@" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}

echo "# md vs LAMMPS, vibrated bed, A = 0.05 cm, f = 50 Hz, dt = 5e-6 s"
echo "# machine: $(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //') ($(nproc) cores)"
echo "# LAMMPS: $("$LMP" -h 2>/dev/null | sed -n '2p' | sed 's/^ *//')"
[ -z "$CASES" ] || {
echo "# one core: ns per particle-step, medians of $ROUNDS alternating rounds (lmp_paper: one"
echo "# run); ratios = LAMMPS (short box) / md"
printf "%7s %5s %10s %10s %10s %10s %12s %12s\n" N W lmp_short lmp_paper md_gear md_verlet \
    short/gear short/verlet
}

for case in $CASES; do
    N=${case%%:*}
    W=${case##*:}
    STEPS=$((PSTEPS / N))
    lammps_data
    # ROUNDS alternating rounds of (LAMMPS short, md gear, md verlet), medians of each: the
    # shared machine's speed drifts by tens of percent over a minute, and alternating keeps
    # both codes exposed to the same drift
    LS=""; GS=""; VS=""
    r=0
    while [ "$r" -lt "$ROUNDS" ]; do
        LS="$LS $(lammps_ns 20 NULL)" || exit 1
        GS="$GS $("$MD" bench --n "$N" --width "$W" --integrator gear --repeats "$REPEATS" \
            --particle-steps "$PSTEPS" --relax-steps "$RELAX" | sed 's/.*ns_per_particle_step=//')"
        VS="$VS $("$MD" bench --n "$N" --width "$W" --integrator verlet --repeats "$REPEATS" \
            --particle-steps "$PSTEPS" --relax-steps "$RELAX" | sed 's/.*ns_per_particle_step=//')"
        r=$((r + 1))
    done
    LSHORT=$(median $LS)
    GNS=$(median $GS)
    VNS=$(median $VS)
    LPAPER=$(lammps_ns 10000.5 10000) || exit 1
    printf "%7s %5s %10s %10s %10s %10s %12.2f %12.2f\n" "$N" "$W" "$LSHORT" "$LPAPER" "$GNS" \
        "$VNS" "$(awk -v a="$LSHORT" -v b="$GNS" 'BEGIN { print a / b }')" \
        "$(awk -v a="$LSHORT" -v b="$VNS" 'BEGIN { print a / b }')"
done

[ -n "$MPI_CASES" ] || exit 0
if ! command -v mpirun >/dev/null 2>&1; then
    echo "bench_lammps.sh: mpirun not found; the two-core table is skipped"
    exit 0
fi
echo
echo "# two cores: LAMMPS on MPI ranks (mpirun -np R lmp, short box) against md on threads"
echo "# (md bench --threads 1,2: both counts interleaved on one system); ns per particle-step,"
echo "# medians of $ROUNDS alternating rounds (lmp_np1: one run); ratios = LAMMPS np2 / md 2 threads"
printf "%7s %5s %10s %10s %10s %10s %10s %10s %12s %12s\n" N W lmp_np1 lmp_np2 gear_t1 gear_t2 \
    verlet_t1 verlet_t2 np2/gear_t2 np2/verlet_t2
for case in $MPI_CASES; do
    N=${case%%:*}
    W=${case##*:}
    STEPS=$((PSTEPS_MPI / N))
    lammps_data
    L2=""; G1=""; G2=""; V1=""; V2=""
    r=0
    while [ "$r" -lt "$ROUNDS" ]; do
        L2="$L2 $(lammps_ns 20 NULL 2)" || exit 1
        for integ in gear verlet; do
            out=$("$MD" bench --n "$N" --width "$W" --integrator "$integ" --repeats "$REPEATS" \
                --particle-steps "$PSTEPS_MPI" --relax-steps "$RELAX" --threads 1,2)
            t1=$(echo "$out" | grep ' threads=1 ' | sed 's/.*ns_per_particle_step=//')
            t2=$(echo "$out" | grep ' threads=2 ' | sed 's/.*ns_per_particle_step=//')
            if [ "$integ" = gear ]; then G1="$G1 $t1"; G2="$G2 $t2"; else V1="$V1 $t1"; V2="$V2 $t2"; fi
        done
        r=$((r + 1))
    done
    L1=$(lammps_ns 20 NULL) || exit 1
    LN2=$(median $L2)
    GT2=$(median $G2)
    VT2=$(median $V2)
    printf "%7s %5s %10s %10s %10s %10s %10s %10s %12.2f %12.2f\n" "$N" "$W" "$L1" "$LN2" \
        "$(median $G1)" "$GT2" "$(median $V1)" "$VT2" \
        "$(awk -v a="$LN2" -v b="$GT2" 'BEGIN { print a / b }')" \
        "$(awk -v a="$LN2" -v b="$VT2" 'BEGIN { print a / b }')"
done
