/* md.h: two-dimensional soft-disk molecular dynamics of a vibrated granular bed.
 *
 * Model (J. Lee, "Scaling behavior of granular particles in a vibrating box", Sec. 2):
 * disks of radius a_i and mass m_i, no rotation, periodic in x with width W, gravity -g in y,
 * a bottom plate at y_b(t) = A sin(2 pi f t) and a top plate at y_b(t) + top_gap.
 * Contact force on i from j, with r = R_i - R_j, n = r/|r|, s = n rotated clockwise by pi/2,
 * v = dr/dt and m_e = m_i m_j/(m_i + m_j) (walls: a_j = infinity, m_e = m_i, v includes the
 * wall velocity):
 *     F_n = k_n (a_i + a_j - |r|) - gamma_n m_e (v.n)                          paper Eq. (fn)
 *     F_s = -gamma_s m_e (v.s) - sign(ds) min(k_s |ds|, mu |F_n|)             paper Eq. (fs)
 * ds is the total tangential displacement accumulated while the contact lasts.
 *
 * Layout: md_params (validated parameters, md_params.c), md_system (particle state in
 * structure-of-arrays form, md_system.c), neighbour lists (md_neighbor.c), contact laws
 * (md_force.c), integrators (md_integrator.c), observers (md_observe.c), the paper's protocol
 * (md_protocol.c) and output (md_output.c). Units: CGS throughout.
 */
#ifndef MD_H
#define MD_H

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

#include <stddef.h>
#include <stdint.h>

#include <stdio.h>

#include "gv_output.h"
#include "gv_scene.h"
#include "gv_util.h"

typedef struct md_system md_system;

/* A contact law: the whole force evaluation (pairs + walls + gravity), like a LAMMPS pair
 * style's compute(), plus `single` that evaluates one contact in isolation for tests. */
typedef struct {
    const char *name;
    /* Compute fx, fy of every particle from the current x, y, vx, vy and the wall state;
     * updates the shear history. Returns GV_OK or GV_EUNSTABLE (NaN or overlap blow-up). */
    int (*compute)(md_system *sys);
} md_contact_law;

/* The laws: frictionless (no shear history, only the gamma_s damping), the paper's total
 * shear displacement, and the LAMMPS-style rule that rescales ds to the Coulomb cap. */
extern const md_contact_law md_contact_frictionless;
extern const md_contact_law md_contact_total;
extern const md_contact_law md_contact_rescale;

/* An integrator: `init` makes the auxiliary state consistent with the current positions and
 * velocities (computes the force); `step` advances by dt. Both return GV_OK or GV_EUNSTABLE. */
typedef struct {
    const char *name;
    int (*init)(md_system *sys);
    int (*step)(md_system *sys);
    /* Stability limits checked by md_params_validate (measured and derived in
     * tests/md/test_md_collision.c, see md/README.md):
     * min_contact_steps: least t_c/dt for the smallest pair (radius_mean - 2 radius_sd); with
     * fewer steps its head-on contacts gain energy when averaged over the phase at which they
     * start within a step (mean e > 1 below 4.03 steps with Gear, 2.89 with Verlet): Gear 4.1,
     * Verlet 3 (the paper's settings give 4.23);
     * max_damping_dt: largest gamma dt (gamma_n and gamma_s) for which the explicit damping
     * of a relative velocity decays by a factor in (0, 1) per step (Verlet: 1 - gamma dt,
     * so 1; Gear: the corrector's amplification matrix has its dominant root in (0, 1) up to
     * gamma dt = 0.1265, a negative parasitic root above, |root| > 1 from 0.1633: 0.12). */
    double min_contact_steps;
    double max_damping_dt;
} md_integrator_type;

extern const md_integrator_type md_integrator_gear;   /* 5th-order Gear predictor-corrector */
extern const md_integrator_type md_integrator_verlet; /* velocity Verlet, half-step v in F */

typedef enum { MD_MASS_SPHERE = 0, MD_MASS_DISK = 1 } md_mass_kind;
typedef enum { MD_SHEAR_TOTAL = 0, MD_SHEAR_RESCALE = 1 } md_shear_rule;

/* Most runs of one scene (the `runs` key's range; the statistics over runs use arrays of it). */
#define MD_RUNS_MAX 1000

/* All parameters of a run (CGS). Filled from a scene by md_params_from_scene(), which also
 * validates them; tests may fill one by hand starting from md_params_default(). */
