/* haff_main.c: the `haff` command line: steady Haff solutions of a vibrated bed.
 *
 *   haff solve [options]    profile T(y), s(y), rho(y) and summary for one x = A f
 *   haff bench [options]    work-precision table of the BVP, and scipy's solve_bvp if present
 *   haff keys               the scene keys with defaults and ranges
 *
 * Exit status: 0 success, 1 failure (I/O, library, no solution), 2 bad input, 3 a solution that
 * misses the tolerance asked for (written, with converged = false).
 */
#include "gv_error.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "haff_solve.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

extern const char haff_default_scene[];
int haff_bench_main(int argc, char **argv);

/* Scene keys of haff. Ranges are the physically meaningful ones; the solver's own checks
 * (e_wall < 1, x or A and f) come on top. */
static const gv_key haff_keys[] = {
    {"closure", GV_KEY_CHOICE, "qi", 0, 0, 0, "qi", "closure of Haff's equations"},
    {"method", GV_KEY_CHOICE, "bvp", 0, 0, 0, "exact|bvp|paper",
     "exact closed form, numerical BVP (KINSOL), or the paper's asymptotic formulas"},
    {"x", GV_KEY_REAL, NULL, 0, 1e4, GV_OPTIONAL, NULL, "wall velocity scale x = A f (cm/s)"},
    {"A", GV_KEY_REAL, NULL, 0, 1e3, GV_OPTIONAL, NULL, "vibration amplitude (cm)"},
    {"f", GV_KEY_REAL, NULL, 0, 1e6, GV_OPTIONAL | GV_LO_OPEN, NULL, "frequency (Hz)"},
    {"H", GV_KEY_REAL, "1.8", 0, 1e6, GV_LO_OPEN, NULL, "rest height of the pile = y0 (cm)"},
    {"t", GV_KEY_REAL, "1", 0, 1e6, GV_LO_OPEN, NULL, "Haff's pressure constant t"},
    {"r", GV_KEY_REAL, "1", 0, 1e6, GV_LO_OPEN, NULL, "Haff's conductivity constant r"},
    {"gamma", GV_KEY_REAL, "1", 0, 1e6, GV_LO_OPEN, NULL, "Haff's dissipation constant gamma"},
    {"a", GV_KEY_REAL, "1", 0, 1e6, GV_LO_OPEN, NULL, "wall constant a of Eq. (bc)"},
    {"e_wall", GV_KEY_REAL, "0.9684", 0, 1, GV_HI_OPEN, NULL,
     "particle-wall restitution coefficient e_w"},
    {"d", GV_KEY_REAL, "0.2", 0, 100, GV_LO_OPEN, NULL, "mean particle diameter (cm)"},
    {"D", GV_KEY_REAL, "3", 1, 3, 0, NULL, "exponent D in rho = m/(d+s)^D"},
    {"g", GV_KEY_REAL, "981", 0, 1e5, GV_LO_OPEN, NULL, "gravity (cm/s^2)"},
    {"rho_rest", GV_KEY_REAL, "1", 0, 1e6, GV_LO_OPEN, NULL,
     "density of the rest pile (sets the units of rho)"},
    {"points", GV_KEY_INT, NULL, 2, 1e6, GV_OPTIONAL, NULL,
     "profile points (exact, paper; default 101) or BVP mesh nodes (default: adaptive)"},
    {"tol", GV_KEY_REAL, "1e-10", 1e-14, 0.5, 0, NULL, "relative accuracy in T"},
    {"stages", GV_KEY_INT, "6", 1, 6, 0, NULL, "Gauss points per BVP interval (order 2*stages)"},
    {"threshold", GV_KEY_REAL, "0.1", 0, 10, GV_LO_OPEN, NULL,
     "s/d above which the QI assumption counts as broken"},
};
#define NKEYS (sizeof haff_keys / sizeof haff_keys[0])

/* One-line summary of the commands. */
static void usage(FILE *out)
{
    fprintf(out, "usage: haff solve [options]     steady profile for one x = A f\n"
                 "       haff bench [options]     work-precision benchmark (haff bench --help)\n"
                 "       haff keys                scene keys, defaults and ranges\n"
                 "       haff --version\n");
}

