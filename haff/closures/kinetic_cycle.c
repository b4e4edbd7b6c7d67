/* kinetic_cycle.c: the time-dependent kinetic model of kinetic_cycle.h: its parameters and mass
 * grid, the IDA residual (mass, momentum and energy on the staggered Lagrangian grid), the
 * starting states, and the outputs of the periodic state (phase by phase, on fixed cells in
 * both frames, the energy budget). The derivation: haff/README.md, Notes 14.5.
 */
#include "kinetic_cycle.h"
#include "closure_kinetic.h"
#include "gv_error.h"
#include "gv_util.h"
#include "periodic.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* IDA's unknowns, per cell j at B = NV j: w_j = ln(phi_c/phi_j - 1), b_j = ln theta_j, u_{j+1}
 * (the face above the cell). Beside them, 2 + n quadratures: the plate's work and loss, and
 * each cell's dissipation. df/dy has 3 bands above the diagonal and 4 below (the Jacobian's
 * derivation: haff/README.md, Notes 14.5). */
#define NV 3
#define IW(j) (NV * (j))
#define MU 3
#define ML 4

typedef struct {
    double M, g, rho_p, sigma, phi_c, e, diss, e_w, s_w, cw;
    int dense;
    double A, omega, y_wall, V0, H;
    size_t n;        /* cells */
    double *dm, *mf; /* cell masses (n), face masses above each cell (n: face j + 1) */
    double *zc;      /* mass fraction at each cell's centre */
    /* per-cell scratch of one residual: the state and what the faces need */
    double *phi, *gap, *th, *p, *visc, *Kk, *Kmt, *lnphi, *gv, *dy, *Pi, *q;
    /* the Jacobian's: d/dw of the cell's p, visc, Kk, Kmt and gv; d Pi_j/d(w_j, b_j, u_{j+1});
     * d q_k/d(w, b) of the cells below (L) and above (R) face k */
    double *p_w, *visc_w, *Kk_w, *Kmt_w, *gv_w, *Pw, *Pb, *PU, *qwL, *qbL, *qwR, *qbR;
    /* the observed period: nsample states and their times */
    double *ys, *ts;
} cyc;

/* The state of cell j from (w, b): everything the residual needs but the velocities, and with
 * `deriv` the derivatives of the Jacobian (with respect to b they follow from the powers of
 * theta: p, Kmt and gv go as theta, theta^(3/2), theta^(3/2); visc and Kk as theta^(1/2)). */
static int cell_eval(cyc *c, size_t j, double w, double b, int deriv)
{
    if (!isfinite(w) || !isfinite(b) || b > 700) return 1;
    double ea = exp(-fabs(w)), phi, gap; /* phi = phi_c/(1 + e^w), gap = e^w/(1 + e^w) */
    if (w > 0) {
        phi = c->phi_c * ea / (1 + ea);
        gap = 1 / (1 + ea);
    } else {
        phi = c->phi_c / (1 + ea);
        gap = ea / (1 + ea);
    }
    if (!(phi > 0) || !(gap > 0)) return 1;
    haff_kinetic_coef k, dk;
    /* d phi/dw = -phi gap, d gap/dw = gap (1 - gap) = gap phi/phi_c */
    if (deriv)
        haff_kinetic_coefficients_dir(phi, -phi * gap, gap, gap * phi / c->phi_c, c->e, c->phi_c,
                                      c->dense, &k, &dk);
    else
        haff_kinetic_coefficients_gap(phi, gap, c->e, c->phi_c, c->dense, &k);
    double th = exp(b), sq = sqrt(th);
    double eta0 = sqrt(M_PI) / 8 * c->rho_p * c->sigma * sq, K = 4 * eta0;
    c->phi[j] = phi;
    c->gap[j] = gap;
    c->th[j] = th;
    c->p[j] = c->rho_p * phi * th * k.pstar;
    c->visc[j] = (k.eta + k.lambda) * eta0;
    c->Kk[j] = K * k.kappa;
    c->Kmt[j] = K * k.mu * th;
    c->lnphi[j] = log(phi);
    /* Gamma/rho: (4/sqrt(pi)) [1 - e^2 + s_pp] chi (1 + 3 a2/16) phi theta^(3/2)/sigma */
    c->gv[j] = 4 / sqrt(M_PI) * c->diss * k.chi * (1 + 3 * k.a2 / 16) * phi * th * sq / c->sigma;
    c->dy[j] = c->dm[j] / (c->rho_p * phi);
    if (deriv) {
        double dphi = -phi * gap;
        c->p_w[j] = c->rho_p * th * (dphi * k.pstar + phi * dk.pstar);
        c->visc_w[j] = (dk.eta + dk.lambda) * eta0;
        c->Kk_w[j] = K * dk.kappa;
        c->Kmt_w[j] = K * dk.mu * th;
        c->gv_w[j] = c->gv[j] * (dk.chi / k.chi - gap); /* d ln phi/dw = -gap */
    }
    return 0;
}

static void plate(const cyc *c, double t, double *yb, double *V)
{
    *yb = c->y_wall + c->A * sin(c->omega * t);
    *V = c->A * c->omega * cos(c->omega * t);
}

