/* cmd_bench.c: `haff bench`, the work-precision benchmarks of the steady solver.
 *
 * For H/l = 2, 10, 40, 200 and a ladder of mesh sizes it times single KINSOL solves of the QI
 * BVP (median of repeated batches, one core) and measures the max relative error of T at the
 * nodes against the closed form; then single solves of the kinetic and haff closures against
 * their own finest mesh, the whole error-controlled solve of every closure, and sweeps by
 * continuation. When Debian's python3-scipy is present it then times
 * scipy.integrate.solve_bvp on the same problems (haff/bench_scipy.py) and prints, at matched
 * error, the ratio of the two times. Timings are medians on a shared machine: compare the
 * ratios, not the absolute numbers.
 */
#define _POSIX_C_SOURCE 200809L
#include "gv_error.h"
#include "gv_opt.h"
#include "gv_output.h"
#include "gv_util.h"
#include "cmd_bench.h"
#include "commands.h"
#include "haff_solve.h"
#include "qi_exact.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef HAFF_SCIPY_SCRIPT
#define HAFF_SCIPY_SCRIPT "haff/bench_scipy.py"
#endif

static const double bench_zs[] = {2, 10, 40, 200};
#define NZ (sizeof bench_zs / sizeof bench_zs[0])
static const size_t bench_nodes[] = {3, 5, 7, 9, 11, 13, 17, 25, 33, 49, 65, 97, 129};
#define NN (sizeof bench_nodes / sizeof bench_nodes[0])

typedef struct {
    double z0;
    size_t nodes;
    double us, err;
    double rel; /* us / time of the reference work (closed form at 64 points), same repeats */
    long iters;
} bench_row;

/* The benchmark problem: the default scene's bed with H = z0 l. */
static haff_qi_params bench_params(double z0)
{
    haff_qi_params p = {1.0, 0, 1, 1, 1, 1, 0.9684, 0.2, 3, 981, 1};
    p.H = z0 * haff_qi_l(&p);
    return p;
}

/* The reference work for drift-free ratios: ln T of the closed form (GSL scaled Bessel
 * functions) at 64 points of the same bed, in microseconds, timed right after each batch of
 * solves. The machine's speed drifts by tens of percent within minutes; the ratio does not. */
static double reference_us(const haff_qi_params *p)
{
    volatile double sink = 0;
    const int reps = 20;
    double t = gv_now();
    for (int r = 0; r < reps; r++)
        for (int i = 0; i < 64; i++) sink += haff_qi_lnT(p, p->H * i / 64.0);
    (void)sink;
    return (gv_now() - t) / reps * 1e6;
}

/* Time single solves at `nodes`; median microseconds over `repeats` batches. */
static int time_solve(double z0, size_t nodes, int stages, int repeats, bench_row *row)
{
    haff_qi_params p = bench_params(z0);
    haff_bvp *b = haff_bvp_alloc(&haff_closure_qi, nodes, stages);
    double *mesh = malloc(nodes * sizeof *mesh), *lnT = malloc(nodes * sizeof *lnT);
    double *times = malloc((size_t)repeats * sizeof *times);
    int rc = GV_OK;
    if (!b || !mesh || !lnT || !times) {
        rc = b ? GV_FAIL(GV_ENOMEM, "out of memory") : GV_ENOMEM;
        goto done;
    }
    long iters = 0;
    if ((rc = haff_qi_bvp_once(b, &p, mesh, lnT, &iters))) goto done;
    double t0 = gv_now();
    int batch = 1;
    while (gv_now() - t0 < 2e-3 && batch < 1 << 20) {
        haff_qi_bvp_once(b, &p, mesh, lnT, NULL);
        batch++;
    }
    double *rel = malloc((size_t)repeats * sizeof *rel);
    if (!rel) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto done;
    }
    for (int r = 0; r < repeats; r++) {
        double t = gv_now();
        for (int i = 0; i < batch; i++) haff_qi_bvp_once(b, &p, mesh, lnT, NULL);
        times[r] = (gv_now() - t) / batch * 1e6;
        rel[r] = times[r] / reference_us(&p);
    }
    row->rel = gv_median(rel, (size_t)repeats);
    free(rel);
    double err = 0;
    for (size_t j = 0; j < nodes; j++) {
        double e = fabs(expm1(lnT[j] - haff_qi_lnT(&p, mesh[j])));
        if (e > err) err = e;
    }
    row->z0 = z0;
    row->nodes = nodes;
    row->us = gv_median(times, (size_t)repeats);
    row->err = err;
    row->iters = iters;
