/* paper.c: what `haff paper` computes and writes (the command, its options and checks:
 * cli/cmd_paper.c): the tables and figure data of the paper's Sec. 4 (J. Lee, arXiv
 * cond-mat/9502028) from md runs, with the theory overlaid like for like.
 *
 * Input: an md directory laid out as data/md/runs (DIR/figs1-4, DIR/fig5, DIR/gaseous and
 * DIR/gamma, each a `md sweep` output; a missing one leaves its figures and rows out, said so
 * on stderr) and optionally the scene fragment of the QI fit (`haff fit --save`).
 *
 * Output (all in OUTDIR, each file atomic):
 *   intervals.csv   kind,f,N,A_low,A_high,paper_low,paper_high, one row per kind and (f, N):
 *     gaseous        the scan points of A between which N_p/N falls through 0.1 (Sec. 4.1);
 *     tmax_snapshot, tmax_pooled  the points of A (x grid of Figs. 1-4) between which the
 *                    local maximum of T(y) disappears (Sec. 4.2), with T = the per-snapshot
 *                    Eq. (defgrt) or the pooled T; empty when it never does in the scan;
 *     t0_peak        the neighbours of the x grid point where T(0) (lab frame, pooled: the
 *                    paper's) is largest, as A; the paper's "a maximum around 4" as A = 4/f;
 *   tmax.csv        per run of Figs. 1-4: whether T(y) has a local maximum (both T's);
 *   t0_peak.csv     the T(0) peak under every frame (lab, plate) and temperature (pooled,
 *                   snapshot, internal): x of the maximum, whether T(0) rises to it and decays
 *                   after it beyond 2 sem;
 *   scaling.csv     y_exp = C x^alpha N^-beta fitted (weighted least squares in logs, GSL's
 *                   gsl_multifit_wlinear) over x <= 2 and x >= 3 at f = 100 Hz, N = 50, 100,
 *                   150, for md and for the kinetic closure on the same runs, beside QI's
 *                   alpha = 2, beta = 1 (Eq. ts) and the published 2D range of alpha;
 *   runs.csv        every run of figs1-4 and fig5 with md's values and the closures';
 *   fig1.dat ... fig6.dat, fig34_x3.dat, fig34_x10.dat, fig34_theory_x3.dat,
 *   fig34_theory_x10.dat: the figure data (gnuplot indexes: one block per f or N),
 *                   plotted by data/paper/plot_paper.gp.
 *
 * A local maximum of T(y) (tmax): over the bed's cells above the bottom cell whose area
 * fraction is at least a tenth of the largest, some cell k has T_k above the smallest T of
 * the cells below it and above the smallest T of the cells above it, each by more than twice
 * the combined sem (sqrt(sem_k^2 + sem_j^2)): a dip, a rise and a fall that three runs
 * resolve. The bottom cell is left out because it holds the plate's own layer (Sec. 4.1 of
 * the paper notes the dip in density there).
 */
#define _POSIX_C_SOURCE 200809L
#include "paper.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_vector.h>

#include "gv_error.h"
#include "gv_keys.h"
#include "gv_mdrun.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "gv_util.h"
#include "compare.h"
#include "haff_solve.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* The paper's numbers (Sec. 4.1 and 4.2 of arXiv cond-mat/9502028). */
static const double G_CGS = 981.0;               /* g (cm/s^2), as in md's default */
static const double paper_gas_A[3][2] = {{0.06, 0.08}, {0.01, 0.02}, {0.003, 0.004}};
static const double paper_gas_Gamma[2][2] = {{2.41, 3.22}, {4.03, 5.64}}; /* N = 100, 150 */
static const double paper_tmax_A[3][2] = {{0.10, 0.15}, {0.04, 0.06}, {0.019, 0.020}};
static const double paper_t0_peak_x = 4; /* "reaches a maximum around 4" */
static const double freqs[3] = {20, 50, 100};

/* One md run and what is known of it. */
typedef struct {
    gv_mdrun v[2][3]; /* views: frame (lab, plate) x temperature (pooled, snapshot, internal) */
    int have_view[2][3];
    long N;
    double f, A, x;
    haff_theory qi, kin;
    int solved;
} prun;

static const char *const frame_name[2] = {"lab", "plate"};
static const char *const temp_name[3] = {"pooled", "snapshot", "internal"};