/* The heat fluxes at the faces (q[0] the plate, q[n] = 0 the free top) and the stresses. */
static void fluxes(cyc *c, const double *y, double V)
{
    size_t n = c->n;
    for (size_t j = 0; j < n; j++) {
        double ulo = j ? y[IW(j - 1) + 2] : V, uhi = y[IW(j) + 2];
        c->Pi[j] = c->p[j] - c->visc[j] * (uhi - ulo) / c->dy[j];
    }
    /* the plate: inelastic and tangential losses at the collision rate of the normal stress
     * (Notes 14.5); no collisions while the bed pulls away (Pi <= 0) */
    double Pw = c->Pi[0] > 0 ? c->Pi[0] : 0;
    c->q[0] = -Pw * sqrt(2 * c->th[0] / M_PI) * c->cw;
    for (size_t k = 1; k < n; k++) {
        double dyf = 0.5 * (c->dy[k - 1] + c->dy[k]);
        double Kk = 0.5 * (c->Kk[k - 1] + c->Kk[k]), Km = 0.5 * (c->Kmt[k - 1] + c->Kmt[k]);
        c->q[k] = -(Kk * (c->th[k] - c->th[k - 1]) + Km * (c->lnphi[k] - c->lnphi[k - 1])) / dyf;
    }
    c->q[n] = 0;
}

/* Every cell (with `deriv` their derivatives), the plate's velocity *V at t, the stresses and
 * the heat fluxes: what the residual, the quadratures and the Jacobian share. */
static int state_eval(cyc *c, double t, const double *y, int deriv, double *V)
{
    for (size_t j = 0; j < c->n; j++)
        if (cell_eval(c, j, y[IW(j)], y[IW(j) + 1], deriv)) return 1;
    double yb;
    plate(c, t, &yb, V);
    fluxes(c, y, *V);
    return 0;
}

static int residual(double t, const double *y, const double *yp, double *F, void *user)
{
    cyc *c = user;
    size_t n = c->n;
    double V;
    if (state_eval(c, t, y, 0, &V)) return 1;
    for (size_t j = 0; j < n; j++) {
        size_t B = IW(j);
        double ulo = j ? y[IW(j - 1) + 2] : V, du = y[B + 2] - ulo;
        /* dv/dt = du/dm, v = (1 + e^w)/(rho_p phi_c): w' = (du/dy)/gap */
        F[B] = yp[B] - du / (c->dy[j] * c->gap[j]);
        /* dtheta/dt = -Pi du/dm - dq/dm - Gamma/rho */
        double rhs = (-c->Pi[j] * du - (c->q[j + 1] - c->q[j])) / c->dm[j] - c->gv[j];
        F[B + 1] = yp[B + 1] - rhs / c->th[j];
        /* du/dt = -g - dPi/dm at the face above the cell (Pi = 0 above the free top) */
        double Pup = j + 1 < n ? c->Pi[j + 1] : 0;
        F[B + 2] = yp[B + 2] - (-c->g - (Pup - c->Pi[j]) / c->mf[j]);
    }
    for (size_t i = 0; i < NV * n; i++)
        if (!isfinite(F[i])) return 1;
    return 0;
}

/* The quadratures' rates: the plate's work Pi_0 V, its loss -q_0, each cell's dissipation. */
static int quadratures(double t, const double *y, double *qdot, void *user)
{
    cyc *c = user;
    double V;
    if (state_eval(c, t, y, 0, &V)) return 1;
    qdot[0] = c->Pi[0] * V;
    qdot[1] = -c->q[0];
    for (size_t j = 0; j < c->n; j++) qdot[2 + j] = c->gv[j] * c->dm[j];
    return 0;
}

/* The derivatives of the stresses Pi_j and of the heat fluxes q_k (fluxes() above). */
static void flux_derivs(cyc *c, const double *y, double V)
{
    size_t n = c->n;
    for (size_t j = 0; j < n; j++) {
        double ulo = j ? y[IW(j - 1) + 2] : V, s = (y[IW(j) + 2] - ulo) / c->dy[j];
        /* Pi = p - visc s, s = du/dy, d dy/dw = dy gap */
        c->Pw[j] = c->p_w[j] - c->visc_w[j] * s + c->visc[j] * s * c->gap[j];
        c->Pb[j] = c->p[j] - 0.5 * c->visc[j] * s;
        c->PU[j] = -c->visc[j] / c->dy[j]; /* d/du_{j+1}; d/du_j is -PU */
    }
    /* q_0 = -Pi_0 r, r = sqrt(2 theta_0/pi) cw, while Pi_0 > 0 */
    double r = sqrt(2 * c->th[0] / M_PI) * c->cw, on = c->Pi[0] > 0;
    c->qwR[0] = -on * c->Pw[0] * r;
    c->qbR[0] = -on * (c->Pb[0] + 0.5 * c->Pi[0]) * r;
    c->qwL[0] = -on * c->PU[0] * r; /* face 0: its d/du_1 kept in qwL */
    c->qbL[0] = 0;
    for (size_t k = 1; k < n; k++) {
        size_t L = k - 1, R = k;
        double dyf = 0.5 * (c->dy[L] + c->dy[R]);
        double Kk = 0.5 * (c->Kk[L] + c->Kk[R]), Km = 0.5 * (c->Kmt[L] + c->Kmt[R]);
        double dth = c->th[R] - c->th[L], dl = c->lnphi[R] - c->lnphi[L], q = c->q[k];
        /* q = -N/dyf, N = Kk dth + Km dl; d lnphi/dw = -gap */
        double NwL = 0.5 * (c->Kk_w[L] * dth + c->Kmt_w[L] * dl) + Km * c->gap[L];
        double NwR = 0.5 * (c->Kk_w[R] * dth + c->Kmt_w[R] * dl) - Km * c->gap[R];
        double NbL = 0.5 * (0.5 * c->Kk[L] * dth + 1.5 * c->Kmt[L] * dl) - Kk * c->th[L];
        double NbR = 0.5 * (0.5 * c->Kk[R] * dth + 1.5 * c->Kmt[R] * dl) + Kk * c->th[R];
        c->qwL[k] = (-NwL - q * 0.5 * c->dy[L] * c->gap[L]) / dyf;
        c->qwR[k] = (-NwR - q * 0.5 * c->dy[R] * c->gap[R]) / dyf;
        c->qbL[k] = -NbL / dyf;
        c->qbR[k] = -NbR / dyf;
    }
}

