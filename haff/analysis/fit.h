/* fit.h: calibration of Haff's undetermined constants against md (`haff fit`), for the QI
 * closure (closed form, qi_exact.h) and for the compressible "haff" closure (closure_haff.c,
 * through the real solver haff_solve).
 *
 * In the QI solution (qi_exact.h) the temperature profile depends on Haff's constants only
 * through lambda = l/d = sqrt(r/gamma) and c = r d / a (a length: the wall term of Eq. (bc)),
 * and the gap, the density and the expansion in addition through t (s = t d T/(g (H - y)),
 * y_exp = (D t/(g H)) int T dy). So (t, lambda, c) are what md's data can determine; r itself
 * is not (the fit sets r = 1, gamma = 1/lambda^2, a = d/c, which give the same solution as any
 * other r with the same lambda and c).
 *
 * The haff closure depends on the same three combinations. Derivation (the closure's equations
 * in the mass coordinate zeta = m/M, xi = 1 - zeta, sigma = s/d; closure_haff.c): with
 * p = t d rho T/s (Eq. (intp)) and p = g M xi (hydrostatics), T = T_p tau with T_p = g H/t and
 * tau = xi sigma (1 + sigma)^D, rho = rho_r (1 + sigma)^-D (Eq. (sandr)). The flux q = -K dE/dy,
 * E = rho T/2, K = r d^2 sqrt(T)/s (Eq. (K)), and dq/dy = -I, I = gamma rho T^(3/2)/s (Eq. (I)),
 * become, for Q = q/(r T_p^(3/2)),
 *     d ln sigma/dzeta = 1/xi - 2 M sigma Q/(d rho^2 tau^(3/2)),
 *     dQ/dzeta = -(gamma/r) M tau^(3/2)/(d sigma),
 * (r and T_p cancel from the first), and the plate condition (the general form of Eq. (bc),
 * q(0) = (a d/2) rho0 sqrt(T0)/s0 [(1 + e_w)^2 x^2 - (1 - e_w^2) T0]) becomes
 *     Q(0) = (a/r) rho0 sqrt(tau0)/(2 sigma0) [(1 + e_w)^2 x^2 t/(g H) - (1 - e_w^2) tau0];
 * the top condition (q -> 0 at xi -> 0, the saddle of the closure) involves Q only through
 * these equations. So sigma(zeta) is fixed by gamma/r = 1/lambda^2, a/r = d/c and t (through
 * x^2 t/(g H)), for the run's bed (M, d, D, e_w, g, H, x). md's observables are functionals of
 * sigma(zeta) and T: the density rho(sigma), the height y(zeta) = H int (1 + sigma)^D dzeta
 * (dy/dzeta = M/rho), y_exp (of y(zeta)) and T = (g H/t) tau. They depend on (t, lambda, c)
 * only: (t, r, gamma, a) and (t, k r, k gamma, k a) give the same solution for every k > 0.
 * The discretised closure keeps this exactly (its unknowns are w = ln sigma + ..., which is
 * invariant, and v = ln q + ..., which shifts by ln k, with a plate row that shifts with it;
 * the mesh depends on l and the top's fixed point only), so the two solves agree to rounding:
 * tests/haff/test_fit_haff.c checks it (to ~1e-14). The haff fit therefore fits (t, lambda, c)
 * as well, and evaluates the closure with (haff_fit_haff_constants)
 *     t,  r = c/d,  gamma = r/lambda^2,  a = 1,   all three of r, gamma, a divided by the
 *                                                 largest of them (which changes nothing),
 * so every value lies in (0, 1] and the scene's ranges ((0, 1e6]) hold for any c > 0.
 *
 * Where the haff closure has no solution. Its solver starts KINSOL from the QI profile with the
 * QI gap, so the start's plate temperature is T_QI(0) (1 + sigma_QI(0))^D (T = T_p xi sigma
 * (1 + sigma)^D); as c -> 0 the QI T(0) tends to the most the plate can heat,
 * (1 + e_w)^2 x^2/(1 - e_w^2) (Eq. (bc) with r d/a = 0), and the start exceeds it: the plate
 * row has no value there and KINSOL fails (on the N = 50 bed below c ~ 3e-3 cm at x = 3 for
 * t ~ 1.2, l/d ~ 6; the failures are ragged, they depend on KINSOL's path). md's bottom
 * temperatures lie near that bound, so the fit of data/md/runs/figs1-4 meets this edge, with
 * chi^2 still falling beyond it: haff_fit_haff reports it (at_edge) and holds c there.
 *
 * Observables, per md run (like for like with haff compare): the bottom cell's mean area
 * fraction, phi_rest rho/rho_rest averaged over [lo, hi); its mass-weighted mean T; y_exp.
 * Each enters the least-squares sum as (theory - md)/sem, the sem floored at 1% of |md|
 * (three runs give rough sems). The parameters are fitted as logarithms (positive), by
 * GSL's gsl_multifit_nlinear (trust region, Levenberg-Marquardt with geodesic acceleration
 * off; QI: GSL's finite-difference Jacobian; haff: forward differences of step 1e-6 in each
 * logarithm, fit.c); their standard errors come from the covariance
 * (J^T J)^-1 at the optimum, scaled by chi^2/dof when that exceeds 1, and are propagated to
 * the constants (sigma_t = t sigma_ln t, ...).
 */