/* `haff solve --help`: every flag, then every scene key with default and range. */
static void solve_help(void)
{
    printf("usage: haff solve [--closure qi] [--method exact|bvp|paper] (--x X | --A A --f F)\n"
           "                  [--H H] [--t T] [--r R] [--gamma G] [--a A] [--e-wall E] [--d D]\n"
           "                  [--D DIM] [--g G] [--rho-rest RHO] [--points N | --tol TOL]\n"
           "                  [--stages K] [--threshold S] [--scene FILE] [--set key=value]\n"
           "                  [--json] [-o FILE.csv] [--summary FILE.json]\n"
           "\n"
           "Solves Haff's steady equations of a vibrated bed in the quasi-incompressible limit\n"
           "(J. Lee, Sec. 3): T(y) = A^2 I0^2((H-y)/l), l = d sqrt(r/gamma), with the wall\n"
           "condition Eq. (bc) at the plate and y0 = H.\n"
           "\n"
           "Values come from the embedded default scene (or --scene FILE instead), then the\n"
           "options in order. Every scene key is an option: --key VALUE, --key=VALUE or\n"
           "--set key=VALUE ('-' and '_' are the same in key names). A command-line --x\n"
           "replaces A and f from a scene, and --A/--f replace x.\n"
           "\n"
           "  --method exact   closed form with GSL's scaled Bessel functions (no overflow)\n"
           "  --method bvp     Gauss collocation BVP on KINSOL; error estimated by a second\n"
           "                   solve on a mesh with every interval halved (default)\n"
           "  --method paper   the paper's asymptotic formulas, Eqs. (tsol), (tsy), (ts),\n"
           "                   with the corrections described in the README\n"
           "  --points N       profile points (exact, paper) or fixed BVP mesh nodes\n"
           "  --tol TOL        relative accuracy in T; bvp refines the mesh until the error\n"
           "                   estimate meets it; converged = (error_estimate <= TOL)\n"
           "  --json           print one JSON object (summary, profile, provenance) only\n"
           "  -o FILE          write the profile as CSV with a provenance header\n"
           "  --summary FILE   write the JSON object to FILE\n"
           "Files are written atomically (temporary file, then rename).\n"
           "\n"
           "Exit status: 0 ok, 1 failure, 2 bad input, 3 not converged (results written).\n"
           "\n"
           "Scene keys:\n");
    gv_scene *sc = gv_scene_alloc(haff_keys, NKEYS);
    if (sc) gv_scene_print_keys(sc, stdout);
    gv_scene_free(sc);
}

typedef struct {
    int json;
    const char *csv_path, *summary_path;
} solve_opts;

