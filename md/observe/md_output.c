/* md_output.c: fields.csv, summary.json and the printed summary of `md run`. The provenance
 * headers come escaped from gv_provenance_write_csv (gv_escape); paths in messages too. */
#define _POSIX_C_SOURCE 200809L
#include "md.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"
#include "gv_output.h"
#include "gv_util.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Statistics over runs of one cell. */
typedef struct {
    double rho, rho_sem, vx, vx_sem, vy, vy_sem, T, T_sem, Ts, Ts_sem, Ti, Ti_sem;
    long occupied; /* runs in which the cell held mass */
} cell_stats;

/* The six profiles of run r in `frame`: rho, vx, vy, T, T_snap, T_int. */
static void frame_profiles(const md_run_result *r, md_frame frame, const double *a[6])
{
    int pl = frame == MD_FRAME_PLATE;
    a[0] = pl ? r->rho_p : r->rho;
    a[1] = pl ? r->vx_p : r->vx;
    a[2] = pl ? r->vy_p : r->vy;
    a[3] = pl ? r->T_p : r->T;
    a[4] = pl ? r->T_snap_p : r->T_snap;
    a[5] = pl ? r->T_int_p : r->T_int;
}

/* Mean and sem over runs of cell c in `frame`. */
static cell_stats cell_stat(const md_result *res, md_frame frame, size_t c)
{
    cell_stats s;
    double v[6][MD_RUNS_MAX];
    size_t nr = (size_t)res->runs;
    if (nr > MD_RUNS_MAX) nr = MD_RUNS_MAX; /* runs <= MD_RUNS_MAX by md_params_validate */
    s.occupied = 0;
    for (size_t k = 0; k < nr; k++) {
        const double *a[6];
        frame_profiles(&res->run[k], frame, a);
        for (int j = 0; j < 6; j++) v[j][k] = a[j][c];
        if (isfinite(v[3][k])) s.occupied++;
    }
    md_mean_sem_finite(v[0], nr, &s.rho, &s.rho_sem);
    md_mean_sem_finite(v[1], nr, &s.vx, &s.vx_sem);
    md_mean_sem_finite(v[2], nr, &s.vy, &s.vy_sem);
    md_mean_sem_finite(v[3], nr, &s.T, &s.T_sem);
    md_mean_sem_finite(v[4], nr, &s.Ts, &s.Ts_sem);
    md_mean_sem_finite(v[5], nr, &s.Ti, &s.Ti_sem);
    return s;
}

/* First and one past the last cell that held mass in any run in `frame` (so the tables end
 * at the bed's top; the plate frame's start at its first occupied cell, k = 0 or above). */
size_t md_out_used_cells(const md_result *res, md_frame frame, size_t *first)
{
    size_t top = 0, bot = res->ncell;
    for (long k = 0; k < res->runs; k++) {
        const double *a[6];
        frame_profiles(&res->run[k], frame, a);
        for (size_t c = 0; c < res->ncell; c++)
            if (a[0][c] > 0) {
                if (c + 1 > top) top = c + 1;
                if (c < bot) bot = c;
            }
    }
    *first = frame == MD_FRAME_PLATE && bot < top ? bot : 0;
    return top;
}

enum {
    S_YCM_REST,
    S_YCM_VIB,
    S_YEXP,
    S_YC_REST,
    S_YC_VIB,
    S_YC_EXP,
    S_NP,
    S_VRMS,
    S_RELAX,
    S_YCMA_REST, /* the area-weighted ones (each disk weighted by pi r^2), after the others */
    S_YCMA_VIB,
    S_YEXPA,
    S_POWER, /* the bottom plate's power into the grains, erg/(cm s) per unit width */
    S_COUNT
};
/* summary.csv writes the scalars before S_YCMA_REST where it always did and the area-weighted
 * ones after the bottom cell's columns (before the timing, its last column) */
#define S_CSV_FIRST S_YCMA_REST
static const char *const scalar_name[S_COUNT] = {
    "y_cm_rest",    "y_cm_vib",  "y_exp",      "y_center_rest", "y_center_vib",
    "y_center_exp", "np_over_n", "v_rms_rest", "relax_steps",   "y_cm_area_rest",
    "y_cm_area_vib", "y_exp_area",    "plate_power"};

