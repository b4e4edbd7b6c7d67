/* periodic.h: the periodic state of a time-periodic system of ODEs y' = f(t, y), written as
 * IDA residuals F(t, y, y') = y' - f(t, y) with a banded Jacobian (the model's own, or IDA's
 * difference quotients over the band). One period is integrated by IDA (IDAS, for its
 * quadratures) from a state; the periodic state is the fixed point of that one-period map,
 * found by integrating period after period until the state stops changing, by Newton's method
 * on the map (KINSOL, Jacobian-free: GMRES with one period integrated per product), or by
 * Anderson-accelerated periods. Quadratures (sums over a period, such as an energy budget)
 * are integrated beside the state on request: IDA's quadratures, outside its Newton system
 * and error test.
 */
#ifndef HAFF_PERIODIC_H
#define HAFF_PERIODIC_H

#include <stddef.h>

/* The matrix handed to the model's Jacobian: IDA's band (a SUNMatrix), or for the tests a
 * dense row-major n x n array. hp_band_at gives entry (i, j), |i - j| within the bandwidths. */
typedef struct hp_band {
    void *band;    /* SUNMatrix, or NULL */
    double *dense; /* when band is NULL */
    size_t n;
} hp_band;
double *hp_band_at(hp_band *J, size_t i, size_t j);

typedef struct {
    size_t n;           /* state unknowns */
    long mu, ml;        /* upper and lower bandwidth of df/dy */
    double period;      /* s */
    double rtol;        /* IDA's relative tolerance */
    const double *atol; /* absolute tolerances (n) */
    const double *scale; /* typical size of each unknown (n, > 0): the periodicity test and
                            Newton's scaling */
    /* F = y' - f(t, y); 0, or > 0 when y is outside the model's domain (IDA retries) */
    int (*res)(double t, const double *y, const double *yp, double *F, void *user);
    /* df/dy into J (zeroed; only the band), 0 or > 0 as res; NULL: IDA's difference
     * quotients */
    int (*jac)(double t, const double *y, hp_band *J, void *user);
    /* 0: IDA's band LU (SUNDIALS'); bs > 0: the band is block tridiagonal in blocks of bs
     * unknowns (n a multiple of bs, mu and ml below 2 bs), solved by blocktri.h */
    size_t block;
    /* nq quadratures: q' = quad(t, y) (0 or > 0 as res); NULL when nq = 0 */
    size_t nq;
    int (*quad)(double t, const double *y, double *qdot, void *user);
    void *user;
    /* called at the nsample times t0 + P (k + 1/2)/nsample of each observed period (NULL:
     * none) */
    void (*sample)(int k, double t, const double *y, void *user);
    int nsample;
} hp_problem;

typedef struct hp_integrator hp_integrator;

/* For the tests: IDA's linear system at (t, y) and c_j, J = c_j I - df/dy from pb->jac, solved
 * for one right-hand side by SUNDIALS' band LU and by the block solver (pb->block); *diff is
 * the largest difference of the two solutions over the largest entry. GV_OK, GV_EINVAL,
 * GV_ECONV (a factorisation failed), GV_ENOMEM. */
int hp_check_linear(const hp_problem *pb, double t, const double *y, double cj, double *diff);

/* IDA's workspace for pb (kept by pointer: pb must outlive it). NULL with the error recorded. */
hp_integrator *hp_new(const hp_problem *pb);
void hp_free(hp_integrator *it);

/* Integrate one period from y at t0 (y is replaced by the state at t0 + P); q (NULL: none)
 * receives the quadratures summed over the period; `observe` calls pb->sample. GV_OK or
 * GV_ECONV. */
int hp_period(hp_integrator *it, double t0, double *y, double *q, int observe);

/* The largest change of a state unknown over one period, in units of its scale. */
double hp_change(const hp_problem *pb, const double *y0, const double *y1);

typedef struct {
    int periods;      /* periods integrated */
    int newton_iters; /* Newton iterations (method newton) */
    long steps;       /* IDA steps in all */
    long res_evals;   /* residual evaluations in all (difference-quotient Jacobians
                         included) */
    long jac_evals;   /* Jacobians in all */
    double change;    /* the last period's change (hp_change) */
} hp_stats;

/* Periods from y at t = 0 until one changes the state by at most tol (hp_change) or
 * max_periods are spent in all, this integrator's earlier periods included (GV_ECONV). y is
 * the state at the start of the last period. */
int hp_solve_cycles(hp_integrator *it, double *y, double tol, int max_periods, hp_stats *st);
/* Plain periods until the change is below 1e-2, then Newton on y -> Phi(y) - y (KINSOL,
 * GMRES, Jacobian-free: one period per product) to a scaled residual of tol; then one period
 * to measure the change as hp_solve_cycles does. */
int hp_solve_newton(hp_integrator *it, double *y, double tol, int max_periods, hp_stats *st);
/* The same with Anderson's acceleration of the periods (KINSOL's fixed point, depth 40 or the
 * unknowns if fewer) after plain periods to a change of 1. */
int hp_solve_anderson(hp_integrator *it, double *y, double tol, int max_periods, hp_stats *st);

#endif
