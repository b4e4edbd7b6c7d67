/* md_system.h: the particle system (md_system.c): state in structure-of-arrays form, Gear's history,
 * the cell and neighbour lists (md_neighbor.c) and the threads of the per-particle loops
 * (md_threads.c). */
#ifndef MD_SYSTEM_H
#define MD_SYSTEM_H

#include <stddef.h>
#include <stdint.h>

#include "gv_util.h"
#include "md_params.h"

/* Hot loops are compiled for AVX2 and AVX-512 as well as the portable baseline and chosen at
 * run time (GCC function multiversioning, x86-64 only): a portable binary runs at the
 * speed of a native build. The arithmetic is the same in every version (ISO C mode: no FMA
 * contraction), so results are bit-identical across them. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(MD_NO_CLONES)
#define MD_HOT __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define MD_HOT
#endif
/* Inlined into each clone of its MD_HOT caller (a function merely marked inline may be
 * compiled once, for the baseline). */
#if defined(__GNUC__)
#define MD_INLINE static inline __attribute__((always_inline))
#else
#define MD_INLINE static inline
#endif

/* ---- the particle system ---- */

/* Gear's history (md_integrator.c): the scaled derivatives dt^k/k! d^k q/dt^k, k = 2..5, held
 * in their predicted values for the next step between steps, and the predicted position and
 * velocity for the next step (arrays of n; NULL with Verlet). */
typedef struct {
    double *gx[4], *gy[4];
    double *px, *py, *pvx, *pvy;
} md_gear;

/* List entries found by one thread of a threaded rebuild (md_neighbor.c), before they are
 * copied into the list. */
typedef struct {
    uint32_t *i, *j;
    double *rs2;
    size_t cap;
} md_entry_buf;

/* The cell and neighbour lists (md_neighbor.c) with the shear history of the listed pairs. */
typedef struct {
    double cut;      /* list cut-off: 2 r_max + skin */
    double *x0, *y0; /* positions at the last rebuild */
    size_t *start;   /* n+1 offsets into j / ds */
    uint32_t *j;
    double *ds;      /* shear history per list entry */
    uint32_t *i;     /* i of each entry (the force loop runs over entries, not particles) */
    double *rs2;     /* (r_i + r_j)^2 of each entry: contact if |R_i - R_j|^2 < this */
    uint32_t *hit;   /* scratch of the force loop: entries in contact */
    uint32_t *live;  /* ascending entries whose ds may be nonzero (the contacts of the last
                        force evaluation, or the carried history after a rebuild) */
    size_t n_live;
    size_t hit_cap;  /* capacity of hit and live (swapped by the force loop) */
    size_t cap;      /* capacity of j and ds (swapped with old_j, old_ds at a rebuild) */
    size_t i_cap;    /* capacity of i and rs2 (not swapped) */
    size_t *old_start; /* previous list, for moving the shear history on a rebuild */
    uint32_t *old_j;
    double *old_ds;
    size_t old_cap;
    uint32_t *cell_of, *cell_start, *cell_list;
    uint32_t *newpos; /* scratch of a rebuild: new index of an old index */
    double *scratch;  /* scratch of a rebuild: one array of n doubles */
    size_t cell_cap;
    uint32_t *bot, *top; /* particles that can touch the bottom / top plate */
    size_t n_bot, n_top;
    long rebuilds;
    long candidates; /* pairs examined by the rebuilds so far (md bench's roofline; not state) */
    int moved_pending; /* the displacement test already done by the integrator's last pass
                          over the positions: 0 not done, 1 no particle moved skin/2, 2 some
                          did (read and cleared by md_neighbor_update, cleared by a rebuild) */
    md_entry_buf *tbuf; /* threaded rebuild: the entries of threads 1 .. MD_THREADS_MAX - 1 */
} md_nlist;

/* Phase timers (md bench's roofline; NULL in runs): wall seconds and calls per phase of the
 * step, accumulated by md_prof_start/stop around each phase (md_integrator.c, md_neighbor.c). */
