/* cmd_solve.c: `haff solve` (the profile and summary for one drive x = A f) and `haff sweep`
 * (the wall values and y_exp over a range of x, by continuation): parse the options into a
 * scene and a request, solve (haff_solve.h), and print or write the result. What a result is
 * called and which fields it has come from the closure's table (haff_closure.h).
 */
#include "gv_util.h"
#include "gv_error.h"
#include "gv_keys.h"
#include "gv_opt.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "args.h"
#include "cmd_solve.h"
#include "commands.h"
#include "compare.h"
#include "haff_solve.h"
#include "uncertainty.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


/* v printed with fmt into buf, or "-" when it is not finite: no printed value is nan or inf. */
static const char *fnum(char *buf, size_t n, const char *fmt, double v)
{
    if (!isfinite(v)) return "-";
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
#endif
    snprintf(buf, n, fmt, v);
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
    return buf;
}

/* Key i was set by the user (a --scene file or the command line, not the embedded default
 * scene) and never read by the closure at hand. */
static int user_unused(const gv_scene *sc, size_t i)
{
    const char *o = gv_scene_origin(sc, i);
    return gv_scene_is_unused(sc, i) &&
           !(o && !strncmp(o, HAFF_EMBEDDED_ORIGIN, strlen(HAFF_EMBEDDED_ORIGIN)));
}

/* One `--closure NAME` paragraph of the help: lines separated by '\n', indented. */
static void closure_help(const char *name, const char *text)
{
    printf("  --closure %-9s", name);
    for (const char *c = text; *c; c++) {
        putchar(*c);
        if (*c == '\n') printf("%21s", "");
    }
    putchar('\n');
}

static void own_help(int sweep);

/* `haff solve --help`: every flag, then every scene key with default and range. */
static void solve_help(void)
{
    printf(
        "usage: haff solve [--closure %s] [--method exact|bvp|paper|relax]\n"
        "                  (--x X | --A A --f F)\n"
        "                  [--H H] [--t T] [--r R] [--gamma G] [--a A] [--e-wall E] [--d D]\n"
        "                  [--D DIM] [--g G] [--rho-rest RHO] [--points N | --tol TOL]\n"
        "                  [--out-points N] [--stages K] [--threshold S] [--scene FILE ...]\n"
        "                  [--set key=value] [--uncertainty] [--json] [-o FILE.csv]\n"
        "                  [--summary FILE.json]\n"
        "\n"
        "Solves the steady equations of a vibrated bed for one drive x = A f.\n",
        haff_closure_choices());
    for (size_t i = 0; i < haff_closure_count(); i++)
        closure_help(haff_closure_at(i)->name, haff_closure_at(i)->help);
    closure_help("auto", haff_auto_help);
    printf(
        "qi and haff with Haff's constants at their defaults of 1 are marked uncalibrated\n"
        "(summary, JSON \"constants\", CSV header): their T is then not in physical units.\n"
        "\n"
        "The embedded default scene is md's default bed (N = 50, W = 1, A = 0.05, f = 50,\n"
        "the paper's grains and contacts). A scene file of `md run` is a valid haff scene:\n"
        "every closure derives d, the mean mass, e_pp, e_w and H from its keys, so --set\n"
        "N=80 changes H for each. Values come from the embedded scene, then every --scene\n"
        "FILE in order (the later wins key by key), then the options in order. Every scene\n"
        "key is an option:\n"
        "--key VALUE, --key=VALUE or --set key=VALUE ('-' and '_' are the same in key names).\n"
        "A command-line --x replaces A and f from a scene, and --A/--f replace x. Keys that\n"
        "are set but not used by the closure are listed as unused in the summary.\n"
        "\n"
        );
    printf(
        "  --method exact   (qi) closed form with GSL's scaled Bessel functions\n"
        "  --method bvp     Gauss collocation BVP on KINSOL; error estimated from the next\n"
        "                   finer mesh (every interval halved) (default)\n"
        "  --method paper   (qi) the paper's asymptotic formulas, Eqs. (tsol), (tsy), (ts),\n"
        "                   with the corrections described in the README\n"
        "  --method relax   (kinetic) the energy equation relaxed in time on IDA (cells of\n"
        "                   the mass coordinate, first order), then KINSOL on the same cells\n"
        "  --points N       profile points (exact, paper) or fixed BVP mesh nodes\n"
        "  --out-points N   the profile on N uniform points in y (dense output)\n"
        "  --tol TOL        relative accuracy in T; bvp refines the mesh until the error\n"
        "                   estimate meets it; converged = (error_estimate <= TOL)\n"
        );
    own_help(0);
    printf(
        "Files are written atomically (temporary file, then rename); both are checked\n"
        "before any work and written all or nothing.\n"
        "Names: T_wall, phi_wall, s_wall are the theory's values at its wall (y = 0, the\n"
        "plate's mean position; kinetic with wall=contact sigma/2 above it); haff compare's\n"
        "T_cell0, phi_cell0 are averages over md's bottom cell. A value a method does not\n"
        "define is '-' in tables, empty in CSV and null in JSON.\n"
        "\n"
        "Exit status: 0 ok, 1 failure, 2 bad input, 3 not converged (results written).\n"
        "\n"
        "Scene keys:\n");
    gv_scene *sc = haff_scene_alloc();
    if (sc) gv_scene_print_keys(sc, stdout, GV_USE_HAFF);
    gv_scene_free(sc);
}