typedef struct {
    long n;                  /* number of particles */
    double width;            /* W, periodic box width (cm) */
    double amp, freq;        /* plate amplitude A (cm) and frequency f (Hz) */
    uint64_t seed;           /* scene seed; run k uses md_run_seed(seed, k) */
    long runs;               /* independent runs */
    double kn, ks;           /* normal and tangential spring constants (dyn/cm) */
    double gamma_n, gamma_s; /* damping rates (1/s), multiplied by m_e */
    double mu;               /* Coulomb friction coefficient */
    md_shear_rule shear_rule;
    double dt;                     /* time step (s) */
    double gravity;                /* g (cm/s^2) */
    double radius_mean, radius_sd; /* Gaussian radii, redrawn outside mean +- 2 sd (cm) */
    double density;                /* particle material density (g/cm^3, or g/cm^2 for disk mass) */
    md_mass_kind mass;             /* sphere: m = density 4/3 pi r^3; disk: m = density pi r^2 */
    const md_integrator_type *integrator;
    long relax_steps;                        /* steps with fixed plates after insertion */
    double relax_tol;     /* then relax on until y_cm moves less than this over each of two
                             consecutive chunks of max(relax_steps/10, 1000) steps (cm); 0: off */
    long relax_max_steps; /* cap on the whole relaxation (steps) */
    double transient_cycles, measure_cycles; /* vibration cycles, unmeasured and measured */
    long sample_interval;                    /* steps between samples during the measurement */
    double cell_h;                           /* height of the observation cells (cm) */
    long phase_bins;      /* phase bins of the cycle for the internal temperature */
    double profile_top;   /* observation cells cover [floor(-A/h) h, profile_top) (cm) */
    double top_gap;       /* distance of the top plate above the bottom plate (cm) */
    double skin;          /* Verlet-list skin (cm) */
    double fill_fraction; /* area fraction of the random insertion region */
    double checkpoint_seconds; /* wall-clock seconds between checkpoints of a run (0: none
                                  except when stopped by a signal); does not change results */
} md_params;

/* Paper defaults (kn 5e6, ks 1e4, gamma_n 1e3, gamma_s 0, mu 0.2, dt 5e-6, radii
 * Gaussian(0.1, 0.02), density 0.5) with N = 50, W = 1, A = 0.05, f = 50. */
md_params md_params_default(void);

/* The scene schema (keys with defaults, ranges and help) and the embedded default scene. */
const gv_key *md_scene_keys(size_t *nkeys);
extern const char md_default_scene[];

/* Fill *p from a loaded scene and validate the combination of values (dt against the contact
 * time, radii truncation, plate gap ...). GV_OK or GV_EINVAL with a message naming the key. */
int md_params_from_scene(const gv_scene *sc, md_params *p);
/* Validate a parameter set (also used by md_params_from_scene). */
int md_params_validate(const md_params *p);

/* Contact time t_c = pi / sqrt(k_n/m_e - gamma_n^2/4) (s) and restitution
 * e = exp(-gamma_n t_c / 2) of the linear spring-dashpot for effective mass m_e (g). NaN when
 * the contact is overdamped. Derivation: the overlap obeys m_e x'' + gamma_n m_e x' + k_n x = 0,
 * a damped oscillator whose half period is t_c; the velocity ratio over it is exp(-gamma_n t_c/2).
 */
double md_contact_time(double kn, double gamma_n, double m_eff);
double md_restitution(double kn, double gamma_n, double m_eff);
/* Mass of a particle of radius r (g). */
double md_particle_mass(const md_params *p, double r);
/* Largest radius the truncated Gaussian can give: radius_mean + 2 radius_sd. */
double md_radius_max(const md_params *p);
/* Seed of run k, derived deterministically (splitmix64) from the scene seed. */
uint64_t md_run_seed(uint64_t seed, long k);
/* Scene seed of point i of a sweep, derived from the sweep's seed (a splitmix64 stream
 * distinct from md_run_seed's, so no point repeats another point's runs). */
uint64_t md_point_seed(uint64_t seed, long i);
/* Steps in `cycles` vibration periods, rounded to the nearest step (the protocol's transient
 * and measurement windows). */
long md_cycle_steps(const md_params *p, double cycles);
/* Steps of one settling chunk of the relaxation: max(relax_steps/10, 1000). */
long md_relax_chunk(const md_params *p);

/* ---- the particle system ---- */

/* Gear's history (md_integrator.c): the scaled derivatives dt^k/k! d^k q/dt^k, k = 2..5, held
 * in their predicted values for the next step between steps, and the predicted position and
 * velocity for the next step (arrays of n; NULL with Verlet). */
