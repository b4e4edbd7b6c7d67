/* test_api.c: the public C interface (gvbox.h, gvbox_haff.h, gvbox_md.h) against the internal
 * functions it wraps, on the static libraries (so that the sanitizer build checks it for leaks
 * and bad accesses; tests/python checks the shared libraries through the Python module, and
 * tests/install the installed ones).
 *   - gvbox_haff_solve gives haff_solve's profile and scalars on the same scene, bit for bit,
 *     for each closure; auto's fallback does not change the caller's scene;
 *   - gvbox_haff_sweep gives haff_solver_solve's values in order;
 *   - gvbox_haff_compare gives haff_compare_solve's values, md's from gv_mdrun_read;
 *   - gvbox_md_read gives gv_mdrun_read_view's cells and scalars;
 *   - profiles and tables: names, NAN for absent or non-finite values, bounds;
 *   - every refusal sets the error's code and message (NULL handles, unknown flags, bad keys,
 *     a directory without a run, bad drives), and the error pointer may be NULL.
 * usage: test_api SOURCE_DIR */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bed.h"
#include "compare.h"
#include "gv_error.h"
#include "gv_keys.h"
#include "gv_mdrun.h"
#include "gv_test.h"
#include "gvbox_haff.h"
#include "gvbox_impl.h"
#include "gvbox_md.h"
#include "haff_solve.h"

static char run_dir[4096];

/* The internal solve of the default scene with closure cname. */
static int internal_solve(const char *cname, haff_request *rq, haff_result *res)
{
    gv_scene *sc = haff_scene_alloc();
    int rc = sc ? gv_scene_set(sc, "closure", cname, "test") : GV_ENOMEM;
    if (!rc) rc = haff_request_from_scene(sc, rq);
    if (!rc) rc = haff_solve(rq, res);
    gv_scene_free(sc);
    return rc;
}

static void test_solve(void)
{
    const char *names[] = {"kinetic", "qi", "haff"};
    for (int c = 0; c < 3; c++) {
        gvbox_error err;
        gvbox_scene *sc = NULL;
        gvbox_profile *p = NULL;
        haff_request rq;
        haff_result res = {0};
        GV_CHECK(gvbox_scene_alloc(&sc, &err) == GVBOX_OK && err.code == 0, "scene alloc");
        GV_CHECK(gvbox_scene_set(sc, "closure", names[c], &err) == GVBOX_OK, names[c]);
        int rc = gvbox_haff_solve(sc, 0, &p, &err);
        GV_CHECK(rc == GVBOX_OK && p, err.message);
        GV_CHECK(internal_solve(names[c], &rq, &res) == GV_OK, "internal solve");
        if (p && res.n) {
            GV_CHECK(gvbox_profile_size(p) == res.n, "profile length");
            const char *cn[] = {"y", "T", "lnT", "s", "rho", "phi", "p", "q"};
            const double *cv[] = {res.y, res.T, res.lnT, res.s, res.rho, res.phi, res.p, res.q};
            for (int k = 0; k < 8; k++) {
                const double *a = gvbox_profile_column(p, cn[k]);
                int same = a != NULL;
                for (size_t i = 0; same && i < res.n; i++)
                    same = isfinite(cv[k][i]) ? a[i] == cv[k][i] : isnan(a[i]);
                GV_CHECK(same, cn[k]);
            }
            GV_CHECK(gvbox_profile_scalar(p, "T_wall") == res.T0, "T_wall");
            GV_CHECK(gvbox_profile_scalar(p, "y_exp") == res.y_exp, "y_exp");
            GV_CHECK(gvbox_profile_scalar(p, "phi_wall") == haff_result_phi_wall(&rq, &res),
                     "phi_wall");
            GV_CHECK(gvbox_profile_scalar(p, "error_estimate") == res.error_estimate, "error");
            GV_CHECK(!strcmp(gvbox_profile_text(p, "closure"), names[c]), "closure text");
            GV_CHECK(!strcmp(gvbox_profile_text(p, "constants"), haff_constants_label(&rq)),
                     "constants");
            GV_CHECK(gvbox_profile_nwarnings(p) == (size_t)res.nwarn, "warnings");
            GV_CHECK(!gvbox_profile_column(p, "nonsense") && isnan(gvbox_profile_scalar(p, "no")) &&
                         !gvbox_profile_has_scalar(p, "no") && !gvbox_profile_text(p, "no"),
                     "absent names");
            GV_CHECK(!gvbox_profile_column_name(p, 99) && !gvbox_profile_warning(p, 99),
                     "out of bounds");
        }
        haff_result_free(&res);
        gvbox_profile_free(p);
        gvbox_scene_free(sc);
    }
}

/* auto with a calibrated qi whose validity fails falls back to kinetic; the caller's scene
 * still says auto afterwards */
