/* fit.c: Haff's constants fitted to md's bottom values and expansion, for the QI closure
 * (closed form) and the haff closure (through haff_solve); see fit.h. */
#include "fit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "gv_error.h"

/* Simpson panels over the bottom cell (the integrands are smooth there: T and s are analytic
 * on [0, H), and the cell is far below the surface singularity of s). */
#define CELL_PANELS 64

/* See fit.h. */
int haff_fit_theory(const haff_fit_point *q, double t, double lambda, double c, double *phi0,
                    double *T0, double *yexp)
{
    haff_qi_params p = q->p;
    p.t = t;
    p.r = 1;
    p.gamma = 1 / (lambda * lambda);
    p.a = p.d / c;
    int rc = haff_qi_check(&p);
    if (rc) return rc;
    double lo = q->lo, hi = q->hi < p.H ? q->hi : p.H;
    if (!(hi > lo)) return GV_FAIL(GV_EINVAL, "bottom cell [%g, %g) outside the pile", lo, hi);
    double m = 0, mt = 0, h = (hi - lo) / CELL_PANELS;
    for (int k = 0; k <= CELL_PANELS; k++) {
        double y = lo + h * k;
        double lnT = haff_qi_lnT(&p, y), T = exp(lnT);
        double s = exp(haff_qi_ln_s(&p, lnT, y));
        double phi = q->phi_rest * haff_qi_rho(&p, s) / p.rho_rest;
        double w = (k == 0 || k == CELL_PANELS) ? 1 : (k % 2 ? 4 : 2);
        m += w * phi;
        mt += w * phi * T;
    }
    *phi0 = m * h / 3 / (hi - lo);
    *T0 = mt / m;
    return haff_qi_yexp(&p, yexp, NULL);
}

typedef struct {
    const haff_fit_point *pts;
    size_t n;
} fit_data;

/* floored sem: 1% of |value| at least */
static double sem_of(double v, double s)
{
    double f = 0.01 * fabs(v);
    return isfinite(s) && s > f ? s : (f > 0 ? f : 1e-12);
}

/* residuals (theory - md)/sem for the three observables of every point; parameters are the
 * logarithms of t, lambda, c */
static int resid(const gsl_vector *x, void *ctx, gsl_vector *f)
{
    const fit_data *d = ctx;
    double t = exp(gsl_vector_get(x, 0)), lam = exp(gsl_vector_get(x, 1)),
           c = exp(gsl_vector_get(x, 2));
    for (size_t i = 0; i < d->n; i++) {
        const haff_fit_point *q = &d->pts[i];
        double phi0, T0, ye;
        if (haff_fit_theory(q, t, lam, c, &phi0, &T0, &ye) != GV_OK || !isfinite(phi0) ||
            !isfinite(T0) || !isfinite(ye))
            return GSL_EDOM;
        gsl_vector_set(f, 3 * i, (phi0 - q->phi0) / sem_of(q->phi0, q->phi0_sem));
        gsl_vector_set(f, 3 * i + 1, (T0 - q->T0) / sem_of(q->T0, q->T0_sem));
        gsl_vector_set(f, 3 * i + 2, (ye - q->yexp) / sem_of(q->yexp, q->yexp_sem));
    }
    return GSL_SUCCESS;
}

/* Optional hook of the least squares (haff): called after every iteration; nonzero stops the
 * iteration as converged (GSL_SUCCESS). */
typedef int (*lsq_stop)(void *ctx, const gsl_multifit_nlinear_workspace *w);

/* The least squares of both closures: fdf (n residuals, p = 3 parameters: the logarithms of t,
 * lambda, c; or p = 2: t and lambda, c fixed at guess[2]) from guess, at most maxiter
 * iterations, GSL's step and gradient tolerances xtol and gtol (ftol 1e-12); fills *out
 * (fitted = n/3; p = 2: c_se = NaN). Without a stop hook this is GSL's driver; with one, the
 * same loop (iterate, then GSL's convergence test) with the hook before the test. cov_out
 * (p x p, or NULL) receives the unscaled covariance (J^T J)^-1 at the result. */