typedef struct {
    double *gx[4], *gy[4];
    double *px, *py, *pvx, *pvy;
} md_gear;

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
} md_nlist;

struct md_system {
    md_params p;
    const md_contact_law *law;
    size_t n;
    /* state, structure of arrays (length n) */
    double *x, *y, *vx, *vy, *fx, *fy, *r, *m, *inv_m;
    md_gear gear;
    double *ds_bot, *ds_top;     /* shear history of wall contacts */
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
};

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

/* Build or rebuild the cell and neighbour lists (keeps the shear history of surviving pairs).
 * GV_OK, GV_ENOMEM, or GV_EUNSTABLE if a position is not finite. */
int md_neighbor_rebuild(md_system *sys);
/* Rebuild if some particle moved more than skin/2 since the last rebuild. */
int md_neighbor_update(md_system *sys);

/* ---- threads (md_threads.c) ----
 * With sys->threads = T > 1 and n >= MD_THREAD_MIN_N the force loop, the integrators'
 * per-particle updates and the list's displacement test run in T parts on a pool of T - 1
 * workers plus the caller, with results bitwise identical to the serial code (md_force.c
 * explains why). Below MD_THREAD_MIN_N the serial code always runs: a step costs less than the
 * hand-offs would save. The list rebuild and the plate forces stay serial. */
#define MD_THREAD_MIN_N 10000
#define MD_THREADS_MAX 64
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
/* Stop and join the workers (md_system_free calls it; the next threaded call restarts them). */
void md_threads_free(md_system *sys);

/* One contact in isolation (like LAMMPS Pair::single): given the overlap (cm), the normal and
 * tangential relative velocities (cm/s), m_e (g), and the shear displacement *ds (updated by
 * vs dt, and rescaled under MD_SHEAR_RESCALE), returns F_n and F_s (dyn) of Eqs. (fn), (fs). */
void md_contact_single(const md_params *p, double overlap, double vn, double vs, double m_eff,
                       double *ds, double *fn, double *fs);

/* ---- observation and protocol ---- */

/* The sums of one frame's cells (md_observe.c): the lab frame (y from the plate's mean
 * position, lab velocities) or the plate frame (y from the plate's position at the sample,
 * velocities relative to the plate's). */
typedef struct {
    /* pooled sums over all samples */
    double *sm, *smvx, *smvy, *smvx2, *smvy2, *sarea;
    /* per-snapshot temperature: sum over samples of T_snapshot, number of occupied samples */
    double *tsnap_sum;
    long *tsnap_n;
    /* per cell and phase bin of the cycle (index c * nphase + b): sums of m, m vx, m vy */
    double *pm, *pmvx, *pmvy;
    long outside; /* particle samples outside the cell range */
} md_cells;

/* Accumulators of one run's measurement window (md_observe.c). */
typedef struct {
    double h; /* cell height (cm) */
    size_t ncell;
    long k_first; /* integer k of array cell 0: cell covers [k h, (k+1) h) */
    int nphase;   /* phase bins of the cycle for the internal temperature */
    double freq;  /* plate frequency (Hz), for the phase */
    md_cells lab, plate;
    /* scratch for one snapshot */
    double *cm, *cmvx, *cmvy, *cmvx2, *cmvy2;
    uint32_t *touched;
    size_t ntouched;
    double *yscratch;
    long samples;
    double sum_ycm, sum_ycenter, sum_contacts;
} md_observer;

typedef enum { MD_FRAME_LAB = 0, MD_FRAME_PLATE = 1 } md_frame;

int md_observer_init(md_observer *ob, const md_params *p);
void md_observer_free(md_observer *ob);
/* The fields of the window so far in one frame (arrays of ob->ncell): rho = area fraction
 * averaged over samples; vx, vy = pooled mass-weighted velocity; T = pooled temperature;
 * T_snap = mean over occupied samples of the per-sample Eq. (defgrt); T_int = the internal
 * temperature, the mean velocity of the cell removed per phase bin of the cycle. NaN (except
 * rho = 0) in cells that never held a particle. Needs ob->samples >= 1. */
void md_observer_fields(const md_observer *ob, const md_params *p, md_frame frame, double *rho,
                        double *vx, double *vy, double *T, double *T_snap, double *T_int);
/* Add one snapshot of sys. */
void md_observer_sample(md_observer *ob, const md_system *sys);
/* Mass-weighted y_cm and the height of the (N/2)-th lowest particle (1-based) (cm).
 * `scratch` has room for n doubles. */
double md_ycm(const md_system *sys);
double md_ycenter(const md_system *sys, double *scratch);