/* Value of scalar `which` in run r (cm; pairs per particle for np_over_n; cm/s for
 * v_rms_rest; erg/(cm s) for plate_power). */
static double scalar_of(const md_run_result *r, int which)
{
    switch (which) {
    case S_YCM_REST: return r->y_cm_rest;
    case S_YCM_VIB: return r->y_cm_vib;
    case S_YEXP: return r->y_cm_vib - r->y_cm_rest;
    case S_YC_REST: return r->y_center_rest;
    case S_YC_VIB: return r->y_center_vib;
    case S_YC_EXP: return r->y_center_vib - r->y_center_rest;
    case S_NP: return r->np_over_n;
    case S_VRMS: return r->v_rms_rest;
    case S_YCMA_REST: return r->y_cm_area_rest;
    case S_YCMA_VIB: return r->y_cm_area_vib;
    case S_YEXPA: return r->y_cm_area_vib - r->y_cm_area_rest;
    case S_POWER: return r->plate_power;
    default: return (double)r->relax_steps;
    }
}

/* Mean and sem over runs of scalar `which`. */
static void scalar_stat(const md_result *res, int which, double *mean, double *sem)
{
    double v[MD_RUNS_MAX];
    size_t nr = (size_t)res->runs;
    if (nr > MD_RUNS_MAX) nr = MD_RUNS_MAX;
    for (size_t k = 0; k < nr; k++) v[k] = scalar_of(&res->run[k], which);
    md_mean_sem_finite(v, nr, mean, sem);
}

/* Derived contact quantities of the mean-radius particle (t_c, e for a pair and a plate). */
static void contact_numbers(const md_params *p, double *tc_pp, double *e_pp, double *tc_w,
                            double *e_w)
{
    double m = md_particle_mass(p, p->radius_mean);
    *tc_pp = md_contact_time(p->kn, p->gamma_n, 0.5 * m);
    *e_pp = md_restitution(p->kn, p->gamma_n, 0.5 * m);
    *tc_w = md_contact_time(p->kn, p->gamma_n, m);
    *e_w = md_restitution(p->kn, p->gamma_n, m);
}

/* Add a number to obj; returns nonzero on failure. */
static int add_num(cJSON *obj, const char *name, double v)
{
    cJSON *x = isfinite(v) ? cJSON_CreateNumber(v) : cJSON_CreateNull();
    if (!x) return 1;
    return !cJSON_AddItemToObject(obj, name, x);
}

/* The identity line of every CSV output, after its provenance (md_output.h). */
void md_out_identity_line(FILE *f, const md_params *p)
{
    char id[32];
    gv_digest_text(md_run_identity(p), id);
    fprintf(f, "# run identity: %s (md's parameters as run and the number of runs; summary.json "
               "records the digest of each file of the set)\n", id);
}

/* The bottom cell [0, h) and the profile of one frame (fr 0: lab, 1: plate) into o; buf holds
 * 11 columns of res->ncell. 1 on allocation failure. */