static int lsq(gsl_multifit_nlinear_fdf *fdf, const double guess[3], int maxiter, double xtol,
               double gtol, lsq_stop stop, void *ctx, gsl_matrix *cov_out,
               haff_fit_result *out)
{
    const size_t nres = fdf->n, np = fdf->p;
    gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *w =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, nres, np);
    gsl_vector *x0 = gsl_vector_alloc(np);
    gsl_matrix *cov = gsl_matrix_alloc(np, np);
    if (!w || !x0 || !cov) {
        if (w) gsl_multifit_nlinear_free(w);
        gsl_vector_free(x0);
        gsl_matrix_free(cov);
        return GV_FAIL(GV_ENOMEM, "out of memory for the fit");
    }
    for (size_t k = 0; k < np; k++) gsl_vector_set(x0, k, log(guess[k]));
    int rc = GV_OK, info = 0;
    int st = gsl_multifit_nlinear_init(x0, fdf, w);
    if (st) {
        rc = GV_FAIL(GV_EINVAL, "fit: the theory cannot be evaluated at the initial guess "
                                "(t, l/d, r d/a) = (%g, %g, %g)", guess[0], guess[1], guess[2]);
        goto done;
    }
    if (!stop) {
        st = gsl_multifit_nlinear_driver((size_t)maxiter, xtol, gtol, 1e-12, NULL, NULL, &info, w);
    } else {
        int iter = 0;
        do {
            st = gsl_multifit_nlinear_iterate(w);
            if (st == GSL_ENOPROG && iter == 0) {
                st = GSL_EMAXITER;
                break;
            }
            iter++;
            if (stop(ctx, w)) {
                st = GSL_SUCCESS;
                break;
            }
            st = gsl_multifit_nlinear_test(xtol, gtol, 1e-12, &info, w);
        } while (st == GSL_CONTINUE && iter < maxiter);
        if (st == GSL_CONTINUE) st = GSL_EMAXITER;
    }
    out->status = st;
    out->iterations = (int)gsl_multifit_nlinear_niter(w);
    const gsl_vector *xf = gsl_multifit_nlinear_position(w);
    gsl_vector *fr = gsl_multifit_nlinear_residual(w);
    double chi2;
    gsl_blas_ddot(fr, fr, &chi2);
    out->chi2 = chi2;
    out->dof = nres - np;
    out->fitted = nres / 3;
    out->chi2_dof = out->dof ? chi2 / (double)out->dof : NAN;
    gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    gsl_multifit_nlinear_covar(J, 0.0, cov);
    if (cov_out) gsl_matrix_memcpy(cov_out, cov);
    double scale = out->chi2_dof > 1 ? sqrt(out->chi2_dof) : 1;
    double v[3], se[3];
    v[2] = guess[2];
    se[2] = NAN;
    for (size_t k = 0; k < np; k++) {
        v[k] = exp(gsl_vector_get(xf, k));
        se[k] = v[k] * scale * sqrt(gsl_matrix_get(cov, k, k));
    }
    out->t = v[0];
    out->lambda = v[1];
    out->c = v[2];
    out->t_se = se[0];
    out->lambda_se = se[1];
    out->c_se = se[2];
    if (st != GSL_SUCCESS)
        rc = GV_FAIL(GV_ECONV, "fit did not converge after %d iterations: %s", out->iterations,
                     gsl_strerror(st));
done:
    gsl_multifit_nlinear_free(w);
    gsl_vector_free(x0);
    gsl_matrix_free(cov);
    return rc;
}

/* The guess: n >= 2 points, three positive constants. */
static int check_guess(size_t n, const double guess[3])
{
    if (n < 2) return GV_FAIL(GV_EINVAL, "fit: %zu md runs, at least 2 are needed", n);
    for (int k = 0; k < 3; k++)
        if (!(guess[k] > 0) || !isfinite(guess[k]))
            return GV_FAIL(GV_EINVAL, "fit: initial guess %d = %g must be positive", k, guess[k]);
    return GV_OK;
}