/* Parse the solve arguments into the scene. GV_EINVAL with a message on any bad argument. */
static int parse_solve(int argc, char **argv, gv_scene *sc, solve_opts *o, int *help)
{
    const char *scene_path = NULL;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            *help = 1;
            return GV_OK;
        }
        if (!strcmp(argv[i], "--scene")) {
            if (i + 1 >= argc) return GV_FAIL(GV_EINVAL, "--scene needs a file name");
            scene_path = argv[++i];
        } else if (!strncmp(argv[i], "--scene=", 8)) {
            scene_path = argv[i] + 8;
        }
    }
    int rc = scene_path ? gv_scene_load_file(sc, scene_path)
                        : gv_scene_load_text(sc, haff_default_scene, "embedded default scene");
    if (rc) return rc;
    int cl_x = 0, cl_af = 0;
    for (int i = 2; i < argc; i++) {
        const char *arg = argv[i];
        if (!strcmp(arg, "--scene")) {
            i++;
            continue;
        }
        if (!strncmp(arg, "--scene=", 8)) continue;
        if (!strcmp(arg, "--json")) {
            o->json = 1;
            continue;
        }
        if (!strcmp(arg, "-o") || !strcmp(arg, "--summary")) {
            if (i + 1 >= argc) return GV_FAIL(GV_EINVAL, "%s needs a file name", arg);
            if (arg[1] == 'o')
                o->csv_path = argv[++i];
            else
                o->summary_path = argv[++i];
            continue;
        }
        char key[128];
        const char *val = NULL;
        if (!strcmp(arg, "--set")) {
            if (i + 1 >= argc) return GV_FAIL(GV_EINVAL, "--set needs key=value");
            const char *kv = argv[++i], *eq = strchr(kv, '=');
            if (!eq || eq == kv || (size_t)(eq - kv) >= sizeof key)
                return GV_FAIL(GV_EINVAL, "--set '%s': expected key=value", kv);
            memcpy(key, kv, (size_t)(eq - kv));
            key[eq - kv] = '\0';
            val = eq + 1;
        } else if (!strncmp(arg, "--", 2) && arg[2]) {
            const char *name = arg + 2, *eq = strchr(name, '=');
            size_t len = eq ? (size_t)(eq - name) : strlen(name);
            if (len >= sizeof key) return GV_FAIL(GV_EINVAL, "unknown option '%s'", arg);
            memcpy(key, name, len);
            key[len] = '\0';
            if (gv_scene_find(sc, key) < 0)
                return GV_FAIL(GV_EINVAL, "unknown option '%s' (see haff solve --help)", arg);
            if (eq) {
                val = eq + 1;
            } else {
                if (i + 1 >= argc) return GV_FAIL(GV_EINVAL, "option '%s' needs a value", arg);
                val = argv[++i];
            }
        } else {
            return GV_FAIL(GV_EINVAL, "unexpected argument '%s' (see haff solve --help)", arg);
        }
        char origin[160];
        snprintf(origin, sizeof origin, "command line (%s)", arg);
        if ((rc = gv_scene_set(sc, key, val, origin))) return rc;
        int idx = gv_scene_find(sc, key);
        const char *kname = gv_scene_key(sc, (size_t)idx)->name;
        if (!strcmp(kname, "x")) {
            cl_x = 1;
        } else if (!strcmp(kname, "A") || !strcmp(kname, "f")) {
            cl_af = 1;
        }
    }
    if (cl_x && cl_af) return GV_FAIL(GV_EINVAL, "give either --x or --A and --f, not both");
    if (cl_x) {
        gv_scene_unset(sc, "A");
        gv_scene_unset(sc, "f");
    } else if (cl_af) {
        gv_scene_unset(sc, "x");
    }
    return GV_OK;
}

/* Build the solve request from a validated scene. */
static int request_from_scene(const gv_scene *sc, haff_request *rq)
{
    memset(rq, 0, sizeof *rq);
    int hx = gv_scene_has(sc, "x"), hA = gv_scene_has(sc, "A"), hf = gv_scene_has(sc, "f");
    if (hx && (hA || hf))
        return GV_FAIL(GV_EINVAL, "the scene gives both x and A/f: give one of them");
    if (!hx && !(hA && hf)) return GV_FAIL(GV_EINVAL, "no wall velocity: give x, or both A and f");
    haff_qi_params *p = &rq->qi;
    p->x = hx ? gv_scene_real(sc, "x") : gv_scene_real(sc, "A") * gv_scene_real(sc, "f");
    p->H = gv_scene_real(sc, "H");
    p->t = gv_scene_real(sc, "t");
    p->r = gv_scene_real(sc, "r");
    p->gamma = gv_scene_real(sc, "gamma");
    p->a = gv_scene_real(sc, "a");
    p->e_w = gv_scene_real(sc, "e_wall");
    p->d = gv_scene_real(sc, "d");
    p->D = gv_scene_real(sc, "D");
    p->g = gv_scene_real(sc, "g");
    p->rho_rest = gv_scene_real(sc, "rho_rest");
    const char *m = gv_scene_str(sc, "method");
    rq->method = !strcmp(m, "exact") ? HAFF_EXACT : !strcmp(m, "paper") ? HAFF_PAPER : HAFF_BVP;
    rq->points = gv_scene_has(sc, "points") ? (size_t)gv_scene_int(sc, "points") : 0;
    rq->tol = gv_scene_real(sc, "tol");
    rq->stages = (int)gv_scene_int(sc, "stages");
    rq->threshold = gv_scene_real(sc, "threshold");
    if (p->x > 0 && !isfinite(log(p->x))) return GV_FAIL(GV_EINVAL, "x = %g is too small", p->x);
    return haff_qi_check(p);
}