static int json_frame(cJSON *o, const md_result *res, int fr, double *buf)
{
    static const char *const bname[2] = {"bottom", "bottom_plate"};
    static const char *const prname[2] = {"profile", "profile_plate"};
    static const char *const pdef[2] = {
        "y: cell centre, cells [k h, (k+1) h) in the lab frame (y from the plate's mean "
        "position, lab velocities); rho: area fraction; T: pooled over all samples (default); "
        "T_snapshot: Eq. (defgrt) per sample, averaged over occupied samples; T_internal: the "
        "cell's mean velocity removed per phase bin of the cycle; mean and sem over runs",
        "y: cell centre, cells [k h, (k+1) h) in the plate frame (y from the plate's position "
        "at each sample, velocities relative to the plate's); rho, T, T_snapshot, T_internal "
        "as in profile; mean and sem over runs"};
    static const char *const pname[11] = {"y",          "rho",        "rho_sem",
                                          "T",          "T_sem",      "T_snapshot",
                                          "T_snapshot_sem", "vx",     "vy",
                                          "T_internal", "T_internal_sem"};
    const md_params *p = &res->p;
    const size_t nc = res->ncell;
    const md_frame frame = fr ? MD_FRAME_PLATE : MD_FRAME_LAB;
    long kb = -res->k_first; /* array index of the bottom cell [0, h) in either frame */
    cJSON *bot = cJSON_AddObjectToObject(o, bname[fr]);
    int bad = !bot;
    if (!bad && kb >= 0 && (size_t)kb < nc) {
        cell_stats s = cell_stat(res, frame, (size_t)kb);
        bad |= gv_json_add_mean_sem(bot, "rho", s.rho, s.rho_sem) != GV_OK;
        bad |= gv_json_add_mean_sem(bot, "T", s.T, s.T_sem) != GV_OK;
        bad |= gv_json_add_mean_sem(bot, "T_snapshot", s.Ts, s.Ts_sem) != GV_OK;
        bad |= gv_json_add_mean_sem(bot, "T_internal", s.Ti, s.Ti_sem) != GV_OK;
        bad |= gv_json_add_mean_sem(bot, "vx", s.vx, s.vx_sem) != GV_OK;
        bad |= gv_json_add_mean_sem(bot, "vy", s.vy, s.vy_sem) != GV_OK;
        bad |= add_num(bot, "y_lo", 0) | add_num(bot, "y_hi", p->cell_h);
    }
    cJSON *prof = cJSON_AddObjectToObject(o, prname[fr]);
    if (bad || !prof) return 1;
    size_t c0 = 0, top = md_out_used_cells(res, frame, &c0), n = top > c0 ? top - c0 : 0;
    double *col[11];
    for (int k = 0; k < 11; k++) col[k] = buf + (size_t)k * (nc ? nc : 1);
    for (size_t j = 0; j < n; j++) {
        size_t c = c0 + j;
        cell_stats s = cell_stat(res, frame, c);
        const double v[11] = {((double)(res->k_first + (long)c) + 0.5) * p->cell_h,
                              s.rho, s.rho_sem, s.T, s.T_sem, s.Ts, s.Ts_sem, s.vx, s.vy,
                              s.Ti, s.Ti_sem};
        for (int k = 0; k < 11; k++) col[k][j] = v[k];
    }
    for (int k = 0; k < 11; k++) bad |= gv_json_add_array(prof, pname[k], col[k], n) != GV_OK;
    return bad | !cJSON_AddStringToObject(prof, "definitions", pdef[fr]);
}

/* The derived contact and drive numbers, the integrator and contact law. 1 on failure. */
static int json_derived(cJSON *o, const md_params *p)
{
    double tc_pp, e_pp, tc_w, e_w;
    contact_numbers(p, &tc_pp, &e_pp, &tc_w, &e_w);
    cJSON *der = cJSON_AddObjectToObject(o, "derived");
    if (!der) return 1;
    int bad = add_num(der, "x_Af", p->amp * p->freq);
    bad |= add_num(der, "Gamma", 4 * M_PI * M_PI * p->amp * p->freq * p->freq / p->gravity);
    bad |= add_num(der, "t_c_pair", tc_pp) | add_num(der, "e_pair", e_pp);
    bad |= add_num(der, "t_c_wall", tc_w) | add_num(der, "e_wall", e_w);
    bad |= add_num(der, "t_c_over_dt", tc_pp / p->dt);
    double rmin = p->radius_mean - 2 * p->radius_sd;
    bad |= add_num(der, "t_c_min_pair_over_dt",
                   md_contact_time(p->kn, p->gamma_n, 0.5 * md_particle_mass(p, rmin)) / p->dt);
    bad |= add_num(der, "steps_per_cycle", 1.0 / (p->freq * p->dt));
    bad |= !cJSON_AddStringToObject(o, "integrator", p->integrator->name);
    bad |= !cJSON_AddStringToObject(
        o, "contact_law",
        (p->mu > 0 && p->ks > 0)
            ? (p->shear_rule == MD_SHEAR_RESCALE ? "rescaled-shear" : "total-shear")
            : "frictionless");
    return bad;
}

