/* haff_solve.c: the solve driver behind `haff solve` and `haff sweep` (see haff_solve.h).
 *
 * BVP solves go through mesh levels n_k = (n_0 - 1) 2^k + 1, each containing the nodes of the
 * one before. A level is solved by KINSOL starting from the dense output of the level below
 * (or, on the first level, from the previous solve of a sweep or the closure's guess); the
 * error of level k is estimated from its difference to level k + 1 at the shared nodes. The
 * workspaces of every level are kept for the next solve.
 */
#include "haff_solve.h"
#include "gv_error.h"
#include "gv_util.h"
#include "gv_scene.h"
#include "relax_mol.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_LEVELS 12 /* up to (n0 - 1) 2^11 + 1 nodes */
#define MAX_NODES 8193
#define RELAX_LEVEL 3 /* the level a relaxed start begins at */

const char *haff_method_name(haff_method m)
{
    switch (m) {
    case HAFF_EXACT: return "exact";
    case HAFF_BVP: return "bvp";
    case HAFF_PAPER: return "paper";
    case HAFF_RELAX: return "relax";
    }
    return "?";
}

void haff_result_warn(haff_result *r, const char *fmt, ...)
{
    if (r->nwarn >= HAFF_MAX_WARNINGS) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->warnings[r->nwarn++], sizeof r->warnings[0], fmt, ap);
    va_end(ap);
}

void haff_result_free(haff_result *res)
{
    free(res->y);
    free(res->lnT);
    free(res->T);
    free(res->s);
    free(res->rho);
    free(res->phi);
    free(res->p);
    free(res->q);
    memset(res, 0, sizeof *res);
}

int haff_result_alloc(haff_result *r, size_t n)
{
    r->n = n;
    double **arr[] = {&r->y, &r->lnT, &r->T, &r->s, &r->rho, &r->phi, &r->p, &r->q};
    for (size_t i = 0; i < sizeof arr / sizeof arr[0]; i++) {
        free(*arr[i]);
        *arr[i] = calloc(n, sizeof **arr[i]);
        if (!*arr[i]) return GV_FAIL(GV_ENOMEM, "out of memory for a profile of %zu points", n);
    }
    return GV_OK;
}

/* One mesh level: its workspace, mesh and last solution (node values). */
typedef struct {
    haff_bvp *b;
    size_t n;
    double *mesh, *Y;
    double yexp; /* the expansion of this solution */
    int have;    /* Y holds a converged solution of an earlier solve */
    long epoch;  /* the drive (solver epoch) the mesh was built for; 0: none */
} level;

struct haff_solver {
    double setup_seconds; /* workspace allocation during the current solve */
    long epoch;           /* incremented at every change of the drive (meshes depend on it) */
    haff_request rq;
    const haff_closure *cl;
    void *par;
    level lv[MAX_LEVELS];
    haff_bvp *spare; /* continuation steps are tried here (size of level 0) */
};

void haff_solver_free(haff_solver *s)
{
    if (!s) return;
    for (int i = 0; i < MAX_LEVELS; i++) {
        haff_bvp_free(s->lv[i].b);
        free(s->lv[i].mesh);
        free(s->lv[i].Y);
    }
    haff_bvp_free(s->spare);
    free(s->par);
    free(s);
}

haff_solver *haff_solver_new(const haff_request *rq, int *rc)
{
    haff_solver *s = calloc(1, sizeof *s);
    if (!s) {
        *rc = GV_FAIL(GV_ENOMEM, "out of memory for a solver");
        return NULL;
    }
    s->rq = *rq;
    s->cl = rq->closure ? rq->closure : &haff_closure_qi;
    s->par = calloc(1, s->cl->par_size);
    if (!s->par) {
        *rc = GV_FAIL(GV_ENOMEM, "out of memory for closure parameters");
        haff_solver_free(s);
        return NULL;
    }
    if ((*rc = s->cl->setup(&rq->model, s->par))) {
        haff_solver_free(s);
        return NULL;
    }
    return s;
}

/* Set the drive x (the closure's set_x); the meshes built for another x are stale. */
static void set_drive(haff_solver *s, double x)
{
    s->cl->set_x(s->par, x);
    s->epoch++;
}

/* Level i with its workspace allocated for n nodes and its mesh built. */
static int level_at(haff_solver *s, int i, size_t n)
{
    level *L = &s->lv[i];
    if (L->b && L->n == n) return GV_OK;
    double t0 = gv_now();
    int rc = GV_OK;
    haff_bvp_free(L->b);
    free(L->mesh);
    free(L->Y);
    memset(L, 0, sizeof *L);
    L->b = haff_bvp_alloc(s->cl, n, s->rq.stages);
    L->mesh = malloc(n * sizeof *L->mesh);
    L->Y = malloc(n * (size_t)s->cl->nvar * sizeof *L->Y);
    if (!L->b || !L->mesh || !L->Y)
        rc = L->b ? GV_FAIL(GV_ENOMEM, "out of memory for %zu nodes", n) : GV_ENOMEM;
    else
        L->n = n;
    s->setup_seconds += gv_now() - t0;
    return rc;
}

