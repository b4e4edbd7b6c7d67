/* haff_solve.c: the solve driver behind `haff solve` (see haff_solve.h). */
#include "haff_solve.h"
#include "gv_error.h"
#include "gv_util.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_sf_bessel.h>

const char *haff_method_name(haff_method m)
{
    switch (m) {
    case HAFF_EXACT: return "exact";
    case HAFF_BVP: return "bvp";
    case HAFF_PAPER: return "paper";
    }
    return "?";
}

/* Append a formatted warning to r (at most HAFF_MAX_WARNINGS are kept). */
static void warn(haff_result *r, const char *fmt, ...) GV_PRINTF(2, 3);
static void warn(haff_result *r, const char *fmt, ...)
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
    memset(res, 0, sizeof *res);
}

/* Allocate the n-point profile arrays of r. */
static int alloc_profile(haff_result *r, size_t n)
{
    r->n = n;
    r->y = malloc(n * sizeof *r->y);
    r->lnT = malloc(n * sizeof *r->lnT);
    r->T = malloc(n * sizeof *r->T);
    r->s = malloc(n * sizeof *r->s);
    r->rho = malloc(n * sizeof *r->rho);
    if (!r->y || !r->lnT || !r->T || !r->s || !r->rho)
        return GV_FAIL(GV_ENOMEM, "out of memory for a profile of %zu points", n);
    return GV_OK;
}

/* Residual tolerance handed to KINSOL. The ln T rows are differences of numbers of size up
 * to 2 z0 + |ln drive|, so their rounding floor is a few ulps of that; the tolerance sits a
 * factor ~50 above it. It must not be looser: the error of ln T at a node is the sum of the
 * continuity residuals below it, so a loose residual test costs accuracy on large meshes. */
static double kinsol_tol(const haff_qi_bvp_par *bp)
{
    return 50 * DBL_EPSILON * (1 + 2 * bp->z0 + fabs(bp->ln_drive));
}

int haff_qi_bvp_once(haff_bvp *b, const haff_qi_params *p, double *mesh, double *lnT, long *iters)
{
    haff_qi_bvp_par bp;
    int rc = haff_qi_bvp_setup(p, &bp);
    if (rc) return rc;
    size_t n = haff_bvp_nodes(b);
    haff_qi_mesh(p, n, mesh);
    haff_bvp_stats st;
    rc = haff_bvp_solve(b, &bp, mesh, NULL, kinsol_tol(&bp), &st);
    if (iters) *iters = st.newton_iters;
    if (rc) return rc;
    const double *Y = haff_bvp_node_values(b);
    for (size_t j = 0; j < n; j++) lnT[j] = Y[2 * j];
    return GV_OK;
}

/* ln T(y) evaluators for the y_fail search. */
typedef struct {
    const haff_qi_params *p;
    haff_method m;
    /* bvp: cubic Hermite interpolation of ln T between nodes, slopes -(2/l) chi */
    size_t n;
    const double *mesh, *Y;
} lnT_eval;

/* ln T at y for the method of e (closed forms, or the BVP's Hermite interpolant). */
static double eval_lnT(const lnT_eval *e, double y)
{
    if (e->m == HAFF_EXACT) return haff_qi_lnT(e->p, y);
    if (e->m == HAFF_PAPER) return haff_qi_paper_lnT(e->p, y);
    size_t lo = gv_bracket(e->mesh, e->n, y), hi = lo + 1;
    double h = e->mesh[hi] - e->mesh[lo], t = (y - e->mesh[lo]) / h;
    double l = haff_qi_l(e->p);
    double f0 = e->Y[2 * lo], f1 = e->Y[2 * hi];
    double d0 = -2.0 / l * e->Y[2 * lo + 1] * h, d1 = -2.0 / l * e->Y[2 * hi + 1] * h;
    double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * f1 +
           (t3 - t2) * d1;
}

/* ln(s/d) - ln(threshold) at y: positive where QI is broken. */
static double fail_fn(const lnT_eval *e, double y, double thr)
{
    const haff_qi_params *p = e->p;
    return haff_qi_ln_s(p, eval_lnT(e, y), y) - log(p->d) - log(thr);
}