/* `haff sweep --help`. */
static void sweep_help(void)
{
    printf("usage: haff sweep [--closure %s] --x-from X0 --x-to X1 [--n K]\n"
           "                  [--spacing log|lin] [--scene FILE ...] [--set key=value] [--json]\n"
           "                  [any solve option]\n"
           "\n"
           "Solves at K values of x from X0 to X1 (default K = 60, geometric spacing), each\n"
           "solve starting from the previous solution (continuation in x) with the same\n"
           "workspaces (closure auto: kinetic, or qi with calibrated constants). Prints x,\n"
           "T_wall, rho_wall, y_exp, converged, valid (the closure's own check) per point;\n"
           "--json prints\n"
           "{\"points\": [...]} with those keys and the provenance. Exit 3 if any point misses\n"
           "its tolerance.\n"
           "\n",
           haff_closure_choices());
    own_help(1);
}

/* --spacing log|lin. */
static int sweep_spacing(void *dest, const char *name, const char *v)
{
    (void)name;
    haff_solve_opts *o = dest;
    if (strcmp(v, "log") && strcmp(v, "lin"))
        return GV_FAIL(GV_EINVAL, "--spacing = '%s': expected log or lin", v);
    o->log_spacing = !strcmp(v, "log");
    return GV_OK;
}

#define SOLVE_NOPT 4
/* haff solve's own options, into o (the parser's and the help's one table, before the scene
 * part of args.h). */
static void solve_table(haff_solve_opts *o, gv_opt opts[SOLVE_NOPT])
{
    const gv_opt t[SOLVE_NOPT] = {
        {"--uncertainty", NULL, GV_OPT_FLAG, &o->uncertainty, 0, 0, 0, NULL, NULL,
         "an error band beside T_wall, phi_wall and y_exp: their spread over the closure's "
         "variants, each solved with one setting changed (kinetic: wall_rate=contact, "
         "spring_loss=off, wall=contact, phi_rest=0.815 and 0.852; qi, haff: the phi_rest "
         "pair and D=2), and the closure's measured error against md at the nearest md run of "
         "data/md (x, f, N/W; data/haff/md_error.csv)"},
        {"--json", NULL, GV_OPT_FLAG, &o->json, 0, 0, 0, NULL, NULL,
         "print one JSON object (summary, profile, provenance) only"},
        {"-o", NULL, GV_OPT_TEXT, &o->csv_path, 0, 0, 0, NULL, "FILE",
         "write the profile as CSV with a provenance header"},
        {"--summary", NULL, GV_OPT_TEXT, &o->summary_path, 0, 0, 0, NULL, "FILE",
         "write the JSON object to FILE"},
    };
    memcpy(opts, t, sizeof t);
}

#define SWEEP_NOPT 5
/* haff sweep's own options, into o (the parser's and the help's one table, before the scene
 * part of args.h). */
static void sweep_table(haff_solve_opts *o, gv_opt opts[SWEEP_NOPT])
{
    const gv_opt t[SWEEP_NOPT] = {
        {"--x-from", NULL, GV_OPT_REAL, &o->x_from, 0, 1e4, GV_OPT_LO_CLOSED, NULL, "X0",
         "the first x (cm/s)"},
        {"--x-to", NULL, GV_OPT_REAL, &o->x_to, 0, 1e4, GV_OPT_LO_CLOSED, NULL, "X1",
         "the last x (cm/s)"},
        {"--n", NULL, GV_OPT_LONG, &o->n, 1, 1e5, 0, NULL, "K", "points (default 60)"},
        {"--spacing", NULL, GV_OPT_CALL, o, 0, 0, 0, sweep_spacing, "log|lin",
         "geometric (default) or uniform spacing in x"},
        {"--json", NULL, GV_OPT_FLAG, &o->json, 0, 0, 0, NULL, NULL,
         "print {\"points\": [...]} and the provenance"},
    };
    memcpy(opts, t, sizeof t);
}

/* The option lines of solve's or sweep's --help: its own options, --scene and --set. */
static void own_help(int sweep)
{
    haff_solve_opts o;
    gv_opt own[SWEEP_NOPT > SOLVE_NOPT ? SWEEP_NOPT : SOLVE_NOPT];
    size_t nown = sweep ? SWEEP_NOPT : SOLVE_NOPT;
    if (sweep)
        sweep_table(&o, own);
    else
        solve_table(&o, own);
    haff_args_help(stdout, own, nown);
}