enum {
    MD_PH_FORCE,     /* the force loop (pairs and plates) */
    MD_PH_INTEGRATE, /* Gear corrector-predictor, or Verlet's kicks and drift */
    MD_PH_MOVED,     /* the displacement test when it runs on its own (the integrator's last
                        pass over the positions does it otherwise, timed with that pass) */
    MD_PH_BIN,       /* rebuild: wrap, cells, renumbering (permutation of every array) */
    MD_PH_LIST,      /* rebuild: the pair search */
    MD_PH_CARRY,     /* rebuild: shear history carried over, plate lists */
    MD_PH_N
};
typedef struct {
    double sec[MD_PH_N];
    long calls[MD_PH_N];
} md_prof;
/* The adaptive split of a threaded per-particle loop (md_split_parts, md_split_learn in
 * md_threads.c): each part's share of the particles, learnt from the parts' measured times
 * (not state: a split changes which thread does the work, never the results). */
#define MD_THREADS_MAX 64
typedef struct {
    int nt;                       /* the thread count the shares are for; 0: not yet learnt */
    double share[MD_THREADS_MAX]; /* fractions of the particles, summing to 1 */
} md_split;
/* The loops that learn their split. */
enum { MD_SPLIT_FORCE, MD_SPLIT_GEAR, MD_SPLIT_DRIFT, MD_SPLIT_KICK, MD_SPLIT_LIST, MD_SPLITS };

struct md_system {
    md_params p;
    const md_contact_law *law;
    size_t n;
    /* state, structure of arrays (length n) */
    double *x, *y, *vx, *vy, *fx, *fy, *r, *m, *inv_m;
    md_gear gear;
    double *ds_bot, *ds_top;     /* shear history of wall contacts */
    double *fb_x, *fb_y; /* per bottom-list entry a: the bottom plate's force on particle
                            nl.bot[a] at the last force evaluation (dyn; 0 out of contact);
                            written by the force loop, read by md_plate_power */
    /* time and walls */
    double t;      /* time (s) */
    long steps;    /* steps taken */
    int vibrating; /* 0: plates fixed at y = 0 and top_gap; 1: y_b = A sin(2 pi f (t - t0)) */
    double t_vib0; /* time the vibration started */
    double wall_y, wall_v; /* bottom plate position and velocity used by the current force */
    md_nlist nl;
    uint32_t *id;     /* id[i]: insertion index of the particle now stored at i (a rebuild
                         reorders the particles by cell) */
    /* diagnostics of the last force evaluation */
    long contacts;      /* particle pairs in contact */
    double max_overlap; /* largest overlap (cm) */
    /* threads of the per-particle loops (1: serial; used only when n >= MD_THREAD_MIN_N) */
    int threads;
    struct md_pool *pool; /* their workers, started on first use (md_threads.c) */
    md_prof *prof;        /* phase timers, NULL unless md bench profiles (not state) */
    md_split split[MD_SPLITS]; /* the learnt splits of the threaded updates (not state) */
};

/* Phase timing (sys->prof set): the time now, then its phase's share from t0 on. */
static inline double md_prof_start(const md_system *sys)
{
    return sys->prof ? gv_now() : 0;
}
static inline void md_prof_stop(md_system *sys, int phase, double t0)
{
    if (!sys->prof) return;
    sys->prof->sec[phase] += gv_now() - t0;
    sys->prof->calls[phase]++;
}

/* Allocate a system of p->n particles with zero state (radii and masses unset). NULL on
 * allocation failure (GV_ENOMEM recorded). The caller owns it; free with md_system_free. */
md_system *md_system_alloc(const md_params *p);
void md_system_free(md_system *sys);
/* Index at which the particle inserted as number `id` is stored now (rebuilds reorder). */
size_t md_system_find(const md_system *sys, uint32_t id);
/* Set radius and mass of particle i. */
void md_system_set_particle(md_system *sys, size_t i, double r);
/* Draw radii (truncated Gaussian) and insert the particles at random overlap-free positions
 * above the bottom plate, at rest, then order them spatially. Uses the GSL MT19937 generator
 * seeded with `seed`. GV_OK, GV_ENOMEM, or GV_EINVAL if the particles cannot be placed. */
int md_system_insert(md_system *sys, uint64_t seed);
/* Position and velocity of the bottom plate at time t (cm, cm/s). */
void md_wall_state(const md_system *sys, double t, double *y, double *v);
/* Start the vibration at the current time. */
void md_system_start_vibration(md_system *sys);
/* Kinetic + gravitational + elastic energy (erg), for conservation tests. */
double md_system_energy(const md_system *sys);
/* The power the bottom plate's contacts give the particles (erg/s): the sum over them of
 * F . v_i, F the force of the last evaluation (fb_x, fb_y), v_i the particle's velocity now
 * (after a step: the full-step velocity of either integrator), summed in list order (the
 * same sum with any number of threads). */
