/* gvbox_haff.c: the public interface of the continuum theory (gvbox_haff.h) over the solve
 * driver (haff_solve.h), the error band (uncertainty.h) and the comparison with md
 * (compare.h): the same functions `haff solve`, `haff sweep` and `haff compare` call. */
#define _POSIX_C_SOURCE 200809L
#include "gvbox_haff.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bed.h"
#include "compare.h"
#include "gv_error.h"
#include "gv_keys.h"
#include "gvbox_impl.h"
#include "haff_solve.h"
#include "uncertainty.h"

/* A private copy of the user's scene with haff's closure descriptions (haff_scene_alloc's
 * schema), so that a solve never changes the caller's scene (auto's fallback sets closure). */
static int private_scene(const gvbox_scene *s, gv_scene **out)
{
    *out = NULL;
    if (!s || !s->sc) return GV_FAIL(GV_EINVAL, "no scene (NULL handle)");
    gv_scene *probe = haff_scene_alloc(); /* sets the closure key's help once */
    gv_scene_free(probe);
    if (!probe) return GV_ENOMEM;
    if (!(*out = gv_scene_dup(s->sc))) return GV_ENOMEM;
    return GV_OK;
}

/* The profile of a solve: its columns, scalars, texts and warnings (gvbox_haff.h). */
static int profile_of(const haff_request *rq, const haff_result *r, const char *asked,
                      const char *reason, const haff_uncertainty *u, gvbox_profile **out)
{
    gvbox_profile *p = *out = gvbox_profile_new(r->n);
    if (!p) return GV_ENOMEM;
    const char *cn[] = {"y", "T", "lnT", "s", "rho", "phi", "p", "q"};
    const double *cv[] = {r->y, r->T, r->lnT, r->s, r->rho, r->phi, r->p, r->q};
    int rc = GV_OK;
    for (size_t k = 0; !rc && k < sizeof cn / sizeof *cn; k++)
        rc = gvbox_profile_add_column(p, cn[k], cv[k]);
    const char *sn[] = {"x", "H", "T_wall", "phi_wall", "s_wall", "rho_wall", "y_exp", "B2",
                        "y_fail", "error_estimate", "tol", "converged", "valid", "nodes",
                        "solve_seconds"};
    double sv[] = {rq->model.x, rq->model.H, r->T0, haff_result_phi_wall(rq, r), r->s0,
                   r->rho0, r->y_exp, r->B2, r->y_fail, r->error_estimate, rq->tol,
                   r->converged, r->valid, (double)r->nodes, r->solve_seconds};
    for (size_t k = 0; !rc && k < sizeof sn / sizeof *sn; k++)
        rc = gvbox_profile_add_scalar(p, sn[k], sv[k]);
    for (int q = 0; u && !rc && q < 3; q++) {
        char name[64];
        snprintf(name, sizeof name, "%s_var_lo", haff_band_names[q]);
        rc = gvbox_profile_add_scalar(p, name, u->lo[q]);
        snprintf(name, sizeof name, "%s_var_hi", haff_band_names[q]);
        if (!rc) rc = gvbox_profile_add_scalar(p, name, u->hi[q]);
        snprintf(name, sizeof name, "md_err_%s", haff_md_err_names[q]);
        if (!rc) rc = gvbox_profile_add_scalar(p, name, u->has_md ? u->md_err[q] : NAN);
    }
    const char *tn[] = {"closure", "closure_asked", "auto_reason", "method", "constants",
                        "wall_plane", "discretisation", "temperature"};
    const char *tv[] = {rq->closure->name, asked, reason, haff_method_name(r->method),
                        haff_constants_label(rq), haff_wall_plane(rq), haff_discretisation(r),
                        "granular temperature per unit mass (cm^2/s^2)"};
    for (size_t k = 0; !rc && k < sizeof tn / sizeof *tn; k++)
        if (tv[k]) rc = gvbox_profile_add_text(p, tn[k], tv[k]);
    for (int k = 0; !rc && k < r->nwarn; k++) rc = gvbox_profile_add_warning(p, r->warnings[k]);
    if (rc) {
        gvbox_profile_free(p);
        *out = NULL;
    }
    return rc;
}

