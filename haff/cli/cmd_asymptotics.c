/* cmd_asymptotics.c: `haff asymptotics`, the I0 approximations of the paper against the exact
 * I0, and what the paper's asymptotic I0 does to its T(y) on a scene.
 *
 * The paper (J. Lee, Sec. 3) replaces I0(z) by e^z/sqrt(2 pi z) (its Eq. (asymi)) to reach the
 * closed form T(y) of Eq. (tsol). This command measures, on a log grid of z, the relative
 * error (approximation/exact - 1) against GSL's gsl_sf_bessel_I0_scaled (e^-z I0(z): every
 * form is divided by e^z, so z = 1e3 does not overflow) of
 *   paper    e^z/sqrt(2 pi z), Eq. (asymi);
 *   large<n> the large-argument series e^z/sqrt(2 pi z) sum_{k<n} a_k z^-k,
 *            a_k = ((2k-1)!!)^2/(k! 8^k) (Abramowitz & Stegun 9.7.1), n = 1..terms
 *            (large1 is the paper's form; the two columns are computed separately);
 *   small<n> the ascending series sum_{k<n} (z/2)^(2k)/(k!)^2 (A&S 9.6.10), n = 1..terms;
 * and where each holds: a large-z form from the smallest z above which |error| <= tol at every
 * grid point up to z-max, a small-z series up to the largest z below which |error| <= tol at
 * every grid point from z-min; the end inside the grid is refined by bisection between the two
 * grid points around it. Then, for a scene (closure qi), the paper's T(y) against the exact
 * T(y) on the heights of `haff solve --method exact`, and the height below which it is within
 * --tol. No value printed or written is nan or inf: JSON has null, the text a word.
 */
#define _POSIX_C_SOURCE 200809L
#include "commands.h"
#include "args.h"
#include "cmd_asymptotics.h"
#include "gv_error.h"
#include "gv_keys.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "compare.h"
#include "haff_solve.h"
#include "qi_exact.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_math.h>
#include <gsl/gsl_sf_bessel.h>


#define NTOL 3
static const double range_tols[NTOL] = {1e-2, 1e-4, 1e-8};
static const char *const tol_label[NTOL] = {"1e-2", "1e-4", "1e-8"};
/* The terms and the z range allowed on the command line: every error stays a finite number
 * (the largest, large12 at z = 1e-6, is about 1e70; small<n> at z = 1e6 gives -1). */
#define MAX_TERMS 12
#define Z_LO 1e-6
#define Z_HI 1e6

/* One form: kind 0 the paper's, 1 the large-argument series, 2 the ascending series. */
typedef struct {
    int kind, terms;
    char name[16];
} asym_form;

/* Where a form holds at one tolerance: status 0 nowhere on the grid, 1 on part of it (the
 * inner end refined), 2 on the whole grid; [lo, hi] the z range when status > 0. */
typedef struct {
    int status;
    double lo, hi;
} asym_range;

typedef struct {
    haff_asymptotics_opts o;
    int nforms;
    asym_form forms[1 + 2 * MAX_TERMS];
    double *z, *i0, *err; /* err[f * n + j] */
    asym_range range[1 + 2 * MAX_TERMS][NTOL];
    /* the scene */
    haff_qi_params p;
    size_t ny;
    double *y, *yerr; /* yerr: NAN at the top, where the paper's T diverges */
    double y_holds;   /* -1: not within tol at the plate */
    char gp[4096];    /* the gnuplot script */
} asym_run;

static void asym_help_options(void);

