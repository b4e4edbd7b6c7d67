/* cmd_fit.c: `haff fit --closure NAME`: parse (the closures it fits are found through the
 * registry, fit_methods), read the md runs, fit, emit. The least squares, the theory of both
 * closures and the invariance of the haff closure under equal t, sqrt(r/gamma), r d/a are in
 * fit.c / fit.h. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "gv_error.h"
#include "gv_keys.h"
#include "gv_mdrun.h"
#include "gv_opt.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "gv_util.h"
#include "compare.h"
#include "bed.h"
#include "commands.h"
#include "cmd_fit.h"
#include "fit.h"
#include "haff_solve.h"

/* The fit point of a run: its scene's bed for the closure, with the constants left to the
 * fit. */
static int fit_point_of(const gv_mdrun *run, const char *closure, haff_fit_point *q)
{
    gv_scene *sc = haff_scene_alloc();
    if (!sc) return GV_ENOMEM;
    haff_request rq;
    int rc = gv_mdrun_apply_scene(run, sc);
    if (!rc) rc = gv_scene_set(sc, "closure", closure, "haff fit");
    if (!rc) rc = haff_request_from_scene(sc, &rq);
    gv_scene_free(sc);
    if (rc) return rc;
    memset(q, 0, sizeof *q);
    q->p = haff_qi_params_of(&rq.model);
    q->rq = rq;
    q->phi_rest = rq.model.phi_rest;
    q->lo = run->bottom_lo < 0 ? 0 : run->bottom_lo;
    q->hi = run->bottom_hi;
    q->phi0 = run->rho0.mean;
    q->phi0_sem = run->rho0.sem;
    q->T0 = run->T0.mean;
    q->T0_sem = run->T0.sem;
    q->yexp = run->y_exp.mean;
    q->yexp_sem = run->y_exp.sem;
    if (!(q->phi_rest > 0))
        return GV_FAIL(GV_EINVAL, "%s: no phi_rest for the run's bed", run->dir);
    return GV_OK;
}

/* The scene constants (t, r, gamma, a) of a fit on a bed of diameter d: qi r = 1 (a capped at
 * the key's 1e6: r d/a below d 1e-6 is a wall term of zero to the fit's precision), haff
 * haff_fit_haff_constants (exact for any c). */
static void scene_constants(int haff, const haff_fit_result *b, double d, double k[4])
{
    if (haff) {
        haff_fit_haff_constants(b->t, b->lambda, b->c, d, k);
        return;
    }
    k[0] = b->t;
    k[1] = 1;
    k[2] = 1 / (b->lambda * b->lambda);
    k[3] = d / b->c < 1e6 ? d / b->c : 1e6;
}

/* Whether every run of pts has a haff solution at the constants v (stops at the first that
 * has none); *k counts those that have one when count is set (all are then tried). */
static int solvable(const haff_fit_point *pts, size_t n, const double v[3], int count, size_t *k)
{
    *k = 0;
    for (size_t i = 0; i < n; i++) {
        double a, b, c;
        if (haff_fit_theory_haff(&pts[i], v[0], v[1], v[2], &a, &b, &c) == GV_OK)
            (*k)++;
        else if (!count)
            return 0;
    }
    return *k == n;
}

/* The haff fit's start from the QI fit v: the haff closure has no solution for small r d/a
 * (on the N = 50 bed below ~3e-3 cm at x = 3: its initial guess, the QI profile, puts the
 * plate's temperature above what the plate can heat, (1 + e_w) x^2/(1 - e_w), and KINSOL
 * fails from it), where the QI fit often ends (md's T0 at that bound). If some runs have no
 * solution at v, c is raised to the first of d 10^(k/2), k = -8 ... 0, above it at which every
 * run has one (or else, t and l/d kept, the one at which most runs have one). */
static void start_c(const haff_fit_point *pts, size_t n, double v[3])
{
    size_t k;
    if (solvable(pts, n, v, 0, &k)) return;
    double c0 = v[2], d = pts[0].p.d;
    for (int j = -8; j <= 0; j++) {
        double w[3] = {v[0], v[1], d * pow(10, 0.5 * j)};
        if (w[2] > c0 && solvable(pts, n, w, 0, &k)) {
            v[2] = w[2];
            return;
        }
    }
    size_t best;
    solvable(pts, n, v, 1, &best);
    for (int j = -8; j <= 0; j++) {
        double w[3] = {v[0], v[1], d * pow(10, 0.5 * j)};
        if (w[2] > c0 && !solvable(pts, n, w, 1, &k) && k > best) {
            best = k;
            v[2] = w[2];
        }
    }
}

/* A run's identity for the fit: md's run identity (every parameter as run and the number of
 * runs: the same trajectory) and the scene keys the run records as set, which haff applies
 * to the bed (gv_mdrun_apply_scene). The same run given twice, copied, hard-linked or written
 * again by md (other dates, other bytes) is the same run; one whose recorded scene differs
 * is another bed. */