int gvbox_haff_solve(const gvbox_scene *s, unsigned flags, gvbox_profile **out,
                     gvbox_error *err)
{
    if (!out) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_haff_solve: NULL out"));
    *out = NULL;
    if (flags & ~GVBOX_HAFF_UNCERTAINTY)
        return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_haff_solve: unknown flags 0x%x",
                                            flags & ~GVBOX_HAFF_UNCERTAINTY));
    gv_scene *sc;
    int rc = private_scene(s, &sc);
    haff_request rq;
    haff_result res = {0};
    haff_uncertainty unc;
    char reason[600] = "";
    char asked[32] = "";
    if (!rc) {
        snprintf(asked, sizeof asked, "%s", gv_scene_str(sc, "closure"));
        rc = haff_request_from_scene(sc, &rq);
    }
    if (!rc) rc = haff_solve_scene(sc, &rq, rq.auto_closure, &res, reason, sizeof reason);
    int unc_ok = 0;
    if (!rc && (flags & GVBOX_HAFF_UNCERTAINTY)) {
        rc = haff_uncertainty_eval(sc, &rq, &res, &unc);
        unc_ok = !rc;
    }
    if (!rc)
        rc = profile_of(&rq, &res, asked, reason[0] ? reason : NULL, unc_ok ? &unc : NULL, out);
    haff_result_free(&res);
    gv_scene_free(sc);
    return gvbox_error_set(err, rc);
}

int gvbox_haff_sweep(const gvbox_scene *s, const double *x, size_t n, gvbox_table **out,
                     gvbox_error *err)
{
    if (!out) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_haff_sweep: NULL out"));
    *out = NULL;
    if (!x || n == 0) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_haff_sweep: no drives"));
    for (size_t i = 0; i < n; i++)
        if (!(x[i] > 0) || !isfinite(x[i]))
            return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_haff_sweep: drive x[%zu] = %g: "
                                                           "must be a finite number > 0 (cm/s)",
                                                i, x[i]));
    gv_scene *sc;
    haff_request rq;
    haff_solver *solver = NULL;
    int rc = private_scene(s, &sc);
    if (!rc) rc = haff_request_from_scene(sc, &rq);
    if (!rc) solver = haff_solver_new(&rq, &rc);
    const char *names[] = {"x", "T_wall", "phi_wall", "s_wall", "y_exp", "error_estimate",
                           "converged", "valid"};
    gvbox_table *t = NULL;
    if (!rc && !(t = gvbox_table_new(8, names, NULL))) rc = GV_ENOMEM;
    for (size_t i = 0; !rc && i < n; i++) {
        haff_result res = {0};
        int src = haff_solver_solve(solver, x[i], &res);
        double row[8] = {x[i], NAN, NAN, NAN, NAN, NAN, 0, 0};
        if (src == GV_OK) {
            double v[8] = {x[i],    res.T0,           haff_result_phi_wall(&rq, &res),
                           res.s0,  res.y_exp,        res.error_estimate,
                           res.converged, res.valid};
            memcpy(row, v, sizeof row);
        } else if (src != GV_ECONV) {
            rc = src;
        }
        haff_result_free(&res);
        if (!rc) rc = gvbox_table_add_row(t, row, NULL);
    }
    haff_solver_free(solver);
    gv_scene_free(sc);
    if (rc) {
        gvbox_table_free(t);
        t = NULL;
    }
    *out = t;
    return gvbox_error_set(err, rc);
}

#define COMPARE_MAX_CLOSURES 8

/* The closures of the list (NULL: qi, haff, kinetic) into names[] (*n), validated. buf holds
 * the names. */