/* Read the runs of one sweep directory (missing: 0 runs, not an error). */
static int read_set(const char *dir, const char *sub, prun **out, size_t *n)
{
    char path[4200];
    struct stat st;
    *out = NULL;
    *n = 0;
    snprintf(path, sizeof path, "%s/%s", dir, sub);
    if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode)) {
        fprintf(stderr, "haff paper: %s: not there; its figures and rows are left out\n", gv_esc(path));
        return GV_OK;
    }
    char **dirs;
    size_t nd;
    int rc = gv_mdrun_find(path, &dirs, &nd);
    if (rc) return rc;
    prun *r = calloc(nd ? nd : 1, sizeof *r);
    if (!r) {
        gv_mdrun_free_list(dirs, nd);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    for (size_t k = 0; k < nd && !rc; k++) {
        for (int fr = 0; fr < 2 && !rc; fr++)
            for (int t = 0; t < 3 && !rc; t++) {
                rc = gv_mdrun_read_view(dirs[k], frame_name[fr], temp_name[t], &r[k].v[fr][t]);
                if (!rc) r[k].have_view[fr][t] = 1;
            }
        if (rc) break;
        gv_scene *sc = haff_scene_alloc();
        if (!sc) {
            rc = GV_ENOMEM;
            break;
        }
        rc = gv_mdrun_apply_scene(&r[k].v[0][0], sc);
        if (!rc) {
            r[k].N = (long)gv_scene_int(sc, "N");
            r[k].f = gv_scene_real(sc, "f");
            r[k].x = r[k].v[0][0].x;
            r[k].A = r[k].x / r[k].f;
        }
        gv_scene_free(sc);
        *n = k + 1;
    }
    gv_mdrun_free_list(dirs, nd);
    *out = r;
    return rc;
}

static void free_set(prun *r, size_t n)
{
    for (size_t k = 0; k < n; k++)
        for (int fr = 0; fr < 2; fr++)
            for (int t = 0; t < 3; t++)
                if (r[k].have_view[fr][t]) gv_mdrun_free(&r[k].v[fr][t]);
    free(r);
}

/* Indices of the runs with N = n and frequency f, in increasing A. */
static size_t select_runs(const prun *r, size_t n, long N, double f, size_t *idx)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (r[i].N == N && fabs(r[i].f - f) < 1e-9 * f) idx[k++] = i;
    for (size_t a = 1; a < k; a++)
        for (size_t b = a; b > 0 && r[idx[b - 1]].A > r[idx[b]].A; b--) {
            size_t t = idx[b];
            idx[b] = idx[b - 1];
            idx[b - 1] = t;
        }
    return k;
}

/* See the top: does T (with sems) on md's cells have a local maximum in the bed? */
int haff_paper_has_tmax(const double *y_lo, const double *rho, const double *T,
                        const double *T_sem, size_t n, double cell_h)
{
    double rmax = 0;
    for (size_t c = 0; c < n; c++)
        if (rho[c] > rmax) rmax = rho[c];
    size_t *w = malloc((n ? n : 1) * sizeof *w), m = 0;
    if (!w) return -1;
    for (size_t c = 0; c < n; c++)
        if (y_lo[c] >= cell_h * (1 - 1e-9) && rho[c] >= 0.1 * rmax && isfinite(T[c]) &&
            isfinite(T_sem[c]))
            w[m++] = c;
    int found = 0;
    for (size_t k = 1; k + 1 < m && !found; k++) {
        size_t c = w[k];
        int below = 0, above = 0;
        for (size_t j = 0; j < k && !below; j++) {
            size_t b = w[j];
            below = T[c] - T[b] > 2 * sqrt(T_sem[c] * T_sem[c] + T_sem[b] * T_sem[b]);
        }
        for (size_t j = k + 1; j < m && !above; j++) {
            size_t b = w[j];
            above = T[c] - T[b] > 2 * sqrt(T_sem[c] * T_sem[c] + T_sem[b] * T_sem[b]);
        }
        found = below && above;
    }
    free(w);
    return found;
}

/* See paper.h. */
int haff_paper_fit_scaling(const double *x, const double *N, const double *y, const double *sem,
                           size_t n, double out[5])
{
    for (int k = 0; k < 5; k++) out[k] = NAN;
    if (n < 4) return GV_FAIL(GV_EINVAL, "scaling fit: %zu points, at least 4 are needed", n);
    gsl_matrix *X = gsl_matrix_alloc(n, 3), *cov = gsl_matrix_alloc(3, 3);
    gsl_vector *yy = gsl_vector_alloc(n), *ww = gsl_vector_alloc(n), *c = gsl_vector_alloc(3);
    gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc(n, 3);
    int rc = GV_OK;
    if (!X || !cov || !yy || !ww || !c || !ws) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto done;
    }
    /* ln y = ln C + alpha ln x - beta ln N; the sem of ln y is sem / y */
    for (size_t i = 0; i < n; i++) {
        gsl_matrix_set(X, i, 0, 1);
        gsl_matrix_set(X, i, 1, log(x[i]));
        gsl_matrix_set(X, i, 2, -log(N[i]));
        gsl_vector_set(yy, i, log(y[i]));
        double s = sem[i] / y[i];
        if (!(s > 0.01)) s = 0.01; /* three runs give rough sems: floored at 1% */
        gsl_vector_set(ww, i, 1 / (s * s));
    }
    double chi2;
    if (gsl_multifit_wlinear(X, ww, yy, c, cov, &chi2, ws) != 0) {
        rc = GV_FAIL(GV_ELIB, "scaling fit: gsl_multifit_wlinear failed");
        goto done;
    }
    double dof = (double)n - 3, scale = dof > 0 && chi2 / dof > 1 ? chi2 / dof : 1;
    out[0] = gsl_vector_get(c, 1);
    out[1] = sqrt(scale * gsl_matrix_get(cov, 1, 1));
    out[2] = gsl_vector_get(c, 2);
    out[3] = sqrt(scale * gsl_matrix_get(cov, 2, 2));
    out[4] = dof > 0 ? chi2 / dof : NAN;