static void test_auto_keeps_scene(void)
{
    gvbox_error err;
    gvbox_scene *sc = NULL;
    gvbox_profile *p = NULL;
    gvbox_scene_alloc(&sc, &err);
    const char *origin, *cal = haff_calibration("qi", &origin);
    GV_CHECK(cal && gvbox_scene_load_text(sc, cal, origin, &err) == GVBOX_OK, err.message);
    GV_CHECK(gvbox_scene_set(sc, "x", "6", &err) == GVBOX_OK, "x = 6: qi's check fails");
    GV_CHECK(gvbox_haff_solve(sc, 0, &p, &err) == GVBOX_OK, err.message);
    GV_CHECK(p && !strcmp(gvbox_profile_text(p, "closure"), "kinetic"), "auto fell back");
    GV_CHECK(p && strstr(gvbox_profile_text(p, "auto_reason"), "not valid"), "its reason");
    GV_CHECK(!strcmp(gvbox_scene_get(sc, "closure"), "auto"), "the caller's scene unchanged");
    gvbox_profile_free(p);
    gvbox_scene_free(sc);
}

static void test_sweep(void)
{
    gvbox_error err;
    gvbox_scene *sc = NULL;
    gvbox_table *t = NULL;
    gvbox_scene_alloc(&sc, &err);
    gvbox_scene_set(sc, "closure", "kinetic", &err);
    double x[4] = {1, 2, 4, 8};
    GV_CHECK(gvbox_haff_sweep(sc, x, 4, &t, &err) == GVBOX_OK, err.message);
    gv_scene *isc = haff_scene_alloc();
    haff_request rq;
    gv_scene_set(isc, "closure", "kinetic", "test");
    int rc = haff_request_from_scene(isc, &rq);
    haff_solver *s = rc ? NULL : haff_solver_new(&rq, &rc);
    GV_CHECK(s && gvbox_table_rows(t) == 4 && gvbox_table_columns(t) == 8, "sweep shape");
    long jy = gvbox_table_column_index(t, "y_exp"), jx = gvbox_table_column_index(t, "x");
    GV_CHECK(jy == 4 && jx == 0 && gvbox_table_column_index(t, "no") == -1, "column index");
    for (size_t i = 0; s && i < 4 && jy >= 0; i++) {
        haff_result res = {0};
        GV_CHECK(haff_solver_solve(s, x[i], &res) == GV_OK, "internal sweep");
        GV_CHECK(gvbox_table_number(t, i, (size_t)jy) == res.y_exp, "sweep y_exp");
        GV_CHECK(gvbox_table_number(t, i, (size_t)jx) == x[i], "sweep x");
        haff_result_free(&res);
    }
    GV_CHECK(isnan(gvbox_table_number(t, 9, 0)) && !gvbox_table_text(t, 0, 0) &&
                 !gvbox_table_is_text(t, 0),
             "table bounds and kinds");
    haff_solver_free(s);
    gv_scene_free(isc);
    gvbox_table_free(t);
    t = NULL;
    double bad[2] = {1, -1};
    GV_CHECK(gvbox_haff_sweep(sc, bad, 2, &t, &err) == GVBOX_EINVAL && !t &&
                 strstr(err.message, "x[1]"),
             "a negative drive refused, named");
    GV_CHECK(gvbox_haff_sweep(sc, bad, 0, &t, &err) == GVBOX_EINVAL, "no drives refused");
    gvbox_scene_free(sc);
}