/* Solve level i from `from` (a solved workspace: its dense output; level i's own: warm
 * start) or else from `guess` (node values, or NULL for the closure's guess). */
static int solve_level(haff_solver *s, int i, const haff_bvp *from, const double *guess,
                       long *iters)
{
    level *L = &s->lv[i];
    if (L->epoch != s->epoch) { /* the mesh depends on the drive only */
        s->cl->mesh(s->par, L->n, L->mesh);
        L->epoch = s->epoch;
    }
    haff_bvp_stats st = {0};
    double tol = s->cl->kinsol_tol(s->par);
    int rc = from ? haff_bvp_resolve(L->b, s->par, L->mesh, from, tol, &st)
                  : haff_bvp_solve(L->b, s->par, L->mesh, guess, tol, &st);
    *iters += st.newton_iters;
    if (rc) return rc;
    memcpy(L->Y, haff_bvp_node_values(L->b), L->n * (size_t)s->cl->nvar * sizeof *L->Y);
    if ((rc = s->cl->yexp(s->par, L->b, &L->yexp))) return rc;
    L->have = 1;
    return GV_OK;
}

/* Level `to` from the dense output of the (coarser) level `from`; a failure names both. */
static int refine_from(haff_solver *s, int from, int to, long *iters)
{
    int rc = solve_level(s, to, s->lv[from].b, NULL, iters);
    if (rc == GV_ECONV)
        rc = GV_FAIL(GV_ECONV, "no solution on %zu nodes from the %zu-node solution: %s",
                     s->lv[to].n, s->lv[from].n, gv_errmsg());
    return rc;
}

/* The mesh levels for this request: nodes of level 0 and how many levels may be used. */
static size_t first_nodes(const haff_solver *s)
{
    if (s->rq.points) return s->rq.points;
    size_t n0 = s->cl->nodes0;
    if (s->cl->tol0 > 0 && s->rq.tol < s->cl->tol0) {
        /* the error falls like h^(2k): the mesh predicted to meet tol, from nodes0 at tol0, so
         * that the first pair of levels usually passes (a short prediction refines as usual) */
        double grow = pow(s->cl->tol0 / s->rq.tol, 1.0 / (2.0 * s->rq.stages));
        double iv = ceil((double)(n0 - 1) * grow - 1e-9);
        n0 = iv < (MAX_NODES - 1) / 2 ? 1 + (size_t)iv : 1 + (MAX_NODES - 1) / 2;
    }
    return n0;
}

/* The closure's depth transfer as an initial-iterate function (haff_bvp_solve_from). */
typedef struct {
    const haff_closure *cl;
    const void *par, *par_from;
    const haff_bvp *from;
} transfer_ctx;

static void transfer_at(void *ctx, size_t n, const double *c, double *Y)
{
    const transfer_ctx *t = ctx;
    t->cl->depth_transfer(t->par, t->par_from, t->from, n, c, Y);
}

static void set_depth(haff_solver *s, double frac);

/* Walk the parameter set by `set` (the drive x, or the closure's bed depth)
 * geometrically from `from` to `to` on mesh level li, starting from li's current solution:
 * each step is tried on a spare workspace started from the dense output of that solution (in
 * depth: from the closure's depth_transfer of it, where it has one), which a failed step
 * leaves intact (the step is then shortened); a step that converges swaps the two. */