/* See fit.h. */
int haff_fit_qi(const haff_fit_point *pts, size_t n, const double guess[3], haff_fit_result *out)
{
    memset(out, 0, sizeof *out);
    int rc = check_guess(n, guess);
    if (rc) return rc;
    fit_data d = {pts, n};
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = resid;
    fdf.df = NULL; /* finite differences */
    fdf.n = 3 * n;
    fdf.p = 3;
    fdf.params = &d;
    return lsq(&fdf, guess, 200, 1e-10, 1e-10, NULL, NULL, NULL, out);
}

/* ---- the haff closure ---- */

/* See fit.h. */
void haff_fit_haff_constants(double t, double lambda, double c, double d, double k[4])
{
    /* r d/a = c and r/gamma = lambda^2 with a = 1; then the common factor (README Notes 14.3) */
    double r = c / d, gamma = r / (lambda * lambda), a = 1;
    double m = fmax(a, fmax(r, gamma));
    k[0] = t;
    k[1] = r / m;
    k[2] = gamma / m;
    k[3] = a / m;
}

/* Cubic Hermite interpolant on [y0, y0 + h] with values f0, f1 and derivatives d0, d1, at
 * u = (y - y0)/h in [0, 1]: its value, and its integral from 0 to u in units of h. */
static double herm(double h, double f0, double d0, double f1, double d1, double u)
{
    double u2 = u * u, u3 = u2 * u;
    return f0 * (2 * u3 - 3 * u2 + 1) + h * d0 * (u3 - 2 * u2 + u) + f1 * (3 * u2 - 2 * u3) +
           h * d1 * (u3 - u2);
}
static double herm_int(double h, double f0, double d0, double f1, double d1, double u)
{
    double u2 = u * u, u3 = u2 * u, u4 = u3 * u;
    return f0 * (0.5 * u4 - u3 + u) + h * d0 * (0.25 * u4 - 2 * u3 / 3 + 0.5 * u2) +
           f1 * (u3 - 0.5 * u4) + h * d1 * (0.25 * u4 - u3 / 3);
}

/* See fit.h. The averages, in terms of the mass coordinate zeta (mass below / M,
 * M = rho_rest H):
 *     int_lo^hi rho dy = M [zeta(hi) - zeta(lo)],   so   phi0 = phi_rest H dzeta/(hi - lo),
 *     T0 = int_lo^hi rho T dy / (M dzeta),
 * with zeta and F = rho T interpolated in y by cubic Hermite polynomials between the solution's
 * nodes, whose derivatives the closure's equations give at every node:
 *     dzeta/dy = rho/M                                  (the mass coordinate),
 *     dF/dy = 2 dE/dy = -2 q/K,   K = r d^2 sqrt(T)/s    (q = -K dE/dy, E = rho T/2: Eqs. (K),
 *                                                        (energy) of closure_haff.c);
 * zeta itself from the pressure, p = g M (1 - zeta) (hydrostatics). The error is O(h^4) in the
 * node spacing h (the closure's mesh puts several nodes in a bottom cell; against a dense
 * reference ~1e-9 relative, tests/haff/test_fit_haff.c), and it changes smoothly with the
 * constants on a fixed mesh. */