/* Lowest height where s/d exceeds thr: a scan of 4000 steps then bisection to 1e-12 H. */
static double find_y_fail(const lnT_eval *e, double thr)
{
    double H = e->p->H;
    if (fail_fn(e, 0, thr) > 0) return 0;
    const int nscan = 4000;
    double prev = 0;
    for (int i = 1; i <= nscan; i++) {
        double y = H * i / nscan;
        if (i == nscan) y = H * (1 - 1e-15);
        if (fail_fn(e, y, thr) > 0) {
            double a = prev, b = y;
            while (b - a > 1e-12 * H) {
                double m = 0.5 * (a + b);
                if (fail_fn(e, m, thr) > 0)
                    b = m;
                else
                    a = m;
            }
            return 0.5 * (a + b);
        }
        prev = y;
    }
    return H;
}

/* Fill T, s, rho from lnT and y. */
static void derive_fields(const haff_qi_params *p, haff_result *r)
{
    for (size_t i = 0; i < r->n; i++) {
        r->T[i] = exp(r->lnT[i]);
        double lns = haff_qi_ln_s(p, r->lnT[i], r->y[i]);
        if (p->x == 0) lns = -INFINITY;
        r->s[i] = exp(lns);
        r->rho[i] = haff_qi_rho(p, r->s[i]);
    }
}

/* Closed forms (exact, paper) on a uniform grid of `points` points in [0, H]. */
static int solve_closed(const haff_request *rq, haff_result *r)
{
    const haff_qi_params *p = &rq->qi;
    size_t n = rq->points ? rq->points : 101;
    int rc = alloc_profile(r, n);
    if (rc) return rc;
    double t0 = gv_now();
    for (size_t i = 0; i < n; i++) {
        r->y[i] = p->H * (double)i / (double)(n - 1);
        r->lnT[i] =
            rq->method == HAFF_EXACT ? haff_qi_lnT(p, r->y[i]) : haff_qi_paper_lnT(p, r->y[i]);
    }
    if (rq->method == HAFF_EXACT) {
        double qerr = 0;
        rc = haff_qi_yexp(p, &r->y_exp, &qerr);
        if (rc) return rc;
        r->B2 = haff_qi_B2(p);
        /* GSL's own error estimates of the Bessel values bound the closed form's error */
        double l = haff_qi_l(p), emax = qerr;
        gsl_sf_result b0, b1;
        if (!gsl_sf_bessel_I0_scaled_e(p->H / l, &b0) && b0.val > 0)
            emax = fmax(emax, 4 * b0.err / b0.val);
        if (!gsl_sf_bessel_I1_scaled_e(p->H / l, &b1) && b1.val > 0)
            emax = fmax(emax, 2 * b1.err / b1.val);
        r->error_estimate = fmax(emax, 4 * 2.2e-16 * (1 + 2 * p->H / l));
    } else {
        r->y_exp = haff_qi_paper_yexp(p);
        r->B2 = haff_qi_paper_B2(p);
        /* the approximation's error against the exact QI solution, below the surface */
        double emax = 0;
        for (size_t i = 0; i < n; i++)
            if (r->y[i] < p->H && p->x > 0) {
                double e = fabs(expm1(r->lnT[i] - haff_qi_lnT(p, r->y[i])));
                if (e > emax) emax = e;
            }
        r->error_estimate = emax;
        warn(r,
             "method paper: asymptotic I0 (Eq. asymi); max relative error in T against the "
             "exact solution below the surface: %.3g (x = %g)",
             emax, p->x);
    }
    r->solve_seconds = gv_now() - t0;
    derive_fields(p, r);
    return GV_OK;
}

/* Solve the BVP at n nodes. On success *mesh_out and *Y_out (2 values per node: ln T, chi)
 * are malloc'd for the caller, *yexp is the expansion and *iters is incremented. */