static int walk(haff_solver *s, int li, double from, double to,
                void (*set)(haff_solver *s, double v), long *iters, int *steps)
{
    const int depth = set == set_depth;
    level *L = &s->lv[li];
    if (s->spare && haff_bvp_nodes(s->spare) != L->n) {
        haff_bvp_free(s->spare);
        s->spare = NULL;
    }
    if (!s->spare) s->spare = haff_bvp_alloc(s->cl, L->n, s->rq.stages);
    if (!s->spare) return GV_ENOMEM;
    double *mesh = malloc(L->n * sizeof *mesh);
    if (!mesh) return GV_FAIL(GV_ENOMEM, "out of memory");
    /* a continuation in depth may start each step from the closure's transfer of the
     * shallower bed's solution (par_from: its parameters) instead of the dense output */
    void *par_from = NULL;
    if (depth && s->cl->depth_transfer) {
        par_from = malloc(s->cl->par_size);
        if (!par_from) {
            free(mesh);
            return GV_FAIL(GV_ENOMEM, "out of memory");
        }
        memcpy(par_from, s->par, s->cl->par_size); /* the parameters of L's solution */
    }
    double ratio = to < from ? 0.5 : 2.0, cur = from;
    int tries = 0, rc = GV_OK;
    /* give up after 200 tries, or once the step is below 1e-6 of the parameter */
    while (cur != to && tries < 200 && fabs(ratio - 1) > 1e-6) {
        double next = to < from ? fmax(cur * ratio, to) : fmin(cur * ratio, to);
        set(s, next);
        s->cl->mesh(s->par, L->n, mesh);
        haff_bvp_stats st = {0};
        double tol = s->cl->kinsol_tol(s->par);
        if (par_from) {
            transfer_ctx t = {s->cl, s->par, par_from, L->b};
            rc = haff_bvp_solve_from(s->spare, s->par, mesh, transfer_at, &t, tol, &st);
        } else {
            rc = haff_bvp_resolve(s->spare, s->par, mesh, L->b, tol, &st);
        }
        *iters += st.newton_iters;
        if (rc) {
            ratio = sqrt(ratio); /* a shorter step */
        } else {
            haff_bvp *t = L->b;
            L->b = s->spare;
            s->spare = t;
            memcpy(L->mesh, mesh, L->n * sizeof *L->mesh);
            L->epoch = s->epoch;
            memcpy(L->Y, haff_bvp_node_values(L->b), L->n * (size_t)s->cl->nvar * sizeof *L->Y);
            if ((rc = s->cl->yexp(s->par, L->b, &L->yexp))) break;
            L->have = 1;
            cur = next;
            if (par_from) memcpy(par_from, s->par, s->cl->par_size);
            ratio = to < from ? fmax(ratio * ratio, 0.25) : fmin(ratio * ratio, 4.0);
        }
        tries++;
        (*steps)++;
    }
    free(mesh);
    free(par_from);
    if (cur != to) {
        char last[512];
        snprintf(last, sizeof last, "%s", rc ? gv_errmsg() : "");
        rc = GV_FAIL(GV_ECONV, "from %g to %g it stalled at %g%s%s%s", from, to, cur,
                     *last ? " (last step: " : "", last, *last ? ")" : "");
    }
    if (cur != to) set(s, to);
    return rc;
}

/* Continuation in x for a cold start that KINSOL cannot take directly: from a drive where the
 * closure's guess converges (a larger x: hotter, more dilute beds are the easy ones; 2^k x up
 * to 2^12 x) back to x. */
static int continuation(haff_solver *s, double x, long *iters, int *steps)
{
    double xs = x;
    int rc = GV_ECONV;
    for (int k = 0; k < 12 && rc; k++) {
        xs *= 2;
        set_drive(s, xs);
        rc = solve_level(s, 0, NULL, NULL, iters);
    }
    if (rc) {
        set_drive(s, x);
        return GV_FAIL(GV_ECONV, "no solution: KINSOL failed from the closure's guess at x = %g "
                                 "and at every x up to %g",
                       x, xs);
    }
    return walk(s, 0, xs, x, set_drive, iters, steps);
}

/* The bed depth as a continuation parameter (closures with set_depth). */
static void set_depth(haff_solver *s, double frac)
{
    s->cl->set_depth(s->par, frac);
    s->epoch++;
}

/* Continuation in the depth of the bed (deep beds): the closure's guess works for a shallow
 * bed of the same grains (depth fraction frac0 of the real one, set_depth); grow it to the
 * real depth on the RELAX_LEVEL mesh, which resolves the hot layer at the plate. */
static int depth_continuation(haff_solver *s, double frac0, long *iters, int *steps, int *start)
{
    const int li = RELAX_LEVEL;
    size_t n0 = first_nodes(s), ns = ((n0 - 1) << li) + 1;
    int rc = level_at(s, li, ns);
    if (rc) return rc;
    set_depth(s, frac0);
    /* the shallow bed by its own levels up to li */
    for (int i = 0; i <= li && !rc; i++) {
        if ((rc = level_at(s, i, ((n0 - 1) << i) + 1))) break;
        rc = i ? solve_level(s, i, s->lv[i - 1].b, NULL, iters) : solve_level(s, 0, NULL, NULL, iters);
    }
    if (!rc) rc = walk(s, li, frac0, 1.0, set_depth, iters, steps);
    if (rc) {
        set_depth(s, 1.0);
        return rc;
    }
    *start = li;
    return GV_OK;
}