static void help_text(void)
{
    printf(
        "usage: haff asymptotics [--z-min Z] [--z-max Z] [--n K] [--terms N] [--scene FILE]...\n"
        "                        [--set key=value]... [--key value] [--tol TOL] [--json]\n"
        "                        [-o FILE.csv] [--summary FILE.json] [--plot FILE.png]\n"
        "\n"
        "The paper's I0(z) ~ e^z/sqrt(2 pi z) (Eq. (asymi)) and the two classical series of I0\n"
        "against the exact I0 (GSL gsl_sf_bessel_I0_scaled; every form is divided by e^z, so no\n"
        "value overflows), as relative errors (approximation/exact - 1), on K points of z spaced\n"
        "geometrically from --z-min to --z-max:\n"
        "  paper     e^z/sqrt(2 pi z), Eq. (asymi) (the same as large1)\n"
        "  large<n>  e^z/sqrt(2 pi z) sum_{k<n} a_k z^-k, a_k = ((2k-1)!!)^2/(k! 8^k)\n"
        "            (Abramowitz & Stegun 9.7.1), n = 1..N\n"
        "  small<n>  sum_{k<n} (z/2)^(2k)/(k!)^2 (A&S 9.6.10, the ascending series), n = 1..N\n"
        "Where each holds, at |rel err| <= 1e-2, 1e-4 and 1e-8:\n"
        "  a large-z form (paper, large<n>): z >= Z, Z the smallest z above which the form is\n"
        "    within tol at every grid point up to --z-max;\n"
        "  a small-z series (small<n>): z <= Z, Z the largest z below which the series is within\n"
        "    tol at every grid point from --z-min;\n"
        "  the end inside the grid is refined by bisection between its two grid points; 'all':\n"
        "  within tol on the whole grid; 'none': not within tol at --z-max (large-z) or at\n"
        "  --z-min (small-z).\n"
        "Then, for the scene (closure qi), the paper's T(y) (Eq. (tsol), haff solve --method\n"
        "paper) against the exact T(y) on the heights of haff solve --method exact (H i/(n-1),\n"
        "n = out_points, else points, else 101), and the height below which it is within\n"
        "--tol at every height from the plate up. The top y = H is reported as 'diverges' (JSON:\n"
        "null): the paper's T is infinite there, the exact T finite.\n"
        "\n"
        );
    asym_help_options();
    printf(
        "  -h, --help             this text\n"
        "The scene's closure and method are forced to qi and exact.\n"
        "Files are checked before any work and written atomically, all or nothing. A value\n"
        "that is not a finite number is never written: null in JSON, 'diverges' or 'none' in\n"
        "the text, an empty CSV field (none occurs for z and N in the ranges allowed).\n"
        "Exit status: 0 ok, 1 failure (I/O, gnuplot), 2 bad input.\n");
}

/* -o, --summary, --plot FILE: a file name, not empty. */
static int file_arg(const char **dest, const char *name, const char *v)
{
    if (!*v) return GV_FAIL(GV_EINVAL, "%s needs a file name", name);
    *dest = v;
    return GV_OK;
}

static int csv_arg(void *dest, const char *name, const char *v)
{
    return file_arg(&((haff_asymptotics_opts *)dest)->csv, name, v);
}

static int summary_arg(void *dest, const char *name, const char *v)
{
    return file_arg(&((haff_asymptotics_opts *)dest)->summary, name, v);
}

static int plot_arg(void *dest, const char *name, const char *v)
{
    return file_arg(&((haff_asymptotics_opts *)dest)->plot, name, v);
}

#define ASYM_NOPT 9
/* haff asymptotics' own options, into o and *terms (the parser's and the help's one table,
 * before the scene part of args.h). */
static void asym_table(haff_asymptotics_opts *o, long *terms, gv_opt opts[ASYM_NOPT])
{
    const gv_opt t[ASYM_NOPT] = {
        {"--z-min", NULL, GV_OPT_REAL, &o->z_min, Z_LO, Z_HI, GV_OPT_LO_CLOSED, NULL, "Z",
         "the z range's lower end (default 1e-3)"},
        {"--z-max", NULL, GV_OPT_REAL, &o->z_max, Z_LO, Z_HI, GV_OPT_LO_CLOSED, NULL, "Z",
         "the z range's upper end (default 1e3)"},
        {"--n", NULL, GV_OPT_LONG, &o->n, 2, 100000, 0, NULL, "K",
         "grid points (default 121: 20 a decade)"},
        {"--terms", NULL, GV_OPT_LONG, terms, 1, MAX_TERMS, 0, NULL, "N",
         "the series with n = 1..N terms (default 6)"},
        {"--tol", NULL, GV_OPT_REAL, &o->tol, 1e-15, 1, GV_OPT_LO_CLOSED, NULL, "TOL",
         "tolerance of the paper's T(y) (default 1e-2); not the scene key tol of haff solve"},
        {"--json", NULL, GV_OPT_FLAG, &o->json, 0, 0, 0, NULL, NULL,
         "print one JSON object (everything, with provenance) only"},
        {"-o", NULL, GV_OPT_CALL, o, 0, 0, 0, csv_arg, "FILE.csv",
         "one row per z: z, i0_scaled = e^-z I0(z), then the relative error of every form; a "
         "provenance header and the ranges as '#' lines"},
        {"--summary", NULL, GV_OPT_CALL, o, 0, 0, 0, summary_arg, "FILE",
         "the JSON object to FILE"},
        {"--plot", NULL, GV_OPT_CALL, o, 0, 0, 0, plot_arg, "FILE.png",
         "|rel err| against z, log-log, every form (gnuplot, with haff/plot_asymptotics.gp); "
         "without gnuplot: exit 2 before any work"},
    };
    memcpy(opts, t, sizeof t);
}

/* The option lines of haff asymptotics --help: its own, --scene and --set. */
static void asym_help_options(void)
{
    haff_asymptotics_opts o;
    long terms;
    gv_opt own[ASYM_NOPT];
    asym_table(&o, &terms, own);
    haff_args_help(stdout, own, ASYM_NOPT);
}