/* The runs: counts, timing, diagnostics and seeds. 1 on failure. */
static int json_runs(cJSON *o, const md_result *res)
{
    const md_params *p = &res->p;
    int bad = add_num(o, "runs", (double)res->runs);
    bad |= add_num(o, "steps", (double)res->steps);
    bad |= add_num(o, "wall_seconds", res->wall_seconds);
    bad |= add_num(o, "ns_per_particle_step",
                   1e9 * res->wall_seconds / ((double)res->steps * (double)p->n));
    double outside = 0, rebuilds = 0;
    for (long k = 0; k < res->runs; k++) {
        outside += res->run[k].outside_fraction / (double)res->runs;
        rebuilds += (double)res->run[k].rebuilds;
    }
    bad |= add_num(o, "outside_fraction", outside);
    bad |= !cJSON_AddBoolToObject(o, "relax_settled", md_result_unsettled(res) == 0);
    bad |= add_num(o, "neighbour_rebuilds", rebuilds);
    cJSON *seeds = cJSON_AddArrayToObject(o, "run_seeds");
    bad |= !seeds;
    for (long k = 0; !bad && k < res->runs; k++) {
        char sbuf[32];
        snprintf(sbuf, sizeof sbuf, "%llu", (unsigned long long)md_run_seed(p->seed, k));
        bad |= !cJSON_AddItemToArray(seeds, cJSON_CreateString(sbuf));
    }
    return bad;
}

/* The provenance (with the scene's seed) and the run identity. 1 on failure. */
static int json_provenance(cJSON *o, const md_result *res, const gv_provenance *pv)
{
    const md_params *p = &res->p;
    cJSON *prov = gv_provenance_json(pv);
    int bad = !prov;
    if (prov) {
        char sbuf[32];
        snprintf(sbuf, sizeof sbuf, "%llu", (unsigned long long)p->seed);
        cJSON_AddStringToObject(prov, "seed", sbuf);
        if (res->jobs > 0) { /* how the runs ran (the results do not depend on it) */
            cJSON *th = cJSON_AddObjectToObject(prov, "threads");
            bad |= !th || !cJSON_AddNumberToObject(th, "runs_at_a_time", res->jobs) ||
                   !cJSON_AddNumberToObject(th, "per_run", res->run_threads) ||
                   !cJSON_AddNumberToObject(th, "cores", md_cores());
        }
        cJSON_AddItemToObject(o, "provenance", prov);
    }
    cJSON *ident = cJSON_AddObjectToObject(o, "identity");
    char id[32];
    gv_digest_text(md_run_identity(p), id);
    return bad | !ident || !cJSON_AddStringToObject(ident, "run", id);
}

cJSON *md_summary_json(const md_result *res, const gv_provenance *pv)
{
    size_t nc = res->ncell; /* the most cells a profile can have */
    double *buf = malloc((nc ? nc : 1) * 11 * sizeof *buf);
    cJSON *o = cJSON_CreateObject();
    int bad = !buf || !o;
    double mean, sem;
    for (int w = 0; !bad && w < S_COUNT; w++) {
        scalar_stat(res, w, &mean, &sem);
        bad |= gv_json_add_mean_sem(o, scalar_name[w], mean, sem) != GV_OK;
    }
    for (int fr = 0; fr < 2 && !bad; fr++) bad |= json_frame(o, res, fr, buf);
    if (!bad) bad |= json_derived(o, &res->p);
    if (!bad) bad |= json_runs(o, res);
    if (!bad) bad |= json_provenance(o, res, pv);
    free(buf);
    if (bad) {
        cJSON_Delete(o);
        GV_FAIL(GV_ENOMEM, "out of memory building the summary");
        return NULL;
    }
    return o;
}

/* Write ",v" with `prec` significant digits, or only "," when v is not finite: an undefined
 * value (a cell no run occupied, a sem of fewer than two runs, Gamma with g = 0) is an empty
 * CSV field, never the text nan or inf (the JSON summary writes null). */