/* The difference of level i to level i + 1: max relative difference of T (through Y[0], a
 * log of T up to a function of the coordinate) at the shared nodes that the profile reports
 * (the closure's report_top) and of y_exp; and the floor that a difference of two solutions
 * cannot see:
 *  - rounding: a few tens of ulps of |ln T|;
 *  - the closure's conditioning (est_floor): solutions of one discrete system from different
 *    starts may differ by more than the rounding of ln T (kinetic closure, x = 3, 65 nodes:
 *    by 2e-14 from the 129-node solution started from its dense output, by 6e-13 from the
 *    one started from the guess, both with residuals ~1e-15); the fine level starts from the
 *    coarse one's dense output, so the difference does not see this.
 * If the error of the fine level is at most half that of the coarse one (asymptotically it is
 * 2^(-2k) of it; at least 1/2 on every mesh tested, tests/haff), then
 *     err_fine <= diff <= 1.5 err_coarse   and   err_coarse <= 2 diff. */
double haff_solution_diff(const haff_closure *cl, const void *par, size_t nc, const double *meshc,
                          const double *Yc, double yc, const double *meshf, const double *Yf,
                          size_t stride, double yf, double *lnmax)
{
    const size_t nv = (size_t)cl->nvar;
    double e = yc == yf ? 0 : fabs(yc - yf) / fmax(fabs(yf), 1e-300), lm = 0;
    double top = cl->report_top ? cl->report_top(par) : INFINITY;
    for (size_t j = 0; j < nc && meshc[j] <= top; j++) {
        const double *yc_j = Yc + j * nv, *yf_j = Yf + j * stride * nv;
        double a = yc_j[0], b = yf_j[0];
        if (cl->lnT) {
            a = cl->lnT(par, meshc[j], yc_j);
            b = cl->lnT(par, meshf[j * stride], yf_j);
        }
        e = fmax(e, fabs(expm1(a - b)));
        lm = fmax(lm, fmax(fabs(a), fabs(b)));
    }
    if (lnmax) *lnmax = lm;
    return e;
}

static int level_diff(haff_solver *s, int i, double *diff, double *floor_)
{
    const level *C = &s->lv[i], *F = &s->lv[i + 1];
    double lnmax, e = haff_solution_diff(s->cl, s->par, C->n, C->mesh, C->Y, C->yexp, F->mesh,
                                         F->Y, 2, F->yexp, &lnmax);
    *diff = e;
    *floor_ = fmax(64 * DBL_EPSILON * (1 + lnmax), s->cl->est_floor);
    if (!isfinite(e)) return GV_FAIL(GV_ECONV, "the error estimate is not finite");
    return GV_OK;
}


/* append the current error message to why (each failed method's, for the final message) */
static void note_failure(char *why, size_t size, const char *method)
{
    size_t n = strlen(why);
    if (n + 1 < size) snprintf(why + n, size - n, "; %s: %s", method, gv_errmsg());
}

/* A first solution where level 0 does not converge from the closure's guess: continuation in
 * x and, for beds deeper than the closure's guess reaches (depth_start < 1), in the bed's
 * depth, which is tried first there (far fewer Newton steps than a failed continuation in x
 * first: README Notes 14.4); then time relaxation (IDA) from the closure's guess. *start gets the level that
 * holds it. */
static int globalise(haff_solver *s, double x, long *iters, int *steps, int *start, int *relaxed,
                     char *why, size_t size)
{
    const haff_closure *cl = s->cl;
    int deep = cl->set_depth && cl->depth_start(s->par) < 1, rc = GV_ECONV;
    if (deep) {
        rc = depth_continuation(s, cl->depth_start(s->par), iters, steps, start);
        if (rc) note_failure(why, size, "continuation in the depth (a fraction of the bed)");
    }
    if (rc) {
        set_drive(s, x);
        *start = 0;
        rc = continuation(s, x, iters, steps);
        if (rc) note_failure(why, size, "continuation in x");
    }
    if (rc && cl->mol) {
        /* relax the energy equation in time from the closure's guess, then start KINSOL from
         * the relaxed profile; the relaxed profile resolves what level 0 may not: start the
         * levels at RELAX_LEVEL (65 nodes for n0 = 9) */
        set_drive(s, x);
        haff_relax_state rs;
        if ((rc = haff_relax(cl, s->par, 256, &rs))) {
            note_failure(why, size, "time relaxation");
            return rc;
        }
        int li = RELAX_LEVEL;
        size_t ns = ((first_nodes(s) - 1) << li) + 1;
        double *g = malloc(ns * (size_t)cl->nvar * sizeof *g);
        if (!g)
            rc = GV_FAIL(GV_ENOMEM, "out of memory");
        else if (!(rc = level_at(s, li, ns))) {
            cl->mesh(s->par, ns, s->lv[li].mesh);
            s->lv[li].epoch = s->epoch;
            haff_relax_to_bvp(cl, s->par, &rs, s->lv[li].mesh, ns, g);
            rc = solve_level(s, li, NULL, g, iters);
            if (!rc) *start = li, *relaxed = 1;
        }
        free(g);
        haff_relax_free(&rs);
        if (rc) note_failure(why, size, "time relaxation");
    }
    return rc;
}