static uint64_t run_digest(const gv_mdrun *R)
{
    uint64_t h = gv_fnv1a64(R->identity, strlen(R->identity), GV_FNV1A64_INIT);
    for (size_t i = 0; i < R->nparam; i++) {
        h = gv_fnv1a64("\n", 1, gv_fnv1a64(R->key[i], strlen(R->key[i]), h));
        h = gv_fnv1a64("=", 1, gv_fnv1a64(R->value[i], strlen(R->value[i]), h));
    }
    return h;
}

/* Every run counted once: a run of the same identity as an earlier one (run_digest) is
 * dropped with a warning on stderr. */
static int dedupe_runs(gv_mdrun *runs, size_t *n)
{
    uint64_t *h = malloc((*n ? *n : 1) * sizeof *h);
    if (!h) return GV_FAIL(GV_ENOMEM, "out of memory");
    size_t k = 0;
    for (size_t r = 0; r < *n; r++) {
        size_t j = 0;
        h[k] = run_digest(&runs[r]);
        while (j < k && h[j] != h[k]) j++;
        if (j < k) {
            fprintf(stderr, "haff: warning: %s is the same run as %s (the same run identity "
                            "%s and recorded scene): counted once\n",
                    gv_esc(runs[r].dir), gv_esc(runs[j].dir), runs[r].identity);
            gv_mdrun_free(&runs[r]);
            continue;
        }
        runs[k++] = runs[r];
    }
    *n = k;
    free(h);
    return GV_OK;
}

/* A fitted run must carry md's sems (its weights): one without (a single md run) is refused
 * unless --allow-missing-sem, which weights it by the 1% floor. */
static int check_sems(const gv_mdrun *R, int allow)
{
    const gv_ms v[3] = {R->rho0, R->T0, R->y_exp};
    static const char *name[3] = {"phi_cell0", "T_cell0", "y_exp"};
    for (int q = 0; q < 3; q++)
        if (!isfinite(v[q].sem) && !allow)
            return GV_FAIL(GV_EINVAL, "fit: %s has no sem of %s (a single md run?): its weight "
                                      "is undefined; --allow-missing-sem weights it by 1%% of "
                                      "the value",
                           gv_esc(R->dir), name[q]);
    return GV_OK;
}

/* A parameter the data do not resolve: GSL's covariance zeroes the standard error of a
 * dependent column, and one larger than 1000 times the value leaves it undetermined. Its
 * standard error becomes NAN (null); returns 1 if so. */
static int unresolved(double v, double *se)
{
    if (isfinite(*se) && *se > 0 && *se <= 1e3 * fabs(v)) return 0;
    if (isnan(*se)) return 0; /* undefined for other reasons (held at the edge, not fitted) */
    *se = NAN;
    return 1;
}

/* "v +- se unit" of a fitted constant, or "v unit (unresolved by the data)" */
static const char *fmt_param(char *buf, size_t n, double v, double se, int unres, const char *unit)
{
    if (unres)
        snprintf(buf, n, "%.6g%s (unresolved by the data)", v, unit);
    else if (isfinite(se))
        snprintf(buf, n, "%.6g +- %.2g%s", v, se, unit);
    else
        snprintf(buf, n, "%.6g%s", v, unit);
    return buf;
}

/* The fitted constants as a scene fragment: the provenance ('#' lines: version, libraries,
 * date, the command) and then `text`, written atomically. */
static int save_fragment(const char *path, int argc, char **argv, const char *text)
{
    gv_afile *af = gv_afile_open(path);
    if (!af) return GV_EIO;
    FILE *f = gv_afile_stream(af);
    gv_provenance pv = {"haff fit", argc, argv, NULL, 0};
    gv_provenance_write_csv(f, &pv);
    fputs(text, f);
    if (ferror(f)) {
        gv_afile_abort(af);
        return GV_FAIL(GV_EIO, "error writing %s", gv_esc(path));
    }
    return gv_afile_commit(af);
}

/* The closures haff fit fits (of those with Haff's constants), and how: found through the
 * registry by their tables, named by them. */
typedef struct {
    const haff_closure *cl;
    const char *label; /* the head's name of the constants */
    int solves;        /* 1: every residual solves the closure (haff_fit_haff); 0: qi_exact.h */
    const char *help;  /* its part of the --closure help */
} fit_method;

static const fit_method fit_methods[] = {
    {&haff_closure_qi, "QI", 0,
     "the QI theory in closed form (qi_exact.h): a fraction of a second."},
    {&haff_closure_haff, "haff-closure", 1,
     "Haff's equations with the exact density law (haff solve --closure haff): every residual "
     "solves the run's scene, like haff compare; started from the QI fit (the haff closure "
     "tends to QI as x -> 0)."},
};
#define NMETHODS (sizeof fit_methods / sizeof fit_methods[0])