static int compare_closures(const char *list, char *buf, size_t len, const char **names,
                            int *n)
{
    if (!list) list = "qi,haff,kinetic";
    if (strlen(list) >= len) return GV_FAIL(GV_EINVAL, "closures '%s': too long", list);
    snprintf(buf, len, "%s", list);
    *n = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (!haff_closure_find(tok) && strcmp(tok, HAFF_CYCLE_COLUMN))
            return GV_FAIL(GV_EINVAL, "closure '%s': expected one of " GV_CLOSURE_CHOICES
                                      " without auto, or " HAFF_CYCLE_COLUMN, tok);
        for (int k = 0; k < *n; k++)
            if (!strcmp(names[k], tok)) return GV_FAIL(GV_EINVAL, "closure '%s' twice", tok);
        if (*n == COMPARE_MAX_CLOSURES)
            return GV_FAIL(GV_EINVAL, "at most %d closures", COMPARE_MAX_CLOSURES);
        names[(*n)++] = tok;
    }
    return *n ? GV_OK : GV_FAIL(GV_EINVAL, "closures: empty list");
}

int gvbox_haff_compare(const char *md_path, const char *closures, const char *frame,
                       const char *temperature, gvbox_table **out, gvbox_error *err)
{
    if (!out) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_haff_compare: NULL out"));
    *out = NULL;
    if (!md_path) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_haff_compare: no md path"));
    char buf[512];
    const char *cl[COMPARE_MAX_CLOSURES];
    int ncl = 0;
    int rc = compare_closures(closures, buf, sizeof buf, cl, &ncl);
    gv_mdrun *runs = NULL;
    size_t nruns = 0;
    char *paths[1] = {(char *)md_path};
    if (!rc) {
        gv_scene *probe = haff_scene_alloc(); /* the closure key's help, once */
        gv_scene_free(probe);
        rc = probe ? haff_read_mdruns_view(paths, 1, frame ? frame : "lab",
                                           temperature ? temperature : "pooled", &runs, &nruns)
                   : GV_ENOMEM;
    }
    const char *names[] = {"run",   "closure",   "constants", "error",
                           "N",     "W",         "f",         "x",
                           "md_phi_cell0", "md_phi_cell0_sem", "phi_cell0", "md_T_cell0",
                           "md_T_cell0_sem", "T_cell0", "md_y_exp", "md_y_exp_sem",
                           "y_exp", "valid", "converged"};
    enum { NCOL = sizeof names / sizeof *names }; /* the first four are text */
    int is_text[NCOL] = {1, 1, 1, 1};
    gvbox_table *t = NULL;
    if (!rc && !(t = gvbox_table_new(NCOL, names, is_text))) rc = GV_ENOMEM;
    for (size_t r = 0; !rc && r < nruns; r++)
        for (int c = 0; !rc && c < ncl; c++) {
            const gv_mdrun *R = &runs[r];
            const char *origin = NULL, *frag = haff_calibration(cl[c], &origin);
            haff_theory th;
            haff_compare_solve(R, cl[c], frag, origin, NULL, 0, &th);
            const char *text[NCOL] = {R->dir, cl[c], th.ok ? th.constants : "",
                                      th.ok ? "" : th.err};
            double num[NCOL] = {NAN,
                                NAN,
                                NAN,
                                NAN,
                                haff_mdrun_key(R, "N"),
                                haff_mdrun_key(R, "W"),
                                haff_mdrun_key(R, "f"),
                                R->x,
                                R->rho0.mean,
                                R->rho0.sem,
                                th.ok ? th.rho0 : NAN,
                                R->T0.mean,
                                R->T0.sem,
                                th.ok ? th.T0 : NAN,
                                R->y_exp.mean,
                                R->y_exp.sem,
                                th.ok ? th.y_exp : NAN,
                                th.ok ? th.valid : 0,
                                th.ok ? th.converged : 0};
            rc = gvbox_table_add_row(t, num, text);
        }
    for (size_t r = 0; r < nruns; r++) gv_mdrun_free(&runs[r]);
    free(runs);
    if (rc) {
        gvbox_table_free(t);
        t = NULL;
    }
    *out = t;
    return gvbox_error_set(err, rc);
}