/* Parse the arguments of solve or sweep into the scene (solve_table or sweep_table, then the
 * scene part of args.h). GV_EINVAL with a message on any bad argument. */
static int parse_args(int argc, char **argv, gv_scene *sc, haff_solve_opts *o, int sweep, int *help)
{
    gv_opt own[SWEEP_NOPT > SOLVE_NOPT ? SWEEP_NOPT : SOLVE_NOPT];
    size_t nown = sweep ? SWEEP_NOPT : SOLVE_NOPT;
    if (sweep)
        sweep_table(o, own);
    else
        solve_table(o, own);
    haff_scene_opts s;
    int rc = haff_args_table(&s, sc, own, nown);
    if (rc) return rc;
    rc = haff_args_parse(argc, argv, &s, sweep ? "haff sweep" : "haff solve", help);
    haff_args_free(&s);
    return rc;
}

/* See cmd_solve.h. */
int haff_solve_parse(int argc, char **argv, haff_solve_args *a, int *help)
{
    memset(a, 0, sizeof *a);
    *help = 0;
    if (!(a->sc = haff_scene_alloc())) return GV_ENOMEM;
    haff_solve_opts *o = &a->o;
    int rc;
    if ((rc = parse_args(argc, argv, a->sc, o, 0, help)) || *help) return rc;
    /* closure = auto (the default): haff_request_from_scene picks kinetic, or qi where
     * Haff's constants are calibrated; haff_solve_main falls back to kinetic when qi's own
     * validity check fails (s/d above `threshold` at the plate or below half the pile). */
    if ((rc = haff_request_from_scene(a->sc, &a->rq))) return rc;
    a->auto_closure = a->rq.auto_closure;
    /* outputs that cannot be written are refused before any work (exit 2) */
    if (o->csv_path && (rc = gv_check_output_path(o->csv_path, "-o"))) return rc;
    if (o->summary_path && (rc = gv_check_output_path(o->summary_path, "--summary"))) return rc;
    return GV_OK;
}

/* See cmd_solve.h. */
int haff_sweep_parse(int argc, char **argv, haff_solve_args *a, int *help)
{
    memset(a, 0, sizeof *a);
    *help = 0;
    if (!(a->sc = haff_scene_alloc())) return GV_ENOMEM;
    haff_solve_opts *o = &a->o;
    o->n = 60;
    o->log_spacing = 1;
    o->x_from = o->x_to = NAN;
    int rc;
    if ((rc = parse_args(argc, argv, a->sc, o, 1, help)) || *help) return rc;
    if (!isfinite(o->x_from) || !isfinite(o->x_to))
        return GV_FAIL(GV_EINVAL, "haff sweep needs --x-from and --x-to");
    if (o->log_spacing && !(o->x_from > 0 && o->x_to > 0))
        return GV_FAIL(GV_EINVAL, "--spacing log needs --x-from and --x-to > 0 (got %g, %g)",
                       o->x_from, o->x_to);
    if ((rc = haff_request_from_scene(a->sc, &a->rq))) return rc;
    a->rq.model.x = o->x_from;
    return GV_OK;
}

void haff_solve_args_free(haff_solve_args *a)
{
    gv_scene_free(a->sc);
    a->sc = NULL;
}

/* The model's derived quantities, for the summary. */
static cJSON *model_json(const haff_request *rq)
{
    const haff_model *m = &rq->model;
    cJSON *o = cJSON_CreateObject();
    if (!o) return NULL;
    cJSON_AddNumberToObject(o, "H", m->H);
    cJSON_AddNumberToObject(o, "d", m->d);
    cJSON_AddNumberToObject(o, "e_wall", m->e_w);
    if (rq->closure->needs == HAFF_NEEDS_GRAINS) { /* what the model derived from the grains */
        cJSON_AddNumberToObject(o, "e_pp", m->e_pp);
        cJSON_AddNumberToObject(o, "sigma", m->sigma);
        cJSON_AddNumberToObject(o, "m_mean", m->m);
        cJSON_AddNumberToObject(o, "rho_p", m->rho_p);
        cJSON_AddNumberToObject(o, "M_per_width", m->M);
        cJSON_AddNumberToObject(o, "phi_rest", m->phi_rest);
        cJSON_AddNumberToObject(o, "spring_loss_pp", m->spring_pp);
        cJSON_AddNumberToObject(o, "spring_loss_wall", m->spring_w);
    }
    return o;
}

/* The set-but-unused keys of the scene, as a JSON array. */
static cJSON *unused_json(const gv_scene *sc)
{
    cJSON *a = cJSON_CreateArray();
    for (size_t i = 0; a && i < gv_scene_size(sc); i++)
        if (user_unused(sc, i))
            cJSON_AddItemToArray(a, cJSON_CreateString(gv_scene_key(sc, i)->name));
    return a;
}