/* df/dy of the residual's f (the derivation: haff/README.md, Notes 14.5). */
static int jacobian(double t, const double *y, hp_band *J, void *user)
{
    cyc *c = user;
    size_t n = c->n;
    double V;
    if (state_eval(c, t, y, 1, &V)) return 1;
    flux_derivs(c, y, V);
#define JAC(i, k) (*hp_band_at(J, (i), (k)))
    for (size_t j = 0; j < n; j++) {
        size_t w = IW(j), b = w + 1, u = w + 2; /* rows and columns of cell j */
        double ulo = j ? y[IW(j - 1) + 2] : V, du = y[u] - ulo, m = c->dm[j];
        /* w' = du/(dy gap), dy gap proportional to e^w */
        double a = 1 / (c->dy[j] * c->gap[j]);
        JAC(w, w) = -du * a;
        JAC(w, u) = a;
        if (j) JAC(w, w - 1) = -a;
        /* b' = rhs/theta, rhs = (-Pi du - (q_{j+1} - q_j))/dm - gv */
        double ith = 1 / c->th[j], fb = ((-c->Pi[j] * du - (c->q[j + 1] - c->q[j])) / m -
                                         c->gv[j]) * ith;
        double qw_up = j + 1 < n ? c->qwL[j + 1] : 0, qb_up = j + 1 < n ? c->qbL[j + 1] : 0;
        JAC(b, w) = ((-c->Pw[j] * du - qw_up + c->qwR[j]) / m - c->gv_w[j]) * ith;
        JAC(b, b) = ((-c->Pb[j] * du - qb_up + c->qbR[j]) / m - 1.5 * c->gv[j]) * ith - fb;
        JAC(b, u) = (-c->PU[j] * du - c->Pi[j] + (j ? 0 : c->qwL[0])) / m * ith;
        if (j) {
            JAC(b, w - 1) = (c->PU[j] * du + c->Pi[j]) / m * ith;
            JAC(b, w - 3) = c->qwL[j] / m * ith;
            JAC(b, w - 2) = c->qbL[j] / m * ith;
        }
        if (j + 1 < n) {
            JAC(b, w + 3) = -c->qwR[j + 1] / m * ith;
            JAC(b, w + 4) = -c->qbR[j + 1] / m * ith;
        }
        /* u' = -g - (Pi_{j+1} - Pi_j)/mf */
        double imf = 1 / c->mf[j];
        JAC(u, w) = c->Pw[j] * imf;
        JAC(u, b) = c->Pb[j] * imf;
        JAC(u, u) = (c->PU[j] + (j + 1 < n ? c->PU[j + 1] : 0)) * imf;
        if (j) JAC(u, w - 1) = -c->PU[j] * imf;
        if (j + 1 < n) {
            JAC(u, w + 3) = -c->Pw[j + 1] * imf;
            JAC(u, w + 4) = -c->Pb[j + 1] * imf;
            JAC(u, w + 5) = -c->PU[j + 1] * imf;
        }
    }
#undef JAC
    return 0;
}

/* Face heights of a state at t: y_f[0] the plate, y_f[n] the free top. */
static void heights(cyc *c, double t, const double *y, double *yf)
{
    double yb, V;
    plate(c, t, &yb, &V);
    yf[0] = yb;
    for (size_t j = 0; j < c->n; j++) {
        double w = y[IW(j)];
        /* v = (1 + e^w)/(rho_p phi_c) */
        yf[j + 1] = yf[j] + c->dm[j] * (1 + exp(w)) / (c->rho_p * c->phi_c);
    }
}

/* The bed's energy per width: internal, kinetic and potential of the moving faces. */
static double energy(cyc *c, double t, const double *y, double *yf)
{
    heights(c, t, y, yf);
    double E = 0;
    for (size_t j = 0; j < c->n; j++) {
        double u = y[IW(j) + 2];
        E += c->dm[j] * exp(y[IW(j) + 1]) + c->mf[j] * (0.5 * u * u + c->g * yf[j + 1]);
    }
    return E;
}

/* ---- set-up ---- */

void haff_cycle_opts_default(haff_cycle_opts *o)
{
    o->ncell = 100;
    o->grading = 0.8;
    o->rtol = 1e-6;
    o->tol = 1e-6;
    o->max_periods = 400;
    o->method = HAFF_CYCLE_PERIODS;
    o->nphase = 20;
    o->per_bin = 10;
    o->cell_h = 0.2;
    o->warm = NULL;
    o->nwarm = 0;
    o->dq_jacobian = 0;
    o->band_lu = 0;
}

static void cyc_free(cyc *c)
{
    double *a[] = {c->dm,  c->mf,  c->zc,     c->phi,  c->gap,   c->th,   c->p,   c->visc,
                   c->Kk,  c->Kmt, c->lnphi,  c->gv,   c->dy,    c->Pi,   c->q,   c->ys,
                   c->ts,  c->p_w, c->visc_w, c->Kk_w, c->Kmt_w, c->gv_w, c->Pw,  c->Pb,
                   c->PU,  c->qwL, c->qbL,    c->qwR,  c->qbR};
    for (size_t i = 0; i < sizeof a / sizeof a[0]; i++) free(a[i]);
    memset(c, 0, sizeof *c);
}