/* The fit method of closure cl, or NULL: haff fit does not fit it. */
static const fit_method *fit_method_of(const haff_closure *cl)
{
    for (size_t k = 0; cl && k < NMETHODS; k++)
        if (fit_methods[k].cl == cl) return &fit_methods[k];
    return NULL;
}

/* See cmd_fit.h. */
const char *haff_fit_closures(char *buf, size_t len, const char *sep)
{
    size_t n = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < haff_closure_count() && n < len; i++)
        if (fit_method_of(haff_closure_at(i)))
            n += (size_t)snprintf(buf + n, len - n, "%s%s", n ? sep : "", haff_closure_at(i)->name);
    return buf;
}

/* The --closure option's value name ("qi|haff") and help (each fitted closure's part, then
 * what they share), built once from the registry and fit_methods. */
static char closure_arg[128], closure_help[1536];

static void closure_texts(void)
{
    if (closure_arg[0]) return;
    haff_fit_closures(closure_arg, sizeof closure_arg, "|");
    size_t n = 0;
    for (size_t i = 0; i < haff_closure_count() && n < sizeof closure_help; i++) {
        const fit_method *m = fit_method_of(haff_closure_at(i));
        if (m)
            n += (size_t)snprintf(closure_help + n, sizeof closure_help - n, "%s: %s ",
                                  m->cl->name, m->help);
    }
    if (n < sizeof closure_help)
        snprintf(closure_help + n, sizeof closure_help - n,
                 "A run on which the closure finds no solution at the start is named with the "
                 "reason and left out. Where the fit runs into constants at which the closure "
                 "has no solution (small r d/a) with chi^2 still falling, r d/a is held at that "
                 "edge and reported as such (at_edge), t and l/d fitted there. Seconds to a "
                 "minute (each solve takes milliseconds, more near the edge)");
}

/* One fit: the runs read, the points fitted, the result and what is reported of it. */
typedef struct {
    gv_mdrun *runs;
    size_t nruns, nread;   /* after and before duplicates are dropped */
    haff_fit_point *pts;   /* the fitted points (npts) */
    haff_fit_point *all;   /* the point of every run */
    size_t *prun;          /* the run of each fitted point */
    haff_fit_excl *ex;     /* haff: a fitted point left out, and why */
    char (*err)[300];      /* per run: why the fitted theory has no value */
    size_t npts;
    haff_fit_result best, qi;
    double hstart[3];      /* haff: the start */
    int hstart_qi;         /* haff: the start is the QI fit */
    int unres[3];          /* t, l/d, r d/a not resolved by the data */
    double seconds, d, kc[4], x_leave;
} fit_job;

/* --md DIR: one more run directory (o->mdpaths has room for argc). */
static int fit_md(void *dest, const char *name, const char *v)
{
    (void)name;
    haff_fit_args *o = dest;
    o->mdpaths[o->nmd++] = (char *)v;
    return GV_OK;
}

#define FIT_NOPT 7
/* haff fit's options, into o (the parser's and the help's one table). */
static void fit_table(haff_fit_args *o, gv_opt opts[FIT_NOPT])
{
    closure_texts();
    const gv_opt t[FIT_NOPT] = {
        {"--closure", NULL, GV_OPT_TEXT, &o->closure, 0, 0, 0, NULL, closure_arg, closure_help},
        {"--md", NULL, GV_OPT_CALL, o, 0, 0, 0, fit_md, "DIR",
         "an md run directory, or a directory of them (repeatable)"},
        {"--x-max", NULL, GV_OPT_REAL, &o->xmax, 0, HUGE_VAL, GV_OPT_LO_CLOSED | GV_OPT_HI_OPEN,
         NULL, "X", "fit the runs with x <= X (default 3)"},
        {"--x-min", NULL, GV_OPT_REAL, &o->xmin, 0, HUGE_VAL, GV_OPT_LO_CLOSED | GV_OPT_HI_OPEN,
         NULL, "X", "fit the runs with x >= X (default 0)"},
        {"--allow-missing-sem", NULL, GV_OPT_FLAG, &o->allow_nosem, 0, 0, 0, NULL, NULL,
         "fit runs without sems too, weighted by 1% of the value"},
        {"--save", NULL, GV_OPT_TEXT, &o->save, 0, 0, 0, NULL, "FILE",
         "the constants as a scene fragment for haff solve --scene (qi: t, r = 1, gamma, a "
         "for the runs' d; haff: closure = haff, t, r, gamma, a for the runs' d, the largest "
         "of r, gamma, a = 1)"},
        {"--json", NULL, GV_OPT_FLAG, &o->json, 0, 0, 0, NULL, NULL,
         "one JSON object: closure, t, lambda, c with their _se (null if undefined or "
         "unresolved), unresolved [names], weights, runs_read, duplicates, chi2_dof, dof, "
         "fitted_runs, x_leaves_md, seconds, iterations, at_edge, constants {t, r, gamma, a} "
         "(the scene's), excluded [{name, reason}], runs [{name, x, phi_cell0, T_cell0, y_exp, "
         "outside_2sem, fitted, error (no solution)}]; haff also start {t, lambda, c}, c_edge, "
         "no_solution_evals"},
    };
    memcpy(opts, t, sizeof t);
}