done:
    gsl_matrix_free(X);
    gsl_matrix_free(cov);
    gsl_vector_free(yy);
    gsl_vector_free(ww);
    gsl_vector_free(c);
    gsl_multifit_linear_free(ws);
    return rc;
}

/* fprintf of a number, or "NaN" (gnuplot skips it) / an empty CSV field. */
static void dat(FILE *f, double v) { fprintf(f, isfinite(v) ? " %.8g" : " NaN", v); }
static void csv(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, ",%.8g", v);
    else
        fputc(',', f);
}

/* Every file haff paper writes into OUTDIR, checked before any work. */
static const char *const paper_files[] = {
    "runs.csv",    "fig1.dat",         "fig2.dat",     "fig6.dat",
    "fig5.dat",    "fig34_x3.dat",     "fig34_theory_x3.dat", "fig34_x10.dat",
    "fig34_theory_x10.dat", "intervals.csv", "tmax.csv", "t0_peak.csv", "scaling.csv"};
#define PAPER_NFILES (sizeof paper_files / sizeof *paper_files)

/* The output set, all or nothing: each file is written in full to its temporary file and
 * kept there (out_close); set_commit (gv_afile_commit_set) renames them all once every one
 * is complete on disk, and
 * set_abort, on any failure, removes them all, leaving OUTDIR's previous files as they were. */
typedef struct {
    gv_afile *af[PAPER_NFILES];
    size_t n;
} paper_set;

typedef struct {
    gv_afile *af;
    FILE *f;
    paper_set *set;
    char path[4200];
} outf;

static int out_open(paper_set *set, outf *o, const char *dir, const char *name, int argc,
                    char **argv)
{
    snprintf(o->path, sizeof o->path, "%s/%s", dir, name);
    o->set = set;
    o->af = gv_afile_open(o->path);
    if (!o->af) return GV_EIO;
    o->f = gv_afile_stream(o->af);
    gv_provenance pv = {"haff paper", argc, argv, NULL, 0};
    gv_provenance_write_csv(o->f, &pv);
    return GV_OK;
}

static int out_close(outf *o)
{
    if (ferror(o->f)) {
        gv_afile_abort(o->af);
        return GV_FAIL(GV_EIO, "error writing %s", o->path);
    }
    if (o->set->n == PAPER_NFILES) {
        gv_afile_abort(o->af);
        return GV_FAIL(GV_EINTERNAL, "haff paper: more files than paper_files lists");
    }
    o->set->af[o->set->n++] = o->af;
    return GV_OK;
}

static int set_commit(paper_set *set)
{
    int rc = gv_afile_commit_set(set->af, set->n);
    set->n = 0;
    return rc;
}

static void set_abort(paper_set *set)
{
    for (size_t i = 0; i < set->n; i++) gv_afile_abort(set->af[i]);
    set->n = 0;
}

/* A theory profile of closure cname on the run's scene (+ the fragment): y, phi, T. */
static void theory_profile(FILE *f, const prun *r, const char *cname, const char *frag,
                           const char *frag_path)
{
    haff_result res = {0};
    double *phi = NULL;
    int rc = haff_solve_on_run(&r->v[0][0], cname, frag, frag_path, NULL, 0, "301", &res, &phi);
    fprintf(f, "# %s on %s (f = %g, x = %g)%s%s\n", cname, gv_esc(r->v[0][0].name), r->f, r->x,
            rc ? ": no solution: " : "", rc ? gv_esc(gv_errmsg()) : "");
    if (!rc) {
        fprintf(f, "# y phi T\n");
        for (size_t i = 0; i < res.n; i++)
            fprintf(f, "%.8g %.8g %.8g\n", res.y[i], phi[i], res.T[i]);
    } else {
        fprintf(f, "NaN NaN NaN\n"); /* keeps the gnuplot index */
    }
    fprintf(f, "\n\n");
    free(phi);
    haff_result_free(&res);
}

/* The interval of A between which a property first goes from present to absent along runs
 * idx (increasing A), as the paper finds it ("we increase A until the local maximum
 * disappears"): the A of the last run where it holds and of the next, where it does not.
 * Empty (NaN) when it never holds, or never stops holding, in the scan. */
