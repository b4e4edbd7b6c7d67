/* periodic.h: the periodic state of a time-periodic system of ODEs y' = f(t, y), written as
 * IDA residuals F(t, y, y') = y' - f(t, y) with a banded Jacobian (difference quotients over
 * the band). One period is integrated by IDA from a state; the periodic state is the fixed
 * point of that one-period map, found either by integrating period after period until the
 * state stops changing, or by Newton's method on the map (KINSOL, Jacobian-free: GMRES with
 * one period integrated per product). Unknowns whose scale is 0 are quadratures (sums over
 * the period, reset to 0 at its start, not part of the state).
 */
#ifndef HAFF_PERIODIC_H
#define HAFF_PERIODIC_H

#include <stddef.h>

typedef struct {
    size_t n;           /* unknowns, quadratures included */
    long mu, ml;        /* upper and lower bandwidth of dF/dy */
    double period;      /* s */
    double rtol;        /* IDA's relative tolerance */
    const double *atol; /* absolute tolerances (n) */
    /* typical size of each unknown (n), for the periodicity test and Newton's scaling; 0 marks
     * a quadrature */
    const double *scale;
    /* F = y' - f(t, y); 0, or > 0 when y is outside the model's domain (IDA retries) */
    int (*res)(double t, const double *y, const double *yp, double *F, void *user);
    void *user;
    /* called at the nsample times t0 + P (k + 1/2)/nsample of each observed period (NULL:
     * none) */
    void (*sample)(int k, double t, const double *y, void *user);
    int nsample;
} hp_problem;

typedef struct hp_integrator hp_integrator;

/* IDA's workspace for pb (kept by pointer: pb must outlive it). NULL with the error recorded. */
hp_integrator *hp_new(const hp_problem *pb);
void hp_free(hp_integrator *it);

/* Integrate one period from y at t0 (y is replaced by the state at t0 + P, its quadratures
 * summed over the period); `observe` calls pb->sample. GV_OK or GV_ECONV. */
int hp_period(hp_integrator *it, double t0, double *y, int observe);

/* The largest change of a state unknown over one period, in units of its scale. */
double hp_change(const hp_problem *pb, const double *y0, const double *y1);

typedef struct {
    int periods;      /* periods integrated */
    int newton_iters; /* Newton iterations (method newton) */
    long steps;       /* IDA steps in all */
    long res_evals;   /* residual evaluations in all (Jacobians included) */
    double change;    /* the last period's change (hp_change) */
} hp_stats;

/* Periods from y at t = 0 until one changes the state by at most tol (hp_change) or
 * max_periods are spent (GV_ECONV). y is the state at the start of the last period. */
int hp_solve_cycles(hp_integrator *it, double *y, double tol, int max_periods, hp_stats *st);
/* Plain periods until the change is below 1e-2, then Newton on y -> Phi(y) - y (KINSOL,
 * GMRES, Jacobian-free: one period per product) to a scaled residual of tol; then one period
 * to measure the change as hp_solve_cycles does. */
int hp_solve_newton(hp_integrator *it, double *y, double tol, int max_periods, hp_stats *st);
/* The same with Anderson's acceleration of the periods (KINSOL's fixed point, depth 5) after
 * plain periods to a change of 1e-1. */
int hp_solve_anderson(hp_integrator *it, double *y, double tol, int max_periods, hp_stats *st);

#endif