static int check_opts(const haff_cycle_opts *o)
{
    if (o->ncell < 8 || o->ncell > 100000)
        return GV_FAIL(GV_EINVAL, "cells = %zu: the cycle needs 8 to 100000 cells", o->ncell);
    if (!(o->grading >= 0 && o->grading < 1))
        return GV_FAIL(GV_EINVAL, "grading = %g: must be in [0, 1)", o->grading);
    if (!(o->rtol >= 1e-12 && o->rtol <= 1e-2))
        return GV_FAIL(GV_EINVAL, "rtol = %g: must be in [1e-12, 1e-2]", o->rtol);
    if (!(o->tol > 0) || o->max_periods < 1 || o->nphase < 1 || o->per_bin < 1)
        return GV_FAIL(GV_EINVAL, "the cycle needs tol > 0, periods, phase bins and samples >= 1");
    if (!(o->cell_h > 0)) return GV_FAIL(GV_EINVAL, "cell_h = %g: must be > 0", o->cell_h);
    return GV_OK;
}

/* Longer than 80 lines on purpose: the model's checks and the grid, one cleanup path. */
static int cyc_setup(const haff_model *m, const haff_cycle_opts *o, cyc *c)
{
    memset(c, 0, sizeof *c);
    int rc = check_opts(o);
    if (rc) return rc;
    if (!(m->A > 0 && m->f > 0))
        return GV_FAIL(GV_EINVAL, "the cycle needs the plate's amplitude A and frequency f "
                                  "(x = A f alone does not fix the motion)");
    if (!(m->e_pp > 0 && m->e_pp <= 1) || !(m->e_w >= 0 && m->e_w < 1))
        return GV_FAIL(GV_EINVAL, "e_pp = %g, e_wall = %g: need 0 < e_pp <= 1, 0 <= e_wall < 1",
                       m->e_pp, m->e_w);
    if (!(m->M > 0 && m->rho_p > 0 && m->sigma > 0 && m->phi_rest > 0.71 && m->phi_rest < 1))
        return GV_FAIL(GV_EINVAL, "the bed needs N, W, radii, density > 0 and phi_rest in "
                                  "(0.71, 1)");
    c->M = m->M;
    c->g = m->g;
    c->rho_p = m->rho_p;
    c->sigma = m->sigma;
    c->phi_c = m->phi_rest;
    c->e = m->e_pp;
    c->diss = 1 - m->e_pp * m->e_pp + m->spring_pp;
    c->e_w = m->e_w;
    c->s_w = m->spring_w;
    c->cw = (1 - m->e_w) + m->spring_w / (1 + m->e_w);
    c->dense = m->enskog;
    c->A = m->A;
    c->omega = 2 * M_PI * m->f;
    c->V0 = c->A * c->omega;
    c->y_wall = m->wall == HAFF_WALL_CONTACT ? 0.5 * m->sigma : 0;
    c->H = m->M / (m->rho_p * m->phi_rest);
    size_t n = c->n = o->ncell;
    double **a[] = {&c->dm,   &c->mf,     &c->zc,   &c->phi,    &c->gap,  &c->th, &c->p,
                    &c->visc, &c->Kk,     &c->Kmt,  &c->lnphi,  &c->gv,   &c->dy, &c->Pi,
                    &c->p_w,  &c->visc_w, &c->Kk_w, &c->Kmt_w,  &c->gv_w, &c->Pw, &c->Pb,
                    &c->PU};
    for (size_t i = 0; i < sizeof a / sizeof a[0]; i++)
        if (!(*a[i] = malloc(n * sizeof(double)))) rc = 1;
    double **b[] = {&c->q, &c->qwL, &c->qbL, &c->qwR, &c->qbR};
    for (size_t i = 0; i < sizeof b / sizeof b[0]; i++)
        if (!(*b[i] = malloc((n + 1) * sizeof(double)))) rc = 1;
    if (rc) {
        cyc_free(c);
        return GV_FAIL(GV_ENOMEM, "out of memory for %zu cells", n);
    }
    /* faces at mass fractions zeta(s) = s - G sin(2 pi s)/(2 pi), s = k/n: the end cells are
     * 1 - G times the mean */
    double z0 = 0;
    for (size_t j = 0; j < n; j++) {
        double s = (double)(j + 1) / (double)n;
        double z1 = j + 1 == n ? 1 : s - o->grading * sin(2 * M_PI * s) / (2 * M_PI);
        c->dm[j] = (z1 - z0) * c->M;
        c->zc[j] = 0.5 * (z0 + z1);
        z0 = z1;
    }
    for (size_t j = 0; j < n; j++)
        c->mf[j] = j + 1 < n ? 0.5 * (c->dm[j] + c->dm[j + 1]) : 0.5 * c->dm[j];
    return GV_OK;
}

/* The probes' layout (haff_cycle_probe): the plate's work and loss, then per cell w, b, u, d
 * at IP(j); IDA's state drops the quadratures. */
#define IP(j) (2 + 4 * (j))

static void probe_to_state(size_t n, const double *y, double *ys)
{
    for (size_t j = 0; j < n; j++)
        for (int v = 0; v < NV; v++) ys[IW(j) + v] = y[IP(j) + v];
}