/* The options (asym_table, then the scene part of args.h) in order after the scenes. *help:
 * -h or --help seen, nothing else done. */
static int parse_args(int argc, char **argv, gv_scene *sc, haff_asymptotics_opts *o, int *help)
{
    long terms = o->terms;
    gv_opt own[ASYM_NOPT];
    asym_table(o, &terms, own);
    haff_scene_opts s;
    int rc = haff_args_table(&s, sc, own, ASYM_NOPT);
    if (rc) return rc;
    rc = haff_args_parse(argc, argv, &s, "haff asymptotics", help);
    haff_args_free(&s);
    o->terms = (int)terms;
    if (rc || *help) return rc;
    if (!(o->z_min < o->z_max))
        return GV_FAIL(GV_EINVAL, "--z-min = %g must be below --z-max = %g", o->z_min, o->z_max);
    return GV_OK;
}

/* The scene's QI bed: closure qi and method exact forced, then the request and the closure's
 * own checks (those of haff solve --closure qi). */
static int scene_bed(gv_scene *sc, haff_asymptotics_args *R)
{
    int rc;
    if ((rc = gv_scene_set(sc, "closure", haff_closure_qi.name, "haff asymptotics (closure qi)")) ||
        (rc = gv_scene_set(sc, "method", "exact", "haff asymptotics (closed forms)")))
        return rc;
    haff_request rq;
    if ((rc = haff_request_from_scene(sc, &rq))) return rc;
    void *par = calloc(1, haff_closure_qi.par_size);
    if (!par) return GV_FAIL(GV_ENOMEM, "out of memory");
    rc = haff_closure_qi.setup(&rq.model, par);
    free(par);
    if (rc) return rc;
    R->p = haff_qi_params_of(&rq.model);
    R->ny = rq.out_points ? rq.out_points : rq.points ? rq.points : 101;
    return GV_OK;
}

/* The plot script: HAFF_ASYMPTOTICS_GP if the build defines it, else beside haff/'s
 * bench_scipy.py (HAFF_SCIPY_SCRIPT, a path in the source tree). */
static int find_script(char *out, size_t n)
{
#ifdef HAFF_ASYMPTOTICS_GP
    snprintf(out, n, "%s", HAFF_ASYMPTOTICS_GP);
#else
    const char *s = HAFF_SCIPY_SCRIPT, *slash = strrchr(s, '/');
    int len = slash ? (int)(slash - s) + 1 : 0;
    snprintf(out, n, "%.*splot_asymptotics.gp", len, s);
#endif
    if (access(out, R_OK) != 0)
        return GV_FAIL(GV_EINVAL, "--plot: the gnuplot script '%s' cannot be read", out);
    return GV_OK;
}

/* See cmd_asymptotics.h. */
int haff_asymptotics_parse(int argc, char **argv, haff_asymptotics_args *a, int *help)
{
    memset(a, 0, sizeof *a);
    *help = 0;
    a->o = (haff_asymptotics_opts){1e-3, 1e3, 1e-2, 121, 6, 0, NULL, NULL, NULL};
    if (!(a->sc = haff_scene_alloc())) return GV_ENOMEM;
    const haff_asymptotics_opts *o = &a->o;
    int rc;
    if ((rc = parse_args(argc, argv, a->sc, &a->o, help)) || *help) return rc;
    if ((rc = scene_bed(a->sc, a))) return rc;
    /* the output paths, before any work */
    if (o->csv && (rc = gv_check_output_path(o->csv, "-o"))) return rc;
    if (o->summary && (rc = gv_check_output_path(o->summary, "--summary"))) return rc;
    return o->plot ? gv_check_output_path(o->plot, "--plot") : GV_OK;
}

void haff_asymptotics_args_free(haff_asymptotics_args *a)
{
    gv_scene_free(a->sc);
    a->sc = NULL;
}

/* --plot, checked after the parse and before any work: gnuplot on PATH and its script. */
static int check_plot(asym_run *R)
{
    const haff_asymptotics_opts *o = &R->o;
    if (!o->plot) return GV_OK;
    if (system("command -v gnuplot >/dev/null 2>&1") != 0)
        return GV_FAIL(GV_EINVAL,
                       "--plot %s: gnuplot was not found on PATH (install gnuplot-nox, or "
                       "leave --plot out)",
                       o->plot);
    return find_script(R->gp, sizeof R->gp);
}

/* The relative error of form f at z against the exact e^-z I0(z) = i0. */
static double form_err(const asym_form *f, double z, double i0)
{
    double v = f->kind == 0   ? 1 / sqrt(2 * M_PI * z) /* Eq. (asymi), divided by e^z */
               : f->kind == 1 ? haff_i0_asym_scaled(z, f->terms)
                              : haff_i0_series_scaled(z, f->terms);
    return v / i0 - 1;
}