/* Level 0 of a BVP solve: from the last solve of this solver, else the closure's guess, else
 * globalise (continuation, relaxation); *start gets the level that holds the solution. */
static int first_level(haff_solver *s, double x, long *iters, int *steps, int *start,
                       haff_result *res)
{
    int rc = GV_ECONV;
    if (s->lv[0].have)
        rc = solve_level(s, 0, haff_bvp_solved(s->lv[0].b) ? s->lv[0].b : NULL, s->lv[0].Y,
                         iters);
    if (rc) rc = solve_level(s, 0, NULL, NULL, iters);
    if (rc) {
        char why[1024];
        snprintf(why, sizeof why, "from the closure's guess: %s", gv_errmsg());
        size_t points = s->rq.points;
        if (points) {
            /* a fixed mesh: find the solution on the closure's own ladder of levels (which is
             * what the continuations and the relaxed start are tuned for), then solve the
             * requested mesh from its dense output; the ladder's level is moved to a slot a
             * fixed-mesh solve does not use (it uses levels 0 and 1) */
            s->rq.points = 0;
            rc = level_at(s, 0, first_nodes(s));
            if (!rc) rc = globalise(s, x, iters, steps, start, &res->relaxed, why, sizeof why);
            s->rq.points = points;
            if (!rc) {
                level t = s->lv[MAX_LEVELS - 1];
                s->lv[MAX_LEVELS - 1] = s->lv[*start];
                s->lv[*start] = t;
                *start = 0;
                rc = level_at(s, 0, points);
                if (!rc) rc = solve_level(s, 0, s->lv[MAX_LEVELS - 1].b, NULL, iters);
            }
        } else {
            rc = globalise(s, x, iters, steps, start, &res->relaxed, why, sizeof why);
        }
        if (rc) return GV_FAIL(GV_ECONV, "no solution %s", why);
    }
    return GV_OK;
}

/* The BVP path: levels until the estimate meets tol (or the fixed mesh and one check). */
static int solve_bvp(haff_solver *s, double x, haff_result *res)
{
    const haff_closure *cl = s->cl;
    long iters = 0;
    int steps = 0, rc, start = 0;
    set_drive(s, x);
    s->setup_seconds = 0;
    double t0 = gv_now();
    size_t n0 = first_nodes(s);
    if ((rc = level_at(s, 0, n0))) return rc;
    if ((rc = first_level(s, x, &iters, &steps, &start, res))) return rc;
    /* the closure may move mesh resolution to features of this first solution (kinetic: the
     * contact value's merging zone); the first level is then solved again on the new mesh,
     * from its own dense output, and every finer level uses the same mesh family. A fixed
     * mesh (--points) is the closure's own, unadapted. */
    if (!s->rq.points && cl->adapt && cl->adapt(s->par, s->lv[start].b)) {
        s->epoch++;
        if ((rc = solve_level(s, start, s->lv[start].b, NULL, &iters)))
            return GV_FAIL(GV_ECONV, "no solution on the adapted mesh: %s", gv_errmsg());
    }
    /* Refine: level i against i + 1. A fixed mesh (--points) returns level 0 with the error
     * bound 2 diff; the adaptive path returns the finer level of the last pair, whose error
     * the difference bounds (level_diff), as soon as that meets tol. */
    int i = start, ret = start;
    double est = INFINITY, est_floor = 0;
    for (;;) {
        size_t nf = 2 * s->lv[i].n - 1;
        if (i + 1 >= MAX_LEVELS || (!s->rq.points && nf > MAX_NODES)) break;
        if ((rc = level_at(s, i + 1, nf))) return rc;
        if ((rc = refine_from(s, i, i + 1, &iters))) return rc;
        double diff, fl;
        if ((rc = level_diff(s, i, &diff, &fl))) return rc;
        est_floor = fl;
        if (s->rq.points) {
            est = 2 * diff + fl;
            ret = i;
            break;
        }
        est = diff + fl;
        ret = i + 1;
        if (est <= s->rq.tol) break;
        /* the floor alone exceeds tol and the levels agree within it: no finer mesh can do
         * better (without this test deep beds refine to the largest mesh for nothing) */
        if (fl > s->rq.tol && diff <= fl) break;
        /* Collocation with k stages is of order 2k at the nodes: m more halvings should cut
         * the estimate by 2^(2k m). Jump to the level predicted to meet tol (solved from the
         * dense output of level i + 1), so error control costs about two solves beyond the
         * one that is returned; a short prediction just loops again. */
        int m = (int)ceil(log2(diff / s->rq.tol) / (2.0 * s->rq.stages));
        if (m < 1) m = 1;
        int to = i + m;
        while (to > i + 1 && (to + 1 >= MAX_LEVELS || ((n0 - 1) << (to + 1)) + 1 > MAX_NODES)) to--;
        if (to > i + 1) {
            if ((rc = level_at(s, to, ((n0 - 1) << to) + 1))) return rc;
            if ((rc = refine_from(s, i + 1, to, &iters))) return rc;
        }
        i = to;
    }
    res->setup_seconds = s->setup_seconds;
    res->solve_seconds = gv_now() - t0 - s->setup_seconds;
    res->nodes = s->lv[ret].n;
    res->newton_iters = iters;
    res->continuation = steps;
    res->error_estimate = est;
    res->y_exp = s->lv[ret].yexp;
    rc = cl->finish(s->par, s->lv[ret].b, &s->rq, res);
    /* an estimate that is mostly its floor says why no mesh reaches tol */
    if (!rc && est > s->rq.tol && est_floor >= 0.5 * est)
        haff_result_warn(res,
                         "the error estimate is at its floor %.2g (rounding of ln T where |ln T| "
                         "is large, or the closure's conditioning): no finer mesh reaches tol",
                         est_floor);
    return rc;
}

