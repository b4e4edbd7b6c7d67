/* haff_fit.h: calibration of the QI closure's undetermined constants against md (`haff fit`).
 *
 * In the QI solution (haff_qi.h) the temperature profile depends on Haff's constants only
 * through lambda = l/d = sqrt(r/gamma) and c = r d / a (a length: the wall term of Eq. (bc)),
 * and the gap, the density and the expansion in addition through t (s = t d T/(g (H - y)),
 * y_exp = (D t/(g H)) int T dy). So (t, lambda, c) are what md's data can determine; r itself
 * is not (the fit sets r = 1, gamma = 1/lambda^2, a = d/c, which give the same solution as any
 * other r with the same lambda and c).
 *
 * Observables, per md run (like for like with haff compare): the bottom cell's mean area
 * fraction, phi_rest rho/rho_rest averaged over [lo, hi); its mass-weighted mean T; y_exp.
 * Each enters the least-squares sum as (theory - md)/sem, the sem floored at 1% of |md|
 * (three runs give rough sems). The parameters are fitted as logarithms (positive), by
 * GSL's gsl_multifit_nlinear (trust region, Levenberg-Marquardt with geodesic acceleration
 * off, finite-difference Jacobian); their standard errors come from the covariance
 * (J^T J)^-1 at the optimum, scaled by chi^2/dof when that exceeds 1, and are propagated to
 * the constants (sigma_t = t sigma_ln t, ...).
 */
#ifndef HAFF_FIT_H
#define HAFF_FIT_H

#include <stddef.h>

#include "haff_qi.h"

/* One md run: the QI parameters of its scene (constants ignored), its bottom cell, and md's
 * values with their sems. */
typedef struct {
    haff_qi_params p;
    double phi_rest;     /* area fraction at rho = rho_rest */
    double lo, hi;       /* bottom cell */
    double phi0, phi0_sem, T0, T0_sem, yexp, yexp_sem;
} haff_fit_point;

typedef struct {
    double t, lambda, c;                /* fitted values */
    double t_se, lambda_se, c_se;       /* standard errors */
    double chi2, chi2_dof;              /* sum of squared weighted residuals, per dof */
    size_t dof;                         /* 3 n - 3 */
    int iterations, status;             /* GSL's iteration count and status (0: converged) */
} haff_fit_result;

/* The three observables of the QI theory for point q with constants (t, lambda, c). GV_OK or
 * GV_EINVAL (parameters out of range) / GV_ELIB (the y_exp quadrature). */
int haff_fit_theory(const haff_fit_point *q, double t, double lambda, double c, double *phi0,
                    double *T0, double *yexp);

/* Fit (t, lambda, c) to n >= 2 points starting from *guess (t, lambda, c > 0). GV_OK, GV_EINVAL
 * (too few points, bad guess) or GV_ECONV (the fit did not converge; *out holds the last
 * iterate). */
int haff_fit_qi(const haff_fit_point *pts, size_t n, const double guess[3], haff_fit_result *out);

#endif