#ifndef HAFF_FIT_H
#define HAFF_FIT_H

#include <stddef.h>

#include "qi_exact.h"
#include "haff_solve.h"

/* One md run: the QI parameters of its scene (constants ignored), its bottom cell, and md's
 * values with their sems. For the haff closure also the request of the run's scene (closure
 * haff; its constants t, r, gamma, a are replaced by the fit's). */
typedef struct {
    haff_qi_params p;
    double phi_rest;     /* area fraction at rho = rho_rest */
    double lo, hi;       /* bottom cell */
    double phi0, phi0_sem, T0, T0_sem, yexp, yexp_sem;
    haff_request rq;     /* haff closure only */
} haff_fit_point;

typedef struct {
    double t, lambda, c;                /* fitted values */
    double t_se, lambda_se, c_se;       /* standard errors */
    double chi2, chi2_dof;              /* sum of squared weighted residuals, per dof */
    size_t dof;                         /* 3 n - 3 (n: the runs fitted; 3 n - 2 at_edge) */
    int iterations, status;             /* GSL's iteration count and status (0: converged) */
    size_t fitted;                      /* runs in the sum (haff: those with a solution) */
    /* haff: trial points of the fit at which some run had no solution (the steps there were
     * rejected), and whether the fit ended at the edge of the region where the closure has
     * solutions, its optimum outside it (the constants are then a bound, not an optimum) */
    long no_solution_evals;
    int at_edge;
    double c_edge; /* at_edge: where the fit met the edge; c is then held at c_edge 2^k,
                    * the smallest with a solution around it (c_se NaN) */
} haff_fit_result;

/* The three observables of the QI theory for point q with constants (t, lambda, c). GV_OK or
 * GV_EINVAL (parameters out of range) / GV_ELIB (the y_exp quadrature). */
int haff_fit_theory(const haff_fit_point *q, double t, double lambda, double c, double *phi0,
                    double *T0, double *yexp);

/* Fit (t, lambda, c) to n >= 2 points starting from *guess (t, lambda, c > 0). GV_OK, GV_EINVAL
 * (too few points, bad guess) or GV_ECONV (the fit did not converge; *out holds the last
 * iterate). */
int haff_fit_qi(const haff_fit_point *pts, size_t n, const double guess[3], haff_fit_result *out);

/* ---- the haff closure ---- */

/* The constants the haff closure is solved with for (t, lambda, c) on a bed of diameter d:
 * k = {t, r, gamma, a} = {t, c/d, c/(d lambda^2), 1} / (1, m, m, m), m the largest of the
 * last three (module comment: only t, sqrt(r/gamma) and r d/a matter). */
void haff_fit_haff_constants(double t, double lambda, double c, double d, double k[4]);

/* Bottom-cell mean area fraction phi_rest rho/rho_rest and mass-weighted mean T over [lo, hi)
 * of a haff-closure solution on its own nodes (fit.c: cubic Hermite interpolation in y
 * with the derivatives the closure's equations give). GV_OK or GV_EINVAL (cell outside the
 * profile). */
int haff_fit_haff_cell(const haff_model *m, const haff_result *res, double phi_rest, double lo,
                       double hi, double *phi0, double *T0);

/* The three observables of the haff closure for point q (q->rq, solved by haff_solve with the
 * constants of haff_fit_haff_constants). GV_OK or the solver's error (GV_EINVAL: the bed is
 * outside the closure's range; GV_ECONV: no solution), with its message (gv_errmsg). */
int haff_fit_theory_haff(const haff_fit_point *q, double t, double lambda, double c,
                         double *phi0, double *T0, double *yexp);

/* A run left out of the haff fit: the closure has no solution for it at the start. */
typedef struct {
    int excluded;
    char why[300];
} haff_fit_excl;

/* Fit (t, lambda, c) with the haff closure to the n points from *guess (a good one: the QI
 * fit's result, which the closure tends to as x -> 0). ex[n] receives which points were left
 * out (no solution at the guess) and why; the others (out->fitted of them, at least 2) are
 * fitted. A trial point of the fit at which a fitted run has no solution is rejected (its
 * residuals are made huge); if the fit then runs along the edge of the region where the
 * closure has solutions (three iterations in a row with such trial points that together gain
 * less than 0.01 max(1, chi^2/dof)), or the Gauss-Newton step from its result leaves the
 * region, or a finite difference at the result has no solution on either side, the result is
 * at_edge: c is held at the edge (c_edge 2^k, the first k = 0 ... 10 with solutions around
 * it), t and lambda are fitted at that c (dof = 3 n - 2, c_se NaN) and c is an upper bound,
 * not an optimum. GV_OK, GV_EINVAL (too few points with a solution, bad guess) or GV_ECONV
 * (*out holds the last iterate). */
int haff_fit_haff(const haff_fit_point *pts, size_t n, const double guess[3],
                  haff_fit_result *out, haff_fit_excl *ex);

#endif
