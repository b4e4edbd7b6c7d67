/* haff_fit_cli.c: `haff fit` (the command; the least squares are haff_fit.c). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "gv_error.h"
#include "gv_keys.h"
#include "gv_mdrun.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "haff_compare.h"
#include "haff_fit.h"
#include "haff_solve.h"

static void fit_usage(FILE *out)
{
    fprintf(out,
            "usage: haff fit --closure qi --md DIR [--md DIR ...] [--x-max X] [--x-min X]\n"
            "                [--save FILE] [--json]\n"
            "\n"
            "Fits the QI closure's undetermined constants to md runs: t, lambda = l/d =\n"
            "sqrt(r/gamma) and c = r d/a (cm), the combinations the QI solution depends on, to\n"
            "md's bottom-cell area fraction and mass-weighted T and to y_exp, weighted by md's\n"
            "sems (floored at 1%%), with GSL's gsl_multifit_nlinear; the runs with x in\n"
            "[x-min, x-max] (default [0, 3]) whose y_exp exceeds twice its sem (fluidised) are\n"
            "fitted. Prints the constants with standard errors, chi^2 per degree of freedom,\n"
            "every run's md values against the fitted theory (all x), and the smallest x at\n"
            "which the fitted theory leaves md's error bars (2 sem in any of the three).\n"
            "--save FILE writes the constants as a scene fragment (t, r = 1, gamma, a for the\n"
            "runs' d) for haff solve --scene. --closure haff is not available yet.\n");
}

/* The QI point of a run: its scene's bed with the constants left to the fit. */
static int fit_point_of(const gv_mdrun *run, haff_fit_point *q)
{
    gv_scene *sc = gv_scene_alloc_all();
    if (!sc) return GV_ENOMEM;
    haff_request rq;
    int rc = gv_mdrun_apply_scene(run, sc);
    if (!rc) rc = gv_scene_set(sc, "closure", "qi", "haff fit");
    if (!rc) rc = haff_request_from_scene(sc, &rq);
    gv_scene_free(sc);
    if (rc) return rc;
    memset(q, 0, sizeof *q);
    q->p = haff_qi_params_of(&rq.model);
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

int haff_fit_main(int argc, char **argv)
{
    char **mdpaths = calloc((size_t)argc, sizeof *mdpaths);
    int nmd = 0, json = 0, rc = GV_OK;
    double xmax = 3, xmin = 0;
    const char *save = NULL, *closure = NULL;
    gv_mdrun *runs = NULL;
    haff_fit_point *pts = NULL, *all = NULL;
    size_t nruns = 0, npts = 0;
    if (!mdpaths) return GV_FAIL(GV_ENOMEM, "out of memory");
    for (int i = 2; i < argc && !rc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fit_usage(stdout);
            goto out;
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if (!strcmp(a, "--md") || !strcmp(a, "--closure") || !strcmp(a, "--save") ||
                   !strcmp(a, "--x-max") || !strcmp(a, "--x-min")) {
            if (!v) {
                rc = GV_FAIL(GV_EINVAL, "%s needs a value", a);
                break;
            }
            i++;
            if (!strcmp(a, "--md"))
                mdpaths[nmd++] = (char *)v;
            else if (!strcmp(a, "--closure"))
                closure = v;
            else if (!strcmp(a, "--save"))
                save = v;
            else {
                char *end;
                double x = strtod(v, &end);
                if (*end || end == v || !isfinite(x) || x < 0 ||
                    strspn(v, "0123456789+-.eE") != strlen(v))
                    rc = GV_FAIL(GV_EINVAL, "%s = '%s': expected a number >= 0", a, v);
                else if (!strcmp(a, "--x-max"))
                    xmax = x;
                else
                    xmin = x;
            }
        } else {
            rc = GV_FAIL(GV_EINVAL, "unknown argument '%s' (see haff fit --help)", a);
        }
    }
    if (rc) goto out;
    if (!closure || strcmp(closure, "qi")) {
        rc = GV_FAIL(GV_EINVAL, closure && !strcmp(closure, "haff")
                                    ? "fit --closure haff: not available yet (only qi)"
                                    : "haff fit needs --closure qi");
        goto out;
    }
    if (nmd == 0) {
        rc = GV_FAIL(GV_EINVAL, "haff fit needs --md DIR (see haff fit --help)");
        goto out;
    }
    if (!(xmax > xmin)) {
        rc = GV_FAIL(GV_EINVAL, "--x-max %g must exceed --x-min %g", xmax, xmin);
        goto out;
    }
    if (save && (rc = gv_check_output_path(save, "--save"))) goto out;
    rc = haff_read_mdruns(mdpaths, nmd, &runs, &nruns);
    if (rc) goto out;
    pts = calloc(nruns ? nruns : 1, sizeof *pts);
    all = calloc(nruns ? nruns : 1, sizeof *all);
    if (!pts || !all) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto out;
    }
    for (size_t r = 0; r < nruns && !rc; r++) {
        rc = fit_point_of(&runs[r], &all[r]);
        const gv_mdrun *R = &runs[r];
        int fluid = haff_mdrun_fluidised(R);
        if (!rc && R->x >= xmin && R->x <= xmax && fluid) pts[npts++] = all[r];
    }
    if (rc) goto out;
    if (npts < 2) {
        rc = GV_FAIL(GV_EINVAL, "fit: %zu fluidised md runs with x in [%g, %g]; at least 2 are "
                                "needed", npts, xmin, xmax);
        goto out;
    }
    /* starts: the constants at 1 (c = d), then a spread, keeping the best converged fit */
    static const double starts[4][3] = {{1, 1, 0.2}, {0.3, 3, 0.05}, {3, 0.3, 1}, {1, 5, 0.5}};
    haff_fit_result best = {0};
    int have = 0;
    for (int s = 0; s < 4; s++) {
        haff_fit_result fr;
        int r2 = haff_fit_qi(pts, npts, starts[s], &fr);
        if (r2 == GV_OK && (!have || fr.chi2 < best.chi2)) {
            best = fr;
            have = 1;
        }
    }
    if (!have) {
        rc = GV_FAIL(GV_ECONV, "fit: no start converged (%s)", gv_errmsg());
        goto out;
    }
    /* every run against the fitted theory; where it leaves md's error bars */
    double x_leave = NAN;
    cJSON *jo = json ? cJSON_CreateObject() : NULL, *jr = jo ? cJSON_AddArrayToObject(jo, "runs") : NULL;
    if (!json) {
        printf("haff fit: QI constants from %zu md runs with x in [%g, %g] (of %zu read)\n", npts,
               xmin, xmax, nruns);
        printf("  t        = %.6g +- %.2g\n", best.t, best.t_se);
        printf("  l/d      = %.6g +- %.2g   (sqrt(r/gamma))\n", best.lambda, best.lambda_se);
        printf("  r d/a    = %.6g +- %.2g cm%s\n", best.c, best.c_se,
               best.c < 3 * best.c_se || best.c < 1e-6 * pts[0].p.d
                   ? "   (consistent with 0: the wall's conduction term "
                                        "is not resolved)"
                                      : "");
        printf("  chi^2/dof = %.4g (%zu dof), %d iterations\n", best.chi2_dof, best.dof,
               best.iterations);
        printf("%-18s %6s %20s %9s %20s %9s %20s %9s\n", "run", "x", "md phi0", "qi", "md T0",
               "qi", "md y_exp", "qi");
    }
    /* runs in order of x for the "leaves the error bars" search */
    size_t *ord = malloc((nruns ? nruns : 1) * sizeof *ord);
    if (!ord) {
        cJSON_Delete(jo);
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto out;
    }
    for (size_t r = 0; r < nruns; r++) ord[r] = r;
    for (size_t a = 1; a < nruns; a++)
        for (size_t b = a; b > 0 && runs[ord[b - 1]].x > runs[ord[b]].x; b--) {
            size_t tmp = ord[b];
            ord[b] = ord[b - 1];
            ord[b - 1] = tmp;
        }
    for (size_t k = 0; k < nruns; k++) {
        size_t r = ord[k];
        const gv_mdrun *R = &runs[r];
        double p0 = NAN, t0 = NAN, ye = NAN;
        int ok = haff_fit_theory(&all[r], best.t, best.lambda, best.c, &p0, &t0, &ye) == GV_OK;
        int fluid = haff_mdrun_fluidised(R);
        int out2 = ok && fluid &&
                   (fabs(p0 - R->rho0.mean) > 2 * R->rho0.sem ||
                    fabs(t0 - R->T0.mean) > 2 * R->T0.sem ||
                    fabs(ye - R->y_exp.mean) > 2 * R->y_exp.sem);
        if (out2 && R->x >= xmin && !isfinite(x_leave)) x_leave = R->x;
        if (json) {
            cJSON *e = cJSON_CreateObject();
            if (!e) continue;
            cJSON_AddStringToObject(e, "name", R->name);
            cJSON_AddNumberToObject(e, "x", R->x);
            haff_json_num_or_null(e, "phi0", p0);
            haff_json_num_or_null(e, "T0", t0);
            haff_json_num_or_null(e, "y_exp", ye);
            cJSON_AddBoolToObject(e, "outside_2sem", out2);
            cJSON_AddBoolToObject(e, "fitted", fluid && R->x >= xmin && R->x <= xmax);
            cJSON_AddItemToArray(jr, e);
        } else {
            printf("%-18s %6.3g %11.4g +- %-6.2g %9.4g %11.4g +- %-6.2g %9.4g %11.4g +- %-6.2g "
                   "%9.4g%s\n",
                   R->name, R->x, R->rho0.mean, R->rho0.sem, p0, R->T0.mean, R->T0.sem, t0,
                   R->y_exp.mean, R->y_exp.sem, ye, out2 ? "  (outside 2 sem)" : "");
        }
    }
    free(ord);
    if (json) {
        cJSON_AddNumberToObject(jo, "t", best.t);
        cJSON_AddNumberToObject(jo, "t_se", best.t_se);
        cJSON_AddNumberToObject(jo, "lambda", best.lambda);
        cJSON_AddNumberToObject(jo, "lambda_se", best.lambda_se);
        cJSON_AddNumberToObject(jo, "c", best.c);
        cJSON_AddNumberToObject(jo, "c_se", best.c_se);
        cJSON_AddNumberToObject(jo, "chi2_dof", best.chi2_dof);
        cJSON_AddNumberToObject(jo, "dof", (double)best.dof);
        cJSON_AddNumberToObject(jo, "fitted_runs", (double)npts);
        haff_json_num_or_null(jo, "x_leaves_md", x_leave);
        char *text = gv_json_print(jo);
        if (text) printf("%s\n", text);
        free(text);
        cJSON_Delete(jo);
    } else if (isfinite(x_leave)) {
        printf("the fitted theory leaves md's error bars (2 sem) first at x = %g\n", x_leave);
    } else {
        printf("the fitted theory stays within md's error bars (2 sem) for every run\n");
    }
    if (save) {
        double d = pts[0].p.d;
        char text[1024];
        snprintf(text, sizeof text,
                 "# QI constants fitted by haff fit to %zu md runs, x in [%g, %g]\n"
                 "# t = %.6g +- %.2g, l/d = %.6g +- %.2g, r d/a = %.6g +- %.2g cm, "
                 "chi^2/dof = %.4g; a below is for d = %g cm\n"
                 "t = %.10g\nr = 1\ngamma = %.10g\na = %.10g\n",
                 npts, xmin, xmax, best.t, best.t_se, best.lambda, best.lambda_se, best.c,
                 best.c_se, best.chi2_dof, d, best.t, 1 / (best.lambda * best.lambda),
                 /* the key's range caps a at 1e6: r d/a below d 1e-6 is a wall term of zero
                  * to the fit's precision */
                 d / best.c < 1e6 ? d / best.c : 1e6);
        if ((rc = gv_write_text_atomic(save, text))) goto out;
        if (!json) printf("  wrote %s\n", save);
    }
out:
    for (size_t r = 0; r < nruns; r++) gv_mdrun_free(&runs[r]);
    free(runs);
    free(pts);
    free(all);
    free(mdpaths);
    return rc;
}