int haff_cycle_probe(const haff_model *m, const haff_cycle_opts *o, double t, const double *y,
                     double *f)
{
    cyc c;
    int rc = cyc_setup(m, o, &c);
    if (rc) return rc;
    size_t n = c.n, nv = NV * n;
    double *ys = calloc(nv, sizeof *ys), *yp = calloc(nv, sizeof *yp), *F = malloc(nv * sizeof *F);
    double *q = malloc((2 + n) * sizeof *q);
    if (!ys || !yp || !F || !q) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory for %zu unknowns", nv);
        goto done;
    }
    probe_to_state(n, y, ys);
    if (residual(t, ys, yp, F, &c) || quadratures(t, ys, q, &c)) {
        rc = GV_FAIL(GV_EINVAL, "the state is outside the model's domain");
        goto done;
    }
    f[0] = q[0];
    f[1] = q[1];
    for (size_t j = 0; j < n; j++) {
        for (int v = 0; v < NV; v++) f[IP(j) + v] = -F[IW(j) + v];
        f[IP(j) + 3] = q[2 + j];
    }
done:
    free(ys);
    free(yp);
    free(F);
    free(q);
    cyc_free(&c);
    return rc;
}

int haff_cycle_probe_jacobian(const haff_model *m, const haff_cycle_opts *o, double t,
                              const double *y, double *J)
{
    cyc c;
    int rc = cyc_setup(m, o, &c);
    if (rc) return rc;
    size_t n = c.n, nv = NV * n, np = IP(n);
    double *ys = calloc(nv, sizeof *ys), *Js = calloc(nv * nv, sizeof *Js);
    if (!ys || !Js) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory for %zu unknowns", nv);
        goto done;
    }
    probe_to_state(n, y, ys);
    hp_band B = {NULL, Js, nv};
    if (jacobian(t, ys, &B, &c)) {
        rc = GV_FAIL(GV_EINVAL, "the state is outside the model's domain");
        goto done;
    }
    memset(J, 0, np * np * sizeof *J);
    for (size_t i = 0; i < nv; i++)
        for (size_t k = 0; k < nv; k++)
            J[(IP(i / NV) + i % NV) * np + IP(k / NV) + k % NV] = Js[i * nv + k];
done:
    free(ys);
    free(Js);
    cyc_free(&c);
    return rc;
}

int haff_cycle_probe_linear(const haff_model *m, const haff_cycle_opts *o, double t,
                            const double *y, double cj, double *diff)
{
    cyc c;
    int rc = cyc_setup(m, o, &c);
    if (rc) return rc;
    size_t n = c.n, nv = NV * n;
    double *ys = malloc(nv * sizeof *ys);
    if (!ys) {
        cyc_free(&c);
        return GV_FAIL(GV_ENOMEM, "out of memory for %zu unknowns", nv);
    }
    probe_to_state(n, y, ys);
    hp_problem pb = {.n = nv, .mu = MU, .ml = ML, .res = residual, .jac = jacobian,
                     .block = NV, .user = &c};
    rc = hp_check_linear(&pb, t, ys, cj, diff);
    free(ys);
    cyc_free(&c);
    return rc;
}

/* ---- starting states ---- */

/* w of the cell at pressure p and temperature th (the equation of state p = rho_p phi theta
 * P*(phi), increasing in phi, so decreasing in w): bisection in w. */
static double eos_w(cyc *c, double p, double th)
{
    double lo = -700, hi = 700;
    for (int it = 0; it < 200 && hi - lo > 1e-13 * (1 + fabs(lo)); it++) {
        double w = 0.5 * (lo + hi);
        if (cell_eval(c, 0, w, log(th), 0)) {
            lo = w;
            continue;
        }
        if (c->p[0] > p)
            lo = w;
        else
            hi = w;
    }
    return 0.5 * (lo + hi);
}

/* The dilute, nearly isothermal estimate of the bed's temperature (Notes 14.2). */
static double theta_iso(const cyc *c)
{
    double NL = 4 * c->M / (M_PI * c->rho_p * c->sigma), V2 = 0.5 * c->V0 * c->V0;
    return 0.5 * (1 + c->e_w) * (1 + 3 * c->e_w) * V2 /
           ((1 - c->e_w * c->e_w) + M_PI / sqrt(2.0) * c->diss * NL);
}

/* At rest in the lab: u = 0; theta from the profile (or theta0), phi from the equation of
 * state at the hydrostatic pressure g M (1 - zeta). */
static void start_state(cyc *c, const haff_result *st, double theta0, double *y)
{
    size_t n = c->n, np = st ? st->n : 0;
    double *mcum = np ? malloc(np * sizeof *mcum) : NULL;
    if (mcum) {
        mcum[0] = 0;
        for (size_t i = 1; i < np; i++)
            mcum[i] = mcum[i - 1] + 0.5 * (st->phi[i] + st->phi[i - 1]) * (st->y[i] - st->y[i - 1]);
        for (size_t i = 0; i < np; i++) mcum[i] /= mcum[np - 1];
    }
    memset(y, 0, NV * n * sizeof *y);
    size_t i = 0;
    for (size_t j = 0; j < n; j++) {
        double th = theta0;
        if (mcum) {
            while (i + 2 < np && mcum[i + 1] < c->zc[j]) i++;
            double s = (c->zc[j] - mcum[i]) / (mcum[i + 1] - mcum[i]);
            s = s < 0 ? 0 : s > 1 ? 1 : s;
            th = exp((1 - s) * log(st->T[i]) + s * log(st->T[i + 1]));
        }
        y[IW(j)] = eos_w(c, c->g * c->M * (1 - c->zc[j]), th);
        y[IW(j) + 1] = log(th);
    }
    free(mcum);
}

/* ---- outputs ---- */