/* The error band as JSON: variants, their spread, the measured error against md. */
static cJSON *uncertainty_json(const haff_uncertainty *u)
{
    cJSON *o = cJSON_CreateObject(), *vars = o ? cJSON_AddArrayToObject(o, "variants") : NULL;
    cJSON *sp = o ? cJSON_AddObjectToObject(o, "spread") : NULL;
    if (!vars || !sp) {
        cJSON_Delete(o);
        return NULL;
    }
    for (int k = 0; k < u->nvar; k++) {
        cJSON *v = cJSON_CreateObject();
        if (!v) break;
        cJSON_AddStringToObject(v, "variant", u->var[k].name);
        cJSON_AddBoolToObject(v, "solved", u->var[k].ok);
        for (int q = 0; u->var[k].ok && q < 3; q++)
            haff_json_num_or_null(v, haff_band_names[q], u->var[k].value[q]);
        cJSON_AddItemToArray(vars, v);
    }
    for (int q = 0; q < 3; q++) {
        cJSON *r = cJSON_AddObjectToObject(sp, haff_band_names[q]);
        if (!r) break;
        haff_json_num_or_null(r, "rel_lo", u->lo[q]);
        haff_json_num_or_null(r, "rel_hi", u->hi[q]);
    }
    if (!u->has_md) {
        cJSON_AddNullToObject(o, "md_error");
        return o;
    }
    cJSON *m = cJSON_AddObjectToObject(o, "md_error");
    if (!m) return o;
    cJSON_AddStringToObject(m, "run", u->md_run);
    cJSON_AddStringToObject(m, "source", "data/haff/md_error.csv (theory/md - 1; cell0: md's "
                                         "bottom cell, the theory averaged over it)");
    haff_json_num_or_null(m, "x", u->md_x);
    haff_json_num_or_null(m, "f", u->md_f);
    haff_json_num_or_null(m, "N", u->md_N);
    haff_json_num_or_null(m, "W", u->md_W);
    for (int q = 0; q < 3; q++) haff_json_num_or_null(m, haff_md_err_names[q], u->md_err[q]);
    return o;
}

/* The summary as JSON (caller frees with cJSON_Delete). */
static cJSON *result_json(const haff_request *rq, const haff_result *r, const gv_provenance *pv,
                          const haff_uncertainty *u)
{
    cJSON *o = cJSON_CreateObject();
    if (!o) return NULL;
    const haff_model *m = &rq->model;
    cJSON_AddStringToObject(o, "closure", rq->closure->name);
    cJSON_AddStringToObject(o, "method", haff_method_name(r->method));
    cJSON_AddNumberToObject(o, "x", m->x);
    cJSON_AddNumberToObject(o, "H", m->H);
    haff_json_num_or_null(o, "l", r->l);
    if (rq->closure->density == HAFF_DENSITY_REST) haff_json_num_or_null(o, "H_over_l", m->H / r->l);
    cJSON_AddStringToObject(o, "constants", haff_constants_label(rq));
    cJSON_AddStringToObject(o, "discretisation", haff_discretisation(r));
    cJSON_AddStringToObject(o, "wall_plane", haff_wall_plane(rq));
    haff_json_num_or_null(o, "y0", r->y0);
    haff_json_num_or_null(o, "B2", r->B2);
    haff_json_num_or_null(o, "T_wall", r->T0);
    haff_json_num_or_null(o, "s_wall", r->s0);
    haff_json_num_or_null(o, "s_wall_over_d", r->s0_over_d);
    haff_json_num_or_null(o, "rho_wall", r->rho0);
    haff_json_num_or_null(o, "phi_wall", haff_result_phi_wall(rq, r));
    haff_json_num_or_null(o, "y_exp", r->y_exp);
    haff_json_num_or_null(o, "y_fail", r->y_fail);
    if (rq->closure->validity == HAFF_VALID_GAP) cJSON_AddNumberToObject(o, "threshold", rq->threshold);
    haff_json_num_or_null(o, "error_estimate", r->error_estimate);
    cJSON_AddNumberToObject(o, "tol", rq->tol);
    cJSON_AddBoolToObject(o, "converged", r->converged);
    cJSON_AddBoolToObject(o, "valid", r->valid);
    cJSON *w = cJSON_AddArrayToObject(o, "warnings");
    for (int i = 0; w && i < r->nwarn; i++)
        cJSON_AddItemToArray(w, cJSON_CreateString(r->warnings[i]));
    cJSON_AddNumberToObject(o, "solve_seconds", r->solve_seconds);
    cJSON_AddNumberToObject(o, "setup_seconds", r->setup_seconds);
    cJSON_AddNumberToObject(o, "nodes", (double)r->nodes);
    cJSON_AddNumberToObject(o, "stages", rq->stages);
    cJSON_AddNumberToObject(o, "newton_iters", (double)r->newton_iters);
    cJSON_AddNumberToObject(o, "continuation_steps", r->continuation);
    cJSON *der = model_json(rq);
    if (der) cJSON_AddItemToObject(o, "derived", der);
    cJSON *un = unused_json(pv->scene);
    if (un) cJSON_AddItemToObject(o, "unused_keys", un);
    cJSON *uj = u ? uncertainty_json(u) : NULL;
    if (uj) cJSON_AddItemToObject(o, "uncertainty", uj);
    cJSON *prof = cJSON_AddObjectToObject(o, "profile");
    if (!prof || gv_json_add_array(prof, "y", r->y, r->n) ||
        gv_json_add_array(prof, "T", r->T, r->n) || gv_json_add_array(prof, "lnT", r->lnT, r->n) ||
        gv_json_add_array(prof, "s", r->s, r->n) || gv_json_add_array(prof, "rho", r->rho, r->n) ||
        gv_json_add_array(prof, "phi", r->phi, r->n) || gv_json_add_array(prof, "p", r->p, r->n) ||
        gv_json_add_array(prof, "q", r->q, r->n)) {
        cJSON_Delete(o);
        return NULL;
    }
    cJSON *prov = gv_provenance_json(pv);
    if (prov) cJSON_AddItemToObject(o, "provenance", prov);
    return o;
}