static void change_interval(const prun *r, const size_t *idx, size_t k, const int *holds,
                            double *lo, double *hi)
{
    *lo = *hi = NAN;
    for (size_t j = 1; j < k; j++)
        if (holds[j - 1] && !holds[j]) {
            *lo = r[idx[j - 1]].A;
            *hi = r[idx[j]].A;
            return;
        }
}

/* See paper.h. */
/* One `haff paper`: its inputs, the md runs of each sweep, scratch arrays and the output set. */
typedef struct {
    const char *mddir, *fit_path, *outdir; /* fit_path: where the QI constants are from */
    int argc;
    char **argv;
    const char *frag;        /* the QI constants (scene text) */
    prun *F14, *F5, *GAS, *GAM;
    size_t n14, n5, ngas, ngam;
    size_t nmax, *idx;       /* nmax: room for every run; idx: select_runs' indexes */
    int *holds;              /* per selected run: whether a property holds */
    paper_set set;
} paper_job;

/* Open OUTDIR/name as a member of the job's set, with the provenance header. */
static int job_open(paper_job *p, outf *o, const char *name)
{
    return out_open(&p->set, o, p->outdir, name, p->argc, p->argv);
}

/* runs.csv: every run of figs1-4 and fig5, md against QI and kinetic. */
static int write_runs(paper_job *p)
{
    outf o;
    int rc = job_open(p, &o, "runs.csv");
    if (rc) return rc;
    fprintf(o.f, "# md (lab frame, pooled T) against QI (constants: %s) and kinetic (nothing "
                 "fitted), theory averaged over md's bottom cell (cell0)\n",
            p->fit_path);
    fprintf(o.f, "name,N,f,A,x,md_y_exp,md_y_exp_sem,md_phi_cell0,md_phi_cell0_sem,md_T_cell0,"
                 "md_T_cell0_sem,qi_y_exp,qi_phi_cell0,qi_T_cell0,kinetic_y_exp,kinetic_phi_cell0,"
                 "kinetic_T_cell0\n");
    const prun *sets[2] = {p->F14, p->F5};
    size_t ns[2] = {p->n14, p->n5};
    for (int s = 0; s < 2; s++)
        for (size_t k = 0; k < ns[s]; k++) {
            const prun *r = &sets[s][k];
            const gv_mdrun *R = &r->v[0][0];
            fprintf(o.f, "%s,%ld", gv_esc(R->name), r->N);
            const double v[] = {r->f,        r->A,       r->x,        R->y_exp.mean,
                                R->y_exp.sem, R->rho0.mean, R->rho0.sem, R->T0.mean,
                                R->T0.sem,   r->qi.y_exp, r->qi.rho0,  r->qi.T0,
                                r->kin.y_exp, r->kin.rho0, r->kin.T0};
            for (size_t q = 0; q < sizeof v / sizeof v[0]; q++) csv(o.f, v[q]);
            fputc('\n', o.f);
        }
    return out_close(&o);
}

/* One row of fig1 (g = 0: y_exp), fig2 (1: rho(0), T(0)) or fig6 (2: rho(0)^(-1/3) on x^2). */
static void fig126_row(FILE *f, int g, const prun *r)
{
    const gv_mdrun *R = &r->v[0][0];
    if (g == 0) {
        fprintf(f, "%.8g", r->x);
        dat(f, R->y_exp.mean);
        dat(f, R->y_exp.sem);
        dat(f, r->qi.y_exp);
        dat(f, r->kin.y_exp);
    } else if (g == 1) {
        fprintf(f, "%.8g", r->x);
        const double v[] = {R->rho0.mean, R->rho0.sem, R->T0.mean, R->T0.sem,
                            r->qi.rho0,   r->kin.rho0, r->qi.T0,   r->kin.T0};
        for (size_t q = 0; q < 8; q++) dat(f, v[q]);
    } else {
        double rho = R->rho0.mean;
        fprintf(f, "%.8g", r->x * r->x);
        dat(f, pow(rho, -1.0 / 3));
        dat(f, R->rho0.sem * pow(rho, -4.0 / 3) / 3);
        dat(f, pow(r->qi.rho0, -1.0 / 3));
        dat(f, pow(r->kin.rho0, -1.0 / 3));
    }
    fputc('\n', f);
}

/* fig1.dat, fig2.dat, fig6.dat: N = 50, one block per frequency. */
static int write_fig126(paper_job *p)
{
    static const char *const fname[3] = {"fig1.dat", "fig2.dat", "fig6.dat"};
    static const char *const fhead[3] = {
        "# x md_y_exp sem qi kinetic",
        "# x md_rho0 sem md_T0 sem qi_rho0 kinetic_rho0 qi_T0 kinetic_T0",
        "# x^2 md_rho0^(-1/3) sem qi kinetic"};
    for (int g = 0; g < 3; g++) {
        outf o;
        int rc = job_open(p, &o, fname[g]);
        if (rc) return rc;
        for (int fi = 0; fi < 3; fi++) {
            size_t k = select_runs(p->F14, p->n14, 50, freqs[fi], p->idx);
            fprintf(o.f, "# f = %g Hz, N = 50\n%s\n", freqs[fi], fhead[g]);
            for (size_t q = 0; q < k; q++) fig126_row(o.f, g, &p->F14[p->idx[q]]);
            fprintf(o.f, "\n\n");
        }
        if ((rc = out_close(&o))) return rc;
    }
    return GV_OK;
}