static void fit_usage(FILE *out)
{
    char names[128];
    fprintf(out,
            "usage: haff fit --closure %s --md DIR [--md DIR ...] [--x-max X] [--x-min X]\n"
            "                [--allow-missing-sem] [--save FILE] [--json]\n"
            "\n"
            "Fits Haff's undetermined constants to md runs: t, lambda = l/d = sqrt(r/gamma)\n"
            "and c = r d/a (cm), the combinations both the QI and the haff closure depend on,\n"
            "to md's bottom-cell area fraction and mass-weighted T and to y_exp, weighted by\n"
            "md's sems (floored at 1%%), with GSL's gsl_multifit_nlinear; the runs with x in\n"
            "[x-min, x-max] (default [0, 3]) whose y_exp exceeds twice its sem (fluidised) are\n"
            "fitted. Prints the constants with standard errors, chi^2 per degree of freedom,\n"
            "every run's md values against the fitted theory (all x), and the smallest x at\n"
            "which the fitted theory leaves md's error bars (2 sem in any of the three).\n"
            "A run is counted once: one whose fields.csv and summary.json are those of an\n"
            "earlier one (given twice, copied, hard-linked) is dropped with a warning. A\n"
            "fitted run without sems (a single md run) is refused: its weight is undefined.\n"
            "A constant the data do not resolve (standard error 0 or over 1000 times the\n"
            "value) is reported without a standard error (null), with a warning.\n"
            "\n",
            haff_fit_closures(names, sizeof names, "|"));
    haff_fit_args o;
    gv_opt opts[FIT_NOPT];
    fit_table(&o, opts);
    gv_opt_help(out, opts, FIT_NOPT);
    fprintf(out,
            "\n"
            "Exit status: 0; 2 for bad input (an option, an unreadable md run, fewer than 2\n"
            "runs to fit, or with a solution); 1 if the fit does not converge.\n");
}

/* See cmd_fit.h. */
int haff_fit_parse(int argc, char **argv, haff_fit_args *o, int *help)
{
    *o = (haff_fit_args){.xmax = 3, .xmin = 0};
    *help = 0;
    if (!(o->mdpaths = calloc((size_t)argc, sizeof *o->mdpaths)))
        return GV_FAIL(GV_ENOMEM, "out of memory");
    gv_opt opts[FIT_NOPT];
    fit_table(o, opts);
    int rc = gv_opt_parse(argc, argv, 2, opts, FIT_NOPT, "haff fit", NULL, NULL, help);
    if (rc || *help) return rc;
    const fit_method *m = o->closure ? fit_method_of(haff_closure_find(o->closure)) : NULL;
    if (!m) {
        char names[256];
        if (o->closure)
            return GV_FAIL(GV_EINVAL, "--closure '%s': haff fit fits %s", o->closure,
                           haff_fit_closures(names, sizeof names, " or "));
        return GV_FAIL(GV_EINVAL, "haff fit needs --closure %s",
                       haff_fit_closures(names, sizeof names, " or --closure "));
    }
    o->cl = m->cl;
    o->solves = m->solves;
    if (o->nmd == 0) return GV_FAIL(GV_EINVAL, "haff fit needs --md DIR (see haff fit --help)");
    if (!(o->xmax > o->xmin))
        return GV_FAIL(GV_EINVAL, "--x-max %g must exceed --x-min %g", o->xmax, o->xmin);
    return o->save ? gv_check_output_path(o->save, "--save") : GV_OK;
}

void haff_fit_args_free(haff_fit_args *a)
{
    free(a->mdpaths);
    a->mdpaths = NULL;
}