done:
    haff_bvp_free(b);
    free(mesh);
    free(lnT);
    free(times);
    return rc;
}

/* Run the scipy script; returns the number of rows read into sc (max cap), -1 if absent. */
typedef struct {
    double z0, tol, us, err;
    int success, nodes;
} scipy_row;

/* Run haff/bench_scipy.py with Debian's /usr/bin/python3 and parse its JSON lines into sc. */
static int run_scipy(scipy_row *sc, int cap)
{
    if (system("/usr/bin/python3 -c 'import scipy' >/dev/null 2>&1") != 0) return -1;
    FILE *pp = popen("/usr/bin/python3 " HAFF_SCIPY_SCRIPT " 2>/dev/null", "r");
    if (!pp) return -1;
    char line[1024];
    int n = 0;
    while (n < cap && fgets(line, sizeof line, pp)) {
        cJSON *j = cJSON_Parse(line);
        if (!j) continue;
        cJSON *z = cJSON_GetObjectItem(j, "z0"), *t = cJSON_GetObjectItem(j, "tol");
        cJSON *u = cJSON_GetObjectItem(j, "us"), *e = cJSON_GetObjectItem(j, "err");
        cJSON *s = cJSON_GetObjectItem(j, "success"), *nn = cJSON_GetObjectItem(j, "nodes");
        if (cJSON_IsNumber(z) && cJSON_IsNumber(t) && cJSON_IsNumber(u) && cJSON_IsNumber(e)) {
            sc[n].z0 = z->valuedouble;
            sc[n].tol = t->valuedouble;
            sc[n].us = u->valuedouble;
            sc[n].err = e->valuedouble;
            sc[n].success = cJSON_IsTrue(s);
            sc[n].nodes = cJSON_IsNumber(nn) ? nn->valueint : 0;
            n++;
        }
        cJSON_Delete(j);
    }
    int st = pclose(pp);
    return st == 0 || n > 0 ? n : -1;
}

/* A request for the bench: the shared scene's defaults (the paper's N = 50 bed) for the
 * kinetic closure, or the QI default bed at H/l = z0. */
static int bench_request(const haff_closure *cl, double x, double tol, double z0, haff_request *rq)
{
    memset(rq, 0, sizeof *rq);
    rq->closure = cl;
    rq->method = HAFF_BVP;
    rq->tol = tol;
    rq->stages = 6;
    rq->threshold = 0.1;
    if (cl == &haff_closure_qi) {
        haff_qi_params p = bench_params(z0);
        p.x = x;
        rq->model = haff_model_of_qi(&p);
        return GV_OK;
    }
    int rc = haff_model_default(&rq->model, cl->needs);
    rq->model.x = x;
    return rc;
}

/* The whole `haff solve` path (a fresh solver each time, error control included): median
 * solve_seconds (numerical work) and wall time (with the workspace setup) over `repeats`
 * solves; the actual max relative error of T at the returned nodes and of y_exp against a
 * 1025-node solve. */