/* Checks common to every closure's result: finite outputs, the converged flag. */
static int check_result(const haff_request *rq, haff_result *res)
{
    /* ln T = -inf only in the rest state x = 0, where T = 0 exactly */
    for (size_t i = 0; i < res->n; i++)
        if (!isfinite(res->y[i]) || !isfinite(res->T[i]) ||
            !(isfinite(res->lnT[i]) || (rq->model.x == 0 && res->T[i] == 0)))
            return GV_FAIL(GV_ECONV, "the solution is not finite at profile point %zu (y = %g)", i,
                           res->y[i]);
    if (!isfinite(res->T0) || !isfinite(res->y_exp))
        return GV_FAIL(GV_ECONV, "the solution is not finite at the plate (T0 = %g, y_exp = %g)",
                       res->T0, res->y_exp);
    res->converged = res->error_estimate <= rq->tol;
    if (!res->converged)
        haff_result_warn(res, "not converged: error estimate %.3g exceeds tol %.3g",
                         res->error_estimate, rq->tol);
    return GV_OK;
}

/* --method relax: the cell solution of relax_mol.h (IDA to the steady state, then KINSOL on
 * the same cells), its error estimated from the steady state on twice as many cells: the
 * difference of y_exp and of the bed's mass-weighted T, times 4. The cell scheme converges at
 * first order (its wall flux takes the first cell's state; README Notes 14.4), for which the error of the coarse solution is twice the difference. The
 * profile is at the cell centres. */
/* The relaxation, its error estimate on twice the cells and the result in one function (a
 * little over 80 lines: they share the two relax states and one cleanup path). */
