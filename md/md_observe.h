/* md_observe.h: what a run measures (md_observe.c) and its results (md_protocol.c): the cells of the two
 * frames, the observer, a run's and a point's results. */
#ifndef MD_OBSERVE_H
#define MD_OBSERVE_H

#include <stddef.h>

#include "gv_util.h"
#include "md_system.h"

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

#endif
