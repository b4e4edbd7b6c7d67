/* compare.c: a closure against one md run, like for like (the analysis behind `haff compare`,
 * cli/cmd_compare.c, and haff paper).
 *
 * For each md run (DIR/fields.csv and DIR/summary.json, read by common/gv_mdrun.c) the scene
 * the run recorded (the keys it set) is solved with each closure asked for, and the theory is
 * averaged over md's own cells:
 *   - rho0: the area fraction of md's bottom cell [y_lo, y_hi) against the theory's mean area
 *     fraction over the same interval of its profile (y from the theory's wall, as md's y from
 *     the plate's mean position). qi and haff have a density in units of the rest density
 *     rho_rest; their area fraction is phi_rest rho / rho_rest (the rest pile's packing,
 *     `phi_rest`, is where rho = rho_rest);
 *   - T0: md's T of that cell (pooled by default; --temperature snapshot or internal, the
 *     latter with the cell's mean velocity removed per phase of the cycle) against the
 *     theory's mass-weighted mean int phi T dy / int phi dy over it;
 *   - y_exp: md's y_cm vibrated minus at rest against the closure's own y_exp;
 *   - profile distance: the rms of T_theory / T_md - 1 over md's bulk cells (area fraction at
 *     least a tenth of md's largest, the bottom cell excluded, and inside the theory's
 *     profile), T_theory mass-weighted over each cell; with the number of cells used.
 * md's cells are read in the lab frame (y from the plate's mean position) or, with --frame
 * plate, in the plate frame (y from the plate's position at each sample); the theory's y is
 * from its wall in both (the wall's position is the closure's documented choice).
 * qi and haff use the scene's t, r, gamma, a (1 unless set: `haff fit` is what puts them in
 * md's units); kinetic has nothing to fit.
 */
#define _POSIX_C_SOURCE 200809L
#include "compare.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "bed.h"
#include "gv_error.h"
#include "gv_mdrun.h"
#include "gv_util.h"
#include "haff_solve.h"
#include "kinetic_cycle.h"

/* See compare.h. */
const char *haff_fmt_ms(char *buf, size_t n, gv_ms v)
{
    if (!isfinite(v.mean))
        snprintf(buf, n, "-");
    else if (!isfinite(v.sem))
        snprintf(buf, n, "%.4g", v.mean);
    else
        snprintf(buf, n, "%.4g +- %.2g", v.mean, v.sem);
    return buf;
}

/* See compare.h. */
const char *haff_calibration(const char *cname, const char **origin)
{
    const haff_closure *cl = haff_closure_find(cname);
    *origin = cl ? cl->calibration_origin : NULL;
    return cl ? cl->calibration : NULL;
}

/* See compare.h. */
int haff_solve_on_run(const gv_mdrun *run, const char *cname, const char *frag,
                      const char *frag_path, char **sets, int nsets, const char *out_points,
                      haff_result *res, double **phi)
{
    *phi = NULL;
    gv_scene *sc = haff_scene_alloc();
    haff_request rq;
    int rc = sc ? GV_OK : GV_ENOMEM;
    if (!rc) rc = gv_mdrun_apply_scene(run, sc);
    if (!rc && frag) rc = gv_scene_load_text(sc, frag, gv_esc(frag_path));
    for (int i = 0; !rc && i < nsets; i++) rc = gv_scene_set_kv(sc, sets[i], "--set");
    if (!rc) rc = gv_scene_set(sc, "closure", cname, "--closure");
    if (!rc) rc = gv_scene_set(sc, "out_points", out_points, "haff compare");
    if (!rc) rc = haff_request_from_scene(sc, &rq);
    if (!rc) rc = haff_solve(&rq, res);
    gv_scene_free(sc);
    if (rc) return rc;
    size_t n = res->n;
    *phi = malloc((n ? n : 1) * sizeof **phi);
    if (!*phi) return GV_FAIL(GV_ENOMEM, "out of memory");
    int has_phi = n > 0 && isfinite(res->phi[0]);
    for (size_t i = 0; i < n; i++)
        (*phi)[i] = has_phi ? res->phi[i] : rq.model.phi_rest * res->rho[i] / rq.model.rho_rest;
    return GV_OK;
}

/* The scene of the run (then frag and sets) with closure kinetic, its request and the steady
 * profile the cycle starts from. */
static int cycle_request(const gv_mdrun *run, const char *frag, const char *frag_path,
                         char **sets, int nsets, haff_request *rq, haff_cycle_opts *o,
                         haff_result *steady)
{
    gv_scene *sc = haff_scene_alloc();
    int rc = sc ? GV_OK : GV_ENOMEM;
    if (!rc) rc = gv_mdrun_apply_scene(run, sc);
    if (!rc && frag) rc = gv_scene_load_text(sc, frag, gv_esc(frag_path));
    for (int i = 0; !rc && i < nsets; i++) rc = gv_scene_set_kv(sc, sets[i], "--set");
    if (!rc) rc = gv_scene_set(sc, "closure", haff_closure_kinetic.name, "haff compare (cycle)");
    if (!rc) rc = gv_scene_set(sc, "method", "bvp", "haff compare (cycle)");
    if (!rc) rc = haff_request_from_scene(sc, rq);
    if (!rc) {
        haff_cycle_opts_default(o);
        o->ncell = 50;
        o->rtol = 1e-8;
        o->method = HAFF_CYCLE_ANDERSON;
        o->nphase = (int)gv_scene_int(sc, "phase_bins");
        o->cell_h = run->cell_h;
        rc = haff_solve(rq, steady);
        if (rc == GV_ECONV) rc = GV_OK; /* a start, converged or not */
    }
    gv_scene_free(sc);
    return rc;
}