/* The md runs (each once) and the points to fit: the fluidised runs with x in range. */
static int fit_load(const haff_fit_args *o, fit_job *j)
{
    int rc = haff_read_mdruns(o->mdpaths, o->nmd, &j->runs, &j->nruns);
    j->nread = j->nruns;
    if (rc || (rc = dedupe_runs(j->runs, &j->nruns))) return rc;
    size_t cap = j->nruns ? j->nruns : 1;
    j->pts = calloc(cap, sizeof *j->pts);
    j->all = calloc(cap, sizeof *j->all);
    j->prun = calloc(cap, sizeof *j->prun);
    j->ex = calloc(cap, sizeof *j->ex);
    j->err = calloc(cap, sizeof *j->err);
    if (!j->pts || !j->all || !j->prun || !j->ex || !j->err)
        return GV_FAIL(GV_ENOMEM, "out of memory");
    for (size_t r = 0; r < j->nruns && !rc; r++) {
        const gv_mdrun *R = &j->runs[r];
        rc = fit_point_of(R, o->cl->name, &j->all[r]);
        if (!rc && R->x >= o->xmin && R->x <= o->xmax && haff_mdrun_fluidised(R) &&
            !(rc = check_sems(R, o->allow_nosem))) {
            j->prun[j->npts] = r;
            j->pts[j->npts++] = j->all[r];
        }
    }
    if (!rc && j->npts < 2)
        rc = GV_FAIL(GV_EINVAL, "fit: %zu fluidised md runs with x in [%g, %g]; at least 2 are "
                                "needed", j->npts, o->xmin, o->xmax);
    return rc;
}

/* The QI starts: the constants at 1 (c = d), then a spread. */
static const double qi_starts[4][3] = {{1, 1, 0.2}, {0.3, 3, 0.05}, {3, 0.3, 1}, {1, 5, 0.5}};

/* The haff fit's start: the QI fit (its r d/a raised where the closure has no solution there,
 * start_c), or, if the closure has solutions for more runs at one of the QI starts, that. */
static void haff_start(fit_job *j, int have_qi)
{
    double cand[5][3];
    int ncand = 0;
    if (have_qi) {
        cand[0][0] = j->qi.t, cand[0][1] = j->qi.lambda, cand[0][2] = j->qi.c;
        start_c(j->pts, j->npts, cand[0]);
        ncand = 1;
    }
    for (int s = 0; s < 4; s++, ncand++)
        for (int k = 0; k < 3; k++) cand[ncand][k] = qi_starts[s][k];
    size_t nbest = 0, m;
    int ibest = 0;
    if (!have_qi || !solvable(j->pts, j->npts, cand[0], 0, &m)) {
        for (int s = 0; s < ncand && nbest < j->npts; s++) {
            solvable(j->pts, j->npts, cand[s], 1, &m);
            if (m > nbest) nbest = m, ibest = s;
        }
    }
    for (int k = 0; k < 3; k++) j->hstart[k] = cand[ibest][k];
    j->hstart_qi = have_qi && ibest == 0;
}

/* The fit: QI from its starts, keeping the best converged one; haff from haff_start. Then
 * the constants the data do not resolve (a warning each) and the scene's t, r, gamma, a. */
static int fit_compute(const haff_fit_args *o, fit_job *j)
{
    double t_start = gv_now();
    int have = 0;
    for (int s = 0; s < 4; s++) {
        haff_fit_result fr;
        if (haff_fit_qi(j->pts, j->npts, qi_starts[s], &fr) == GV_OK && (!have || fr.chi2 < j->qi.chi2)) {
            j->qi = fr;
            have = 1;
        }
    }
    if (!o->solves) {
        j->best = j->qi;
    } else {
        haff_start(j, have);
        int r2 = haff_fit_haff(j->pts, j->npts, j->hstart, &j->best, j->ex);
        if (r2 != GV_OK) {
            if (r2 == GV_EINVAL) /* too few runs with a solution: which, and why */
                for (size_t k = 0; k < j->npts; k++)
                    if (j->ex[k].excluded)
                        fprintf(stderr, "haff: left out: %s: %s\n",
                                gv_esc(j->runs[j->prun[k]].name), gv_esc(j->ex[k].why));
            return r2 == GV_EINVAL ? r2
                                   : GV_FAIL(GV_ECONV, "fit: the haff fit did not converge (%s)",
                                             gv_errmsg());
        }
        have = 1;
    }
    if (!have) return GV_FAIL(GV_ECONV, "fit: no start converged (%s)", gv_errmsg());
    j->seconds = gv_now() - t_start;
    haff_fit_result *b = &j->best;
    j->unres[0] = unresolved(b->t, &b->t_se);
    j->unres[1] = unresolved(b->lambda, &b->lambda_se);
    j->unres[2] = b->at_edge ? 0 : unresolved(b->c, &b->c_se);
    static const char *pname[3] = {"t", "l/d", "r d/a"};
    for (int k = 0; k < 3; k++)
        if (j->unres[k])
            fprintf(stderr, "haff: warning: fit: %s is not resolved by the data (its standard "
                            "error is 0 or over 1000 times its value): reported without one\n",
                    pname[k]);
    j->d = j->pts[0].p.d;
    scene_constants(o->solves, b, j->d, j->kc);
    return GV_OK;
}