int haff_fit_haff_cell(const haff_model *m, const haff_result *res, double phi_rest, double lo,
                       double hi, double *phi0, double *T0)
{
    size_t n = res->n;
    if (n < 2 || !(hi > lo) || lo < res->y[0] || !(hi <= res->y[n - 1]))
        return GV_FAIL(GV_EINVAL, "bottom cell [%g, %g) outside the haff profile [%g, %g]", lo,
                       hi, n ? res->y[0] : NAN, n ? res->y[n - 1] : NAN);
    const double M = m->rho_rest * m->H, gM = m->g * M, rd2 = m->r * m->d * m->d;
    double zlo = NAN, zhi = NAN, mt = 0;
    for (size_t i = 0; i + 1 < n && res->y[i] < hi; i++) {
        double y0 = res->y[i], y1 = res->y[i + 1], h = y1 - y0;
        if (!(h > 0) || y1 < lo) continue;
        double z0 = 1 - res->p[i] / gM, z1 = 1 - res->p[i + 1] / gM;
        double dz0 = res->rho[i] / M, dz1 = res->rho[i + 1] / M;
        double F0 = res->rho[i] * res->T[i], F1 = res->rho[i + 1] * res->T[i + 1];
        double dF0 = -2 * res->q[i] * res->s[i] / (rd2 * sqrt(res->T[i]));
        double dF1 = -2 * res->q[i + 1] * res->s[i + 1] / (rd2 * sqrt(res->T[i + 1]));
        double ua = y0 < lo ? (lo - y0) / h : 0, ub = y1 > hi ? (hi - y0) / h : 1;
        if (y0 <= lo && lo <= y1) zlo = herm(h, z0, dz0, z1, dz1, ua);
        if (y0 <= hi && hi <= y1) zhi = herm(h, z0, dz0, z1, dz1, ub);
        mt += h * (herm_int(h, F0, dF0, F1, dF1, ub) - herm_int(h, F0, dF0, F1, dF1, ua));
    }
    double dz = zhi - zlo;
    if (!(dz > 0) || !isfinite(mt))
        return GV_FAIL(GV_ECONV, "the haff profile gives no mass in the bottom cell [%g, %g)", lo,
                       hi);
    *phi0 = phi_rest * m->H * dz / (hi - lo);
    *T0 = mt / (M * dz);
    return GV_OK;
}

/* See fit.h. */
int haff_fit_theory_haff(const haff_fit_point *q, double t, double lambda, double c,
                         double *phi0, double *T0, double *yexp)
{
    haff_request rq = q->rq;
    if (rq.closure != &haff_closure_haff)
        return GV_FAIL(GV_EINVAL, "fit: the run's request is not for the haff closure");
    if (!(t > 0 && lambda > 0 && c > 0 && isfinite(t) && isfinite(lambda) && isfinite(c)))
        return GV_FAIL(GV_EINVAL, "fit: (t, l/d, r d/a) = (%g, %g, %g) must be positive", t,
                       lambda, c);
    double k[4];
    haff_fit_haff_constants(t, lambda, c, rq.model.d, k);
    rq.model.t = k[0];
    rq.model.r = k[1];
    rq.model.gamma = k[2];
    rq.model.a = k[3];
    rq.method = HAFF_BVP;
    rq.out_points = 0; /* the nodes, with their derivatives (haff_fit_haff_cell) */
    haff_result res;
    int rc = haff_solve(&rq, &res);
    if (rc) return rc;
    rc = haff_fit_haff_cell(&rq.model, &res, q->phi_rest, q->lo, q->hi, phi0, T0);
    *yexp = res.y_exp;
    haff_result_free(&res);
    if (!rc && !(isfinite(*phi0) && isfinite(*T0) && isfinite(*yexp)))
        rc = GV_FAIL(GV_ECONV, "the haff solution gives non-finite observables");
    return rc;
}

/* Residuals of the haff fit. A trial point at which a run has no solution gets residuals of
 * PENALTY (the trust region rejects the step: its cost exceeds any it has reached, every
 * point the fit starts from or accepts having a solution for every fitted run). */
#define PENALTY 1e8
/* Forward-difference step in each logarithm (backward where the forward point has no
 * solution): far above the solver's noise (its solutions change smoothly with the constants,
 * to ~1e-12 relative; a change of mesh level moves them by less than its tolerance 1e-10),
 * far below the constants' standard errors. */
#define FD_STEP 1e-6
/* The edge of the closure's region of solutions: EDGE_ITERS iterations in a row with a trial
 * point without a solution, which together lowered chi^2 by less than EDGE_GAIN max(1,
 * chi^2/dof) (a hundredth of what moves a constant by one standard error). */