/* A relative difference as a signed percentage: +18, -3.7, +0.0; "-" when undefined. */
static const char *pct(char *buf, size_t n, double rel)
{
    return fnum(buf, n, fabs(rel) < 0.1 ? "%+.1f" : "%+.0f", 100 * rel);
}

/* The three lines of the error band: each quantity with the spread over the variants, and for
 * md's comparable quantities the measured error at the nearest md run. */
static void band_lines(const haff_uncertainty *u, char band[3][200])
{
    static const char *unit[3] = {" cm^2/s^2", "", " cm"};
    for (int q = 0; q < 3; q++) {
        char v[40], lo[40], hi[40];
        int n = snprintf(band[q], 200, "%-8s %s%s (variants %s..%s%%", haff_band_names[q],
                         fnum(v, 40, "%.4g", u->nominal[q]), unit[q], pct(lo, 40, u->lo[q]),
                         pct(hi, 40, u->hi[q]));
        if (q == 2 && u->has_md)
            snprintf(band[q] + n, (size_t)(200 - n), "; against md at x = %g, f = %g Hz, N = %g, W = %g: %s%%)",
                     u->md_x, u->md_f, u->md_N, u->md_W, pct(v, 40, u->md_err[2]));
        else if (q < 2 && u->has_md)
            snprintf(band[q] + n, (size_t)(200 - n), "; md's bottom cell there: %s %s%%)",
                     haff_md_err_names[q == 0 ? 1 : 0], pct(v, 40, u->md_err[q == 0 ? 1 : 0]));
        else
            snprintf(band[q] + n, (size_t)(200 - n), "; no md run to compare)");
    }
}

/* v as %.17g, or nothing when it is not finite (a quantity the closure does not define there,
 * e.g. s at the free surface where it diverges): CSV rows never hold nan or inf. */
static void csv_field(FILE *f, double v, int first)
{
    if (!first) fputc(',', f);
    if (isfinite(v)) fprintf(f, "%.17g", v);
}

/* The profile as CSV with the provenance header, into an open (uncommitted) atomic file. */
static void write_csv(gv_afile *af, const haff_request *rq, const haff_result *r,
                      const gv_provenance *pv, const haff_uncertainty *u)
{
    FILE *f = gv_afile_stream(af);
    gv_provenance_write_csv(f, pv);
    char tw[32], sw[32], ye[32], ee[32];
    fprintf(f,
            "# closure %s, method %s (%s), constants %s: T_wall = %s, s_wall = %s, y_exp = %s, "
            "error_estimate = %s, converged = %s, valid = %s\n",
            rq->closure->name, haff_method_name(r->method), haff_discretisation(r),
            haff_constants_label(rq), fnum(tw, sizeof tw, "%.17g", r->T0),
            fnum(sw, sizeof sw, "%.17g", r->s0), fnum(ye, sizeof ye, "%.17g", r->y_exp),
            fnum(ee, sizeof ee, "%.3g", r->error_estimate), r->converged ? "true" : "false",
            r->valid ? "true" : "false");
    fprintf(f, "# y from the theory's wall: %s; T is the granular temperature per unit mass\n",
            haff_wall_plane(rq));
    if (rq->uncalibrated)
        fprintf(f, "# uncalibrated: Haff's constants t = r = gamma = a = 1, T is not in physical "
                   "units (calibrate with haff fit, or --scene data/haff/calibration_%s.scene)\n",
                rq->closure->name);
    fprintf(f, "# units: y cm, T cm^2/s^2, sqrtT cm/s, s cm, rho %s, phi area fraction, "
               "p dyn/cm, q erg/(cm s); an empty field: not defined there (s diverges at the "
               "free surface; relax has no s or p)\n",
            rq->closure->density == HAFF_DENSITY_PHI ? "= phi (area fraction)"
                                                      : "in units of rho_rest");
    if (u) {
        char band[3][200];
        band_lines(u, band);
        for (int q = 0; q < 3; q++) fprintf(f, "# uncertainty: %s\n", band[q]);
    }
    fprintf(f, "y,T,sqrtT,s,rho,lnT,phi,p,q\n");
    for (size_t i = 0; i < r->n; i++) {
        double v[9] = {r->y[i], r->T[i],   sqrt(r->T[i]), r->s[i], r->rho[i],
                       r->lnT[i], r->phi[i], r->p[i],     r->q[i]};
        for (int k = 0; k < 9; k++) csv_field(f, v[k], k == 0);
        fputc('\n', f);
    }
}