static int bvp_at(const haff_request *rq, size_t n, double **mesh_out, double **Y_out, double *yexp,
                  long *iters)
{
    const haff_qi_params *p = &rq->qi;
    haff_qi_bvp_par bp;
    int rc = haff_qi_bvp_setup(p, &bp);
    if (rc) return rc;
    double *mesh = malloc(n * sizeof *mesh), *Y = malloc(2 * n * sizeof *Y);
    haff_bvp *b = haff_bvp_alloc(&haff_closure_qi, n, rq->stages);
    haff_bvp_stats st = {0};
    if (!mesh || !Y || !b) {
        rc = b ? GV_FAIL(GV_ENOMEM, "out of memory for %zu nodes", n) : GV_ENOMEM;
        goto fail;
    }
    haff_qi_mesh(p, n, mesh);
    rc = haff_bvp_solve(b, &bp, mesh, NULL, kinsol_tol(&bp), &st);
    *iters += st.newton_iters;
    if (rc) goto fail;
    memcpy(Y, haff_bvp_node_values(b), 2 * n * sizeof *Y);
    /* int_0^H T dy on the dense output: T varies by up to e^(2h/l) across an interval of the
     * graded mesh, so each interval is split into pieces of at most l/4, each integrated by
     * 8-point Gauss-Legendre (nodes and weights: Abramowitz & Stegun Table 25.4) */
    double integral = 0;
    static const double gx[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                 0.9602898564975363};
    static const double gw[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                 0.1012285362903763};
    double lnTmax = -INFINITY;
    for (size_t j = 0; j < n; j++) lnTmax = fmax(lnTmax, Y[2 * j]);
    for (size_t j = 0; j + 1 < n; j++) {
        double h = mesh[j + 1] - mesh[j];
        /* an interval below e^-90 of the maximum at both ends adds nothing at 1e-16 */
        if (Y[2 * j] < lnTmax - 90 && Y[2 * j + 2] < lnTmax - 90) continue;
        int pieces = (int)fmin(ceil(h / (0.25 * bp.l)), 4096);
        double hp = h / pieces;
        for (int q = 0; q < pieces; q++) {
            double mid = mesh[j] + (q + 0.5) * hp, acc = 0;
            for (int g = 0; g < 4; g++) {
                double Ya[2], Yb[2];
                haff_bvp_eval(b, mid - 0.5 * hp * gx[g], Ya);
                haff_bvp_eval(b, mid + 0.5 * hp * gx[g], Yb);
                acc += gw[g] * (exp(Ya[0]) + exp(Yb[0]));
            }
            integral += 0.5 * hp * acc;
        }
    }
    *yexp = p->D * p->t / (p->g * p->H) * integral;
    haff_bvp_free(b);
    *mesh_out = mesh;
    *Y_out = Y;
    return GV_OK;
fail:
    haff_bvp_free(b);
    free(mesh);
    free(Y);
    return rc;
}

/* BVP with an error estimate from a second solve on the mesh with every interval halved
 * (its nodes include the coarse ones); the estimate is that of the returned, coarser,
 * solution: max relative difference of T at the shared nodes and of y_exp. With points = 0
 * the mesh is refined until the estimate meets tol. */