/* fig5.dat: scaled expansion y_exp N/50 (the theory's y_exp H is independent of H, Eq. ts). */
static int write_fig5(paper_job *p)
{
    outf o;
    int rc = job_open(p, &o, "fig5.dat");
    if (rc) return rc;
    static const long Ns[3] = {50, 100, 150};
    for (int ni = 0; ni < 3; ni++) {
        prun *src = ni == 0 ? p->F14 : p->F5;
        size_t k = select_runs(src, ni == 0 ? p->n14 : p->n5, Ns[ni], 100, p->idx);
        fprintf(o.f, "# N = %ld, f = 100 Hz\n# x md_y_exp*N/50 sem qi kinetic\n", Ns[ni]);
        for (size_t q = 0; q < k; q++) {
            const prun *r = &src[p->idx[q]];
            double sc = (double)Ns[ni] / 50;
            fprintf(o.f, "%.8g", r->x);
            dat(o.f, r->v[0][0].y_exp.mean * sc);
            dat(o.f, r->v[0][0].y_exp.sem * sc);
            dat(o.f, r->qi.y_exp * sc);
            dat(o.f, r->kin.y_exp * sc);
            fputc('\n', o.f);
        }
        fprintf(o.f, "\n\n");
    }
    return out_close(&o);
}

/* md's profile block of fig34 at one frequency (pick: the run at that x, or NULL). */
static void fig34_md_block(FILE *f, double freq, double x, const prun *pick)
{
    fprintf(f, "# f = %g Hz, x = %g%s\n# y rho rho_sem T T_sem T_snapshot "
               "T_snapshot_sem T_internal T_internal_sem\n",
            freq, x, pick ? "" : ": no md run");
    if (!pick) fprintf(f, "NaN NaN NaN NaN NaN NaN NaN NaN NaN\n");
    for (size_t c = 0; pick && c < pick->v[0][0].ncell; c++) {
        const gv_mdrun *P = &pick->v[0][0], *I = &pick->v[0][2];
        fprintf(f, "%.8g", P->y[c]);
        const double v[] = {P->rho[c], P->rho_sem[c], P->T[c], P->T_sem[c],
                            P->Ts[c],  P->Ts_sem[c],  c < I->ncell ? I->T[c] : NAN,
                            c < I->ncell ? I->T_sem[c] : NAN};
        for (size_t q = 0; q < 8; q++) dat(f, v[q]);
        fputc('\n', f);
    }
    fprintf(f, "\n\n");
}

/* figs 3 and 4: md's profiles and the closures' at x = 3 and 10. */
static int write_fig34(paper_job *p)
{
    static const double xprof[2] = {3, 10};
    for (int xi = 0; xi < 2; xi++) {
        char nm[64];
        outf o, ot;
        snprintf(nm, sizeof nm, "fig34_x%g.dat", xprof[xi]);
        int rc = job_open(p, &o, nm);
        if (rc) return rc;
        snprintf(nm, sizeof nm, "fig34_theory_x%g.dat", xprof[xi]);
        if ((rc = job_open(p, &ot, nm))) {
            gv_afile_abort(o.af);
            return rc;
        }
        fprintf(ot.f, "# indexes 0-2: kinetic at f = 20, 50, 100; 3-5: qi\n");
        const prun *pick[3] = {NULL, NULL, NULL};
        for (int fi = 0; fi < 3; fi++) {
            size_t k = select_runs(p->F14, p->n14, 50, freqs[fi], p->idx);
            for (size_t q = 0; q < k; q++)
                if (fabs(p->F14[p->idx[q]].x - xprof[xi]) < 1e-9) pick[fi] = &p->F14[p->idx[q]];
            fig34_md_block(o.f, freqs[fi], xprof[xi], pick[fi]);
        }
        for (int cl = 0; cl < 2; cl++)
            for (int fi = 0; fi < 3; fi++) {
                if (pick[fi])
                    theory_profile(ot.f, pick[fi], cl ? haff_closure_qi.name : haff_closure_kinetic.name,
                                   cl ? p->frag : NULL,
                                   cl ? p->fit_path : NULL);
                else
                    fprintf(ot.f, "# no md run\nNaN NaN NaN\n\n\n");
            }
        rc = out_close(&o);
        int rc2 = out_close(&ot);
        if (rc || (rc = rc2)) return rc;
    }
    return GV_OK;
}