#define EDGE_ITERS 3
#define EDGE_GAIN 0.01

typedef struct {
    const haff_fit_point *pts;
    size_t *idx;         /* the points fitted, largest x first (the first to fail) */
    size_t n;            /* their number */
    size_t np;           /* parameters: 3 (ln t, ln lambda, ln c), or 2 with c fixed */
    double c_fixed;
    gsl_vector *xc, *fc; /* the last complete evaluation: parameters and residuals */
    gsl_vector *f1;      /* scratch */
    int have;            /* xc, fc hold one */
    int jac_bad;         /* a column of the last Jacobian had no solution either way */
    long nosol;          /* evaluations with a run without a solution (all) */
    long nosol_iter;     /* the same since the last iteration */
    int edge_run;        /* iterations in a row with one */
    double chi2_run;     /* chi^2 before the first of them */
    double chi2_last;    /* after the last iteration (NaN: set by the start's evaluation) */
    size_t dof;
    int edge;            /* the hook stopped the fit at the edge */
} hfit_data;

/* Residuals at x into f; 0, or -1 if a run has no solution there (f = PENALTY, the remaining
 * runs not solved). */
static int haff_eval(hfit_data *d, const gsl_vector *x, gsl_vector *f)
{
    double t = exp(gsl_vector_get(x, 0)), lam = exp(gsl_vector_get(x, 1)),
           c = d->np == 3 ? exp(gsl_vector_get(x, 2)) : d->c_fixed;
    for (size_t i = 0; i < d->n; i++) {
        const haff_fit_point *q = &d->pts[d->idx[i]];
        double phi0, T0, ye;
        if (haff_fit_theory_haff(q, t, lam, c, &phi0, &T0, &ye) != GV_OK) {
            gsl_vector_set_all(f, PENALTY);
            d->nosol++;
            d->nosol_iter++;
            return -1;
        }
        gsl_vector_set(f, 3 * i, (phi0 - q->phi0) / sem_of(q->phi0, q->phi0_sem));
        gsl_vector_set(f, 3 * i + 1, (T0 - q->T0) / sem_of(q->T0, q->T0_sem));
        gsl_vector_set(f, 3 * i + 2, (ye - q->yexp) / sem_of(q->yexp, q->yexp_sem));
    }
    return 0;
}

static int haff_resid(const gsl_vector *x, void *ctx, gsl_vector *f)
{
    hfit_data *d = ctx;
    haff_eval(d, x, f);
    gsl_vector_memcpy(d->xc, x);
    gsl_vector_memcpy(d->fc, f);
    d->have = 1;
    if (isnan(d->chi2_last)) gsl_blas_ddot(f, f, &d->chi2_last); /* the start's */
    return GSL_SUCCESS;
}

/* One-sided differences of step FD_STEP in each logarithm; f(x) from the last evaluation (the
 * trust region evaluates f at a point before it asks for the Jacobian there). */
static int haff_jac(const gsl_vector *x, void *ctx, gsl_matrix *J)
{
    hfit_data *d = ctx;
    if (!d->have || !gsl_vector_equal(x, d->xc)) {
        haff_eval(d, x, d->fc);
        gsl_vector_memcpy(d->xc, x);
        d->have = 1;
    }
    d->jac_bad = 0;
    double xk[3];
    for (size_t k = 0; k < d->np; k++) xk[k] = gsl_vector_get(x, k);
    gsl_vector_view xv = gsl_vector_view_array(xk, d->np);
    for (size_t k = 0; k < d->np; k++) {
        double h = FD_STEP;
        xk[k] = gsl_vector_get(x, k) + h;
        if (haff_eval(d, &xv.vector, d->f1)) {
            h = -FD_STEP;
            xk[k] = gsl_vector_get(x, k) + h;
            if (haff_eval(d, &xv.vector, d->f1)) d->jac_bad |= 1 << k;
        }
        xk[k] = gsl_vector_get(x, k);
        /* a column without a solution on either side is 0: no step along it */
        for (size_t r = 0; r < 3 * d->n; r++)
            gsl_matrix_set(J, r, k,
                           d->jac_bad & (1 << k)
                               ? 0
                               : (gsl_vector_get(d->f1, r) - gsl_vector_get(d->fc, r)) / h);
    }
    return GSL_SUCCESS;
}