static int solve_bvp(const haff_request *rq, haff_result *r)
{
    const haff_qi_params *p = &rq->qi;
    const size_t nmax = 8193;
    size_t n = rq->points ? rq->points : 5;
    double *mesh = NULL, *Y = NULL, yexp = 0;
    long iters = 0;
    double t0 = gv_now();
    int rc = bvp_at(rq, n, &mesh, &Y, &yexp, &iters);
    if (rc) return rc;
    for (;;) {
        double *mesh2 = NULL, *Y2 = NULL, yexp2 = 0;
        if ((rc = bvp_at(rq, 2 * n - 1, &mesh2, &Y2, &yexp2, &iters))) goto done;
        /* The coarse error is diff / (1 - q) when the fine error is q times the coarse one;
         * asymptotically q = 2^-2k, on coarse meshes it is larger. Factor 2 (q <= 1/2) keeps
         * the estimate above the error on every mesh tested (tests/haff/test_qi.c). On top,
         * the rounding floor of ln T (a few ulps of |ln T|), which the difference of two
         * solutions cannot see. */
        double est = fabs(yexp - yexp2) / fmax(fabs(yexp2), 1e-300), lnmax = 0;
        for (size_t j = 0; j < n; j++) {
            double e = fabs(expm1(Y[2 * j] - Y2[4 * j]));
            if (e > est) est = e;
            lnmax = fmax(lnmax, fabs(Y[2 * j]));
        }
        est = 2 * est + 16 * DBL_EPSILON * (1 + lnmax);
        r->error_estimate = est;
        if (rq->points || est <= rq->tol || 4 * n - 3 > nmax) {
            free(mesh2);
            free(Y2);
            break;
        }
        free(mesh);
        free(Y);
        mesh = mesh2;
        Y = Y2;
        yexp = yexp2;
        n = 2 * n - 1;
    }
    r->solve_seconds = gv_now() - t0;
    r->nodes = n;
    r->newton_iters = iters;
    r->y_exp = yexp;
    if ((rc = alloc_profile(r, n))) goto done;
    for (size_t j = 0; j < n; j++) {
        r->y[j] = mesh[j];
        r->lnT[j] = Y[2 * j];
    }
    r->B2 = exp(Y[0]) / (p->x * p->x);
    derive_fields(p, r);
    lnT_eval e = {p, HAFF_BVP, n, mesh, Y};
    r->y_fail = find_y_fail(&e, rq->threshold);
done:
    free(mesh);
    free(Y);
    return rc;
}

int haff_solve(const haff_request *rq, haff_result *res)
{
    memset(res, 0, sizeof *res);
    res->method = rq->method;
    const haff_qi_params *p = &rq->qi;
    int rc = haff_qi_check(p);
    if (rc) return rc;
    if (p->e_w >= 1)
        return GV_FAIL(GV_EINVAL,
                       "e_wall = %g: must be < 1 (an elastic wall gives no "
                       "dissipation at the plate)",
                       p->e_w);
    res->l = haff_qi_l(p);
    res->y0 = p->H;
    if (rq->method == HAFF_BVP && p->x == 0) {
        /* T is proportional to x^2 (the problem is linear in sqrt T with a source ~ x):
         * x = 0 is the rest state, T = 0 everywhere; nothing to iterate. */
        haff_request r2 = *rq;
        r2.method = HAFF_EXACT;
        rc = solve_closed(&r2, res);
        res->method = HAFF_BVP;
        res->error_estimate = 0;
    } else if (rq->method == HAFF_BVP) {
        rc = solve_bvp(rq, res);
    } else {
        rc = solve_closed(rq, res);
    }
    if (rc) {
        haff_result_free(res);
        return rc;
    }
    if (rq->method != HAFF_BVP || p->x == 0) {
        lnT_eval e = {p, rq->method, 0, NULL, NULL};
        res->y_fail = p->x == 0 ? p->H : find_y_fail(&e, rq->threshold);
        if (p->x == 0) res->B2 = rq->method == HAFF_PAPER ? haff_qi_paper_B2(p) : haff_qi_B2(p);
    }
    res->T0 = res->T[0];
    res->s0 = res->s[0];
    res->rho0 = res->rho[0];
    res->s0_over_d = res->s0 / p->d;
    res->converged = res->error_estimate <= rq->tol;
    if (!res->converged)
        warn(res, "not converged: error estimate %.3g exceeds tol %.3g", res->error_estimate,
             rq->tol);
    int bottom_ok = res->s0_over_d <= rq->threshold;
    int half_ok = res->y_fail >= 0.5 * p->H;
    res->valid = bottom_ok && half_ok;
    if (!bottom_ok)
        warn(res, "QI assumption fails at the plate: s(0)/d = %.3g exceeds threshold %.3g",
             res->s0_over_d, rq->threshold);
    if (!half_ok)
        warn(res, "QI assumption fails above y = %.4g (below half the pile height H = %.4g)",
             res->y_fail, p->H);
    return GV_OK;
}
