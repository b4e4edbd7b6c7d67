/* haff_fit.c: QI constants fitted to md's bottom values and expansion (see haff_fit.h). */
#include "haff_fit.h"

#include <math.h>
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

/* See haff_fit.h. */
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

/* See haff_fit.h. */
int haff_fit_qi(const haff_fit_point *pts, size_t n, const double guess[3], haff_fit_result *out)
{
    memset(out, 0, sizeof *out);
    if (n < 2) return GV_FAIL(GV_EINVAL, "fit: %zu md runs, at least 2 are needed", n);
    for (int k = 0; k < 3; k++)
        if (!(guess[k] > 0) || !isfinite(guess[k]))
            return GV_FAIL(GV_EINVAL, "fit: initial guess %d = %g must be positive", k, guess[k]);
    fit_data d = {pts, n};
    const size_t nres = 3 * n, np = 3;
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = resid;
    fdf.df = NULL; /* finite differences */
    fdf.n = nres;
    fdf.p = np;
    fdf.params = &d;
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
    int st = gsl_multifit_nlinear_init(x0, &fdf, w);
    if (st) {
        rc = GV_FAIL(GV_EINVAL, "fit: the theory cannot be evaluated at the initial guess "
                                "(t, l/d, r d/a) = (%g, %g, %g)", guess[0], guess[1], guess[2]);
        goto done;
    }
    st = gsl_multifit_nlinear_driver(200, 1e-10, 1e-10, 1e-12, NULL, NULL, &info, w);
    out->status = st;
    out->iterations = (int)gsl_multifit_nlinear_niter(w);
    const gsl_vector *xf = gsl_multifit_nlinear_position(w);
    gsl_vector *fr = gsl_multifit_nlinear_residual(w);
    double chi2;
    gsl_blas_ddot(fr, fr, &chi2);
    out->chi2 = chi2;
    out->dof = nres - np;
    out->chi2_dof = out->dof ? chi2 / (double)out->dof : NAN;
    gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    gsl_multifit_nlinear_covar(J, 0.0, cov);
    double scale = out->chi2_dof > 1 ? sqrt(out->chi2_dof) : 1;
    double v[3], se[3];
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