/* The stop hook: EDGE_ITERS iterations in a row with trial points without a solution that
 * together gained less than EDGE_GAIN max(1, chi^2/dof) in chi^2: the fit runs along the edge
 * of the region where the closure has solutions, towards an optimum outside it. */
static int haff_edge(void *ctx, const gsl_multifit_nlinear_workspace *w)
{
    hfit_data *d = ctx;
    double chi2;
    gsl_blas_ddot(gsl_multifit_nlinear_residual(w), gsl_multifit_nlinear_residual(w), &chi2);
    if (d->nosol_iter) {
        if (d->edge_run++ == 0) d->chi2_run = d->chi2_last;
    } else {
        d->edge_run = 0;
    }
    d->nosol_iter = 0;
    d->chi2_last = chi2;
    double unit = d->dof && chi2 > (double)d->dof ? chi2 / (double)d->dof : 1;
    if (d->edge_run >= EDGE_ITERS && d->chi2_run - chi2 < EDGE_GAIN * unit) d->edge = 1;
    return d->edge;
}

/* One least-squares run of the haff fit on d's points: p = 3 from v, or p = 2 (t, lambda)
 * with c = v[2] fixed; *out filled, out->at_edge from the hook, a column of the Jacobian
 * without a solution or the Gauss-Newton step from the result (p = 3: whether the optimum
 * lies outside the region). */
static int haff_lsq(hfit_data *d, size_t np, const double v0[3], haff_fit_result *out)
{
    d->np = np;
    d->c_fixed = v0[2];
    gsl_vector_free(d->xc);
    d->xc = gsl_vector_alloc(np);
    d->have = 0;
    d->jac_bad = 0;
    d->nosol_iter = 0;
    d->edge_run = 0;
    d->edge = 0;
    d->chi2_last = NAN;
    d->dof = 3 * d->n - np;
    gsl_matrix *cov = gsl_matrix_alloc(np, np);
    if (!cov || !d->xc) {
        gsl_matrix_free(cov);
        return GV_FAIL(GV_ENOMEM, "out of memory for the fit");
    }
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = haff_resid;
    fdf.df = haff_jac;
    fdf.n = 3 * d->n;
    fdf.p = np;
    fdf.params = d;
    long nosol0 = d->nosol;
    memset(out, 0, sizeof *out);
    int rc = lsq(&fdf, v0, 200, 1e-8, 1e-10, haff_edge, d, cov, out);
    out->at_edge = d->edge;
    double *se[3] = {&out->t_se, &out->lambda_se, &out->c_se};
    for (size_t k = 0; k < np; k++)
        if (d->jac_bad & (1 << k)) {
            *se[k] = NAN;
            out->at_edge = 1;
        }
    /* a result at which trial points had no solution: is the Gauss-Newton step from it,
     * -(J^T J)^-1 J^T f, blocked by the edge? */
    if (rc == GV_OK && np == 3 && d->nosol > nosol0 && !out->at_edge) {
        gsl_vector *g = gsl_vector_alloc(3), *dx = gsl_vector_alloc(3), *xg = gsl_vector_alloc(3);
        gsl_matrix *J = gsl_matrix_alloc(3 * d->n, 3);
        const double v[3] = {out->t, out->lambda, out->c};
        if (g && dx && xg && J) {
            for (size_t k = 0; k < 3; k++) gsl_vector_set(xg, k, log(v[k]));
            haff_resid(xg, d, d->fc);
            haff_jac(xg, d, J);
            gsl_blas_dgemv(CblasTrans, 1.0, J, d->fc, 0.0, g);
            gsl_blas_dgemv(CblasNoTrans, -1.0, cov, g, 0.0, dx);
            if (gsl_blas_dnrm2(dx) > 1e-6) {
                gsl_vector_add(xg, dx);
                if (haff_eval(d, xg, d->f1)) out->at_edge = 1;
            }
        }
        gsl_vector_free(g);
        gsl_vector_free(dx);
        gsl_vector_free(xg);
        gsl_matrix_free(J);
    }
    gsl_matrix_free(cov);
    return rc;
}

