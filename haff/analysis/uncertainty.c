/* uncertainty.c: the error band of `haff solve --uncertainty` (uncertainty.h). */
#define _POSIX_C_SOURCE 200809L
#include "uncertainty.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"

extern const char haff_md_error[]; /* data/haff/md_error.csv, embedded (haff/CMakeLists.txt) */

const char *const haff_band_names[3] = {"T_wall", "phi_wall", "y_exp"};
const char *const haff_md_err_names[3] = {"phi_cell0", "T_cell0", "y_exp"};

/* See uncertainty.h. */
const char *const *haff_variant_list(const char *cname, int *n)
{
    const haff_closure *cl = haff_closure_find(cname);
    *n = cl ? cl->nvariants : 0;
    return cl ? cl->variants : NULL;
}

/* A scene key's value and origin, to put it back after a variant. */
typedef struct {
    char key[32];
    char *value, *origin;
    int user;
} saved_key;

static int save_key(const gv_scene *sc, const char *key, saved_key *sk)
{
    int i = gv_scene_find(sc, key);
    memset(sk, 0, sizeof *sk);
    if (i < 0) return GV_FAIL(GV_EINTERNAL, "variant key '%s' is not a scene key", key);
    snprintf(sk->key, sizeof sk->key, "%s", key);
    const char *v = gv_scene_value(sc, (size_t)i), *o = gv_scene_origin(sc, (size_t)i);
    sk->user = gv_scene_user_set_at(sc, (size_t)i);
    sk->value = v ? strdup(v) : NULL;
    sk->origin = o ? strdup(o) : NULL;
    if ((v && !sk->value) || (o && !sk->origin)) return GV_FAIL(GV_ENOMEM, "out of memory");
    return GV_OK;
}

static int restore_key(gv_scene *sc, saved_key *sk)
{
    int rc = sk->user && sk->value ? gv_scene_set(sc, sk->key, sk->value, sk->origin)
                                   : gv_scene_reset(sc, sk->key);
    free(sk->value);
    free(sk->origin);
    sk->value = sk->origin = NULL;
    return rc;
}

/* The three band quantities of a result. */
static void band_values(const haff_request *rq, const haff_result *r, double v[3])
{
    v[0] = r->T0;
    v[1] = haff_result_phi_wall(rq, r);
    v[2] = r->y_exp;
}

/* Solve the scene with "key=value" kv applied (closure fixed to the answer's). */
static int solve_variant(gv_scene *sc, const char *closure, const char *kv, haff_variant *var)
{
    saved_key sk[2];
    char key[32];
    size_t klen = strcspn(kv, "=");
    snprintf(key, sizeof key, "%.*s", (int)klen, kv);
    snprintf(var->name, sizeof var->name, "%s", kv);
    var->ok = 0;
    int rc = save_key(sc, "closure", &sk[0]);
    if (!rc) rc = save_key(sc, key, &sk[1]);
    if (rc) {
        free(sk[0].value), free(sk[0].origin), free(sk[1].value), free(sk[1].origin);
        return rc;
    }
    haff_request rq;
    haff_result r = {0};
    if (!gv_scene_set(sc, "closure", closure, "--uncertainty") &&
        !gv_scene_set_kv(sc, kv, "--uncertainty") && !haff_request_from_scene(sc, &rq) &&
        !haff_solve(&rq, &r)) {
        band_values(&rq, &r, var->value);
        var->ok = isfinite(var->value[0]) && isfinite(var->value[2]);
    }
    haff_result_free(&r);
    /* a variant without a solution is reported (ok = 0), not an error */
    int r1 = restore_key(sc, &sk[1]), r0 = restore_key(sc, &sk[0]);
    return r1 ? r1 : r0;
}

/* Split one CSV line (at most nf fields) in place. */
static int split_csv(char *line, char **f, int nf)
{
    int n = 0;
    for (char *p = line; n < nf;) {
        f[n++] = p;
        p = strchr(p, ',');
        if (!p) break;
        *p++ = '\0';
    }
    return n;
}

/* Column indices of the md error table, by name. */
enum { C_RUN, C_CLOSURE, C_N, C_W, C_F, C_X, C_MDPHI, C_PHI, C_MDT, C_T, C_MDY, C_MDYSEM, C_Y, NCOL };
static const char *const col_names[NCOL] = {
    "run", "closure", "N", "W", "f", "x", "md_phi_cell0", "phi_cell0", "md_T_cell0", "T_cell0",
    "md_y_exp", "md_y_exp_sem", "y_exp"};