/* The readable head: the runs fitted, the weights, the constants, chi^2, the table's head. */
static void print_head(const haff_fit_args *o, const fit_job *j)
{
    const haff_fit_result *b = &j->best;
    const char *cname = o->cl->name;
    printf("haff fit: %s constants from %zu md runs with x in [%g, %g] (of %zu read%s)\n",
           fit_method_of(o->cl)->label, b->fitted ? b->fitted : j->npts, o->xmin, o->xmax,
           j->nread, j->nread > j->nruns ? ", duplicates counted once" : "");
    printf("  weights: 1/sem^2, md's sem over its runs, floored at 1%% of the value%s\n",
           o->allow_nosem ? " (also where a run has none: --allow-missing-sem)" : "");
    if (o->solves)
        printf("  start: t = %.6g, l/d = %.6g, r d/a = %.4g cm (%s)\n", j->hstart[0],
               j->hstart[1], j->hstart[2],
               !j->hstart_qi              ? "a QI start: the haff closure solves more runs"
               : j->hstart[2] != j->qi.c ? "the QI fit, r d/a raised to where the closure solves"
                                          : "the QI fit");
    char pb[2][96];
    printf("  t        = %s\n", fmt_param(pb[0], sizeof pb[0], b->t, b->t_se, j->unres[0], ""));
    printf("  l/d      = %s   (sqrt(r/gamma))\n",
           fmt_param(pb[1], sizeof pb[1], b->lambda, b->lambda_se, j->unres[1], ""));
    if (b->at_edge)
        printf("  r d/a    = %.6g cm   (held: the edge of the closure's solutions, met at "
               "%.4g cm)\n", b->c, b->c_edge);
    else
        printf("  r d/a    = %s%s\n", fmt_param(pb[0], sizeof pb[0], b->c, b->c_se, j->unres[2], " cm"),
               j->unres[2] || b->c < 3 * b->c_se || b->c < 1e-6 * j->d
                   ? ": consistent with 0, the wall's conduction term is not resolved"
                   : "");
    printf("  chi^2/dof = %.4g (%zu dof), %d iterations, %.3g s\n", b->chi2_dof, b->dof,
           b->iterations, j->seconds);
    if (b->at_edge)
        printf("  at the edge: chi^2 still falls where the haff closure has no solution (%ld\n"
               "  trial points of the fit), so r d/a is held at the edge and t, l/d are\n"
               "  fitted there: r d/a is an upper bound, not an optimum, and t, l/d are\n"
               "  conditional on it\n", b->no_solution_evals);
    for (size_t k = 0; k < j->npts; k++)
        if (j->ex[k].excluded)
            printf("  left out: %s: %s\n", gv_esc(j->runs[j->prun[k]].name), gv_esc(j->ex[k].why));
    printf("%-18s %6s %20s %9s %20s %9s %20s %9s\n", "run", "x", "md phi_cell0", cname,
           "md T_cell0", cname, "md y_exp", cname);
}

/* Run r's row: md against the fitted theory, as a JSON entry of jr or a table line. */
static void run_row(const haff_fit_args *o, fit_job *j, size_t r, int ok, const double t[3], int out2,
                    cJSON *jr)
{
    const gv_mdrun *R = &j->runs[r];
    if (o->json) {
        int left_out = 0;
        for (size_t k = 0; k < j->npts; k++)
            if (j->prun[k] == r && j->ex[k].excluded) left_out = 1;
        cJSON *e = cJSON_CreateObject();
        if (!e) return;
        cJSON_AddStringToObject(e, "name", R->name);
        cJSON_AddNumberToObject(e, "x", R->x);
        haff_json_num_or_null(e, "phi_cell0", t[0]);
        haff_json_num_or_null(e, "T_cell0", t[1]);
        haff_json_num_or_null(e, "y_exp", t[2]);
        cJSON_AddBoolToObject(e, "outside_2sem", out2);
        cJSON_AddBoolToObject(e, "fitted", haff_mdrun_fluidised(R) && R->x >= o->xmin &&
                                               R->x <= o->xmax && !left_out);
        if (!ok) cJSON_AddStringToObject(e, "error", j->err[r]);
        cJSON_AddItemToArray(jr, e);
        return;
    }
    char m[3][40], th[3][24];
    gv_ms v[3] = {R->rho0, R->T0, R->y_exp};
    for (int q = 0; q < 3; q++) {
        haff_fmt_ms(m[q], sizeof m[q], v[q]);
        if (ok && isfinite(t[q]))
            snprintf(th[q], sizeof th[q], "%.4g", t[q]);
        else
            snprintf(th[q], sizeof th[q], "-");
    }
    printf("%-18s %6.3g %20s %9s %20s %9s %20s %9s%s\n", gv_esc(R->name), R->x, m[0], th[0], m[1],
           th[1], m[2], th[2], !ok ? "  (no solution)" : out2 ? "  (outside 2 sem)" : "");
}