/* Results of one run. Profiles have ncell entries; NaN where a cell never held mass. */
typedef struct {
    double y_cm_rest, y_cm_vib, y_center_rest, y_center_vib, np_over_n;
    double v_rms_rest; /* rms particle speed at the end of the relaxation (cm/s) */
    long relax_steps;  /* relaxation steps taken (relax_steps, or more until settled) */
    int relax_settled; /* 1: settled (or relax_tol = 0); 0: stopped at relax_max_steps */
    double *rho, *vx, *vy, *T, *T_snap, *T_int;             /* lab frame */
    double *rho_p, *vx_p, *vy_p, *T_p, *T_snap_p, *T_int_p; /* plate frame */
    long steps;
    double wall_seconds;
    long rebuilds;
    double outside_fraction;
} md_run_result;

/* The result of all runs: per-run values plus mean and standard error over runs. */
typedef struct {
    md_params p;
    long runs;
    size_t ncell;
    long k_first;
    md_run_result *run;  /* runs entries */
    long steps;          /* total over runs */
    double wall_seconds; /* total over runs */
} md_result;

/* Run the paper's protocol `p->runs` times (insertion, relaxation, transient, measurement).
 * `progress` may be NULL. On success *res is filled (free with md_result_free). GV_OK,
 * GV_ENOMEM, GV_EINVAL (insertion impossible) or GV_EUNSTABLE. */
int md_protocol_run(const md_params *p, md_result *res, gv_progress *progress);
void md_result_free(md_result *res);
/* One run with seed `seed`; fills *out (arrays allocated here, ncell long; free with
 * md_run_result_free). */
int md_protocol_single(const md_params *p, uint64_t seed, md_run_result *out, size_t ncell);
void md_run_result_free(md_run_result *r);
/* The profiles of r in a fixed order (lab rho, vx, vy, T, T_snap, T_int, then the same in the
 * plate frame), for code that treats them alike (allocation, checkpoints). */
#define MD_RUN_NFIELD 12
void md_run_result_profiles(md_run_result *r, double **out[MD_RUN_NFIELD]);
/* res->p = *p, res->ncell and k_first set, p->runs zeroed run slots allocated. */
int md_result_alloc(md_result *res, const md_params *p);
/* After every slot is filled: res->runs = p.runs, total steps and seconds. */
void md_result_tally(md_result *res);
/* Number of observation cells for p and the integer index k of the first. */
size_t md_observer_ncell(const md_params *p, long *k_first);

/* Number of runs whose relaxation stopped at relax_max_steps before settling. */
long md_result_unsettled(const md_result *res);

/* Mean and standard error over runs of per-run scalar values, skipping NaN. */
void md_mean_sem_finite(const double *v, size_t n, double *mean, double *sem);

/* ---- output (md_output.c) ---- */

/* The summary object (scalars as {mean, sem} over runs, the bottom cell, the profile, timing,
 * derived contact quantities and the provenance). NULL on allocation failure (GV_ENOMEM).
 * The caller owns it (cJSON_Delete). */
struct cJSON;
struct cJSON *md_summary_json(const md_result *res, const gv_provenance *pv);
/* The output set of a point, in directory `dir` (which exists): fields.csv (the profile
 * table, lab frame), fields_plate.csv (plate frame), summary.csv (one row of the scalars and
 * the bottom cell, for collecting scans; its last column, timing, is not reproducible) and
 * summary.json, committed as one set (gv_afile_commit_set: the previous set or the new one,
 * never a mix). Every file carries the run identity (md_run_identity); summary.json, the
 * manifest, also the FNV-1a digest of each of the other three files' bytes, which the
 * readers check (gv_mdrun.h), so a file of another run or a set half renamed is refused.
 * *json (may be NULL) receives summary.json's text (malloc'd). GV_OK, GV_ENOMEM or GV_EIO. */
int md_write_outputs(const md_result *res, const gv_provenance *pv, const char *dir, char **json);
/* The two tables printed to a stream, each with its provenance and identity line. */
void md_print_fields(FILE *f, const md_result *res, const gv_provenance *pv, md_frame frame);
void md_print_summary_csv(FILE *f, const md_result *res, const gv_provenance *pv);
/* Human-readable summary. */
void md_print_summary(FILE *out, const md_result *res);

/* ---- runs that survive being killed (md_protocol.c, md_checkpoint.c) ---- */

