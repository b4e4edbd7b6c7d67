/* haff_solve.h: one steady solve of the vibrated bed, by closure and method, with its
 * diagnostics (error estimate, QI validity). This is what `haff solve` prints.
 */
#ifndef HAFF_SOLVE_H
#define HAFF_SOLVE_H

#include <stddef.h>

#include "haff_qi.h"

typedef enum { HAFF_EXACT, HAFF_BVP, HAFF_PAPER } haff_method;

#define HAFF_MAX_WARNINGS 8

typedef struct {
    haff_qi_params qi;
    haff_method method;
    size_t points;    /* profile points (exact, paper) or mesh nodes (bvp); 0 = automatic */
    double tol;       /* relative accuracy in T asked for */
    int stages;       /* Gauss points per interval of the BVP */
    double threshold; /* s/d above which QI is considered broken */
} haff_request;

typedef struct {
    haff_method method;
    size_t n;                      /* profile points */
    double *y, *lnT, *T, *s, *rho; /* profile (n each); s = inf, rho = 0 at the free surface */
    double T0, s0, rho0;           /* values at the plate y = 0 */
    double B2;                     /* T0 / x^2 */
    double y_exp, y0, l;
    double s0_over_d;
    double y_fail;         /* lowest height where s/d > threshold (H if none) */
    double error_estimate; /* estimated max relative error of T on the profile */
    int converged;         /* error_estimate <= tol */
    int valid;             /* QI holds at the plate and over the lower half of the pile */
    size_t nodes;          /* BVP mesh nodes (0 for closed forms) */
    long newton_iters;     /* summed over the solves of the error estimate */
    double solve_seconds;  /* wall time of the solve alone */
    int nwarn;
    char warnings[HAFF_MAX_WARNINGS][200];
} haff_result;

/* Solve. `res` is filled (arrays malloc'd: release with haff_result_free). Returns GV_OK,
 * GV_EINVAL for bad parameters, GV_ECONV only when no solution at all was obtained (a solution
 * that misses the tolerance is returned with converged = 0 and a warning). */
int haff_solve(const haff_request *rq, haff_result *res);
void haff_result_free(haff_result *res);

const char *haff_method_name(haff_method m);

/* One BVP solve of the QI problem at `nodes` mesh points with a reusable workspace; fills
 * lnT at the nodes (mesh given back in `mesh`). For the benchmark and the tests. */
int haff_qi_bvp_once(haff_bvp *b, const haff_qi_params *p, double *mesh, double *lnT, long *iters);

#endif
