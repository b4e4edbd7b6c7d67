/* md_observe.h: what a run measures (md_observe.c) and its results (md_protocol.c): the cells of the two
 * frames, the observer, a run's and a point's results. */
#ifndef MD_OBSERVE_H
#define MD_OBSERVE_H

#include <stddef.h>

#include "gv_util.h"
#include "md_dump.h"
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
    /* per cell and phase bin of the cycle (index c * nphase + b): sums of m, m vx, m vy (the
     * internal temperature), m |v|^2, the disks' area pi r^2 and the particle count */
    double *pm, *pmvx, *pmvy, *pmv2, *parea, *pn;
    /* per species class, cell and phase bin (index (s * ncell + c) * nphase + b), only with
     * nspecies > 1: sums of m, m vx, m vy, m |v|^2 and area */
    double *sm_s, *smvx_s, *smvy_s, *smv2_s, *sarea_s;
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
    /* per phase bin: samples, sums of the plate's position and velocity and of the bed's
     * mass- and area-weighted y_cm at those samples */
    long *bin_n;
    double *bin_yb, *bin_vb, *bin_ycm, *bin_ycma;
    double sum_ycma; /* sum over samples of the area-weighted y_cm */
    double sum_power; /* sum over every step of the measurement of the bottom plate's power
                         (md_plate_power, erg/s; every step: its contacts last ~9 steps) */
    long power_steps; /* the steps summed */
    /* species classes (md_observer_classes): nspecies > 1 only; cls[id] = class of the
     * particle with insertion id `id`; per class its size and radius range */
    size_t nspecies;
    unsigned char *cls;
    long *cls_count;
    double *cls_rmin, *cls_rmax;
    /* scratch for one snapshot */
    double *cm, *cmvx, *cmvy, *cmvx2, *cmvy2;
    uint32_t *touched;
    size_t ntouched;
    double *yscratch;
    long samples;
    double sum_ycm, sum_ycenter, sum_contacts;
    md_dump *dump; /* the particle frames of this run (run 0 with dump_every > 0), else NULL;
                      owned (md_observer_free frees it) */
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
/* Assign the species classes of sys's particles (nspecies > 1): rank the radii (ties by
 * insertion id), class s = floor(rank K / N). Depends only on the radii and ids, which never
 * change, so a resumed run recomputes the same classes. */
int md_observer_classes(md_observer *ob, const md_system *sys); /* GV_OK or GV_ENOMEM */
/* Mass-weighted y_cm, area-weighted y_cm (each disk weighted by pi r^2) and the height of
 * the (N/2)-th lowest particle (1-based) (cm). `scratch` has room for n doubles. */
double md_ycm(const md_system *sys);
double md_ycm_area(const md_system *sys);
double md_ycenter(const md_system *sys, double *scratch);

/* The shape of a run's phase-resolved and per-species values: cells, phase bins, species
 * classes (0 when species_classes = 1: none kept). */
typedef struct {
    size_t nc, nb, ns;
} md_obs_dims;

/* Per cell and phase bin quantities of one frame (md_obs_cb, index c * nb + b): area
 * fraction, mean velocity, pooled T (the bin's share: about the cell's time-averaged mean
 * velocity), internal T (about the bin's own mean velocity), the bin's share of the cell's
 * mass S_m,b / S_m and the particle count. */
enum { MD_CB_RHO, MD_CB_VX, MD_CB_VY, MD_CB_T, MD_CB_TI, MD_CB_MSHARE, MD_CB_N, MD_CB_COUNT };
/* Per phase bin (md_obs_bin): samples, mean plate position and velocity, y_cm mass- and
 * area-weighted (lab frame). */
enum { MD_BIN_SAMPLES, MD_BIN_YB, MD_BIN_VB, MD_BIN_YCM, MD_BIN_YCMA, MD_BIN_COUNT };
/* Per species class and cell (md_obs_sp, index s * nc + c, time-averaged) and per class,
 * cell and bin (md_obs_spb, index (s * nc + c) * nb + b): area fraction, pooled T. */
enum { MD_SP_RHO, MD_SP_T, MD_SP_COUNT };
/* Per species class (md_obs_cls): grains in it, smallest and largest radius. */
enum { MD_CLS_COUNT, MD_CLS_RMIN, MD_CLS_RMAX, MD_CLS_NQ };

md_obs_dims md_obs_dims_of(const md_params *p, size_t ncell);
size_t md_obs_len(md_obs_dims d);
/* Pointers into obs (the layout: every array in the order of the enums, lab frame first). */
double *md_obs_cb(double *obs, md_obs_dims d, int frame, int q);
double *md_obs_bin(double *obs, md_obs_dims d, int q);
double *md_obs_sp(double *obs, md_obs_dims d, int frame, int q);
double *md_obs_spb(double *obs, md_obs_dims d, int frame, int q);
double *md_obs_cls(double *obs, md_obs_dims d, int q);

/* Results of one run. Profiles have ncell entries; NaN where a cell never held mass. */
typedef struct {
    double y_cm_rest, y_cm_vib, y_center_rest, y_center_vib, np_over_n;
    double v_rms_rest; /* rms particle speed at the end of the relaxation (cm/s) */
    long relax_steps;  /* relaxation steps taken (relax_steps, or more until settled) */
    int relax_settled; /* 1: settled (or relax_tol = 0); 0: stopped at relax_max_steps */
    double *rho, *vx, *vy, *T, *T_snap, *T_int;             /* lab frame */
    double *rho_p, *vx_p, *vy_p, *T_p, *T_snap_p, *T_int_p; /* plate frame */
    double y_cm_area_rest, y_cm_area_vib; /* area-weighted y_cm (each disk by pi r^2) */
    double plate_power; /* the bottom plate's mean power into the particles per unit width,
                           erg/(cm s): sum of F . v_i over its contacts, every step */
    /* the phase-resolved and per-species values (md_obs_* below), one allocation */
    md_obs_dims dims;
    double *obs;
    long steps;
    double wall_seconds;
    long rebuilds;
    double outside_fraction;
    md_dump *dump; /* run 0's particle frames (dump_every > 0), else NULL; owned */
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
    int jobs, run_threads; /* runs at a time and threads in each (0: not recorded) */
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
/* Allocate every array of *r (profiles of ncell, obs of md_obs_len) zeroed, r->dims set.
 * GV_OK or GV_ENOMEM (then nothing is left allocated). */
int md_run_result_alloc(md_run_result *r, const md_params *p, size_t ncell);
/* The phase-resolved and per-species values of the window so far into r->obs. */
void md_observer_phase(const md_observer *ob, const md_params *p, md_run_result *r);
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