static void test_compare_and_read(void)
{
    gvbox_error err;
    gvbox_table *t = NULL;
    GV_CHECK(gvbox_haff_compare(run_dir, "kinetic,qi", NULL, NULL, &t, &err) == GVBOX_OK,
             err.message);
    gv_mdrun R;
    GV_CHECK(gv_mdrun_read(run_dir, &R) == GV_OK, "internal read");
    haff_theory th;
    const char *origin, *cal = haff_calibration("qi", &origin);
    haff_compare_solve(&R, "qi", cal, origin, NULL, 0, &th);
    long jc = gvbox_table_column_index(t, "closure"), jT = gvbox_table_column_index(t, "T_cell0");
    long jm = gvbox_table_column_index(t, "md_T_cell0_sem");
    GV_CHECK(gvbox_table_rows(t) == 2 && jc >= 0 && jT >= 0 && jm >= 0, "compare shape");
    if (gvbox_table_rows(t) == 2 && jc >= 0 && jT >= 0 && jm >= 0) {
        GV_CHECK(gvbox_table_is_text(t, (size_t)jc) &&
                     !strcmp(gvbox_table_text(t, 1, (size_t)jc), "qi"),
                 "closure column");
        GV_CHECK(th.ok && gvbox_table_number(t, 1, (size_t)jT) == th.T0, "qi's T_cell0");
        GV_CHECK(gvbox_table_number(t, 0, (size_t)jm) == R.T0.sem, "md's sem");
    }
    gvbox_table_free(t);
    gvbox_profile *p = NULL;
    GV_CHECK(gvbox_md_read(run_dir, "lab", "pooled", &p, &err) == GVBOX_OK, err.message);
    GV_CHECK(p && gvbox_profile_size(p) == R.ncell, "cells");
    const double *T = gvbox_profile_column(p, "T"), *y = gvbox_profile_column(p, "y");
    int same = T && y;
    for (size_t i = 0; same && i < R.ncell; i++)
        same = (isnan(R.T[i]) ? isnan(T[i]) : T[i] == R.T[i]) && y[i] == R.y[i];
    GV_CHECK(same, "md's T and y");
    const char *sn[] = {"x", "cell_h", "phi_cell0", "phi_cell0_sem", "T_cell0", "T_cell0_sem",
                        "bottom_lo", "bottom_hi", "y_exp", "y_exp_sem", "y_cm_rest",
                        "y_cm_rest_sem", "np_over_n", "np_over_n_sem"};
    double sv[] = {R.x,         R.cell_h,      R.rho0.mean,      R.rho0.sem,      R.T0.mean,
                   R.T0.sem,    R.bottom_lo,   R.bottom_hi,      R.y_exp.mean,    R.y_exp.sem,
                   R.y_cm_rest.mean, R.y_cm_rest.sem, R.np_over_n.mean, R.np_over_n.sem};
    for (size_t k = 0; k < sizeof sn / sizeof *sn; k++)
        GV_CHECK(gvbox_profile_scalar(p, sn[k]) == sv[k], sn[k]);
    GV_CHECK(gvbox_profile_scalar(p, "runs") == (double)R.runs, "runs");
    GV_CHECK(!strcmp(gvbox_profile_text(p, "identity"), R.identity), "identity");
    gvbox_profile_free(p);
    gv_mdrun_free(&R);
    /* refusals */
    p = NULL;
    GV_CHECK(gvbox_md_read("/nonexistent-dir", NULL, NULL, &p, &err) == GVBOX_EINVAL && !p &&
                 err.code == GVBOX_EINVAL && err.message[0],
             "no run: refused with a message");
    GV_CHECK(gvbox_md_read(run_dir, "sideways", NULL, &p, NULL) == GVBOX_EINVAL,
             "a bad frame, with a NULL error pointer");
    GV_CHECK(gvbox_haff_compare(run_dir, "kinetic,magic", NULL, NULL, &t, &err) == GVBOX_EINVAL &&
                 strstr(err.message, "magic"),
             "an unknown closure named");
    GV_CHECK(gvbox_haff_compare(run_dir, "kinetic,kinetic", NULL, NULL, &t, &err) ==
                 GVBOX_EINVAL,
             "a closure twice");
}

static void test_refusals(void)
{
    gvbox_error err;
    gvbox_profile *p = NULL;
    gvbox_scene *sc = NULL;
    GV_CHECK(gvbox_haff_solve(NULL, 0, &p, &err) == GVBOX_EINVAL && !p, "NULL scene");
    GV_CHECK(gvbox_scene_set(NULL, "N", "3", &err) == GVBOX_EINVAL, "NULL scene set");
    gvbox_scene_alloc(&sc, &err);
    GV_CHECK(gvbox_haff_solve(sc, 8, &p, &err) == GVBOX_EINVAL && strstr(err.message, "flags"),
             "unknown flags");
    GV_CHECK(gvbox_scene_set(sc, "N", "-3", &err) == GVBOX_EINVAL && strstr(err.message, "N"),
             "a bad value named");
    GV_CHECK(gvbox_scene_set(sc, "nonsense", "1", &err) == GVBOX_EINVAL, "an unknown key");
    GV_CHECK(gvbox_scene_load_file(sc, "/nonexistent.scene", &err) == GVBOX_EINVAL,
             "a missing scene file");
    GV_CHECK(gvbox_scene_load_text(sc, "N = = 3\n", NULL, &err) == GVBOX_EINVAL,
             "malformed scene text");
    GV_CHECK(!strcmp(gvbox_scene_get(sc, "N"), "50") && !gvbox_scene_get(sc, "nonsense"),
             "a refused set changes nothing");
    size_t nkeys;
    const gv_key *keys = gv_scene_keys(&nkeys);
    GV_CHECK(gvbox_scene_nkeys(sc) == nkeys && !strcmp(gvbox_scene_key_name(sc, 0), keys[0].name),
             "the schema's keys");
    GV_CHECK(gvbox_md_run(sc, "", 1, &err) == GVBOX_EINVAL, "an empty outdir");
    GV_CHECK(gvbox_scene_set(sc, "dt", "1e-3", &err) == GVBOX_OK, "dt set");
    GV_CHECK(gvbox_md_run(sc, "never-made", 1, &err) == GVBOX_EINVAL && strstr(err.message, "dt") &&
                 !gv_test_exists("never-made"),
             "md refuses an unstable dt before writing anything");
    gvbox_scene_free(sc);
    GV_CHECK(!strcmp(gvbox_version(), GVBOX_VERSION_STRING), "version");
    GV_CHECK(!strcmp(gvbox_status_name(GVBOX_EINVAL), gv_status_name(GV_EINVAL)), "status names");
    /* non-finite values are stored as NAN */
    gvbox_profile *q = gvbox_profile_new(2);
    double v[2] = {INFINITY, 1};
    GV_CHECK(q && !gvbox_profile_add_column(q, "c", v) && !gvbox_profile_add_scalar(q, "s", -INFINITY),
             "profile build");
    GV_CHECK(q && isnan(gvbox_profile_column(q, "c")[0]) && gvbox_profile_column(q, "c")[1] == 1 &&
                 isnan(gvbox_profile_scalar(q, "s")) && gvbox_profile_has_scalar(q, "s"),
             "inf stored as NAN");
    gvbox_profile_free(q);
}