/* One interval row of intervals.csv: kind, f, N, md's A interval, the paper's. */
static void interval_row(FILE *f, const char *kind, double freq, long N, double lo, double hi,
                         double plo, double phi)
{
    fprintf(f, "%s,%g,%ld", kind, freq, N);
    csv(f, lo);
    csv(f, hi);
    csv(f, plo);
    csv(f, phi);
    fputc('\n', f);
}

/* intervals.csv's gaseous rows: N = 50 at each f, N = 100 and 150 at f = 100. */
static void gaseous_rows(paper_job *p, FILE *f)
{
    for (int fi = 0; fi < 3; fi++) {
        size_t k = select_runs(p->GAS, p->ngas, 50, freqs[fi], p->idx);
        for (size_t q = 0; q < k; q++) p->holds[q] = p->GAS[p->idx[q]].v[0][0].np_over_n.mean >= 0.1;
        double lo, hi;
        change_interval(p->GAS, p->idx, k, p->holds, &lo, &hi);
        interval_row(f, "gaseous", freqs[fi], 50, lo, hi, paper_gas_A[fi][0], paper_gas_A[fi][1]);
    }
    for (int ni = 0; ni < 2; ni++) {
        long N = ni ? 150 : 100;
        size_t k = select_runs(p->GAM, p->ngam, N, 100, p->idx);
        for (size_t q = 0; q < k; q++) p->holds[q] = p->GAM[p->idx[q]].v[0][0].np_over_n.mean >= 0.1;
        double lo, hi, conv = G_CGS / (4 * M_PI * M_PI * 100 * 100);
        change_interval(p->GAM, p->idx, k, p->holds, &lo, &hi);
        interval_row(f, "gaseous", 100, N, lo, hi, paper_gas_Gamma[ni][0] * conv,
                     paper_gas_Gamma[ni][1] * conv);
    }
}

/* tmax.csv's rows and intervals.csv's tmax_* rows: where T(y)'s local maximum disappears. */
static int tmax_rows(paper_job *p, FILE *f, FILE *ftm)
{
    int rc = GV_OK;
    for (int def = 0; def < 2; def++) /* tmax_snapshot, tmax_pooled */
        for (int fi = 0; fi < 3; fi++) {
            size_t k = select_runs(p->F14, p->n14, 50, freqs[fi], p->idx);
            for (size_t q = 0; q < k; q++) {
                const prun *r = &p->F14[p->idx[q]];
                const gv_mdrun *P = &r->v[0][0];
                p->holds[q] = haff_paper_has_tmax(P->y_lo, P->rho, def ? P->T : P->Ts,
                                                  def ? P->T_sem : P->Ts_sem, P->ncell, P->cell_h);
                if (p->holds[q] < 0) rc = GV_FAIL(GV_ENOMEM, "out of memory");
                fprintf(ftm, "%s,%g,%g,%g,%s,%d\n", gv_esc(P->name), freqs[fi], r->x, r->A,
                        def ? "pooled" : "snapshot", p->holds[q]);
            }
            double lo, hi;
            change_interval(p->F14, p->idx, k, p->holds, &lo, &hi);
            interval_row(f, def ? "tmax_pooled" : "tmax_snapshot", freqs[fi], 50, lo, hi,
                         paper_tmax_A[fi][0], paper_tmax_A[fi][1]);
        }
    return rc;
}

/* intervals.csv's t0_peak rows: the neighbours of the largest T(0) (lab, pooled). */
static void t0_peak_rows(paper_job *p, FILE *f)
{
    for (int fi = 0; fi < 3; fi++) {
        size_t k = select_runs(p->F14, p->n14, 50, freqs[fi], p->idx), best = 0;
        const prun *F = p->F14;
        for (size_t q = 1; q < k; q++)
            if (F[p->idx[q]].v[0][0].T0.mean > F[p->idx[best]].v[0][0].T0.mean) best = q;
        interval_row(f, "t0_peak", freqs[fi], 50, k && best > 0 ? F[p->idx[best - 1]].A : NAN,
                     k && best + 1 < k ? F[p->idx[best + 1]].A : NAN, paper_t0_peak_x / freqs[fi],
                     paper_t0_peak_x / freqs[fi]);
    }
}

/* intervals.csv and tmax.csv. */
static int write_intervals(paper_job *p)
{
    outf o, otm;
    int rc = job_open(p, &o, "intervals.csv");
    if (rc) return rc;
    fprintf(o.f, "# gaseous: scan points of A (cm) between which N_p/N falls through 0.1; tmax_*: "
                 "between which the local maximum of T(y) disappears (lab frame); t0_peak: the "
                 "neighbours of the largest T(0) (lab, pooled); paper: Sec. 4.1-4.2 of arXiv "
                 "cond-mat/9502028 (Gamma intervals and x = 4 converted to A = Gamma g/(4 pi^2 "
                 "f^2) and x/f)\n");
    fprintf(o.f, "kind,f,N,A_low,A_high,paper_low,paper_high\n");
    gaseous_rows(p, o.f);
    if ((rc = job_open(p, &otm, "tmax.csv"))) {
        gv_afile_abort(o.af);
        return rc;
    }
    fprintf(otm.f, "# 1: T(y) has a local maximum in the bed (lab frame; the rule at the top "
                   "of haff/analysis/paper.c)\nname,f,x,A,definition,local_max\n");
    rc = tmax_rows(p, o.f, otm.f);
    t0_peak_rows(p, o.f);
    if (rc) {
        gv_afile_abort(o.af);
        gv_afile_abort(otm.af);
        return rc;
    }
    rc = out_close(&o);
    int rc2 = out_close(&otm);
    return rc ? rc : rc2;
}