/* See fit.h. (A little over 80 lines: the exclusion of unsolvable runs and the refit share
 * the workspace and one cleanup path.) */
int haff_fit_haff(const haff_fit_point *pts, size_t n, const double guess[3],
                  haff_fit_result *out, haff_fit_excl *ex)
{
    memset(out, 0, sizeof *out);
    for (size_t i = 0; i < n; i++) {
        ex[i].excluded = 0;
        ex[i].why[0] = 0;
    }
    int rc = check_guess(n, guess);
    if (rc) return rc;
    /* the points without a solution at the guess are left out, with the solver's reason */
    size_t m = 0;
    size_t *idx = malloc(n * sizeof *idx);
    if (!idx) return GV_FAIL(GV_ENOMEM, "out of memory for the fit");
    for (size_t i = 0; i < n; i++) {
        double a, b, c;
        if (haff_fit_theory_haff(&pts[i], guess[0], guess[1], guess[2], &a, &b, &c) != GV_OK) {
            ex[i].excluded = 1;
            snprintf(ex[i].why, sizeof ex[i].why,
                     "no haff solution at the start (t, l/d, r d/a) = (%.4g, %.4g, %.4g): %s",
                     guess[0], guess[1], guess[2], gv_errmsg());
        } else {
            idx[m++] = i;
        }
    }
    if (m < 2) {
        free(idx);
        return GV_FAIL(GV_EINVAL, "fit: %zu of %zu md runs have a haff solution at the start; "
                                  "at least 2 are needed", m, n);
    }
    /* largest x first: the runs that lose their solution first (hotter, more dilute) */
    for (size_t a = 1; a < m; a++)
        for (size_t b = a; b > 0 && pts[idx[b - 1]].p.x < pts[idx[b]].p.x; b--) {
            size_t tmp = idx[b];
            idx[b] = idx[b - 1];
            idx[b - 1] = tmp;
        }
    hfit_data d;
    memset(&d, 0, sizeof d);
    d.pts = pts;
    d.idx = idx;
    d.n = m;
    d.fc = gsl_vector_alloc(3 * m);
    d.f1 = gsl_vector_alloc(3 * m);
    if (!d.fc || !d.f1) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory for the fit");
        goto done;
    }
    rc = haff_lsq(&d, 3, guess, out);
    if (rc == GV_OK && out->at_edge) {
        /* at the edge: r d/a is held (the data would take it across, where the closure has no
         * solution) and t, l/d are fitted at it; held first at the edge, then, if the closure
         * has no solution on either side of a finite difference there (the edge is ragged:
         * KINSOL's failures depend on the path), at twice that, ... up to 2^10 times it */
        haff_fit_result o1 = *out, o2;
        int iters = o1.iterations;
        out->c_edge = o1.c;
        for (int k = 0; k <= 10; k++) {
            const double v[3] = {o1.t, o1.lambda, o1.c * pow(2, k)};
            memset(&o2, 0, sizeof o2);
            int r2 = haff_lsq(&d, 2, v, &o2);
            iters += o2.iterations;
            if (r2 == GV_OK && !d.jac_bad) {
                *out = o2;
                out->c_edge = o1.c;
                break;
            }
        }
        out->c_se = NAN;
        out->iterations = iters; /* of every run */
        out->at_edge = 1;
    }
    out->no_solution_evals = d.nosol;
    out->fitted = m;
done:
    gsl_vector_free(d.xc);
    gsl_vector_free(d.fc);
    gsl_vector_free(d.f1);
    free(idx);
    return rc;
}