double md_plate_power(const md_system *sys);

/* Build or rebuild the cell and neighbour lists (keeps the shear history of surviving pairs).
 * GV_OK, GV_ENOMEM, or GV_EUNSTABLE if a position is not finite. */
int md_neighbor_rebuild(md_system *sys);
/* Rebuild if some particle moved more than skin/2 since the last rebuild. */
int md_neighbor_update(md_system *sys);

/* ---- threads (md_threads.c) ----
 * With sys->threads = T > 1 and n >= MD_THREAD_MIN_N the force loop (pairs and plates), the
 * integrators' per-particle updates (with the displacement test) and the list rebuild run in
 * T parts on a pool of T - 1 workers plus the caller, with results bitwise identical to the
 * serial code (md_force.c and md_neighbor.c explain why). Below MD_THREAD_MIN_N the serial
 * code always runs: a step costs less than the hand-offs would save. What stays serial: the
 * rebuild's counting sort and shear-history carry, the plate state, the splits and the
 * reductions of the parts' results. */
#define MD_THREAD_MIN_N 10000
/* First index a of the ascending v[0 .. nv) with v[a] >= key (bisection). */
static inline size_t md_lower_bound_u32(const uint32_t *v, size_t nv, size_t key)
{
    size_t a = 0, b = nv;
    while (a < b) {
        const size_t c = a + (b - a) / 2;
        if (v[c] < key)
            a = c + 1;
        else
            b = c;
    }
    return a;
}

/* 1 if sys runs its per-particle loops on threads. */
static inline int md_threaded(const md_system *sys)
{
    return sys->threads > 1 && sys->n >= MD_THREAD_MIN_N;
}
/* A task: part t of nt. */
typedef void (*md_task_fn)(void *ctx, int t, int nt);
/* Run fn(ctx, t, nt) for t = 0 .. nt - 1 (nt = sys->threads; part 0 on the calling thread) and
 * return when all parts are done. Starts the pool on first use (and again when sys->threads
 * changed). Returns 0, or -1 if the pool cannot be started (nothing ran; sys->threads is then
 * set to 1 so the serial code runs from now on). */
int md_threads_run(md_system *sys, md_task_fn fn, void *ctx);
/* Inside a task: wait until every part has reached this call (all nt parts must make it). */
void md_threads_barrier(md_system *sys);
/* Scratch memory of the pool, at least `bytes` (kept between calls; the pool is started if
 * needed). NULL on failure. Call outside tasks only. */
void *md_threads_scratch(md_system *sys, size_t bytes);
/* The share of the work that a split gives the parts before part t (t / nt until the split
 * has learnt the threads' speeds for nt threads). */
double md_split_before(const md_split *sp, int nt, int t);
/* The parts lo[0] = 0 <= lo[1] <= ... <= lo[nt] = n of n particles by the split's shares
 * (every inner bound a multiple of 8, so that two parts never write one cache line of an
 * array of doubles). */
void md_split_parts(const md_split *sp, size_t n, int nt, size_t lo[]);
/* Learn from one run of nt parts that did amount[t] work (particles, or a modelled cost) in
 * sec[t] seconds each: the shares move a fifth of the way towards the ones that would have
 * made the parts take equal times, each by at most a fifth of itself (one preempted part
 * shifts little). */
void md_split_learn(md_split *sp, int nt, const double amount[], const double sec[]);
/* Stop and join the workers (md_system_free calls it; the next threaded call restarts them). */
void md_threads_free(md_system *sys);
/* The cores this process may run on (sched_getaffinity where available, else the online
 * processors; at least 1). */
int md_cores(void);
/* How `md run` spreads `runs` runs of n particles over `avail` cores: *jobs runs at a time,
 * each on *threads threads (jobs * threads <= avail), the layout with the shortest estimated
 * time ceil(runs / jobs) / speedup(threads), fewer threads on a tie. The speedup of T > 1
 * threads is taken as T MD_THREAD_SPEEDUP2 / 2 (two threads: 1.4, between the 1.52 of Gear
 * and the 1.22 of Verlet measured at N = 1e5, md/README) from n >= MD_RUN_THREAD_MIN_N on, 1
 * below (the threaded step does not pay there). */
#define MD_RUN_THREAD_MIN_N MD_THREAD_MIN_N
#define MD_THREAD_SPEEDUP2 1.4
void md_run_layout(long n, long runs, int avail, int *jobs, int *threads);

#endif