static int within(const asym_form *f, double z, double tol)
{
    return fabs(form_err(f, z, gsl_sf_bessel_I0_scaled(z))) <= tol;
}

/* The end of a range between grid points a (within tol) and b (not), by bisection in ln z
 * to 1e-10 relative. */
static double refine(const asym_form *f, double a, double b, double tol)
{
    for (int it = 0; it < 200 && fabs(b - a) > 1e-10 * fmin(a, b); it++) {
        double m = sqrt(a * b);
        if (within(f, m, tol))
            a = m;
        else
            b = m;
    }
    return a;
}

/* Where form fi holds at tol (the definitions at the top of the file). */
static asym_range find_range(const asym_run *R, int fi, double tol)
{
    const asym_form *f = &R->forms[fi];
    const double *e = R->err + (size_t)fi * (size_t)R->o.n, *z = R->z;
    long n = R->o.n, j;
    asym_range r = {0, NAN, NAN};
    if (f->kind != 2) { /* large z: the run of grid points within tol that ends at z-max */
        for (j = n; j > 0 && fabs(e[j - 1]) <= tol; j--) {
        }
        if (j == n) return r;
        r.status = j == 0 ? 2 : 1;
        r.lo = j == 0 ? z[0] : refine(f, z[j], z[j - 1], tol);
        r.hi = z[n - 1];
    } else { /* small z: the run that starts at z-min */
        for (j = -1; j + 1 < n && fabs(e[j + 1]) <= tol; j++) {
        }
        if (j < 0) return r;
        r.status = j == n - 1 ? 2 : 1;
        r.lo = z[0];
        r.hi = j == n - 1 ? z[n - 1] : refine(f, z[j], z[j + 1], tol);
    }
    return r;
}

/* Height i of n on [0, H]: the grid of haff solve --method exact (qi_closed in
 * closure_qi.c), with the top at H itself. */
static double p_height(const haff_qi_params *p, size_t i, size_t n)
{
    return i + 1 == n ? p->H : p->H * (double)i / (double)(n - 1);
}

/* The forms, the z table with every error, the ranges, and the scene's heights. */
static int compute(asym_run *R)
{
    const haff_asymptotics_opts *o = &R->o;
    size_t n = (size_t)o->n;
    R->nforms = 1 + 2 * o->terms;
    R->forms[0] = (asym_form){0, 1, "paper"};
    for (int k = 1; k <= o->terms; k++) {
        R->forms[k] = (asym_form){1, k, ""};
        snprintf(R->forms[k].name, sizeof R->forms[k].name, "large%d", k);
        R->forms[o->terms + k] = (asym_form){2, k, ""};
        snprintf(R->forms[o->terms + k].name, sizeof R->forms[0].name, "small%d", k);
    }
    R->z = malloc(n * sizeof *R->z);
    R->i0 = malloc(n * sizeof *R->i0);
    R->err = malloc(n * (size_t)R->nforms * sizeof *R->err);
    R->y = malloc(R->ny * sizeof *R->y);
    R->yerr = malloc(R->ny * sizeof *R->yerr);
    if (!R->z || !R->i0 || !R->err || !R->y || !R->yerr)
        return GV_FAIL(GV_ENOMEM, "out of memory");
    double lr = log(o->z_max / o->z_min);
    for (size_t j = 0; j < n; j++) {
        R->z[j] = j + 1 == n ? o->z_max : j == 0 ? o->z_min
                                                 : o->z_min * exp(lr * (double)j / (double)(n - 1));
        R->i0[j] = gsl_sf_bessel_I0_scaled(R->z[j]);
        for (int f = 0; f < R->nforms; f++)
            R->err[(size_t)f * n + j] = form_err(&R->forms[f], R->z[j], R->i0[j]);
    }
    for (int f = 0; f < R->nforms; f++)
        for (int t = 0; t < NTOL; t++) R->range[f][t] = find_range(R, f, range_tols[t]);
    /* the scene: the heights of haff solve --method exact (closure_qi.c), the top y = H */
    for (size_t i = 0; i < R->ny; i++) {
        R->y[i] = p_height(&R->p, i, R->ny);
        R->yerr[i] = i + 1 == R->ny ? NAN : haff_qi_paper_relerr(&R->p, R->y[i]);
    }
    R->y_holds = haff_qi_paper_holds_below(&R->p, R->ny, o->tol);
    return GV_OK;
}

/* Where a form holds, in words: "z >= 12.4", "z <= 0.2", "all" or "none". */
static const char *range_text(char *buf, size_t n, const asym_form *f, const asym_range *r)
{
    if (r->status == 0) return "none";
    if (r->status == 2) return "all";
    snprintf(buf, n, "z %s %.4g", f->kind == 2 ? "<=" : ">=", f->kind == 2 ? r->hi : r->lo);
    return buf;
}