void md_out_csv_num(FILE *f, double v, int prec)
{
    if (isfinite(v))
        fprintf(f, ",%.*g", prec, v);
    else
        fputc(',', f);
}

/* See md.h. Columns: k, y_lo, y (centre), then mean and sem over runs of each field. */
void md_print_fields(FILE *f, const md_result *res, const gv_provenance *pv, md_frame frame)
{
    gv_provenance_write_csv(f, pv);
    md_out_identity_line(f, &res->p);
    /* the drive as run: with x given, A = x / f (the provenance then lists no A) */
    fprintf(f, "# drive as run: A = %.10g cm, f = %.10g Hz, x = A f = %.10g cm/s\n", res->p.amp,
            res->p.freq, res->p.amp * res->p.freq);
    fprintf(f,
            "# fields of %ld runs (mean and sem over runs); cells [k h, (k+1) h), h = %.17g, "
            "%s; rho = area fraction; T pooled over samples, T_snapshot = Eq. "
            "(defgrt) per sample averaged over occupied samples, T_internal = the cell's mean "
            "velocity removed per phase bin of the cycle (phase_bins = %ld); an empty field is "
            "undefined (no run occupied the cell; sem: fewer than two runs did)\n",
            res->runs, res->p.cell_h,
            frame == MD_FRAME_PLATE
                ? "plate frame (y from the plate's position at each sample, velocities "
                  "relative to the plate's)"
                : "lab frame (y from the plate's mean position)",
            res->p.phase_bins);
    fprintf(f, "k,y_lo,y,rho,rho_sem,vx,vx_sem,vy,vy_sem,T,T_sem,T_snapshot,T_snapshot_sem,"
               "runs_occupied,T_internal,T_internal_sem\n");
    size_t c0, nc = md_out_used_cells(res, frame, &c0);
    for (size_t c = c0; c < nc; c++) {
        cell_stats s = cell_stat(res, frame, c);
        long k = res->k_first + (long)c;
        double ylo = (double)k * res->p.cell_h;
        const double col[12] = {ylo,      ylo + 0.5 * res->p.cell_h, s.rho, s.rho_sem, s.vx,
                                s.vx_sem, s.vy,     s.vy_sem,   s.T,   s.T_sem,   s.Ts, s.Ts_sem};
        fprintf(f, "%ld", k);
        for (int j = 0; j < 12; j++) md_out_csv_num(f, col[j], 17);
        fprintf(f, ",%ld", s.occupied);
        md_out_csv_num(f, s.Ti, 17);
        md_out_csv_num(f, s.Ti_sem, 17);
        fputc('\n', f);
    }
}