/* The output set (-o CSV and --summary JSON) all or nothing: both are written in full to
 * temporary files first and renamed only when both are complete. */
static int write_outputs(const haff_solve_opts *o, const haff_request *rq, const haff_result *r,
                         const gv_provenance *pv, const char *json_text,
                         const haff_uncertainty *u)
{
    gv_afile *csv = NULL, *sum = NULL;
    if (o->csv_path && !(csv = gv_afile_open(o->csv_path))) return GV_EIO;
    if (o->summary_path && !(sum = gv_afile_open(o->summary_path))) {
        gv_afile_abort(csv);
        return GV_EIO;
    }
    if (csv) write_csv(csv, rq, r, pv, u);
    if (sum) fprintf(gv_afile_stream(sum), "%s\n", json_text);
    if ((csv && ferror(gv_afile_stream(csv))) || (sum && ferror(gv_afile_stream(sum)))) {
        gv_afile_abort(csv);
        gv_afile_abort(sum);
        return GV_FAIL(GV_EIO, "error writing the output files");
    }
    gv_afile *set[2] = {csv, sum};
    return gv_afile_commit_set(set, 2);
}

/* The readable summary's head: the closure, the bed and the wall values. */
static void print_head(const haff_request *rq, const haff_result *r)
{
    const haff_model *m = &rq->model;
    int phi = rq->closure->density == HAFF_DENSITY_PHI;
    char b[5][40];
    printf("haff solve: closure %s, method %s, x = A f = %g cm/s, H = %g cm", rq->closure->name,
           haff_method_name(r->method), m->x, m->H);
    if (!phi)
        printf(", l = %s cm (H/l = %s)\n", fnum(b[0], 40, "%g", r->l),
               fnum(b[1], 40, "%g", m->H / r->l));
    else
        printf(", e_pp = %.5g, e_w = %.5g, spring loss %.3g/%.3g\n", m->e_pp, m->e_w, m->spring_pp,
               m->spring_w);
    if (rq->uncalibrated)
        printf("  UNCALIBRATED: Haff's constants t = r = gamma = a = 1, so T is not in physical "
               "units\n  (use --scene data/haff/calibration_%s.scene, fitted to md, or the kinetic "
               "closure)\n",
               rq->closure->name);
    printf("  wall values at y = 0 (%s):\n", haff_wall_plane(rq));
    if (phi)
        printf("  T_wall = %s cm^2/s^2 (T_wall/x^2 = %s), phi_wall = %s, s_wall/d = %s\n",
               fnum(b[0], 40, "%.10g", r->T0), fnum(b[1], 40, "%.6g", r->B2),
               fnum(b[2], 40, "%.6g", r->rho0), fnum(b[3], 40, "%.4g", r->s0_over_d));
    else
        printf("  T_wall = %s cm^2/s^2 (B^2 = %s), s_wall/d = %s, rho_wall/rho_rest = %s\n",
               fnum(b[0], 40, "%.10g", r->T0), fnum(b[1], 40, "%.10g", r->B2),
               fnum(b[2], 40, "%.4g", r->s0_over_d), fnum(b[3], 40, "%.6g", r->rho0 / m->rho_rest));
    printf("  y_exp = %s cm (centre-of-mass rise over the rest pile)", fnum(b[0], 40, "%.6g", r->y_exp));
    if (!isfinite(r->y_fail))
        printf(", validity not evaluated by this method\n");
    else if (rq->closure->validity == HAFF_VALID_KNUDSEN)
        printf(", hydrodynamics valid below y = %.6g cm (Knudsen number < 1)\n", r->y_fail);
    else
        printf(", top y0 = %g cm, valid below y = %.6g cm (s/d < %g)\n", r->y0, r->y_fail,
               rq->threshold);
}