static const char *form_formula(const asym_form *f)
{
    return f->kind == 0   ? "e^z/sqrt(2 pi z), the paper's Eq. (asymi)"
           : f->kind == 1 ? "e^z/sqrt(2 pi z) sum_{k<n} a_k z^-k, a_k = ((2k-1)!!)^2/(k! 8^k) "
                            "(A&S 9.7.1)"
                          : "sum_{k<n} (z/2)^(2k)/(k!)^2 (A&S 9.6.10)";
}

static const char range_def[] =
    "|rel err| <= tol at every grid point of the range; a large-z form (paper, large<n>) "
    "holds for z >= z_from, the smallest z above which it stays within tol up to z_max; a "
    "small-z series (small<n>) for z <= z_to, the largest z below which it stays within tol "
    "from z_min; the inner end refined by bisection between its two grid points; holds = "
    "false: not within tol at z_max (large-z) or z_min (small-z); whole_grid: within tol at "
    "every grid point";

static cJSON *form_json(const asym_run *R, int fi)
{
    const asym_form *f = &R->forms[fi];
    cJSON *o = cJSON_CreateObject(), *rs = o ? cJSON_AddArrayToObject(o, "ranges") : NULL;
    if (!rs) return cJSON_Delete(o), NULL;
    cJSON_AddStringToObject(o, "name", f->name);
    cJSON_AddStringToObject(o, "kind", f->kind == 0   ? "paper (large z)"
                                       : f->kind == 1 ? "large-z series"
                                                      : "small-z series");
    cJSON_AddNumberToObject(o, "terms", f->terms);
    cJSON_AddStringToObject(o, "formula", form_formula(f));
    for (int t = 0; t < NTOL; t++) {
        const asym_range *r = &R->range[fi][t];
        cJSON *e = cJSON_CreateObject();
        if (!e) return cJSON_Delete(o), NULL;
        cJSON_AddNumberToObject(e, "tol", range_tols[t]);
        cJSON_AddBoolToObject(e, "holds", r->status > 0);
        cJSON_AddBoolToObject(e, "whole_grid", r->status == 2);
        haff_json_num_or_null(e, "z_from", r->lo);
        haff_json_num_or_null(e, "z_to", r->hi);
        cJSON_AddItemToArray(rs, e);
    }
    return o;
}

/* The scene's part: the bed, the paper's T against the exact T on the heights. */
static cJSON *scene_json(const asym_run *R)
{
    const haff_qi_params *p = &R->p;
    double l = haff_qi_l(p);
    cJSON *o = cJSON_CreateObject();
    if (!o) return NULL;
    cJSON_AddStringToObject(o, "closure", haff_closure_qi.name);
    cJSON_AddNumberToObject(o, "H", p->H);
    cJSON_AddNumberToObject(o, "l", l);
    cJSON_AddNumberToObject(o, "H_over_l", p->H / l);
    cJSON_AddNumberToObject(o, "x", p->x);
    cJSON_AddNumberToObject(o, "B2_exact", haff_qi_B2(p));
    cJSON_AddNumberToObject(o, "B2_paper", haff_qi_paper_B2(p));
    cJSON_AddNumberToObject(o, "tol", R->o.tol);
    haff_json_num_or_null(o, "holds_below", R->y_holds >= 0 ? R->y_holds : NAN);
    haff_json_num_or_null(o, "holds_below_over_l", R->y_holds >= 0 ? R->y_holds / l : NAN);
    cJSON_AddStringToObject(o, "holds_below_definition",
                            "the paper's T is within tol of the exact T at every height of y "
                            "below it (first failing height refined by bisection to 1e-12 H); "
                            "null: not within tol at the plate");
    cJSON_AddStringToObject(o, "top", "y = H: the paper's T diverges (Eq. (tsol)), the exact "
                                      "T is finite; its rel_err_T is null");
    cJSON_AddNumberToObject(o, "points", (double)R->ny);
    if (gv_json_add_array(o, "y", R->y, R->ny) ||
        gv_json_add_array(o, "rel_err_T", R->yerr, R->ny))
        return cJSON_Delete(o), NULL;
    return o;
}