static int solve_relax(haff_solver *s, double x, haff_result *res)
{
    const haff_closure *cl = s->cl;
    if (!cl->mol) return GV_FAIL(GV_EINVAL, "method relax: the %s closure has no time relaxation", cl->name);
    set_drive(s, x);
    size_t n = s->rq.points ? s->rq.points : 400;
    double t0 = gv_now();
    haff_relax_state rs, r2;
    int rc = haff_relax(cl, s->par, n, &rs);
    if (rc) return rc;
    /* the same problem on 2n cells, from the coarse state */
    memset(&r2, 0, sizeof r2);
    r2.ncell = 2 * n;
    r2.c = malloc(2 * n * sizeof(double));
    r2.lnT = malloc(2 * n * sizeof(double));
    r2.phi = malloc(2 * n * sizeof(double));
    r2.face = malloc((2 * n + 1) * sizeof(double));
    r2.q = malloc((2 * n + 1) * sizeof(double));
    double sums[2][2] = {{0, 0}, {0, 0}}; /* y_cm, int T dc */
    if (!r2.c || !r2.lnT || !r2.phi || !r2.face || !r2.q) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto done;
    }
    cl->mesh(s->par, 2 * n + 1, r2.face);
    for (size_t i = 0; i < 2 * n; i++) {
        r2.c[i] = 0.5 * (r2.face[i] + r2.face[i + 1]);
        size_t j = i / 2;
        r2.lnT[i] = rs.lnT[j];
        r2.phi[i] = rs.phi[j];
    }
    if ((rc = haff_relax_steady(cl, s->par, &r2))) goto done;
    const haff_relax_state *sts[2] = {&rs, &r2};
    for (int l = 0; l < 2; l++) {
        const haff_relax_state *st = sts[l];
        double y = cl->mol->y_wall(s->par);
        for (size_t i = 0; i < st->ncell; i++) {
            double dc = st->face[i + 1] - st->face[i];
            double dy = cl->mol->dydc(s->par, st->c[i], st->lnT[i], st->phi[i]) * dc;
            sums[l][0] += (y + 0.5 * dy) * dc;
            sums[l][1] += exp(st->lnT[i]) * dc;
            y += dy;
        }
    }
    double rest = cl->mol->rest_ycm(s->par);
    double ye0 = sums[0][0] - rest, ye1 = sums[1][0] - rest;
    res->error_estimate = 4 * fmax(fabs(ye0 - ye1) / fabs(ye1), fabs(sums[0][1] / sums[1][1] - 1));
    res->y_exp = ye0;
    res->solve_seconds = gv_now() - t0;
    res->t_steady = rs.t_steady;
    res->ida_vs_kinsol = rs.ida_vs_kinsol;
    res->newton_iters = rs.kinsol_iters + r2.kinsol_iters;
    res->nodes = n;
    /* the profile at the cell centres */
    if ((rc = haff_result_alloc(res, n))) goto done;
    double y = cl->mol->y_wall(s->par);
    for (size_t i = 0; i < n; i++) {
        double dc = rs.face[i + 1] - rs.face[i];
        double dy = cl->mol->dydc(s->par, rs.c[i], rs.lnT[i], rs.phi[i]) * dc;
        res->y[i] = y + 0.5 * dy;
        y += dy;
        res->lnT[i] = rs.lnT[i];
        res->T[i] = exp(rs.lnT[i]);
        res->phi[i] = res->rho[i] = rs.phi[i];
        res->s[i] = NAN;
        res->p[i] = NAN;
        res->q[i] = 0.5 * (rs.q[i] + rs.q[i + 1]);
    }
    res->T0 = res->T[0];
    res->rho0 = res->phi[0];
    res->B2 = res->T0 / (x * x);
    res->y0 = res->y[n - 1];
    res->l = res->s0 = res->s0_over_d = NAN;
    res->y_fail = NAN;
    res->valid = 1;
    haff_result_warn(res, "method relax: %zu cells, first order; profile at the cell centres "
                          "(steady at t = %.3g s after %ld IDA steps; IDA and KINSOL steady "
                          "states differ by %.2g in ln T)",
                     n, rs.t_steady, rs.ida_steps, rs.ida_vs_kinsol);
done:
    haff_relax_free(&rs);
    haff_relax_free(&r2);
    return rc;
}

int haff_solver_solve(haff_solver *s, double x, haff_result *res)
{
    memset(res, 0, sizeof *res);
    res->method = s->rq.method;
    res->uncalibrated = s->rq.uncalibrated;
    int rc;
    if (s->rq.method == HAFF_RELAX && x > 0) {
        rc = solve_relax(s, x, res);
    } else if (s->rq.method != HAFF_BVP || x == 0) {
        if (!s->cl->closed)
            return GV_FAIL(GV_EINVAL,
                           x == 0 ? "x = 0: the %s closure needs a drive x > 0 (at x = 0 the bed is "
                                    "at rest)"
                                  : "method %s: the %s closure has no closed form (use bvp)",
                           x == 0 ? s->cl->name : haff_method_name(s->rq.method), s->cl->name);
        haff_request r2 = s->rq;
        r2.model.x = x;
        set_drive(s, x);
        rc = s->cl->closed(s->par, &r2, res);
    } else {
        rc = solve_bvp(s, x, res);
    }
    if (!rc) rc = check_result(&s->rq, res);
    if (rc) haff_result_free(res);
    return rc;
}

int haff_solve(const haff_request *rq, haff_result *res)
{
    memset(res, 0, sizeof *res);
    int rc;
    haff_solver *s = haff_solver_new(rq, &rc);
    if (!s) return rc;
    rc = haff_solver_solve(s, rq->model.x, res);
    haff_solver_free(s);
    return rc;
}

/* Haff's constants of the scene are not all at their defaults of 1 (read by index, so that a
 * kinetic bed still reports them as unused). */
static int haff_scene_calibrated(const gv_scene *sc)
{
    const char *k[4] = {"t", "r", "gamma", "a"};
    for (int i = 0; i < 4; i++) {
        const char *v = gv_scene_value(sc, (size_t)gv_scene_find(sc, k[i]));
        if (v && strtod(v, NULL) != 1) return 1;
    }
    return 0;
}