/* t0_peak.csv: the x of the largest T(0) in every frame and temperature. */
static int write_t0_peak(paper_job *p)
{
    outf o;
    int rc = job_open(p, &o, "t0_peak.csv");
    if (rc) return rc;
    fprintf(o.f, "# x of the largest T(0) (bottom cell [0, cell_h)) on the x grid of Figs. 1-4, "
                 "N = 50; rises/decays: T(0) at the peak exceeds the first/last x's by more "
                 "than 2 combined sem (the paper: rises, peaks near x = 4, then decays)\n");
    fprintf(o.f, "f,frame,temperature,x_peak,T0_peak,T0_peak_sem,rises,decays\n");
    const prun *F = p->F14;
    for (int fr = 0; fr < 2; fr++)
        for (int t = 0; t < 3; t++)
            for (int fi = 0; fi < 3; fi++) {
                size_t k = select_runs(p->F14, p->n14, 50, freqs[fi], p->idx), best = 0;
                const size_t *ix = p->idx;
                if (!k) continue;
                for (size_t q = 1; q < k; q++)
                    if (F[ix[q]].v[fr][t].T0.mean > F[ix[best]].v[fr][t].T0.mean) best = q;
                gv_ms pk = F[ix[best]].v[fr][t].T0, a = F[ix[0]].v[fr][t].T0,
                      z = F[ix[k - 1]].v[fr][t].T0;
                int rises = best > 0 && pk.mean - a.mean > 2 * sqrt(pk.sem * pk.sem + a.sem * a.sem);
                int decays = best + 1 < k &&
                             pk.mean - z.mean > 2 * sqrt(pk.sem * pk.sem + z.sem * z.sem);
                fprintf(o.f, "%g,%s,%s", freqs[fi], frame_name[fr], temp_name[t]);
                csv(o.f, F[ix[best]].x);
                csv(o.f, pk.mean);
                csv(o.f, pk.sem);
                fprintf(o.f, ",%d,%d\n", rises, decays);
            }
    return out_close(&o);
}

/* The fluidised runs at f = 100 with x in [lo, hi] (figs1-4 and fig5): md's y_exp (src 0) or
 * the kinetic closure's (src 1), weighted by md's relative sem. *m gets how many. */
static void scaling_points(const paper_job *p, int src, double lo, double hi, double *xs,
                           double *Nv, double *yv, double *sv, size_t *m)
{
    const prun *sets[2] = {p->F14, p->F5};
    size_t ns[2] = {p->n14, p->n5};
    *m = 0;
    for (int s = 0; s < 2; s++)
        for (size_t k = 0; k < ns[s]; k++) {
            const prun *r = &sets[s][k];
            const gv_mdrun *R = &r->v[0][0];
            if (fabs(r->f - 100) > 1e-9 || r->x < lo || r->x > hi || !haff_mdrun_fluidised(R))
                continue;
            double y = src ? r->kin.y_exp : R->y_exp.mean;
            if (!(y > 0)) continue;
            xs[*m] = r->x;
            Nv[*m] = (double)r->N;
            yv[*m] = y;
            /* the theory has no sem: md's relative sem weights it alike */
            sv[*m] = src ? R->y_exp.sem / R->y_exp.mean * y : R->y_exp.sem;
            (*m)++;
        }
}