static int time_adaptive(const haff_closure *cl, double x, double tol, double z0, int repeats,
                         double *solve_us, double *wall_us, double *err, size_t *nodes)
{
    haff_request rq;
    int rc = bench_request(cl, x, tol, z0, &rq);
    if (rc) return rc;
    haff_request rr = rq;
    haff_result ref, r;
    /* the reference: a mesh of at least 1025 nodes that contains the returned one; where the
     * closure adapts its mesh to the solution (kinetic), the adaptive path's own finer levels
     * at a tolerance of 4 est_floor, whose mesh family is the same */
    if ((rc = haff_solve(&rq, &r))) return rc;
    rr.points = r.nodes;
    while (rr.points < 1025) rr.points = 2 * rr.points - 1;
    if (cl->adapt) {
        rr.points = 0;
        rr.tol = 4 * cl->est_floor;
    }
    haff_result_free(&r);
    if ((rc = haff_solve(&rr, &ref))) return rc;
    double *ts = malloc((size_t)repeats * sizeof *ts), *tw = malloc((size_t)repeats * sizeof *tw);
    if (!ts || !tw) {
        free(ts);
        free(tw);
        haff_result_free(&ref);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    for (int k = 0; k < repeats && !rc; k++) {
        double t0 = gv_now();
        rc = haff_solve(&rq, &r);
        tw[k] = (gv_now() - t0) * 1e6;
        if (rc) break;
        ts[k] = r.solve_seconds * 1e6;
        if (k == 0) {
            /* compare at the reference's nodes: the returned mesh is a sub-mesh of it */
            *nodes = r.nodes;
            double e = fabs(r.y_exp / ref.y_exp - 1);
            size_t step = (ref.nodes - 1) / (r.nodes - 1);
            for (size_t j = 0; j < r.n && j * step < ref.n; j++)
                e = fmax(e, fabs(expm1(r.lnT[j] - ref.lnT[j * step])));
            *err = e;
        }
        haff_result_free(&r);
    }
    if (!rc) {
        *solve_us = gv_median(ts, (size_t)repeats);
        *wall_us = gv_median(tw, (size_t)repeats);
    }
    free(ts);
    free(tw);
    haff_result_free(&ref);
    return rc;
}

/* A sweep of n points over [x0, x1] (geometric) by continuation: wall seconds, all converged. */
static int time_sweep(const haff_closure *cl, double x0, double x1, int n, double tol, double *sec,
                      int *nconv)
{
    haff_request rq;
    int rc = bench_request(cl, x0, tol, 10, &rq);
    if (rc) return rc;
    double t0 = gv_now();
    haff_solver *s = haff_solver_new(&rq, &rc);
    if (!s) return rc;
    *nconv = 0;
    for (int k = 0; k < n && !rc; k++) {
        haff_result r;
        rc = haff_solver_solve(s, x0 * pow(x1 / x0, k / (n - 1.0)), &r);
        if (!rc) {
            *nconv += r.converged;
            haff_result_free(&r);
        }
    }
    haff_solver_free(s);
    *sec = gv_now() - t0;
    return rc;
}

/* ---- single solves of the compressible closures on fixed meshes ---- */

/* One closure's BVP at drive x on nested meshes of 9, 17, ..., 1025 nodes: level 0 from the
 * closure's guess (a chain that fails there is reported as failed), each further level from the
 * dense output of the previous one, so every error is measured against the 1025-node solution
 * at shared nodes. */
#define WP_LEVELS 8 /* 9 .. 1025 nodes */
typedef struct {
    const haff_closure *cl;
    void *par;
    haff_bvp *b[WP_LEVELS];
    double *mesh[WP_LEVELS];
} wp_chain;

static size_t wp_nodes(int i)
{
    return ((size_t)8 << i) + 1;
}

static void wp_free(wp_chain *w)
{
    for (int i = 0; i < WP_LEVELS; i++) {
        haff_bvp_free(w->b[i]);
        free(w->mesh[i]);
    }
    free(w->par);
}

static int wp_build(wp_chain *w, const haff_closure *cl, double x, int adapt)
{
    memset(w, 0, sizeof *w);
    w->cl = cl;
    haff_request rq;
    int rc = bench_request(cl, x, 1e-8, 10, &rq);
    if (rc) return rc;
    if (!(w->par = calloc(1, cl->par_size))) return GV_FAIL(GV_ENOMEM, "out of memory");
    if ((rc = cl->setup(&rq.model, w->par))) return rc;
    for (int i = 0; i < WP_LEVELS; i++) {
        w->b[i] = haff_bvp_alloc(cl, wp_nodes(i), 6);
        w->mesh[i] = malloc(wp_nodes(i) * sizeof(double));
        if (!w->b[i] || !w->mesh[i]) return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    double tol = cl->kinsol_tol(w->par);
    haff_bvp_stats st;
    cl->mesh(w->par, wp_nodes(0), w->mesh[0]);
    if ((rc = haff_bvp_solve(w->b[0], w->par, w->mesh[0], NULL, tol, &st))) return rc;
    if (adapt && cl->adapt && cl->adapt(w->par, w->b[0])) {
        /* the adaptive path's mesh family: level 0 again on the adapted mesh */
        cl->mesh(w->par, wp_nodes(0), w->mesh[0]);
        if ((rc = haff_bvp_resolve(w->b[0], w->par, w->mesh[0], w->b[0], tol, &st))) return rc;
    }
    for (int i = 1; i < WP_LEVELS && !rc; i++) {
        cl->mesh(w->par, wp_nodes(i), w->mesh[i]);
        rc = haff_bvp_resolve(w->b[i], w->par, w->mesh[i], w->b[i - 1], tol, &st);
    }
    return rc;
}

/* ln T at node j of level i, for the comparison */
/* Max relative error of T at the reported nodes and of y_exp, level i against the finest:
 * the solver's own measure of a difference (haff_solution_diff). */
static double wp_error(const wp_chain *w, int i)
{
    const int f = WP_LEVELS - 1;
    double yi, yf;
    w->cl->yexp(w->par, w->b[i], &yi);
    w->cl->yexp(w->par, w->b[f], &yf);
    return haff_solution_diff(w->cl, w->par, wp_nodes(i), w->mesh[i],
                              haff_bvp_node_values(w->b[i]), yi, w->mesh[f],
                              haff_bvp_node_values(w->b[f]), (size_t)1 << (f - i), yf, NULL);
}

/* Median microseconds of one solve on level i: from the dense output of level i - 1 (a
 * refinement step), and from the closure's guess (NAN where KINSOL fails from it); the solve's
 * y_exp included, as in haff solve. */
static void wp_time(wp_chain *w, int i, int repeats, double *refine_us, double *guess_us)
{
    const haff_closure *cl = w->cl;
    haff_bvp *t = haff_bvp_alloc(cl, wp_nodes(i), 6);
    double *ts = malloc((size_t)repeats * sizeof *ts), tol = cl->kinsol_tol(w->par), y;
    *refine_us = *guess_us = NAN;
    if (!t || !ts) goto done;
    for (int pass = 0; pass < 2; pass++) {
        int ok = 1;
        for (int r = 0; r < repeats && ok; r++) {
            haff_bvp_stats st;
            double t0 = gv_now();
            int rc = pass || i == 0 ? haff_bvp_solve(t, w->par, w->mesh[i], NULL, tol, &st)
                                    : haff_bvp_resolve(t, w->par, w->mesh[i], w->b[i - 1], tol, &st);
            if (!rc) rc = cl->yexp(w->par, t, &y);
            ts[r] = (gv_now() - t0) * 1e6;
            ok = !rc;
        }
        if (ok) *(pass ? guess_us : refine_us) = gv_median(ts, (size_t)repeats);
    }
done:
    haff_bvp_free(t);
    free(ts);
}

static void bench_wp_closures(int repeats)
{
    printf("\n# single solves of the compressible closures (paper's N = 50 bed, 6 stages): error =\n"
           "# max relative error of T at the reported nodes and of y_exp against the 1025-node\n"
           "# solve (self-convergence); refine_us = one solve from the dense output of the\n"
           "# next coarser mesh (what each level of error control costs), guess_us = from the\n"
           "# closure's guess ('-': KINSOL fails from it); y_exp included; median of %d\n",
           repeats);
    printf("# mesh: the closure's own (--points N), or adapted to the level-0 solution as the\n"
           "# adaptive path does (kinetic: the contact value's merging zone; guess_us there is\n"
           "# on the adapted mesh)\n");
    printf("%8s %8s %6s %7s %12s %12s %12s\n", "closure", "mesh", "x", "nodes", "refine_us",
           "guess_us", "error");
    /* every closure without a closed form, on its own mesh and (if it adapts) the adapted one */
    const haff_closure *cls[2 * HAFF_MAX_CLOSURES];
    int adapt[2 * HAFF_MAX_CLOSURES], ncl = 0;
    for (size_t i = 0; i < haff_closure_count(); i++) {
        const haff_closure *cl = haff_closure_at(i);
        if (cl->closed) continue;
        cls[ncl] = cl, adapt[ncl++] = 0;
        if (cl->adapt) cls[ncl] = cl, adapt[ncl++] = 1;
    }
    const double xs[] = {0.3, 1, 3, 10};
    for (int c = 0; c < ncl; c++)
        for (int ix = 0; ix < 4; ix++) {
            wp_chain w;
            const char *mname = adapt[c] ? "adapted" : "closure";
            int rc = wp_build(&w, cls[c], xs[ix], adapt[c]);
            if (rc) {
                printf("%8s %8s %6g   failed: %s\n", cls[c]->name, mname, xs[ix], gv_errmsg());
                wp_free(&w);
                continue;
            }
            for (int i = 0; i < WP_LEVELS - 2; i++) {
                double ru, gu, e = wp_error(&w, i);
                wp_time(&w, i, repeats, &ru, &gu);
                printf("%8s %8s %6g %7zu", cls[c]->name, mname, xs[ix], wp_nodes(i));
                if (i == 0) printf(" %12s", "-");
                else printf(" %12.1f", ru);
                if (isnan(gu)) printf(" %12s", "-");
                else printf(" %12.1f", gu);
                printf(" %12.3e\n", e);
                fflush(stdout);
                if (e < 1e-12) break;
            }
            wp_free(&w);
        }
}

/* The closures' table: the adaptive path at three tolerances, and sweeps. */
static void bench_closures(int repeats)
{
    printf("\n# the whole solve path with error control (haff solve --tol TOL): a fresh solver per\n"
           "# solve; solve_us = numerical work (KINSOL on every mesh level, estimate, y_exp),\n"
           "# wall_us = with workspace allocation; err = actual max relative error of T at the\n"
           "# nodes and of y_exp against a >= 1025-node mesh containing them (kinetic: its own\n"
           "# adapted mesh family at tol 4e-12); median of %d\n",
           repeats);
    printf("# ref = the QI closed form at 64 points (H/l = 10), timed with each row: solve/ref is\n"
           "# the drift-free figure\n");
    printf("%8s %6s %8s %7s %11s %11s %10s %12s\n", "closure", "x", "tol", "nodes", "solve_us",
           "wall_us", "solve/ref", "err");
    haff_qi_params refp = bench_params(10);
    const haff_closure *cls[HAFF_MAX_CLOSURES]; /* every closure */
    int ncl = (int)haff_closure_count();
    for (int c = 0; c < ncl; c++) cls[c] = haff_closure_at((size_t)c);
    const double xs[] = {1, 3, 10}, tols[] = {1e-6, 1e-8, 1e-10};
    for (int c = 0; c < ncl; c++)
        for (int ix = 0; ix < 3; ix++)
            for (int it = 0; it < 3; it++) {
                double su = 0, wu = 0, err = 0;
                size_t nodes = 0;
                double refs[5];
                for (int r = 0; r < 5; r++) refs[r] = reference_us(&refp);
                int rc = time_adaptive(cls[c], xs[ix], tols[it], 10, repeats, &su, &wu, &err, &nodes);
                double ref = gv_median(refs, 5);
                if (rc) {
                    printf("%8s %6g %8.0e   failed: %s\n", cls[c]->name, xs[ix], tols[it],
                           gv_errmsg());
                    continue;
                }
                printf("%8s %6g %8.0e %7zu %11.1f %11.1f %10.1f %12.2e\n", cls[c]->name, xs[ix],
                       tols[it], nodes, su, wu, su / ref, err);
                fflush(stdout);
            }
    printf("\n# sweeps by continuation (haff sweep): 60 points, x = 0.05 .. 30 (geometric)\n");
    printf("%8s %8s %10s %12s %10s\n", "closure", "tol", "seconds", "ms/point", "converged");
    for (int c = 0; c < ncl; c++)
        for (int it = 0; it < 2; it++) {
            double tol = it ? 1e-10 : 1e-8, sec = 0;
            int nconv = 0;
            double med[5];
            int rc = GV_OK;
            for (int r = 0; r < 5 && !rc; r++) rc = time_sweep(cls[c], 0.05, 30, 60, tol, &med[r], &nconv);
            if (rc) {
                printf("%8s %8.0e   failed: %s\n", cls[c]->name, tol, gv_errmsg());
                continue;
            }
            sec = gv_median(med, 5);
            printf("%8s %8.0e %10.4f %12.2f %7d/60\n", cls[c]->name, tol, sec, 1e3 * sec / 60, nconv);
        }
}

#define BENCH_NOPT 3
/* haff bench's options, into o (the parser's and the help's one table). */
static void bench_table(haff_bench_args *o, gv_opt opts[BENCH_NOPT])
{
    const gv_opt t[BENCH_NOPT] = {
        {"--repeats", NULL, GV_OPT_LONG, &o->repeats, 1, 1000, 0, NULL, "N",
         "batches per timing, the median reported (default 9)"},
        {"--stages", NULL, GV_OPT_LONG, &o->stages, 1, HAFF_BVP_MAXSTAGES, 0, NULL, "K",
         "collocation stages of the QI table (default 6)"},
        {"--no-scipy", NULL, GV_OPT_FLAG, &o->no_scipy, 0, 0, 0, NULL, NULL,
         "skip scipy.integrate.solve_bvp"},
    };
    memcpy(opts, t, sizeof t);
}

static void bench_help(void)
{
    haff_bench_args o;
    gv_opt opts[BENCH_NOPT];
    bench_table(&o, opts);
    printf("usage: haff bench [--repeats N] [--stages K] [--no-scipy]\n");
    gv_opt_help(stdout, opts, BENCH_NOPT);
    printf("Work-precision table of the QI BVP (single KINSOL solves, median of N\n"
           "batches) against the closed form for H/l = 2, 10, 40, 200; single solves\n"
           "of the kinetic (own and adapted mesh) and haff closures against their\n"
           "1025-node solutions at x = 0.3, 1, 3, 10; the whole `haff solve --tol`\n"
           "path of every closure at tol 1e-6, 1e-8, 1e-10; 60-point sweeps; then\n"
           "scipy.integrate.solve_bvp on the QI problems (Debian python3-scipy,\n"
           "skipped when absent) and the time ratio at matched error. --stages sets\n"
           "the QI table's collocation stages (the other tables use 6).\n");
}

/* See cmd_bench.h. */
int haff_bench_parse(int argc, char **argv, haff_bench_args *o, int *help)
{
    *o = (haff_bench_args){.repeats = 9, .stages = 6};
    *help = 0;
    gv_opt opts[BENCH_NOPT];
    bench_table(o, opts);
    return gv_opt_parse(argc, argv, 2, opts, BENCH_NOPT, "haff bench", NULL, NULL, help);
}

/* The QI table: single solves on the nested meshes against the closed form, into rows;
 * returns their number. */
static int bench_qi(int stages, int repeats, bench_row *rows)
{
    printf("# haff bench: QI BVP, Gauss collocation with %d stages (order %d) on KINSOL\n", stages,
           2 * stages);
    printf("# version %s (git %s), GSL %s, SUNDIALS %s; median of %d batches\n",
           gv_project_version(), gv_git_hash(), gv_gsl_version(), gv_sundials_version(), repeats);
    printf("# problem: default scene bed (d = 0.2, t = r = gamma = a = 1, e_w = 0.9684, x = 1), "
           "H = (H/l) l\n");
    printf("# ref = the closed form at 64 points, timed after each batch (drift-free ratio)\n");
    printf("%8s %7s %12s %10s %14s %8s\n", "H/l", "nodes", "us/solve", "solve/ref", "max_rel_err_T",
           "newton");
    int nrows = 0;
    for (size_t iz = 0; iz < NZ; iz++) {
        for (size_t in = 0; in < NN; in++) {
            bench_row r;
            int rc = time_solve(bench_zs[iz], bench_nodes[in], stages, repeats, &r);
            if (rc) {
                printf("%8g %7zu   failed: %s\n", bench_zs[iz], bench_nodes[in], gv_errmsg());
                continue;
            }
            rows[nrows++] = r;
            printf("%8g %7zu %12.2f %10.2f %14.3e %8ld\n", r.z0, r.nodes, r.us, r.rel, r.err,
                   r.iters);
            fflush(stdout);
            if (r.err < 1e-13) break;
        }
    }
    return nrows;
}

/* scipy.integrate.solve_bvp on the same problems, against the cheapest haff mesh that is as
 * accurate (rows: the QI table). */
static void bench_scipy(const bench_row *rows, int nrows)
{
    scipy_row sc[128];
    int ns = run_scipy(sc, 128);
    if (ns < 0) {
        printf("# scipy.integrate.solve_bvp: skipped (/usr/bin/python3 with scipy not found)\n");
        return;
    }
    printf("\n# scipy.integrate.solve_bvp on the same problems (haff/bench_scipy.py)\n");
    printf("# ratio = scipy time / time of the cheapest haff mesh with error <= scipy's error;\n"
           "# 'wrong': solve_bvp's max relative error in T exceeds 0.1 (whatever it reports)\n");
    printf("%8s %9s %8s %9s %12s %14s %12s %10s\n", "H/l", "tol", "success", "nodes", "us/solve",
           "max_rel_err_T", "haff_us", "ratio");
    for (int i = 0; i < ns; i++) {
        const bench_row *best = NULL;
        for (int j = 0; j < nrows; j++)
            if (rows[j].z0 == sc[i].z0 && rows[j].err <= sc[i].err &&
                (!best || rows[j].us < best->us))
                best = &rows[j];
        printf("%8g %9.1e %8s %9d %12.1f %14.3e", sc[i].z0, sc[i].tol, sc[i].success ? "yes" : "no",
               sc[i].nodes, sc[i].us, sc[i].err);
        if (sc[i].err > 0.1) /* no haff time to match: solve_bvp's answer is wrong */
            printf(" %12s %10s\n", "-", "wrong");
        else if (best)
            printf(" %12.2f %10.0f\n", best->us, sc[i].us / best->us);
        else
            printf(" %12s %10s\n", "-", "-");
    }
}

int haff_bench_main(int argc, char **argv)
{
    haff_bench_args o;
    int help, rc = haff_bench_parse(argc, argv, &o, &help);
    if (rc) return rc;
    if (help) {
        bench_help();
        return GV_OK;
    }
    bench_row rows[NZ * NN];
    int nrows = bench_qi((int)o.stages, (int)o.repeats, rows);
    bench_wp_closures((int)o.repeats);
    bench_closures((int)o.repeats);
    if (!o.no_scipy) bench_scipy(rows, nrows);
    return GV_OK;
}