static void sample(int k, double t, const double *y, void *user)
{
    cyc *c = user;
    size_t nv = NV * c->n;
    memcpy(c->ys + (size_t)k * nv, y, nv * sizeof *y);
    c->ts[k] = t;
}

/* Sums of one frame's fixed cells: mass, momentum, mass times u^2 and times theta, over the
 * cycle and per phase bin. */
typedef struct {
    double *m, *mu, *mu2, *mth;     /* mcell */
    double *bm, *bmu, *bmu2, *bmth; /* mcell * nphase */
} cell_sums;

/* Add the Lagrangian cell [ya, yb) (density rho, theta th, velocity linear from ua to ub) to
 * the fixed cells of height h from k_first, bin b. */
static void deposit(cell_sums *s, size_t mcell, long k_first, double h, int nph, int b, double ya,
                    double yb, double rho, double th, double ua, double ub)
{
    if (!(yb > ya)) return;
    double slope = (ub - ua) / (yb - ya);
    long k0 = (long)floor(ya / h) - k_first, k1 = (long)floor(yb / h) - k_first;
    for (long k = k0 < 0 ? 0 : k0; k <= k1 && k < (long)mcell; k++) {
        double lo = fmax(ya, (double)(k + k_first) * h),
               hi = fmin(yb, (double)(k + k_first + 1) * h);
        if (!(hi > lo)) continue;
        double L = hi - lo, um = ua + slope * (0.5 * (lo + hi) - ya);
        double m = rho * L, mu = m * um, mu2 = m * (um * um + slope * slope * L * L / 12);
        size_t kb = (size_t)k * (size_t)nph + (size_t)b;
        s->m[k] += m;
        s->mu[k] += mu;
        s->mu2[k] += mu2;
        s->mth[k] += m * th;
        s->bm[kb] += m;
        s->bmu[kb] += mu;
        s->bmu2[kb] += mu2;
        s->bmth[kb] += m * th;
    }
}

/* md's definitions from the sums (md_observe.c): area fraction, mean vy, pooled and internal
 * T, over the cycle and per bin; ns samples in all, ns/nphase per bin. */
static void cell_fields(const cell_sums *s, size_t mcell, int nph, double h, double rho_p,
                        double ns, haff_cycle_cells *f)
{
    for (size_t k = 0; k < mcell; k++) {
        f->phi[k] = s->m[k] / (rho_p * h * ns);
        double coh = 0;
        for (int b = 0; b < nph; b++) {
            size_t kb = k * (size_t)nph + (size_t)b;
            double m = s->bm[kb];
            f->phi_b[kb] = m / (rho_p * h * ns / nph);
            if (m > 0) coh += s->bmu[kb] * s->bmu[kb] / m;
        }
        if (!(s->m[k] > 0)) {
            f->vy[k] = f->T[k] = f->T_int[k] = NAN;
            for (int b = 0; b < nph; b++) {
                size_t kb = k * (size_t)nph + (size_t)b;
                f->vy_b[kb] = f->T_b[kb] = f->T_int_b[kb] = NAN;
            }
            continue;
        }
        double im = 1 / s->m[k], vy = s->mu[k] * im;
        f->vy[k] = vy;
        /* <vx^2> = theta, <vy^2> = u^2 + theta (one fluid element: Maxwellian about u) */
        f->T[k] = 0.5 * ((2 * s->mth[k] + s->mu2[k]) * im - vy * vy);
        f->T_int[k] = 0.5 * (2 * s->mth[k] + s->mu2[k] - coh) * im;
        for (int b = 0; b < nph; b++) {
            size_t kb = k * (size_t)nph + (size_t)b;
            double m = s->bm[kb];
            if (!(m > 0)) {
                f->vy_b[kb] = f->T_b[kb] = f->T_int_b[kb] = NAN;
                continue;
            }
            double ub = s->bmu[kb] / m, e2 = (2 * s->bmth[kb] + s->bmu2[kb]) / m;
            f->vy_b[kb] = ub;
            f->T_b[kb] = 0.5 * (e2 - 2 * vy * ub + vy * vy);
            f->T_int_b[kb] = 0.5 * (e2 - ub * ub);
        }
    }
}

long haff_cycle_cell_at(const haff_cycle_result *r, double y)
{
    long k = lround(y / r->cell_h) - r->k_first;
    return k >= 0 && k < (long)r->mcell ? k : -1;
}

void haff_cycle_result_free(haff_cycle_result *r)
{
    haff_cycle_cells *f[] = {&r->lab, &r->plate};
    for (int i = 0; i < 2; i++) {
        double *a[] = {f[i]->phi,   f[i]->vy,   f[i]->T,   f[i]->T_int,
                       f[i]->phi_b, f[i]->vy_b, f[i]->T_b, f[i]->T_int_b};
        for (size_t k = 0; k < sizeof a / sizeof a[0]; k++) free(a[k]);
    }
    double *a[] = {r->phase, r->y, r->phi, r->u, r->T, r->p, r->ycm, r->ycm_b, r->state};
    for (size_t k = 0; k < sizeof a / sizeof a[0]; k++) free(a[k]);
    memset(r, 0, sizeof *r);
}

static int alloc_cells(haff_cycle_cells *f, size_t mcell, int nph)
{
    size_t nb = mcell * (size_t)nph;
    f->phi = malloc(mcell * sizeof(double));
    f->vy = malloc(mcell * sizeof(double));
    f->T = malloc(mcell * sizeof(double));
    f->T_int = malloc(mcell * sizeof(double));
    f->phi_b = malloc(nb * sizeof(double));
    f->vy_b = malloc(nb * sizeof(double));
    f->T_b = malloc(nb * sizeof(double));
    f->T_int_b = malloc(nb * sizeof(double));
    return f->phi && f->vy && f->T && f->T_int && f->phi_b && f->vy_b && f->T_b && f->T_int_b;
}