/* The phases of one run of the protocol, in order. */
typedef enum {
    MD_PHASE_RELAX = 0,     /* relax_steps with fixed plates */
    MD_PHASE_SETTLE = 1,    /* chunks until y_cm is quiet (relax_tol > 0) */
    MD_PHASE_TRANSIENT = 2, /* vibrated, not measured */
    MD_PHASE_MEASURE = 3,   /* vibrated, sampled */
    MD_PHASE_DONE = 4
} md_phase;

/* Where a run stands: together with the particle system and the observer's sums this is all
 * a run needs to continue exactly as if it had never stopped. */
typedef struct {
    int phase;         /* md_phase */
    long phase_step;   /* steps taken in the phase (SETTLE: in the current chunk) */
    long relax_steps;  /* relaxation steps of the finished RELAX phase and chunks */
    int quiet;         /* consecutive quiet chunks so far */
    int relax_settled; /* as in md_run_result */
    double y_before;   /* y_cm at the start of the current chunk */
    double y_cm_rest, y_center_rest, v_rms_rest; /* at the end of the relaxation */
} md_run_state;

/* How a run is driven from outside. Zeroed: no checkpoints, never stopped. */
typedef struct {
    const char *ckpt_path; /* checkpoint file of this run; NULL: none is written */
    double interval;       /* seconds between checkpoints (0: only when stopping) */
    int resume;            /* 1: continue from ckpt_path if that file exists */
    int threads;           /* threads of the run's per-particle loops (sys->threads; <= 1:
                              serial; they run only for n >= MD_THREAD_MIN_N) */
    /* called before each checkpoint is written (creates its directory); may be NULL */
    int (*prepare)(void *arg);
    void *prepare_arg;
    volatile int *cancel;  /* nonzero: stop at once without a checkpoint (a sibling failed) */
    /* progress: steps done are added here (may be NULL); written by one thread per run */
    volatile long *steps_done;
    /* test hook: when the run is in phase kill_phase with at least kill_step steps done in
     * it, write the checkpoint and kill the process with SIGKILL (kill_phase < 0: off);
     * set from the environment variable GV_MD_KILL_AT (md_run_control_env) */
    int kill_phase;
    long kill_step;
    long kill_run; /* only the run with this index (-1: any) */
    long run_index;
} md_run_control;

/* Set by SIGINT/SIGTERM while runs are in flight (md_stop_install): the signal number. Every
 * run checks it between steps, writes its checkpoint and returns GV_ESTOPPED. */
int md_stop_signal(void);
void md_stop_request(int sig);
/* Route SIGINT and SIGTERM to md_stop_request (install = 1), or back to gv_init's handlers
 * that remove temporary files and end the process (install = 0). */
void md_stop_install(int install);

/* Parse GV_MD_KILL_AT = "PHASE:STEP[:RUN]" (PHASE relax|settle|transient|measure) into ctl
 * (kill_phase = -1 when unset). GV_EINVAL for a malformed value. */
int md_run_control_env(md_run_control *ctl);

/* One run as md_protocol_single, under ctl (NULL: plain). GV_ESTOPPED after a stop request
 * (checkpoint written when ctl->ckpt_path is set). */
int md_protocol_exec(const md_params *p, uint64_t seed, md_run_result *out, size_t ncell,
                     const md_run_control *ctl);

/* Checkpoint files (binary, this machine's byte order; a header names the format version,
 * the build and a hash of the parameters and seed; a trailing FNV-1a checksum covers the
 * rest). Save: atomically (temporary file, fsync, rename). Load: GV_EINVAL naming the file
 * for a file that is truncated, corrupted, of another format or of other parameters. */
int md_checkpoint_save(const char *path, const md_params *p, uint64_t seed,
                       const md_system *sys, const md_run_state *st, const md_observer *ob);
/* *sys is allocated here; ob must be initialised (md_observer_init) for p. */
int md_checkpoint_load(const char *path, const md_params *p, uint64_t seed, md_system **sys,
                       md_run_state *st, md_observer *ob);
/* The result of a finished run (its profiles allocated on load). */
int md_run_result_save(const char *path, const md_params *p, uint64_t seed,
                       const md_run_result *r, size_t ncell);
int md_run_result_load(const char *path, const md_params *p, uint64_t seed, md_run_result *r,
                       size_t ncell);
/* Hash of every parameter that changes a run's trajectory (not runs, checkpoint_seconds). */
uint64_t md_params_hash(const md_params *p);
/* The identity of an output set: md_params_hash and the number of runs, that is every
 * parameter as run (after x -> A and every derivation) that changes the outputs' numbers.
 * Written as "fnv1a64:" and 16 hex digits in every output file (md_output.c). */
uint64_t md_run_identity(const md_params *p);

#endif