/* The header's column of each name (-1: missing). */
static int header_columns(char **f, int n, int *col)
{
    for (int c = 0; c < NCOL; c++) {
        col[c] = -1;
        for (int k = 0; k < n; k++)
            if (!strcmp(f[k], col_names[c])) col[c] = k;
        if (col[c] < 0)
            return GV_FAIL(GV_EINTERNAL, "data/haff/md_error.csv: no column '%s'", col_names[c]);
    }
    return GV_OK;
}

/* Consider one row of the table as the nearest md run to (x, f, N/W) for closure. */
static void consider_row(char **f, const int *col, const char *closure, const haff_model *m,
                         double freq, haff_uncertainty *u, double *best)
{
    if (strcmp(f[col[C_CLOSURE]], closure)) return;
    double v[NCOL];
    for (int c = C_N; c < NCOL; c++) v[c] = *f[col[c]] ? strtod(f[col[c]], NULL) : NAN;
    /* a fluidised md run (y_exp above twice its sem) with every value defined */
    if (!(v[C_MDY] > 2 * (isfinite(v[C_MDYSEM]) ? v[C_MDYSEM] : 0))) return;
    for (int c = C_N; c < NCOL; c++)
        if (c != C_MDYSEM && !isfinite(v[c])) return;
    double dx = log(m->x / v[C_X]), df = log(freq / v[C_F]);
    double dn = log((m->N / m->W) / (v[C_N] / v[C_W]));
    double dist = dx * dx + df * df + dn * dn;
    if (!(dist < *best)) return;
    *best = dist;
    u->has_md = 1;
    snprintf(u->md_run, sizeof u->md_run, "%s", f[col[C_RUN]]);
    u->md_x = v[C_X], u->md_f = v[C_F], u->md_N = v[C_N], u->md_W = v[C_W];
    u->md_err[0] = v[C_PHI] / v[C_MDPHI] - 1;
    u->md_err[1] = v[C_T] / v[C_MDT] - 1;
    u->md_err[2] = v[C_Y] / v[C_MDY] - 1;
}

/* The nearest md run's measured error for the closure (u->has_md = 0 if none). */
static int nearest_md(const char *closure, const haff_model *m, double freq, haff_uncertainty *u)
{
    char *text = strdup(haff_md_error);
    if (!text) return GV_FAIL(GV_ENOMEM, "out of memory");
    int col[NCOL], have_header = 0, rc = GV_OK;
    double best = INFINITY;
    for (char *line = strtok(text, "\n"); line && !rc; line = strtok(NULL, "\n")) {
        if (*line == '#') continue;
        char *f[32];
        int n = split_csv(line, f, 32);
        if (!have_header) {
            rc = header_columns(f, n, col);
            have_header = 1;
        } else if (n > col[C_Y]) {
            consider_row(f, col, closure, m, freq, u, &best);
        }
    }
    free(text);
    return rc;
}

/* See uncertainty.h. */
int haff_uncertainty_eval(gv_scene *sc, const haff_request *rq, const haff_result *res,
                          haff_uncertainty *u)
{
    memset(u, 0, sizeof *u);
    band_values(rq, res, u->nominal);
    int n;
    const char *const *list = haff_variant_list(rq->closure->name, &n);
    for (int q = 0; q < 3; q++) u->lo[q] = u->hi[q] = isfinite(u->nominal[q]) ? 0 : NAN;
    for (int k = 0; k < n; k++) {
        haff_variant *v = &u->var[u->nvar++];
        int rc = solve_variant(sc, rq->closure->name, list[k], v);
        if (rc) return rc;
        for (int q = 0; v->ok && q < 3; q++) {
            double rel = v->value[q] / u->nominal[q] - 1;
            if (!isfinite(rel) || !isfinite(u->lo[q])) continue;
            u->lo[q] = fmin(u->lo[q], rel);
            u->hi[q] = fmax(u->hi[q], rel);
        }
    }
    /* the drive's frequency: the model's, or the scene's f where the closure reads only x */
    double freq = isfinite(rq->model.f) ? rq->model.f : gv_scene_real(sc, "f");
    return nearest_md(rq->closure->name, &rq->model, freq, u);
}