/* See md.h. */
void md_print_summary_csv(FILE *f, const md_result *res, const gv_provenance *pv)
{
    const md_params *p = &res->p;
    gv_provenance_write_csv(f, pv);
    md_out_identity_line(f, p);
    fprintf(f, "N,W,A,f,x,Gamma,integrator,mass,runs");
    for (int w = 0; w < S_CSV_FIRST; w++) fprintf(f, ",%s,%s_sem", scalar_name[w], scalar_name[w]);
    fprintf(f, ",rho0,rho0_sem,T0,T0_sem,T0_snapshot,T0_snapshot_sem,T0_internal,"
               "T0_internal_sem,rho0_plate,rho0_plate_sem,T0_plate,T0_plate_sem,"
               "T0_snapshot_plate,T0_snapshot_plate_sem,T0_internal_plate,"
               "T0_internal_plate_sem");
    for (int w = S_CSV_FIRST; w < S_COUNT; w++)
        fprintf(f, ",%s,%s_sem", scalar_name[w], scalar_name[w]);
    fprintf(f, ",ns_per_particle_step\n");
    fprintf(f, "%ld", p->n);
    md_out_csv_num(f, p->width, 17);
    md_out_csv_num(f, p->amp, 17);
    md_out_csv_num(f, p->freq, 17);
    md_out_csv_num(f, p->amp * p->freq, 17);
    md_out_csv_num(f, 4 * M_PI * M_PI * p->amp * p->freq * p->freq / p->gravity, 17);
    fprintf(f, ",%s,%s,%ld", p->integrator->name, p->mass == MD_MASS_DISK ? "disk" : "sphere",
            res->runs);
    double mean, sem;
    for (int w = 0; w < S_CSV_FIRST; w++) {
        scalar_stat(res, w, &mean, &sem);
        md_out_csv_num(f, mean, 17);
        md_out_csv_num(f, sem, 17);
    }
    long kb = -res->k_first;
    for (int fr = 0; fr < 2; fr++) {
        cell_stats s = cell_stat(res, fr ? MD_FRAME_PLATE : MD_FRAME_LAB,
                                 (size_t)(kb >= 0 ? kb : 0));
        const double bot[8] = {s.rho, s.rho_sem, s.T, s.T_sem, s.Ts, s.Ts_sem, s.Ti, s.Ti_sem};
        for (int j = 0; j < 8; j++) md_out_csv_num(f, bot[j], 17);
    }
    for (int w = S_CSV_FIRST; w < S_COUNT; w++) {
        scalar_stat(res, w, &mean, &sem);
        md_out_csv_num(f, mean, 17);
        md_out_csv_num(f, sem, 17);
    }
    md_out_csv_num(f, 1e9 * res->wall_seconds / ((double)res->steps * (double)p->n), 6);
    fputc('\n', f);
}

/* The files of a point's output set, summary.json (the manifest) last; fields_species.csv
 * only with species_classes > 1, dump.xyz only when run 0 took particle frames. */
#define MD_OUT_MAX 8
static const char *const out_names[MD_OUT_MAX] = {
    "fields.csv", "fields_plate.csv",   "summary.csv", "fields_phase.csv",
    "phase.csv",  "fields_species.csv", "dump.xyz",    "summary.json"};

/* The names of res's set into names (summary.json last); returns their number. */
static int out_set(const md_result *res, const char *names[MD_OUT_MAX])
{
    int n = 0;
    const int dump = res->runs > 0 && res->run[0].dump;
    for (int k = 0; k < MD_OUT_MAX; k++)
        if ((k != 5 || res->p.species_classes > 1) && (k != 6 || dump)) names[n++] = out_names[k];
    return n;
}

/* Table `name` of the set printed to f. */
static void print_table(FILE *f, const char *name, const md_result *res, const gv_provenance *pv)
{
    if (!strcmp(name, "fields.csv")) md_print_fields(f, res, pv, MD_FRAME_LAB);
    else if (!strcmp(name, "fields_plate.csv")) md_print_fields(f, res, pv, MD_FRAME_PLATE);
    else if (!strcmp(name, "summary.csv")) md_print_summary_csv(f, res, pv);
    else if (!strcmp(name, "fields_phase.csv")) md_print_fields_phase(f, res, pv);
    else if (!strcmp(name, "phase.csv")) md_print_phase(f, res, pv);
    else if (!strcmp(name, "dump.xyz")) md_print_dump(f, res, pv);
    else md_print_fields_species(f, res, pv);
}

/* The tables of the set (all but summary.json) rendered in memory (their digests go into
 * summary.json before any file is written). GV_OK or GV_ENOMEM. */
static int render_tables(const md_result *res, const gv_provenance *pv, const char **names,
                         int nt, char **text, size_t *len)
{
    for (int k = 0; k < nt; k++) {
        FILE *f = open_memstream(&text[k], &len[k]);
        if (!f) return GV_FAIL(GV_ENOMEM, "out of memory rendering the outputs");
        print_table(f, names[k], res, pv);
        if (fclose(f) != 0) return GV_FAIL(GV_ENOMEM, "out of memory rendering the outputs");
    }
    return GV_OK;
}