/* See compare.h. */
int haff_compare_cycle_run(const gv_mdrun *run, const char *frag, const char *frag_path,
                           char **sets, int nsets, int nphase, haff_cycle_result *cy)
{
    haff_request rq;
    haff_cycle_opts o;
    haff_result steady = {0};
    memset(cy, 0, sizeof *cy);
    int rc = cycle_request(run, frag, frag_path, sets, nsets, &rq, &o, &steady);
    if (!rc && nphase > 0) o.nphase = nphase;
    if (!rc) rc = haff_cycle_solve(&rq.model, &o, steady.n ? &steady : NULL, cy);
    if (rc == GV_ECONV && cy->periods > 0) rc = GV_OK; /* not periodic to tol: cy says so */
    haff_result_free(&steady);
    return rc;
}

/* See compare.h. */
void haff_compare_cycle_theory(const gv_mdrun *run, const haff_cycle_result *cy, haff_theory *th)
{
    memset(th, 0, sizeof *th);
    th->rho0 = th->T0 = th->y_exp = th->dist = NAN;
    const haff_cycle_cells *f = !strcmp(run->frame, "plate") ? &cy->plate : &cy->lab;
    const double *T = !strcmp(run->temperature, "internal") ? f->T_int
                      : !strcmp(run->temperature, "pooled") ? f->T
                                                             : NULL;
    double *Tth = malloc((run->ncell ? run->ncell : 1) * sizeof *Tth);
    if (!Tth) {
        snprintf(th->err, sizeof th->err, "out of memory");
        return;
    }
    for (size_t c = 0; c < run->ncell; c++) {
        long k = haff_cycle_cell_at(cy, run->y_lo[c]);
        Tth[c] = T && k >= 0 ? T[k] : NAN;
        if (fabs(run->y_lo[c] - run->bottom_lo) < 1e-9 && k >= 0) {
            th->rho0 = f->phi[k];
            th->T0 = Tth[c];
        }
    }
    th->y_exp = cy->y_exp;
    th->dist = haff_cells_distance(run, Tth, &th->ncells);
    th->valid = 1;
    th->converged = cy->converged;
    th->constants = "none";
    th->ok = 1;
    free(Tth);
}

/* The time-dependent kinetic model (haff cycle's defaults) on the run, as a column. */
static void compare_cycle(const gv_mdrun *run, const char *frag, const char *frag_path,
                          char **sets, int nsets, haff_theory *th)
{
    haff_cycle_result cy = {0};
    if (haff_compare_cycle_run(run, frag, frag_path, sets, nsets, 0, &cy))
        snprintf(th->err, sizeof th->err, "%s", gv_errmsg());
    else
        haff_compare_cycle_theory(run, &cy, th);
    haff_cycle_result_free(&cy);
}

/* See compare.h. */
void haff_compare_solve(const gv_mdrun *run, const char *cname, const char *frag,
                        const char *frag_path, char **sets, int nsets, haff_theory *th)
{
    memset(th, 0, sizeof *th);
    th->rho0 = th->T0 = th->y_exp = th->dist = NAN;
    if (!strcmp(cname, HAFF_CYCLE_COLUMN)) {
        compare_cycle(run, frag, frag_path, sets, nsets, th);
        return;
    }
    haff_result res = {0};
    double *phi = NULL;
    if (haff_solve_on_run(run, cname, frag, frag_path, sets, nsets, "4001", &res, &phi)) {
        snprintf(th->err, sizeof th->err, "%s", gv_errmsg());
        goto done;
    }
    size_t n = res.n;
    double p0, t0;
    if (haff_cell_mean(res.y, phi, res.T, n, run->bottom_lo, run->bottom_hi, &p0, &t0)) {
        th->rho0 = p0;
        th->T0 = t0;
    }
    th->y_exp = res.y_exp;
    th->dist = haff_profile_distance(run, res.y, phi, res.T, n, &th->ncells);
    th->valid = res.valid;
    th->converged = res.converged;
    const haff_closure *cl = haff_closure_find(cname);
    th->constants = !cl || !haff_closure_has_constants(cl) ? "none"
                    : res.uncalibrated                     ? "uncalibrated"
                                                           : "calibrated";
    th->ok = 1;
done:
    free(phi);
    haff_result_free(&res);
}

void haff_json_num_or_null(cJSON *o, const char *k, double v)
{
    if (isfinite(v))
        cJSON_AddNumberToObject(o, k, v);
    else
        cJSON_AddNullToObject(o, k);
}
