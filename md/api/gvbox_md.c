/* gvbox_md.c: the public interface of md (gvbox_md.h) over the run set machinery of `md run`
 * (md_batch.h) and the run reader (gv_mdrun.h). */
#define _POSIX_C_SOURCE 200809L
#include "gvbox_md.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gv_error.h"
#include "gv_mdrun.h"
#include "gvbox_impl.h"
#include "md.h"
#include "md_batch.h"

int gvbox_md_run(const gvbox_scene *s, const char *outdir, int jobs, gvbox_error *err)
{
    if (!s || !s->sc) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "no scene (NULL handle)"));
    if (!outdir) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_md_run: no outdir"));
    md_params p;
    gv_scene *sc = gv_scene_dup(s->sc);
    int rc = sc ? md_params_from_scene(sc, &p) : GV_ENOMEM;
    if (!rc) rc = md_fresh_outdir(outdir, "outdir");
    if (rc) {
        gv_scene_free(sc);
        return gvbox_error_set(err, rc);
    }
    md_point *pt = NULL;
    int lock_fd = -1;
    rc = md_point_open(&pt, &p, sc, outdir, &lock_fd); /* takes sc */
    if (!rc) rc = md_point_run(pt, jobs, 0, "gvbox_md_run", 0, NULL, 0);
    if (pt && pt->dir) md_unlock_dir(pt->dir, &lock_fd);
    md_batch_free_points(pt, pt ? 1 : 0);
    return gvbox_error_set(err, rc);
}

int gvbox_md_read(const char *dir, const char *frame, const char *temperature,
                  gvbox_profile **out, gvbox_error *err)
{
    if (!out) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_md_read: NULL out"));
    *out = NULL;
    if (!dir) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_md_read: no directory"));
    gv_mdrun r;
    int rc = gv_mdrun_read_view(dir, frame ? frame : "lab", temperature ? temperature : "pooled",
                                &r);
    if (rc) return gvbox_error_set(err, rc);
    gvbox_profile *p = gvbox_profile_new(r.ncell);
    if (!p) rc = GV_ENOMEM;
    const char *cn[] = {"y_lo", "y", "phi", "phi_sem", "T", "T_sem"};
    const double *cv[] = {r.y_lo, r.y, r.rho, r.rho_sem, r.T, r.T_sem};
    for (size_t k = 0; !rc && k < sizeof cn / sizeof *cn; k++)
        rc = gvbox_profile_add_column(p, cn[k], cv[k]);
    const char *sn[] = {"x",          "runs",          "cell_h",      "phi_cell0",
                        "phi_cell0_sem", "T_cell0",    "T_cell0_sem", "bottom_lo",
                        "bottom_hi",  "y_exp",         "y_exp_sem",   "y_cm_rest",
                        "y_cm_rest_sem", "np_over_n",  "np_over_n_sem", "plate_power",
                        "plate_power_sem"};
    double sv[] = {r.x,         (double)r.runs, r.cell_h,      r.rho0.mean,   r.rho0.sem,
                   r.T0.mean,   r.T0.sem,       r.bottom_lo,   r.bottom_hi,   r.y_exp.mean,
                   r.y_exp.sem, r.y_cm_rest.mean, r.y_cm_rest.sem, r.np_over_n.mean,
                   r.np_over_n.sem, r.plate_power.mean, r.plate_power.sem};
    for (size_t k = 0; !rc && k < sizeof sn / sizeof *sn; k++)
        rc = gvbox_profile_add_scalar(p, sn[k], sv[k]);
    const char *tn[] = {"dir", "frame", "temperature", "identity"};
    const char *tv[] = {r.dir, r.frame, r.temperature, r.identity};
    for (size_t k = 0; !rc && k < sizeof tn / sizeof *tn; k++)
        rc = gvbox_profile_add_text(p, tn[k], tv[k]);
    for (size_t i = 0; !rc && i < r.nparam; i++) {
        char name[160];
        snprintf(name, sizeof name, "scene.%s", r.key[i]);
        rc = gvbox_profile_add_text(p, name, r.value[i]);
    }
    gv_mdrun_free(&r);
    if (rc) {
        gvbox_profile_free(p);
        p = NULL;
    }
    *out = p;
    return gvbox_error_set(err, rc);
}