/* See haff_solve.h. */
int haff_request_from_scene(const gv_scene *sc, haff_request *rq)
{
    memset(rq, 0, sizeof *rq);
    const char *cname = gv_scene_str(sc, "closure");
    const char *mname = gv_scene_str(sc, "method");
    if (!strcmp(cname, "auto")) {
        int qi_method = !strcmp(mname, "exact") || !strcmp(mname, "paper");
        rq->auto_closure = 1;
        cname = qi_method || haff_scene_calibrated(sc) ? haff_auto_calibrated()->name
                                                       : haff_auto_physical()->name;
    }
    rq->closure = haff_closure_find(cname);
    if (!rq->closure) return GV_FAIL(GV_EINVAL, "closure = '%s': unknown closure", cname);
    int rc = haff_model_from_scene(sc, rq->closure->needs, &rq->model);
    if (rc) return rc;
    const char *m = mname;
    rq->method = !strcmp(m, "exact")   ? HAFF_EXACT
                 : !strcmp(m, "paper") ? HAFF_PAPER
                 : !strcmp(m, "relax") ? HAFF_RELAX
                                       : HAFF_BVP;
    if (rq->method == HAFF_RELAX && !rq->closure->mol)
        return GV_FAIL(GV_EINVAL, "method = relax: the %s closure has no time relaxation (use bvp)",
                       rq->closure->name);
    if ((rq->method == HAFF_EXACT || rq->method == HAFF_PAPER) && !rq->closure->closed)
        return GV_FAIL(GV_EINVAL, "method = %s: the %s closure has no closed form (use bvp)", m,
                       rq->closure->name);
    rq->points = gv_scene_has(sc, "points") ? (size_t)gv_scene_int(sc, "points") : 0;
    rq->out_points = gv_scene_has(sc, "out_points") ? (size_t)gv_scene_int(sc, "out_points") : 0;
    rq->tol = gv_scene_real(sc, "tol");
    rq->stages = (int)gv_scene_int(sc, "stages");
    if (rq->closure->validity == HAFF_VALID_GAP) rq->threshold = gv_scene_real(sc, "threshold");
    if (haff_closure_has_constants(rq->closure)) {
        const haff_model *md = &rq->model;
        rq->uncalibrated = md->t == 1 && md->r == 1 && md->gamma == 1 && md->a == 1;
    }
    return GV_OK;
}

/* See haff_solve.h. */
const char *haff_auto_reason(const haff_request *rq)
{
    if (rq->closure == haff_auto_physical())
        return "kinetic: its temperature is in physical units with nothing fitted (qi and haff "
               "need Haff's constants t, r, gamma, a calibrated: they are at their defaults "
               "of 1)";
    if (rq->uncalibrated)
        return "qi: the method asked for is qi's own (its constants are uncalibrated)";
    return "qi: Haff's constants are calibrated";
}

/* See haff_solve.h. */
int haff_solve_scene(gv_scene *sc, haff_request *rq, int auto_closure, haff_result *res,
                     char *reason, size_t n)
{
    int rc = haff_solve(rq, res);
    if (rc || !auto_closure) return rc;
    int qi = rq->closure != haff_auto_physical();
    if (!qi || rq->method == HAFF_EXACT || rq->method == HAFF_PAPER || res->valid) {
        snprintf(reason, n, "%s%s", haff_auto_reason(rq),
                 qi && res->valid ? ", and its validity check passes (s/d below threshold at "
                                    "the plate and over the lower half of the pile)"
                                  : "");
        return GV_OK;
    }
    snprintf(reason, n, "%s: %s (calibrated) is not valid (%s)", haff_auto_physical()->name,
             rq->closure->name, res->nwarn ? res->warnings[0] : "its validity check fails");
    haff_result_free(res);
    memset(res, 0, sizeof *res);
    if ((rc = gv_scene_set(sc, "closure", haff_auto_physical()->name, "--closure auto")))
        return rc;
    if ((rc = haff_request_from_scene(sc, rq))) return rc;
    return haff_solve(rq, res);
}

/* See haff_solve.h. */
const char *haff_discretisation(const haff_result *r)
{
    switch (r->method) {
    case HAFF_EXACT: return "closed form (exact)";
    case HAFF_PAPER: return "the paper's asymptotic closed form";
    case HAFF_RELAX: return "first-order cells of the mass coordinate (profile at cell centres)";
    default: return "Gauss collocation, error-controlled";
    }
}

/* See haff_solve.h. */
const char *haff_wall_plane(const haff_request *rq)
{
    if (!rq->closure->wall_key) return "the plate's mean position";
    return rq->model.wall == HAFF_WALL_CONTACT ? "sigma/2 above the plate's mean position"
                                               : "the plate's mean position";
}

/* See haff_solve.h. */
const char *haff_constants_label(const haff_request *rq)
{
    if (!haff_closure_has_constants(rq->closure)) return "none";
    return rq->uncalibrated ? "uncalibrated" : "calibrated";
}

/* See haff_solve.h. */
double haff_result_phi_wall(const haff_request *rq, const haff_result *r)
{
    if (r->n && isfinite(r->phi[0])) return r->phi[0];
    return rq->model.phi_rest * r->rho0 / rq->model.rho_rest;
}