/* The phase-by-phase state on the mass grid and y_cm from the stored samples. */
static void phase_state(cyc *c, haff_cycle_result *r, double *yf)
{
    size_t n = c->n, nv = NV * n;
    double P = 2 * M_PI / c->omega, sum = 0;
    for (size_t k = 0; k < r->nsample; k++) {
        const double *y = c->ys + k * nv;
        double t = c->ts[k], yb, V, ycm = 0;
        heights(c, t, y, yf);
        plate(c, t, &yb, &V);
        r->phase[k] = t / P - floor(t / P);
        for (size_t j = 0; j < n; j++) {
            size_t kj = k * n + j;
            if (cell_eval(c, j, y[IW(j)], y[IW(j) + 1], 0)) continue; /* IDA's accepted states */
            double ulo = j ? y[IW(j - 1) + 2] : V;
            r->y[kj] = 0.5 * (yf[j] + yf[j + 1]);
            r->phi[kj] = c->phi[j];
            r->u[kj] = 0.5 * (ulo + y[IW(j) + 2]);
            r->T[kj] = c->th[j];
            r->p[kj] = c->p[j];
            ycm += c->dm[j] * r->y[kj];
        }
        r->ycm[k] = ycm / c->M;
        sum += r->ycm[k];
    }
    r->y_cm = sum / (double)r->nsample;
    r->y_cm_rest = c->y_wall + 0.5 * c->H;
    r->y_exp = r->y_cm - r->y_cm_rest;
}

/* Height below which 1 - 1e-4 of the mass lies, largest over the samples. */
static double top_height(cyc *c, const haff_cycle_result *r, double *yf)
{
    size_t nv = NV * c->n;
    double ymax = 0;
    for (size_t k = 0; k < r->nsample; k++) {
        heights(c, c->ts[k], c->ys + k * nv, yf);
        double m = 0;
        size_t j = 0;
        while (j + 1 < c->n && m + c->dm[j] < (1 - 1e-4) * c->M) m += c->dm[j++];
        ymax = fmax(ymax, yf[j + 1]);
    }
    return ymax;
}

/* Longer than 80 lines on purpose: both frames' sums over every sample, in one pass. */
static int fixed_cells(cyc *c, const haff_cycle_opts *o, haff_cycle_result *r, double *yf)
{
    int nph = o->nphase;
    double h = o->cell_h;
    r->nphase = nph;
    r->cell_h = h;
    r->k_first = (long)floor((c->y_wall - c->A) / h);
    r->mcell = (size_t)((long)ceil((top_height(c, r, yf) + c->A) / h) - r->k_first);
    size_t mc = r->mcell, nb = mc * (size_t)nph;
    double *buf = calloc(2 * 4 * (mc + nb), sizeof *buf);
    if (!buf || !alloc_cells(&r->lab, mc, nph) || !alloc_cells(&r->plate, mc, nph) ||
        !(r->ycm_b = calloc((size_t)nph, sizeof *r->ycm_b))) {
        free(buf);
        return GV_FAIL(GV_ENOMEM, "out of memory for %zu cells", mc);
    }
    cell_sums s[2];
    double *q = buf;
    for (int f = 0; f < 2; f++) {
        double **a[] = {&s[f].m, &s[f].mu, &s[f].mu2, &s[f].mth};
        double **b[] = {&s[f].bm, &s[f].bmu, &s[f].bmu2, &s[f].bmth};
        for (int i = 0; i < 4; i++, q += mc) *a[i] = q;
        for (int i = 0; i < 4; i++, q += nb) *b[i] = q;
    }
    size_t n = c->n, nv = NV * n;
    for (size_t k = 0; k < r->nsample; k++) {
        const double *y = c->ys + k * nv;
        double yb, V;
        plate(c, c->ts[k], &yb, &V);
        heights(c, c->ts[k], y, yf);
        int b = (int)(r->phase[k] * nph);
        if (b >= nph) b = nph - 1;
        r->ycm_b[b] += r->ycm[k] / ((double)r->nsample / nph);
        double shift = yb - c->y_wall; /* the plate frame: y from the plate's surface */
        for (size_t j = 0; j < n; j++) {
            double ua = j ? y[IW(j - 1) + 2] : V, ub = y[IW(j) + 2];
            double rho = c->dm[j] / (yf[j + 1] - yf[j]), th = exp(y[IW(j) + 1]);
            deposit(&s[0], mc, r->k_first, h, nph, b, yf[j], yf[j + 1], rho, th, ua, ub);
            deposit(&s[1], mc, r->k_first, h, nph, b, yf[j] - shift, yf[j + 1] - shift, rho, th,
                    ua - V, ub - V);
        }
    }
    cell_fields(&s[0], mc, nph, h, c->rho_p, (double)r->nsample, &r->lab);
    cell_fields(&s[1], mc, nph, h, c->rho_p, (double)r->nsample, &r->plate);
    free(buf);
    return GV_OK;
}

/* ---- the solve ---- */