/* Handles are independent: four threads solving at once (each its own scene, two closures,
 * two drives) give the serial answers bit for bit, and a refusal's message stays with its
 * thread. */
typedef struct {
    const char *closure, *x, *bad_n; /* bad_n: a value of N out of range, the thread's own */
    double T_wall, y_exp;
    int rc, bad_rc;
    char bad_msg[1024];
} thread_job;

static void *thread_solve(void *arg)
{
    thread_job *j = arg;
    gvbox_error err;
    gvbox_scene *sc = NULL;
    gvbox_profile *p = NULL;
    j->rc = gvbox_scene_alloc(&sc, &err);
    if (!j->rc) j->rc = gvbox_scene_set(sc, "closure", j->closure, &err);
    if (!j->rc) j->rc = gvbox_scene_set(sc, "x", j->x, &err);
    for (int rep = 0; !j->rc && rep < 3; rep++) {
        gvbox_profile_free(p);
        p = NULL;
        j->rc = gvbox_haff_solve(sc, 0, &p, &err);
        j->bad_rc = gvbox_scene_set(sc, "N", j->bad_n, &err);
        snprintf(j->bad_msg, sizeof j->bad_msg, "%s", err.message);
    }
    j->T_wall = gvbox_profile_scalar(p, "T_wall");
    j->y_exp = gvbox_profile_scalar(p, "y_exp");
    gvbox_profile_free(p);
    gvbox_scene_free(sc);
    return NULL;
}

static void test_threads(void)
{
    thread_job jobs[4] = {{.closure = "kinetic", .x = "2", .bad_n = "-11"},
                          {.closure = "qi", .x = "1", .bad_n = "-12"},
                          {.closure = "kinetic", .x = "-5", .bad_n = "-13"},
                          {.closure = "haff", .x = "4", .bad_n = "-14"}};
    thread_job serial[4];
    memcpy(serial, jobs, sizeof jobs);
    for (int k = 0; k < 4; k++) thread_solve(&serial[k]);
    pthread_t th[4];
    for (int k = 0; k < 4; k++) GV_CHECK(!pthread_create(&th[k], NULL, thread_solve, &jobs[k]), "spawn");
    for (int k = 0; k < 4; k++) pthread_join(th[k], NULL);
    for (int k = 0; k < 4; k++) {
        GV_CHECK(jobs[k].rc == serial[k].rc, "the same status in a thread");
        if (k == 2) {
            GV_CHECK(jobs[k].rc == GVBOX_EINVAL, "x = -5 refused");
            continue;
        }
        GV_CHECK(jobs[k].rc == GVBOX_OK && jobs[k].T_wall == serial[k].T_wall &&
                     jobs[k].y_exp == serial[k].y_exp,
                 "threaded solves are the serial ones");
        /* each thread's refusal names its own value: messages do not cross threads */
        char want[32];
        snprintf(want, sizeof want, "N = %s ", jobs[k].bad_n);
        GV_CHECK(jobs[k].bad_rc == GVBOX_EINVAL && strstr(jobs[k].bad_msg, want),
                 "each thread's message is its own");
    }
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_api SOURCE_DIR\n");
        return 2;
    }
    snprintf(run_dir, sizeof run_dir, "%s/data/md/runs/default/md_default", argv[1]);
    test_solve();
    test_auto_keeps_scene();
    test_sweep();
    test_compare_and_read();
    test_refusals();
    test_threads();
    return gv_test_summary("test_api");
}
