/* kinetic_cycle.h: the bed over one vibration cycle. The time-dependent hydrodynamics of the
 * kinetic closure (the same revised-Enskog coefficients, closure_kinetic.h, plus the shear and
 * bulk viscosities of the same theory) on a staggered Lagrangian mass grid, the plate an
 * impermeable boundary moving as y_b(t) = A sin(2 pi f t), the top free; integrated on IDA to
 * its periodic state (numerics/periodic.h). The equations, the plate and the outputs:
 * haff/README.md, section 5.7 and Notes 14.5.
 */
#ifndef HAFF_KINETIC_CYCLE_H
#define HAFF_KINETIC_CYCLE_H

#include <stddef.h>

#include "haff_model.h"
#include "haff_result.h"

typedef enum {
    HAFF_CYCLE_PERIODS = 0,
    HAFF_CYCLE_NEWTON = 1,
    HAFF_CYCLE_ANDERSON = 2
} haff_cycle_method;

typedef struct {
    size_t ncell;    /* cells of the mass grid */
    double grading;  /* in [0, 1): cells crowd toward the plate and the top (0: equal mass) */
    double rtol;     /* IDA's relative tolerance */
    double tol;      /* periodic state: largest change of a scaled unknown over a period */
    int max_periods; /* periods allowed to reach it */
    haff_cycle_method method;
    int nphase;    /* phase bins of the phase-resolved output (md's phase_bins) */
    int per_bin;   /* samples of the state per phase bin */
    double cell_h; /* the cells of the cycle-averaged fields (md's cell_h, cm) */
    /* NULL, or the periodic state of an earlier solve on the same grid (its r->state, nwarm
     * values) to start from instead (a sweep's continuation) */
    const double *warm;
    size_t nwarm;
    int dq_jacobian; /* 1: IDA's difference quotients instead of the analytic Jacobian */
    int band_lu;     /* 1: SUNDIALS' band LU instead of the block-tridiagonal solver */
} haff_cycle_opts;

/* Defaults: 100 cells, grading 0.8, rtol 1e-6, tol 1e-6, 400 periods, periods, 20 bins of
 * 10 samples, cells of 0.2 cm. */
void haff_cycle_opts_default(haff_cycle_opts *o);

/* Fields on fixed cells [y_lo(k), y_lo(k) + h) of one frame, averaged over the cycle and per
 * phase bin (index k * nphase + b), defined as md defines its own (md/README.md): the area
 * fraction is the grains' area per cell area, vy the mass-weighted mean velocity, T the
 * pooled temperature (1/2)(<vx^2> + <vy^2> - <vy>^2) over the samples of the cycle (per bin:
 * over the bin's samples about the cycle-mean velocity), T_int the internal one (about each
 * bin's mean velocity). NaN where a cell never holds mass. */
typedef struct {
    double *phi, *vy, *T, *T_int;         /* ncell */
    double *phi_b, *vy_b, *T_b, *T_int_b; /* ncell * nphase */
} haff_cycle_cells;

typedef struct haff_cycle_result {
    /* the periodic state on the mass grid at the nsample phases (k + 1/2)/nsample (index
     * k * ncell + j): cell centre height (lab frame: from the plate's mean position), area
     * fraction, velocity (mean of the cell's faces), temperature, pressure */
    size_t ncell, nsample;
    double *phase, *y, *phi, *u, *T, *p;
    double *ycm;                   /* nsample: the centre of mass (mass- and area-weighted alike) */
    double y_cm, y_cm_rest, y_exp; /* cycle average, the theory's rest pile, their difference */
    /* cycle-averaged and phase-binned fields on cells of cell_h: lab frame (y from the plate's
     * mean position, k from k_first) and plate frame (y from the plate, k from 0) */
    int nphase;
    double cell_h;
    long k_first;
    size_t mcell;
    haff_cycle_cells lab, plate;
    double *ycm_b; /* nphase: y_cm per phase bin */
    /* the energy budget of the last period (erg per cm of width): the plate's work, the
     * loss at the plate, the bed's dissipation, the change of the bed's energy, and
     * |work - loss - dissipation - change|/work */
    double work, wall_loss, dissipation, dE, budget;
    /* (work - wall_loss) f: the net energy entering the bed at the plate per unit time and
     * width (erg/(cm s)); the steady kinetic closure given it (haff_model.wall_flux) has the
     * same input (haff/README.md 5.7) */
    double plate_flux;
    /* the solve */
    haff_cycle_method method;
    int periods, newton_iters, converged;
    long steps, res_evals, jac_evals; /* IDA's steps, residuals, Jacobians (all periods) */
    double change, seconds;
    double theta_start; /* the starting state: isothermal at this theta, or 0 from a profile */
    int warm_start;     /* started from opts.warm */
    double *state;      /* the periodic state at phase 0 (nstate = 3 ncell unknowns, per cell j
                           from the plate w_j, b_j, u_{j+1} as in haff_cycle_probe: opts.warm
                           of a later solve) */
    size_t nstate;
} haff_cycle_result;

/* The periodic state of the bed of m (its A and f both given) from a steady profile `start`
 * (a kinetic closure's result; NULL: an isothermal bed at the dilute estimate). GV_OK,
 * GV_EINVAL naming the problem, GV_ECONV when no periodic state was reached (r holds the
 * last state), GV_ENOMEM. */
int haff_cycle_solve(const haff_model *m, const haff_cycle_opts *o, const haff_result *start,
                     haff_cycle_result *r);
void haff_cycle_result_free(haff_cycle_result *r);
/* The index of r's fixed cell whose lower edge is at height y (cell_h, k_first), -1 if none. */
long haff_cycle_cell_at(const haff_cycle_result *r, double y);

/* For the tests: the right-hand sides f(t, y) of the model of m on the mass grid of o (the
 * residual at y' = 0, negated: y' = f) for a state y, both of 2 + 4 o->ncell unknowns laid out
 * as: [0] the plate's work (f: Pi_0 V), [1] the loss at the plate (f: -q_0), then for cell j
 * (from the plate) at 2 + 4 j: w_j = ln(phi_c/phi_j - 1), b_j = ln theta_j, u_{j+1} (the face
 * above the cell; u_0 is the plate's velocity), d_j (the cell's dissipation, f: Gamma/rho dm_j).
 * The grid: faces at mass fractions s - G sin(2 pi s)/(2 pi), s = k/ncell, G = o->grading.
 * GV_OK, GV_EINVAL (the model or the options, or y outside the model's domain), GV_ENOMEM. */
int haff_cycle_probe(const haff_model *m, const haff_cycle_opts *o, double t, const double *y,
                     double *f);
/* For the tests: the model's analytic Jacobian df/dy at the same state and in the same layout,
 * J[i * nv + k] = d f_i/d y_k for nv = 2 + 4 o->ncell. The rows and columns of the quadratures
 * (the work, the loss, each d_j) are 0: they are not in IDA's Newton system. Errors as the
 * probe. */
int haff_cycle_probe_jacobian(const haff_model *m, const haff_cycle_opts *o, double t,
                              const double *y, double *J);
/* For the tests: IDA's linear system c_j I - df/dy at the same state solved by SUNDIALS' band
 * LU and by the block-tridiagonal solver; *diff their largest difference over the largest
 * entry of the solution. Errors as the probe. */
int haff_cycle_probe_linear(const haff_model *m, const haff_cycle_opts *o, double t,
                            const double *y, double cj, double *diff);

#endif