/* Every run, in order of x, against the fitted theory (all x); j->x_leave gets the smallest
 * x >= x-min at which the theory leaves md's error bars (2 sem in any of the three). */
static int run_rows(const haff_fit_args *o, fit_job *j, cJSON *jr)
{
    size_t n = j->nruns, *ord = malloc((n ? n : 1) * sizeof *ord);
    if (!ord) return GV_FAIL(GV_ENOMEM, "out of memory");
    for (size_t r = 0; r < n; r++) ord[r] = r;
    for (size_t a = 1; a < n; a++)
        for (size_t b = a; b > 0 && j->runs[ord[b - 1]].x > j->runs[ord[b]].x; b--) {
            size_t tmp = ord[b];
            ord[b] = ord[b - 1];
            ord[b - 1] = tmp;
        }
    const haff_fit_result *b = &j->best;
    j->x_leave = NAN;
    for (size_t k = 0; k < n; k++) {
        size_t r = ord[k];
        const gv_mdrun *R = &j->runs[r];
        double t[3] = {NAN, NAN, NAN};
        int ok = (o->solves ? haff_fit_theory_haff(&j->all[r], b->t, b->lambda, b->c, &t[0], &t[1], &t[2])
                          : haff_fit_theory(&j->all[r], b->t, b->lambda, b->c, &t[0], &t[1], &t[2])) ==
                 GV_OK;
        if (!ok) snprintf(j->err[r], sizeof j->err[r], "%s", gv_errmsg());
        int out2 = ok && haff_mdrun_fluidised(R) &&
                   (fabs(t[0] - R->rho0.mean) > 2 * R->rho0.sem ||
                    fabs(t[1] - R->T0.mean) > 2 * R->T0.sem ||
                    fabs(t[2] - R->y_exp.mean) > 2 * R->y_exp.sem);
        if (out2 && R->x >= o->xmin && !isfinite(j->x_leave)) j->x_leave = R->x;
        run_row(o, j, r, ok, t, out2, jr);
    }
    free(ord);
    return GV_OK;
}

/* The fit's scalars into the JSON object jo (its runs array is filled by run_rows). */
static void fit_json(const haff_fit_args *o, const fit_job *j, cJSON *jo)
{
    const haff_fit_result *b = &j->best;
    cJSON_AddStringToObject(jo, "closure", o->cl->name);
    cJSON_AddNumberToObject(jo, "t", b->t);
    haff_json_num_or_null(jo, "t_se", b->t_se);
    cJSON_AddNumberToObject(jo, "lambda", b->lambda);
    haff_json_num_or_null(jo, "lambda_se", b->lambda_se);
    cJSON_AddNumberToObject(jo, "c", b->c);
    haff_json_num_or_null(jo, "c_se", b->c_se);
    haff_json_num_or_null(jo, "chi2_dof", b->chi2_dof);
    cJSON_AddNumberToObject(jo, "dof", (double)b->dof);
    cJSON_AddNumberToObject(jo, "fitted_runs", (double)(b->fitted ? b->fitted : j->npts));
    haff_json_num_or_null(jo, "x_leaves_md", j->x_leave);
    cJSON_AddNumberToObject(jo, "seconds", j->seconds);
    cJSON_AddNumberToObject(jo, "iterations", b->iterations);
    cJSON_AddBoolToObject(jo, "at_edge", b->at_edge);
    cJSON *uj = cJSON_AddArrayToObject(jo, "unresolved");
    static const char *jname[3] = {"t", "lambda", "c"};
    for (int k = 0; uj && k < 3; k++)
        if (j->unres[k]) cJSON_AddItemToArray(uj, cJSON_CreateString(jname[k]));
    cJSON_AddStringToObject(jo, "weights", o->allow_nosem ? "1/sem^2, sem floored at 1% of the "
                                                            "value (also where a run has none)"
                                                          : "1/sem^2, sem floored at 1% of the value");
    cJSON_AddNumberToObject(jo, "runs_read", (double)j->nread);
    cJSON_AddNumberToObject(jo, "duplicates", (double)(j->nread - j->nruns));
    if (o->solves) {
        haff_json_num_or_null(jo, "c_edge", b->at_edge ? b->c_edge : NAN);
        cJSON_AddNumberToObject(jo, "no_solution_evals", (double)b->no_solution_evals);
    }
    cJSON *kj = cJSON_AddObjectToObject(jo, "constants");
    static const char *kname[4] = {"t", "r", "gamma", "a"};
    for (int k = 0; kj && k < 4; k++) cJSON_AddNumberToObject(kj, kname[k], j->kc[k]);
    if (o->solves) {
        cJSON *sj = cJSON_AddObjectToObject(jo, "start");
        static const char *sname[3] = {"t", "lambda", "c"};
        for (int k = 0; sj && k < 3; k++) cJSON_AddNumberToObject(sj, sname[k], j->hstart[k]);
    }
    cJSON *ej = cJSON_AddArrayToObject(jo, "excluded");
    for (size_t k = 0; ej && k < j->npts; k++)
        if (j->ex[k].excluded) {
            cJSON *e = cJSON_CreateObject();
            if (!e) break;
            cJSON_AddStringToObject(e, "name", j->runs[j->prun[k]].name);
            cJSON_AddStringToObject(e, "reason", j->ex[k].why);
            cJSON_AddItemToArray(ej, e);
        }
}