/* The readable summary and profile table on stdout. */
static void print_human(const haff_request *rq, const haff_result *r, const gv_scene *sc,
                        const haff_uncertainty *u)
{
    int phi = rq->closure->density == HAFF_DENSITY_PHI; /* its columns: phi, p, q or s, rho */
    char b[6][40];
    print_head(rq, r);
    printf("  error estimate %s (tol %.3g): %s; %s", fnum(b[0], 40, "%.3g", r->error_estimate),
           rq->tol, r->converged ? "converged" : "NOT converged", r->valid ? "valid" : "NOT valid");
    if (r->nodes) printf("; %zu %s, %ld Newton iterations", r->nodes,
                         r->method == HAFF_RELAX ? "cells" : "nodes", r->newton_iters);
    if (r->continuation) printf(" (%d continuation steps)", r->continuation);
    if (r->relaxed) printf(" (started from a time relaxation)");
    printf("; solve %.3g ms\n", 1e3 * r->solve_seconds);
    if (r->method == HAFF_RELAX || r->method == HAFF_PAPER)
        printf("  discretisation: %s\n", haff_discretisation(r));
    if (u) {
        char band[3][200];
        band_lines(u, band);
        printf("  error band (--uncertainty):\n");
        for (int q = 0; q < 3; q++) printf("    %s\n", band[q]);
        printf("    variants:");
        for (int k = 0; k < u->nvar; k++)
            printf(" %s%s%s", u->var[k].name, u->var[k].ok ? "" : " (no solution)",
                   k + 1 < u->nvar ? "," : "\n");
    }
    for (int i = 0; i < r->nwarn; i++) printf("  warning: %s\n", r->warnings[i]);
    int md_only = 0;
    for (size_t i = 0; i < gv_scene_size(sc); i++) {
        if (!user_unused(sc, i)) continue;
        if (gv_scene_key(sc, i)->use & GV_USE_HAFF)
            printf("  note: key %s is set but not used by this closure\n", gv_scene_key(sc, i)->name);
        else
            md_only++;
    }
    if (md_only) printf("  note: md's own keys, set but not read by haff:");
    for (size_t i = 0; md_only && i < gv_scene_size(sc); i++) /* md's own keys: one line */
        if (user_unused(sc, i) && !(gv_scene_key(sc, i)->use & GV_USE_HAFF))
            printf(" %s", gv_scene_key(sc, i)->name);
    if (md_only) printf("\n");
    if (phi)
        printf("%14s %14s %14s %14s %14s %14s\n", "y", "T", "sqrtT", "phi", "p", "q");
    else
        printf("%14s %14s %14s %14s %14s\n", "y", "T", "sqrtT", "s", "rho");
    int undefined = 0;
    for (size_t i = 0; i < r->n; i++) {
        double v[6] = {r->y[i], r->T[i], sqrt(r->T[i]), phi ? r->phi[i] : r->s[i],
                       phi ? r->p[i] : r->rho[i], r->q[i]};
        for (int k = 0; k < (phi ? 6 : 5); k++) {
            printf("%s%14s", k ? " " : "", fnum(b[k], 40, "%.8g", v[k]));
            undefined |= !isfinite(v[k]);
        }
        printf("\n");
    }
    if (undefined)
        printf("(-: not defined there: s diverges at the free surface; relax has no s or p)\n");
}

/* `haff solve`: parse, solve, write; returns the exit status (0, 1, 2 or 3). */
int haff_solve_main(int argc, char **argv)
{
    haff_solve_args a;
    int help = 0, rc;
    haff_result res = {0};
    haff_uncertainty unc;
    cJSON *json = NULL;
    char *text = NULL;
    rc = haff_solve_parse(argc, argv, &a, &help);
    const haff_solve_opts o = a.o;
    gv_scene *sc = a.sc;
    haff_request rq = a.rq;
    int auto_closure = a.auto_closure;
    if (rc) goto out;
    if (help) {
        solve_help();
        goto out;
    }
    char reason[600] = "";
    if ((rc = haff_solve_scene(sc, &rq, auto_closure, &res, reason, sizeof reason))) goto out;
    if (auto_closure && !o.json) printf("closure auto: %s\n", reason);
    if (o.uncertainty && (rc = haff_uncertainty_eval(sc, &rq, &res, &unc))) goto out;
    gv_provenance pv = {"haff solve", argc, argv, sc, GV_USE_HAFF};
    if (o.json || o.summary_path) {
        json = result_json(&rq, &res, &pv, o.uncertainty ? &unc : NULL);
        if (json && auto_closure) {
            cJSON *ch = cJSON_CreateObject();
            if (ch) {
                cJSON_AddStringToObject(ch, "asked", "auto");
                cJSON_AddStringToObject(ch, "chosen", rq.closure->name);
                cJSON_AddStringToObject(ch, "reason", reason);
                cJSON_AddItemToObject(json, "closure_choice", ch);
            }
        }
        text = json ? gv_json_print(json) : NULL;
        if (!text) {
            rc = GV_FAIL(GV_ENOMEM, "out of memory writing JSON");
            goto out;
        }
    }
    if ((o.csv_path || o.summary_path) && (rc = write_outputs(&o, &rq, &res, &pv, text,
                                                              o.uncertainty ? &unc : NULL)))
        goto out;
    if (o.json)
        printf("%s\n", text);
    else
        print_human(&rq, &res, sc, o.uncertainty ? &unc : NULL);
out:
    free(text);
    cJSON_Delete(json);
    int converged = res.converged || help || rc;
    haff_result_free(&res);
    haff_solve_args_free(&a);
    if (rc) return rc;
    return converged ? 0 : 3;
}