/* The summary as JSON (caller frees with cJSON_Delete). */
static cJSON *result_json(const haff_request *rq, const haff_result *r, const gv_provenance *pv)
{
    cJSON *o = cJSON_CreateObject();
    if (!o) return NULL;
    cJSON_AddStringToObject(o, "closure", "qi");
    cJSON_AddStringToObject(o, "method", haff_method_name(r->method));
    cJSON_AddNumberToObject(o, "x", rq->qi.x);
    cJSON_AddNumberToObject(o, "H", rq->qi.H);
    cJSON_AddNumberToObject(o, "l", r->l);
    cJSON_AddNumberToObject(o, "H_over_l", rq->qi.H / r->l);
    cJSON_AddNumberToObject(o, "y0", r->y0);
    cJSON_AddNumberToObject(o, "B2", r->B2);
    cJSON_AddNumberToObject(o, "T0", r->T0);
    cJSON_AddNumberToObject(o, "s0", r->s0);
    cJSON_AddNumberToObject(o, "s0_over_d", r->s0_over_d);
    cJSON_AddNumberToObject(o, "rho0", r->rho0);
    cJSON_AddNumberToObject(o, "y_exp", r->y_exp);
    cJSON_AddNumberToObject(o, "y_fail", r->y_fail);
    cJSON_AddNumberToObject(o, "threshold", rq->threshold);
    cJSON_AddNumberToObject(o, "error_estimate", r->error_estimate);
    cJSON_AddNumberToObject(o, "tol", rq->tol);
    cJSON_AddBoolToObject(o, "converged", r->converged);
    cJSON_AddBoolToObject(o, "valid", r->valid);
    cJSON *w = cJSON_AddArrayToObject(o, "warnings");
    for (int i = 0; w && i < r->nwarn; i++)
        cJSON_AddItemToArray(w, cJSON_CreateString(r->warnings[i]));
    cJSON_AddNumberToObject(o, "solve_seconds", r->solve_seconds);
    cJSON_AddNumberToObject(o, "nodes", (double)r->nodes);
    cJSON_AddNumberToObject(o, "stages", rq->stages);
    cJSON_AddNumberToObject(o, "newton_iters", (double)r->newton_iters);
    cJSON *prof = cJSON_AddObjectToObject(o, "profile");
    if (!prof || gv_json_add_array(prof, "y", r->y, r->n) ||
        gv_json_add_array(prof, "T", r->T, r->n) || gv_json_add_array(prof, "lnT", r->lnT, r->n) ||
        gv_json_add_array(prof, "s", r->s, r->n) || gv_json_add_array(prof, "rho", r->rho, r->n)) {
        cJSON_Delete(o);
        return NULL;
    }
    cJSON *prov = gv_provenance_json(pv);
    if (prov) cJSON_AddItemToObject(o, "provenance", prov);
    return o;
}

/* The profile as CSV with the provenance header, written atomically. */
static int write_csv(const char *path, const haff_result *r, const gv_provenance *pv)
{
    gv_afile *af = gv_afile_open(path);
    if (!af) return GV_EIO;
    FILE *f = gv_afile_stream(af);
    gv_provenance_write_csv(f, pv);
    fprintf(f,
            "# method %s: T0 = %.17g, s0 = %.17g, y_exp = %.17g, error_estimate = %.3g, "
            "converged = %s, valid = %s\n",
            haff_method_name(r->method), r->T0, r->s0, r->y_exp, r->error_estimate,
            r->converged ? "true" : "false", r->valid ? "true" : "false");
    fprintf(f, "# units: y cm, T cm^2/s^2, sqrtT cm/s, s cm, rho in units of rho_rest\n");
    fprintf(f, "y,T,sqrtT,s,rho,lnT\n");
    for (size_t i = 0; i < r->n; i++)
        fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", r->y[i], r->T[i], sqrt(r->T[i]),
                r->s[i], r->rho[i], r->lnT[i]);
    return gv_afile_commit(af);
}