/* Everything as one JSON object. */
static cJSON *build_json(const asym_run *R, const gv_provenance *pv)
{
    size_t n = (size_t)R->o.n;
    cJSON *o = cJSON_CreateObject();
    if (!o) return NULL;
    cJSON_AddStringToObject(o, "command", "haff asymptotics");
    cJSON_AddStringToObject(o, "exact", "GSL gsl_sf_bessel_I0_scaled: e^-z I0(z)");
    cJSON_AddStringToObject(o, "rel_err", "approximation / exact - 1, both divided by e^z");
    cJSON_AddStringToObject(o, "range_definition", range_def);
    cJSON *g = cJSON_AddObjectToObject(o, "grid"), *tl = cJSON_AddArrayToObject(o, "tolerances");
    cJSON *forms = cJSON_AddArrayToObject(o, "forms"), *tab = cJSON_AddObjectToObject(o, "table");
    cJSON *re = tab ? cJSON_AddObjectToObject(tab, "rel_err") : NULL;
    int ok = g && tl && forms && tab && re;
    if (ok) {
        cJSON_AddNumberToObject(g, "z_min", R->o.z_min);
        cJSON_AddNumberToObject(g, "z_max", R->o.z_max);
        cJSON_AddNumberToObject(g, "n", (double)n);
        cJSON_AddStringToObject(g, "spacing", "geometric");
        cJSON_AddNumberToObject(g, "terms", R->o.terms);
        ok = !gv_json_add_array(tab, "z", R->z, n) && !gv_json_add_array(tab, "i0_scaled", R->i0, n);
    }
    for (int t = 0; ok && t < NTOL; t++) {
        cJSON *v = cJSON_CreateNumber(range_tols[t]);
        ok = v != NULL;
        cJSON_AddItemToArray(tl, v);
    }
    for (int f = 0; ok && f < R->nforms; f++) {
        cJSON *fj = form_json(R, f);
        ok = fj && !gv_json_add_array(re, R->forms[f].name, R->err + (size_t)f * n, n);
        cJSON_AddItemToArray(forms, fj);
    }
    cJSON *sc = ok ? scene_json(R) : NULL, *prov = sc ? gv_provenance_json(pv) : NULL;
    if (sc) cJSON_AddItemToObject(o, "scene", sc);
    if (prov) cJSON_AddItemToObject(o, "provenance", prov);
    if (!prov) {
        cJSON_Delete(o);
        return NULL;
    }
    return o;
}

/* A CSV field: v as %.17g, or nothing when it is not finite. */
static void csv_num(FILE *f, double v)
{
    fputc(',', f);
    if (isfinite(v)) fprintf(f, "%.17g", v);
}

static void write_csv(FILE *f, const asym_run *R, const gv_provenance *pv)
{
    size_t n = (size_t)R->o.n;
    char b[48];
    gv_provenance_write_csv(f, pv);
    fprintf(f, "# haff asymptotics: relative error (approximation / exact - 1) of approximations "
               "of I0(z) against GSL gsl_sf_bessel_I0_scaled, on %zu points of z spaced "
               "geometrically from %.17g to %.17g\n", n, R->o.z_min, R->o.z_max);
    fprintf(f, "# columns: z; i0_scaled = e^-z I0(z), the exact value; then the relative "
               "error of each form:\n#   paper: %s\n", form_formula(&R->forms[0]));
    fprintf(f, "#   large1..large%d (n terms): %s\n", R->o.terms, form_formula(&R->forms[1]));
    fprintf(f, "#   small1..small%d (n terms): %s\n", R->o.terms,
            form_formula(&R->forms[R->o.terms + 1]));
    fprintf(f, "# an empty field: not a finite number. Where each form holds (%s):\n", range_def);
    for (int k = 0; k < R->nforms; k++) {
        fprintf(f, "#   %s:", R->forms[k].name);
        for (int t = 0; t < NTOL; t++)
            fprintf(f, " tol %s %s;", tol_label[t],
                    range_text(b, sizeof b, &R->forms[k], &R->range[k][t]));
        fprintf(f, "\n");
    }
    fprintf(f, "z,i0_scaled");
    for (int k = 0; k < R->nforms; k++) fprintf(f, ",%s", R->forms[k].name);
    fprintf(f, "\n");
    for (size_t j = 0; j < n; j++) {
        fprintf(f, "%.17g", R->z[j]);
        csv_num(f, R->i0[j]);
        for (int k = 0; k < R->nforms; k++) csv_num(f, R->err[(size_t)k * n + j]);
        fprintf(f, "\n");
    }
}