/* --save: the constants as a scene fragment (save_fragment adds the provenance). */
static int fit_save(const haff_fit_args *o, const fit_job *j, int argc, char **argv)
{
    const haff_fit_result *b = &j->best;
    char text[1536], pt[96], pl[96], cs[120];
    fmt_param(pt, sizeof pt, b->t, b->t_se, j->unres[0], "");
    fmt_param(pl, sizeof pl, b->lambda, b->lambda_se, j->unres[1], "");
    if (b->at_edge) {
        snprintf(cs, sizeof cs, "%.6g cm (held at the edge of the closure's solutions)", b->c);
    } else {
        char pc[96];
        snprintf(cs, sizeof cs, "%s", fmt_param(pc, sizeof pc, b->c, b->c_se, j->unres[2], " cm"));
    }
    const double *kc = j->kc;
    if (o->solves)
        snprintf(text, sizeof text,
                 "# haff-closure constants fitted by haff fit to %zu md runs, x in [%g, %g]\n"
                 "# t = %s, l/d = %s, r d/a = %s, chi^2/dof = %.4g\n"
                 "# the solution depends on t, sqrt(r/gamma) and r d/a only: r, gamma, a "
                 "below are for d = %g cm\n"
                 "closure = %s\nt = %.17g\nr = %.17g\ngamma = %.17g\na = %.17g\n",
                 b->fitted, o->xmin, o->xmax, pt, pl, cs, b->chi2_dof, j->d, o->cl->name, kc[0],
                 kc[1], kc[2], kc[3]);
    else
        snprintf(text, sizeof text,
                 "# QI constants fitted by haff fit to %zu md runs, x in [%g, %g]\n"
                 "# t = %s, l/d = %s, r d/a = %s, chi^2/dof = %.4g; a below is for d = %g "
                 "cm\n"
                 "t = %.10g\nr = 1\ngamma = %.10g\na = %.10g\n",
                 j->npts, o->xmin, o->xmax, pt, pl, cs, b->chi2_dof, j->d, kc[0], kc[2], kc[3]);
    int rc = save_fragment(o->save, argc, argv, text);
    if (!rc && !o->json) printf("  wrote %s\n", gv_esc(o->save));
    return rc;
}

/* The fit's report: the head and every run's row (or one JSON object), then where the
 * theory leaves md's error bars. */
static int fit_report(const haff_fit_args *o, fit_job *j)
{
    cJSON *jo = o->json ? cJSON_CreateObject() : NULL;
    cJSON *jr = jo ? cJSON_AddArrayToObject(jo, "runs") : NULL;
    if (!o->json) print_head(o, j);
    int rc = run_rows(o, j, jr);
    if (rc) {
        cJSON_Delete(jo);
        return rc;
    }
    if (o->json) {
        if (jo) fit_json(o, j, jo);
        char *text = jo ? gv_json_print(jo) : NULL;
        if (text) printf("%s\n", text);
        free(text);
        cJSON_Delete(jo);
    } else if (isfinite(j->x_leave)) {
        printf("the fitted theory leaves md's error bars (2 sem) first at x = %g\n", j->x_leave);
    } else {
        printf("the fitted theory stays within md's error bars (2 sem) for every run\n");
    }
    return GV_OK;
}

int haff_fit_main(int argc, char **argv)
{
    haff_fit_args o;
    fit_job j;
    memset(&j, 0, sizeof j);
    int help = 0, rc;
    if ((rc = haff_fit_parse(argc, argv, &o, &help)) || help) {
        if (help) fit_usage(stdout);
    } else if (!(rc = fit_load(&o, &j)) && !(rc = fit_compute(&o, &j)) &&
               !(rc = fit_report(&o, &j)) && o.save) {
        rc = fit_save(&o, &j, argc, argv);
    }
    for (size_t r = 0; r < j.nruns; r++) gv_mdrun_free(&j.runs[r]);
    free(j.runs);
    free(j.pts);
    free(j.all);
    free(j.prun);
    free(j.ex);
    free(j.err);
    haff_fit_args_free(&o);
    return rc;
}