/* The readable summary and profile table on stdout. */
static void print_human(const haff_request *rq, const haff_result *r)
{
    printf("haff solve: closure qi, method %s, x = A f = %g cm/s, H = %g cm, l = %g cm "
           "(H/l = %g)\n",
           haff_method_name(r->method), rq->qi.x, rq->qi.H, r->l, rq->qi.H / r->l);
    printf("  T(0) = %.10g cm^2/s^2 (B^2 = %.10g), s(0)/d = %.4g, rho(0)/rho_rest = %.6g\n", r->T0,
           r->B2, r->s0_over_d, r->rho0 / rq->qi.rho_rest);
    printf("  y_exp = %.6g cm, y0 = H = %g cm, QI valid below y = %.6g cm (s/d < %g)\n", r->y_exp,
           r->y0, r->y_fail, rq->threshold);
    printf("  error estimate %.3g (tol %.3g): %s; %s", r->error_estimate, rq->tol,
           r->converged ? "converged" : "NOT converged", r->valid ? "QI valid" : "QI NOT valid");
    if (r->nodes) printf("; %zu nodes, %ld Newton iterations", r->nodes, r->newton_iters);
    printf("; solve %.3g ms\n", 1e3 * r->solve_seconds);
    for (int i = 0; i < r->nwarn; i++) printf("  warning: %s\n", r->warnings[i]);
    printf("%14s %14s %14s %14s %14s\n", "y", "T", "sqrtT", "s", "rho");
    for (size_t i = 0; i < r->n; i++)
        printf("%14.8g %14.8g %14.8g %14.8g %14.8g\n", r->y[i], r->T[i], sqrt(r->T[i]), r->s[i],
               r->rho[i]);
}

/* `haff solve`: parse, solve, write; returns the exit status (0, 1, 2 or 3). */
static int cmd_solve(int argc, char **argv)
{
    solve_opts o = {0};
    int help = 0, rc;
    haff_request rq;
    haff_result res = {0};
    cJSON *json = NULL;
    char *text = NULL;
    gv_scene *sc = gv_scene_alloc(haff_keys, NKEYS);
    if (!sc) return gv_report(stderr, "haff", GV_ENOMEM);
    if ((rc = parse_solve(argc, argv, sc, &o, &help))) goto out;
    if (help) {
        solve_help();
        goto out;
    }
    if ((rc = request_from_scene(sc, &rq))) goto out;
    if ((rc = haff_solve(&rq, &res))) goto out;
    gv_provenance pv = {"haff solve", argc, argv, sc};
    if (o.json || o.summary_path) {
        json = result_json(&rq, &res, &pv);
        text = json ? gv_json_print(json) : NULL;
        if (!text) {
            rc = GV_FAIL(GV_ENOMEM, "out of memory writing JSON");
            goto out;
        }
    }
    if (o.csv_path && (rc = write_csv(o.csv_path, &res, &pv))) goto out;
    if (o.summary_path && (rc = gv_write_line_atomic(o.summary_path, text))) goto out;
    if (o.json)
        printf("%s\n", text);
    else
        print_human(&rq, &res);
out:
    free(text);
    cJSON_Delete(json);
    int converged = res.converged || help || rc;
    haff_result_free(&res);
    gv_scene_free(sc);
    if (rc) return gv_report(stderr, "haff", rc);
    return converged ? 0 : 3;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("haff %s (git %s), GSL %s, SUNDIALS %s, cJSON %s\n", gv_project_version(),
               gv_git_hash(), gv_gsl_version(), gv_sundials_version(), gv_cjson_version());
        return 0;
    }
    if (!strcmp(argv[1], "solve")) return cmd_solve(argc, argv);
    if (!strcmp(argv[1], "bench")) return haff_bench_main(argc, argv);
    if (!strcmp(argv[1], "keys")) {
        gv_scene *sc = gv_scene_alloc(haff_keys, NKEYS);
        if (!sc) return gv_report(stderr, "haff", GV_ENOMEM);
        gv_scene_print_keys(sc, stdout);
        gv_scene_free(sc);
        return 0;
    }
    fprintf(stderr, "haff: error: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}