/* The scene's part of the readable summary. */
static void print_scene(const asym_run *R)
{
    const haff_qi_params *p = &R->p;
    double l = haff_qi_l(p);
    size_t n = R->ny, step = n > 11 ? (n - 1 + 9) / 10 : 1;
    printf("Scene (closure qi): H = %g cm, l = %g cm, H/l = %g, x = %g cm/s\n", p->H, l, p->H / l,
           p->x);
    printf("  the paper's T(y) (Eq. (tsol)) against the exact T(y) on %zu heights H i/%zu:\n", n,
           n - 1);
    if (R->y_holds >= 0)
        printf("  within %g at every height below y = %.6g cm (%.4g l, %.3g H)\n", R->o.tol,
               R->y_holds, R->y_holds / l, R->y_holds / p->H);
    else
        printf("  not within %g even at the plate\n", R->o.tol);
    printf("  at the plate: %.4g (B^2: paper %.10g, exact %.10g); at the top y = H: diverges\n",
           R->yerr[0], haff_qi_paper_B2(p), haff_qi_B2(p));
    printf("%12s %10s %12s\n", "y (cm)", "y/l", "rel err T");
    for (size_t i = 0; i < n; i++) {
        if (i % step && i + 1 != n) continue;
        printf("%12.6g %10.4g ", R->y[i], R->y[i] / l);
        if (isfinite(R->yerr[i]))
            printf("%12.4e\n", R->yerr[i]);
        else
            printf("%12s\n", "diverges");
    }
}

/* The readable summary: the ranges per form, a table at every step-th z, the scene. */
static void print_human(const asym_run *R)
{
    const haff_asymptotics_opts *o = &R->o;
    size_t n = (size_t)o->n, step = n > 13 ? (n - 1 + 11) / 12 : 1;
    char b[48];
    printf("haff asymptotics: I0(z) approximations against the exact I0 (GSL "
           "gsl_sf_bessel_I0_scaled),\n  relative error = approximation/exact - 1, on %zu z "
           "from %g to %g (geometric)\n", n, o->z_min, o->z_max);
    printf("  paper = %s\n  large<n> = %s\n  small<n> = %s\n", form_formula(&R->forms[0]),
           form_formula(&R->forms[1]), form_formula(&R->forms[o->terms + 1]));
    printf("Where each form holds, |rel err| <= tol at every grid z of the range: a large-z form "
           "(paper, large<n>)\n  from the smallest z above which it stays within tol up to "
           "z-max; a small-z series up to the\n  largest z below which it stays within tol from "
           "z-min (inner end refined by bisection);\n  all: the whole grid; none: not within "
           "tol at z-max (large-z) or z-min (small-z)\n");
    printf("%-8s", "form");
    for (int t = 0; t < NTOL; t++) {
        snprintf(b, sizeof b, "tol %s", tol_label[t]);
        printf(" %21s", b);
    }
    printf("\n");
    for (int k = 0; k < R->nforms; k++) {
        printf("%-8s", R->forms[k].name);
        for (int t = 0; t < NTOL; t++)
            printf(" %21s", range_text(b, sizeof b, &R->forms[k], &R->range[k][t]));
        printf("\n");
    }
    printf("Relative errors at one z in %zu (the CSV of -o has all %zu):\n%9s %10s", step, n,
           "z", "I0 e^-z");
    for (int k = 0; k < R->nforms; k++) printf(" %8s", R->forms[k].name);
    printf("\n");
    for (size_t j = 0; j < n; j++) {
        if (j % step && j + 1 != n) continue;
        printf("%9.3g %10.4e", R->z[j], R->i0[j]);
        for (int k = 0; k < R->nforms; k++) {
            double e = R->err[(size_t)k * n + j];
            if (isfinite(e))
                printf(" %8.1e", e);
            else
                printf(" %8s", "-");
        }
        printf("\n");
    }
    print_scene(R);
}

/* s in single quotes for sh (each ' written as '\''); 0, or -1 if it does not fit. */
static int sh_quote(const char *s, char *out, size_t n)
{
    size_t k = 0;
    if (n < 3) return -1;
    out[k++] = '\'';
    for (; *s; s++) {
        const char *piece = *s == '\'' ? "'\\''" : NULL;
        size_t len = piece ? 4 : 1;
        if (k + len + 2 > n) return -1;
        if (piece)
            memcpy(out + k, piece, len);
        else
            out[k] = *s;
        k += len;
    }
    out[k++] = '\'';
    out[k] = '\0';
    return 0;
}

/* The figure's data, |rel err| per form at each z ("NaN" where it is zero or not finite:
 * gnuplot leaves those points out on log axes), into a new temporary file *path. */
static int write_plot_data(const asym_run *R, char *path, size_t len)
{
    size_t n = (size_t)R->o.n;
    snprintf(path, len, "/tmp/haff-asymptotics-XXXXXX");
    int fd = mkstemp(path);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        if (fd >= 0) close(fd), unlink(path);
        return GV_FAIL(GV_EIO, "--plot: cannot create the figure's data file: %s", strerror(errno));
    }
    fprintf(f, "# z, then |rel err| of each form (haff asymptotics)\n");
    for (size_t j = 0; j < n; j++) {
        fprintf(f, "%.17g", R->z[j]);
        for (int k = 0; k < R->nforms; k++) {
            double e = fabs(R->err[(size_t)k * n + j]);
            if (isfinite(e) && e > 0)
                fprintf(f, " %.6e", e);
            else
                fprintf(f, " NaN");
        }
        fprintf(f, "\n");
    }
    if (ferror(f) | (fclose(f) != 0)) {
        unlink(path);
        return GV_FAIL(GV_EIO, "--plot: error writing the figure's data file");
    }
    return GV_OK;
}