/* scaling.csv: y_exp = C x^alpha N^-beta over x <= 2 and x >= 3, md and kinetic. */
static int write_scaling(paper_job *p)
{
    outf o;
    int rc = job_open(p, &o, "scaling.csv");
    if (rc) return rc;
    fprintf(o.f, "# y_exp = C x^alpha N^-beta, weighted least squares in logs (sems floored at "
                 "1%%, errors scaled by sqrt(chi2/dof) when above 1), fluidised runs (y_exp > 2 "
                 "sem) at f = 100 Hz; qi: Eq. (ts) of arXiv cond-mat/9502028; published 2D "
                 "alpha range as summarised by Yang and Candela, arXiv cond-mat/0001115\n");
    fprintf(o.f, "source,x_min,x_max,points,alpha,alpha_se,beta,beta_se,chi2_dof,qi_alpha,"
                 "qi_beta,published_alpha_low,published_alpha_high\n");
    static const double ranges[2][2] = {{0, 2}, {3, 1e9}};
    size_t n = p->nmax;
    double *xs = malloc(n * sizeof *xs), *Nv = malloc(n * sizeof *Nv), *yv = malloc(n * sizeof *yv),
           *sv = malloc(n * sizeof *sv);
    if (!xs || !Nv || !yv || !sv) rc = GV_FAIL(GV_ENOMEM, "out of memory");
    for (int src = 0; !rc && src < 2; src++)
        for (int rg = 0; rg < 2; rg++) {
            size_t m;
            scaling_points(p, src, ranges[rg][0], ranges[rg][1], xs, Nv, yv, sv, &m);
            double res[5];
            int frc = haff_paper_fit_scaling(xs, Nv, yv, sv, m, res);
            fprintf(o.f, "%s,%g,", src ? haff_closure_kinetic.name : "md", ranges[rg][0]);
            if (ranges[rg][1] < 1e8) fprintf(o.f, "%g", ranges[rg][1]);
            fprintf(o.f, ",%zu", m);
            for (int q = 0; q < 5; q++) csv(o.f, frc ? NAN : res[q]);
            fprintf(o.f, ",2,1,1.3,1.5\n");
        }
    free(xs);
    free(Nv);
    free(yv);
    free(sv);
    if (rc) {
        gv_afile_abort(o.af);
        return rc;
    }
    return out_close(&o);
}

/* Everything checked before any work: the runs of the four sweeps (at least one), the output
 * directory (made) and every output path in it; then the scratch arrays. */
static int paper_inputs(paper_job *p)
{
    int rc;
    if ((rc = read_set(p->mddir, "figs1-4", &p->F14, &p->n14)) ||
        (rc = read_set(p->mddir, "fig5", &p->F5, &p->n5)) ||
        (rc = read_set(p->mddir, "gaseous", &p->GAS, &p->ngas)) ||
        (rc = read_set(p->mddir, "gamma", &p->GAM, &p->ngam)))
        return rc;
    if (p->n14 + p->n5 + p->ngas + p->ngam == 0)
        return GV_FAIL(GV_EINVAL, "--md %s: no md run in its figs1-4, fig5, gaseous or gamma "
                                  "(laid out as data/md/runs)", gv_esc(p->mddir));
    if ((rc = gv_mkdir(p->outdir))) return rc;
    for (size_t k = 0; k < PAPER_NFILES; k++) { /* every output, before any work */
        char probe[4200];
        snprintf(probe, sizeof probe, "%s/%s", p->outdir, paper_files[k]);
        if ((rc = gv_check_output_path(probe, "-o"))) return rc;
    }
    p->nmax = p->n14 + p->n5 + p->ngas + p->ngam + 1;
    p->idx = malloc(p->nmax * sizeof *p->idx);
    p->holds = malloc(p->nmax * sizeof *p->holds);
    return p->idx && p->holds ? GV_OK : GV_FAIL(GV_ENOMEM, "out of memory");
}

/* The closures on every run of figs1-4 and fig5. */
static void paper_solve(paper_job *p)
{
    prun *sets[2] = {p->F14, p->F5};
    size_t ns[2] = {p->n14, p->n5};
    for (int s = 0; s < 2; s++)
        for (size_t k = 0; k < ns[s]; k++) {
            prun *r = &sets[s][k];
            haff_compare_solve(&r->v[0][0], haff_closure_qi.name, p->frag, p->fit_path, NULL, 0,
                               &r->qi);
            haff_compare_solve(&r->v[0][0], haff_closure_kinetic.name, NULL, NULL, NULL, 0,
                               &r->kin);
            r->solved = 1;
        }
}

/* The writers of the output set, in order. */
static int (*const paper_writers[])(paper_job *) = {write_runs,      write_fig126, write_fig5,
                                                    write_fig34,     write_intervals,
                                                    write_t0_peak,   write_scaling};

/* See paper.h. */
int haff_paper_write(const haff_paper_input *in, size_t nruns[4])
{
    paper_job p;
    memset(&p, 0, sizeof p);
    p.mddir = in->mddir;
    p.fit_path = in->frag_origin;
    p.outdir = in->outdir;
    p.frag = in->frag;
    p.argc = in->argc;
    p.argv = in->argv;
    int rc = paper_inputs(&p);
    if (!rc) {
        paper_solve(&p);
        for (size_t w = 0; !rc && w < sizeof paper_writers / sizeof *paper_writers; w++)
            rc = paper_writers[w](&p);
        if (!rc) rc = set_commit(&p.set);
        set_abort(&p.set); /* the one cleanup: nothing of a failed set is left */
    }
    nruns[0] = p.n14, nruns[1] = p.n5, nruns[2] = p.ngas, nruns[3] = p.ngam;
    free(p.idx);
    free(p.holds);
    free_set(p.F14, p.n14);
    free_set(p.F5, p.n5);
    free_set(p.GAS, p.ngas);
    free_set(p.GAM, p.ngam);
    return rc;
}