static int alloc_result(haff_cycle_result *r, size_t n, size_t ns)
{
    memset(r, 0, sizeof *r);
    r->ncell = n;
    r->nsample = ns;
    r->phase = malloc(ns * sizeof(double));
    r->ycm = malloc(ns * sizeof(double));
    double **a[] = {&r->y, &r->phi, &r->u, &r->T, &r->p};
    int ok = r->phase && r->ycm;
    for (size_t i = 0; i < sizeof a / sizeof a[0]; i++)
        ok &= !!(*a[i] = calloc(n * ns, sizeof(double)));
    return ok ? GV_OK : GV_FAIL(GV_ENOMEM, "out of memory for the cycle's output");
}

/* Tolerances and scales: logs absolutely to rtol, velocities to rtol V0. */
static void tolerances(const cyc *c, double rtol, double *atol, double *scale)
{
    for (size_t j = 0; j < c->n; j++) {
        size_t B = IW(j);
        atol[B] = atol[B + 1] = rtol;
        atol[B + 2] = rtol * c->V0;
        scale[B] = scale[B + 1] = 1;
        scale[B + 2] = c->V0;
    }
}

/* The budget of one period from y (its start): work, loss, dissipation, energy change. */
static int budget(hp_integrator *it, cyc *c, const double *y, double *yf, haff_cycle_result *r)
{
    size_t nv = NV * c->n;
    double *y1 = malloc(nv * sizeof *y1), *q = malloc((2 + c->n) * sizeof *q);
    if (!y1 || !q) {
        free(y1);
        free(q);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    memcpy(y1, y, nv * sizeof *y1);
    int rc = hp_period(it, 0, y1, q, 1);
    if (rc == GV_OK) {
        double E0 = energy(c, 0, y, yf), E1 = energy(c, 2 * M_PI / c->omega, y1, yf), D = 0;
        for (size_t j = 0; j < c->n; j++) D += q[2 + j];
        r->work = q[0];
        r->wall_loss = q[1];
        r->dissipation = D;
        r->dE = E1 - E0;
        r->budget = fabs(r->work - r->wall_loss - D - r->dE) / fabs(r->work);
        r->plate_flux = (r->work - r->wall_loss) * c->omega / (2 * M_PI);
    }
    free(y1);
    free(q);
    return rc;
}

static int solve_with(haff_cycle_method m, hp_integrator *it, double *y, double tol, int maxp,
                      hp_stats *st)
{
    return m == HAFF_CYCLE_NEWTON     ? hp_solve_newton(it, y, tol, maxp, st)
           : m == HAFF_CYCLE_ANDERSON ? hp_solve_anderson(it, y, tol, maxp, st)
                                      : hp_solve_cycles(it, y, tol, maxp, st);
}

/* Longer than 80 lines on purpose: set-up, the periodic state, the observed period and the
 * outputs share one cleanup path. */
int haff_cycle_solve(const haff_model *m, const haff_cycle_opts *o, const haff_result *start,
                     haff_cycle_result *r)
{
    memset(r, 0, sizeof *r);
    cyc c;
    int rc = cyc_setup(m, o, &c);
    if (rc) return rc;
    size_t n = c.n, nv = NV * n, ns = (size_t)o->nphase * (size_t)o->per_bin;
    double *y = malloc(nv * sizeof *y), *atol = malloc(nv * sizeof *atol);
    double *scale = malloc(nv * sizeof *scale), *yf = malloc((n + 1) * sizeof *yf);
    c.ys = malloc(ns * nv * sizeof *c.ys);
    c.ts = malloc(ns * sizeof *c.ts);
    hp_integrator *it = NULL;
    if (!y || !atol || !scale || !yf || !c.ys || !c.ts) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory for the cycle (%zu cells)", n);
        goto done;
    }
    if ((rc = alloc_result(r, n, ns))) goto done;
    r->method = o->method;
    r->theta_start = start ? 0 : theta_iso(&c);
    if (o->warm && o->nwarm == nv) {
        memcpy(y, o->warm, nv * sizeof *y);
        r->warm_start = 1;
        r->theta_start = 0;
    } else {
        start_state(&c, start, r->theta_start, y);
    }
    tolerances(&c, o->rtol, atol, scale);
    hp_problem pb = {.n = nv,
                     .mu = MU,
                     .ml = ML,
                     .period = 2 * M_PI / c.omega,
                     .rtol = o->rtol,
                     .atol = atol,
                     .scale = scale,
                     .res = residual,
                     .jac = o->dq_jacobian ? NULL : jacobian,
                     .block = o->band_lu ? 0 : NV,
                     .nq = 2 + n,
                     .quad = quadratures,
                     .user = &c,
                     .sample = sample,
                     .nsample = (int)ns};
    double t0 = gv_now();
    if (!(it = hp_new(&pb))) {
        rc = GV_ELIB;
        goto done;
    }
    hp_stats st = {0};
    rc = solve_with(o->method, it, y, o->tol, o->max_periods, &st);
    r->converged = rc == GV_OK;
    if (rc && rc != GV_ECONV) goto done;
    int rc2 = budget(it, &c, y, yf, r);
    if (rc2) {
        rc = rc2;
        goto done;
    }
    r->periods = st.periods;
    r->newton_iters = st.newton_iters;
    r->change = st.change;
    r->seconds = gv_now() - t0;
    phase_state(&c, r, yf);
    if ((r->state = malloc(nv * sizeof *r->state))) {
        memcpy(r->state, y, nv * sizeof *y);
        r->nstate = nv;
    }
    rc2 = fixed_cells(&c, o, r, yf);
    if (rc2) rc = rc2;
    r->steps = st.steps;
    r->res_evals = st.res_evals;
    r->jac_evals = st.jac_evals;
done:
    hp_free(it);
    free(y);
    free(atol);
    free(scale);
    free(yf);
    cyc_free(&c);
    return rc;
}