/* The readable sweep's head. */
static void sweep_head(const haff_solve_opts *o, const haff_request *rq)
{
    printf("# haff sweep: closure %s%s, %ld points, x from %g to %g (%s spacing)%s\n",
           rq->closure->name, rq->auto_closure ? " (auto)" : "", o->n, o->x_from, o->x_to,
           o->log_spacing ? "log" : "lin",
           rq->uncalibrated ? "; UNCALIBRATED: Haff's constants t = r = gamma = a = 1, T "
                              "not in physical units"
                            : "");
    printf("%14s %16s %14s %14s %10s %6s %8s\n", "x", "T_wall", "rho_wall", "y_exp",
           "converged", "valid", "ms");
}

/* One point of the sweep: into the JSON array points, or a row of the table (points NULL). */
static int sweep_point(cJSON *points, double x, const haff_result *res)
{
    if (!points) {
        char b[3][40];
        printf("%14.8g %16s %14s %14s %10s %6s %8.3f\n", x, fnum(b[0], 40, "%.10g", res->T0),
               fnum(b[1], 40, "%.8g", res->rho0), fnum(b[2], 40, "%.8g", res->y_exp),
               res->converged ? "true" : "false", res->valid ? "true" : "FALSE",
               1e3 * res->solve_seconds);
        return GV_OK;
    }
    cJSON *pt = cJSON_CreateObject();
    if (!pt) return GV_FAIL(GV_ENOMEM, "out of memory");
    cJSON_AddNumberToObject(pt, "x", x);
    static const char *const wall[3] = {"T_wall", "rho_wall", "y_exp"};
    const double wv[3] = {res->T0, res->rho0, res->y_exp};
    for (int q = 0; q < 3; q++) haff_json_num_or_null(pt, wall[q], wv[q]);
    cJSON_AddBoolToObject(pt, "converged", res->converged);
    cJSON_AddBoolToObject(pt, "valid", res->valid);
    haff_json_num_or_null(pt, "error_estimate", res->error_estimate);
    cJSON_AddNumberToObject(pt, "nodes", (double)res->nodes);
    cJSON_AddNumberToObject(pt, "newton_iters", (double)res->newton_iters);
    cJSON_AddItemToArray(points, pt);
    return GV_OK;
}

/* The sweep's JSON on stdout: its points, the closure and the provenance. */
static int sweep_json(cJSON *json, const haff_request *rq, gv_scene *sc, int argc, char **argv)
{
    cJSON_AddStringToObject(json, "closure", rq->closure->name);
    cJSON_AddStringToObject(json, "constants", haff_constants_label(rq));
    cJSON *un = unused_json(sc);
    if (un) cJSON_AddItemToObject(json, "unused_keys", un);
    gv_provenance pv = {"haff sweep", argc, argv, sc, GV_USE_HAFF};
    cJSON *prov = gv_provenance_json(&pv);
    if (prov) cJSON_AddItemToObject(json, "provenance", prov);
    char *text = gv_json_print(json);
    if (!text) return GV_FAIL(GV_ENOMEM, "out of memory writing JSON");
    printf("%s\n", text);
    free(text);
    return GV_OK;
}

/* `haff sweep`: continuation over x; returns the exit status. */
int haff_sweep_main(int argc, char **argv)
{
    haff_solve_args a;
    int help = 0, rc, all_converged = 1;
    haff_solver *solver = NULL;
    cJSON *json = NULL, *points = NULL;
    rc = haff_sweep_parse(argc, argv, &a, &help);
    const haff_solve_opts o = a.o;
    gv_scene *sc = a.sc;
    const haff_request rq = a.rq;
    if (rc) goto out;
    if (help) {
        sweep_help();
        goto out;
    }
    if (!(solver = haff_solver_new(&rq, &rc))) goto out;
    if (o.json) {
        json = cJSON_CreateObject();
        points = json ? cJSON_AddArrayToObject(json, "points") : NULL;
        if (!points) {
            rc = GV_FAIL(GV_ENOMEM, "out of memory");
            goto out;
        }
    } else {
        sweep_head(&o, &rq);
    }
    for (long k = 0; k < o.n; k++) {
        double f = o.n > 1 ? (double)k / (double)(o.n - 1) : 0;
        double x = o.log_spacing ? o.x_from * pow(o.x_to / o.x_from, f)
                                 : o.x_from + (o.x_to - o.x_from) * f;
        if (k == o.n - 1) x = o.x_to;
        haff_result res;
        if ((rc = haff_solver_solve(solver, x, &res))) goto out;
        all_converged &= res.converged;
        rc = sweep_point(points, x, &res);
        haff_result_free(&res);
        if (rc) goto out;
    }
    if (o.json) rc = sweep_json(json, &rq, sc, argc, argv);
out:
    cJSON_Delete(json);
    haff_solver_free(solver);
    haff_solve_args_free(&a);
    if (rc) return rc;
    return help || all_converged ? 0 : 3;
}