/* Draw the figure with gnuplot (haff/plot_asymptotics.gp), its PNG read from gnuplot's
 * standard output into the open atomic file png. */
static int run_gnuplot(const asym_run *R, gv_afile *png)
{
    char dat[64], script[8300], cmd[8800];
    int rc = write_plot_data(R, dat, sizeof dat);
    if (rc) return rc;
    if (sh_quote(R->gp, script, sizeof script)) {
        unlink(dat);
        return GV_FAIL(GV_EINVAL, "--plot: the script path is too long");
    }
    snprintf(cmd, sizeof cmd, "gnuplot -e \"dat='%s'; nterms=%d; zmin=%.17g; zmax=%.17g\" %s", dat,
             R->o.terms, R->o.z_min, R->o.z_max, script);
    fflush(NULL);
    FILE *pp = popen(cmd, "r"), *out = gv_afile_stream(png);
    if (!pp) {
        unlink(dat);
        return GV_FAIL(GV_EIO, "--plot: cannot run gnuplot: %s", strerror(errno));
    }
    unsigned char buf[8192], head[8] = {0};
    size_t got, total = 0;
    while ((got = fread(buf, 1, sizeof buf, pp)) > 0) {
        if (total < 8) memcpy(head + total, buf, got < 8 - total ? got : 8 - total);
        fwrite(buf, 1, got, out);
        total += got;
    }
    int st = pclose(pp);
    unlink(dat);
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (st != 0 || total < 8 || memcmp(head, sig, 8))
        return GV_FAIL(GV_EIO, "--plot %s: gnuplot failed (status %d, %zu bytes, not a PNG)",
                       R->o.plot, st, total);
    return GV_OK;
}

/* -o, --summary and --plot all or nothing: each written in full to its temporary file, then
 * all renamed (a failed rename leaves the later ones unrenamed and removed). */
static int write_outputs(const asym_run *R, const gv_provenance *pv, const char *json)
{
    const char *paths[3] = {R->o.csv, R->o.summary, R->o.plot};
    gv_afile *af[3] = {NULL, NULL, NULL};
    int rc = GV_OK;
    for (int k = 0; k < 3 && !rc; k++)
        if (paths[k] && !(af[k] = gv_afile_open(paths[k]))) rc = GV_EIO;
    if (!rc && af[0]) write_csv(gv_afile_stream(af[0]), R, pv);
    if (!rc && af[1]) fprintf(gv_afile_stream(af[1]), "%s\n", json);
    if (!rc && af[2]) rc = run_gnuplot(R, af[2]);
    for (int k = 0; k < 3 && !rc; k++)
        if (af[k] && ferror(gv_afile_stream(af[k])))
            rc = GV_FAIL(GV_EIO, "error writing '%s'", paths[k]);
    for (int k = 0; k < 3; k++) {
        if (!af[k]) continue;
        if (rc)
            gv_afile_abort(af[k]);
        else
            rc = gv_afile_commit(af[k]);
    }
    return rc;
}

static void run_free(asym_run *R)
{
    free(R->z);
    free(R->i0);
    free(R->err);
    free(R->y);
    free(R->yerr);
}

int haff_asymptotics_main(int argc, char **argv)
{
    haff_asymptotics_args a;
    asym_run *R = NULL;
    cJSON *json = NULL;
    char *text = NULL;
    int help = 0, rc = haff_asymptotics_parse(argc, argv, &a, &help);
    if (rc) goto out;
    if (help) {
        help_text();
        goto out;
    }
    if (!(R = calloc(1, sizeof *R))) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto out;
    }
    R->o = a.o;
    R->p = a.p;
    R->ny = a.ny;
    if ((rc = check_plot(R)) || (rc = compute(R))) goto out;
    gv_provenance pv = {"haff asymptotics", argc, argv, a.sc, GV_USE_HAFF};
    if (R->o.json || R->o.summary) {
        json = build_json(R, &pv);
        if (!json || !(text = gv_json_print(json))) {
            rc = GV_FAIL(GV_ENOMEM, "out of memory writing JSON");
            goto out;
        }
    }
    if ((R->o.csv || R->o.summary || R->o.plot) && (rc = write_outputs(R, &pv, text))) goto out;
    if (R->o.json)
        printf("%s\n", text);
    else
        print_human(R);
out:
    free(text);
    cJSON_Delete(json);
    if (R) run_free(R);
    free(R);
    haff_asymptotics_args_free(&a);
    return rc;
}
