/* fit.h: calibration of Haff's undetermined constants against md (`haff fit`), for the QI
 * closure (closed form, qi_exact.h) and for the compressible "haff" closure (closure_haff.c,
 * through the real solver haff_solve). Both depend on Haff's constants only through
 * t, lambda = l/d = sqrt(r/gamma) and c = r d/a, which are fitted (as logarithms, by GSL's
 * gsl_multifit_nlinear) to md's bottom-cell area fraction and temperature and y_exp; why, and
 * the edge where the haff closure has no solution: haff/README.md, Notes 14.3.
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
 * last three (README Notes 14.3: only t, sqrt(r/gamma) and r d/a matter). */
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