/* See md.h. */
int md_write_outputs(const md_result *res, const gv_provenance *pv, const char *dir, char **json)
{
    const char *names[MD_OUT_MAX];
    const int nf = out_set(res, names), nt = nf - 1; /* names[nt] = summary.json */
    char *text[MD_OUT_MAX] = {NULL}, path[4200];
    size_t len[MD_OUT_MAX] = {0};
    gv_afile *af[MD_OUT_MAX] = {NULL};
    cJSON *summary = NULL;
    int rc = strlen(dir) > 4000 ? GV_FAIL(GV_EINVAL, "'%s': too long", gv_esc(dir)) : GV_OK;
    if (!rc) rc = render_tables(res, pv, names, nt, text, len);
    if (!rc && !(summary = md_summary_json(res, pv))) rc = GV_ENOMEM;
    cJSON *files = summary ? cJSON_AddObjectToObject(cJSON_GetObjectItem(summary, "identity"), "files") : NULL;
    for (int k = 0; k < nt && !rc; k++) {
        char d[32];
        gv_digest_text(gv_fnv1a64(text[k], len[k], GV_FNV1A64_INIT), d);
        if (!files || !cJSON_AddStringToObject(files, names[k], d)) rc = GV_FAIL(GV_ENOMEM, "out of memory");
    }
    if (!rc && !(text[nt] = gv_json_print(summary))) rc = GV_FAIL(GV_ENOMEM, "out of memory printing the summary");
    if (!rc) len[nt] = strlen(text[nt]);
    /* the files as one set: all complete on disk before any is renamed */
    for (int k = 0; k < nf && !rc; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        if (!(af[k] = gv_afile_open(path))) rc = GV_EIO;
        else if (fwrite(text[k], 1, len[k], gv_afile_stream(af[k])) != len[k] ||
                 (k == nt && fputc('\n', gv_afile_stream(af[k])) == EOF))
            rc = GV_FAIL(GV_EIO, "%s: write failed", gv_esc(path));
    }
    if (!rc) rc = gv_afile_commit_set(af, (size_t)nf);
    for (int k = 0; k < nf; k++) gv_afile_abort(af[k]); /* those not committed (NULL: none) */
    cJSON_Delete(summary);
    for (int k = 0; k < nt; k++) free(text[k]);
    if (!rc && json)
        *json = text[nt];
    else
        free(text[nt]);
    return rc;
}

/* See md.h. */
void md_print_summary(FILE *out, const md_result *res)
{
    const md_params *p = &res->p;
    double mean, sem;
    fprintf(out,
            "md run: N = %ld, W = %g, A = %g cm, f = %g Hz (x = A f = %g, Gamma = %.3g), "
            "%s, %ld run(s)\n",
            p->n, p->width, p->amp, p->freq, p->amp * p->freq,
            4 * M_PI * M_PI * p->amp * p->freq * p->freq / p->gravity, p->integrator->name,
            res->runs);
    for (int w = 0; w < S_COUNT; w++) {
        scalar_stat(res, w, &mean, &sem);
        fprintf(out, "  %-16s %12.6g +- %.2g\n", scalar_name[w], mean, sem);
    }
    long kb = -res->k_first;
    for (int fr = 0; fr < 2 && kb >= 0 && (size_t)kb < res->ncell; fr++) {
        cell_stats s = cell_stat(res, fr ? MD_FRAME_PLATE : MD_FRAME_LAB, (size_t)kb);
        fprintf(out,
                "  bottom cell [0, %g), %s frame: rho = %.4g +- %.2g, T = %.4g +- %.2g, "
                "T_snapshot = %.4g +- %.2g, T_internal = %.4g +- %.2g (cm^2/s^2)\n",
                p->cell_h, fr ? "plate" : "lab", s.rho, s.rho_sem, s.T, s.T_sem, s.Ts,
                s.Ts_sem, s.Ti, s.Ti_sem);
    }
    fprintf(out, "  %ld steps in %.3g s: %.3g ns per particle-step", res->steps,
            res->wall_seconds, 1e9 * res->wall_seconds / ((double)res->steps * (double)p->n));
    if (res->jobs > 0)
        fprintf(out, " (%d run(s) at a time, %d thread(s) each, of %d core(s))", res->jobs,
                res->run_threads, md_cores());
    fprintf(out, "\n");
}
