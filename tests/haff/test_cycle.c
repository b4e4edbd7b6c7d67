/* test_cycle.c: the bed over one vibration cycle (haff/closures/kinetic_cycle.h,
 * haff/numerics/periodic.h) and `haff cycle`: the viscosities in their known limits, the
 * model's right-hand sides against an independent transcription of its equations, the energy
 * budget of the periodic state, grid and time-step convergence, independence from the starting
 * state and the method, md like for like (nothing fitted), and bad input.
 *
 * Reference values and where they come from:
 *  - elastic dense disks (e = 1): Enskog's shear viscosity eta* = 1/chi + 2 phi + (1 + 8/pi)
 *    phi^2 chi and bulk viscosity lambda* = (16/pi) phi^2 chi in units of eta_0 =
 *    (sqrt(pi)/8) rho_p sigma sqrt(theta) (Gass, J. Chem. Phys. 54, 1898 (1971); the e = 1
 *    limit of Garzo and Dufty, Phys. Rev. E 59, 5895 (1999), at d = 2);
 *  - the dilute inelastic gas: eta* = 1/(nu_eta* - zeta* / 2), nu_eta* = (3/8)(7/3 - e)(1 + e)
 *    (1 - a2/32), zeta* = (1/2)(1 - e^2)(1 + 3 a2/16) (Garzo and Dufty 1999, first Sonine
 *    approximation at d = 2) with a2 = 16 (1 - e)(1 - 2 e^2)/(57 - 25 e + 30 (1 - e) e^2) (van
 *    Noije and Ernst, Granular Matter 1, 57 (1998), at d = 2), each transcribed here;
 *  - the right-hand sides: this test's own transcription of the equations of haff/README.md,
 *    Notes 14.5 (the Lagrangian mass, energy and momentum balances with the stress
 *    Pi = p - (eta* + lambda*) eta_0 du/dy, the heat flux of the kinetic closure, the plate's
 *    loss and the dissipation), with the grid's mass fractions s - G sin(2 pi s)/(2 pi);
 *  - the energy budget: conservation of energy over a period (work = loss + dissipation +
 *    change of the bed's energy) and, periodic, no net storage;
 *  - convergence: the observed order of three grids (second order expected of the staggered
 *    centred scheme) and of four IDA tolerances;
 *  - md: data/md/runs/figs1-4/n50_f20_x3 (N = 50, f = 20 Hz, x = 3 cm/s; its fields.csv,
 *    fields_plate.csv and summary.json), like for like with its own scene; the steady kinetic
 *    closure on the same scene for contrast.
 *
 * Usage: test_cycle SOURCE_DIR HAFF SCRATCH_DIR
 */
#define _POSIX_C_SOURCE 200809L
#include "closure_kinetic.h"
#include "gv_error.h"
#include "gv_mdrun.h"
#include "gv_scene.h"
#include "gv_test.h"
#include "haff_solve.h"
#include "kinetic_request.h"
#include "kinetic_cycle.h"
#include "blocktri.h"

#include <math.h>

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static const char *src, *haff, *scratch;

/* the bed of tests 3 to 6 */
static const char *const bed[] = {"N=50", "W=1", "A=0.06", "f=50", NULL};

static void bed_opts(haff_cycle_opts *o)
{
    haff_cycle_opts_default(o);
    o->ncell = 24;
    o->rtol = 1e-8;
    o->method = HAFF_CYCLE_ANDERSON;
}

/* The fixed cell [0, cell_h) of a result (-1: none). */
static long bottom_cell(const haff_cycle_result *r)
{
    long k = -r->k_first;
    return k >= 0 && k < (long)r->mcell ? k : -1;
}

/* ---- 1. the viscosities ---- */

/* a2 of the homogeneous cooling state at d = 2 (van Noije and Ernst 1998) */
static double a2_vne(double e)
{
    return 16 * (1 - e) * (1 - 2 * e * e) / (57 - 25 * e + 30 * (1 - e) * e * e);
}

/* Garzo and Dufty's shear and bulk viscosity at d = 2, this test's transcription */
static void gd_viscosity(double phi, double chi, double a2, double e, int dense, double *eta,
                         double *lambda)
{
    double pc = dense ? phi * chi : 0;
    double zeta = 0.5 * chi * (1 - e * e) * (1 + 3 * a2 / 16);
    double nu = 3.0 / 8 * chi * (7.0 / 3 - e) * (1 + e) * (1 - a2 / 32);
    double etak = (1 - (1 + e) * (1 - 3 * e) * pc / 4) / (nu - zeta / 2);
    double lam = dense ? 8 / M_PI * phi * phi * chi * (1 + e) * (1 - a2 / 16) : 0;
    *eta = etak * (1 + (1 + e) * pc / 2) + lam / 2;
    *lambda = lam;
}

static void test_viscosity(void)
{
    const double phic = 0.82;
    const double phis[] = {0.05, 0.3, 0.6};
    for (int i = 0; i < 3; i++) {
        haff_kinetic_coef c, g;
        double phi = phis[i];
        haff_kinetic_coefficients(phi, 1, phic, 1, &c);
        double chi = c.chi;
        char what[160];
        snprintf(what, sizeof what,
                 "e = 1, phi = %g: Enskog's eta* = 1/chi + 2 phi + (1 + 8/pi) phi^2 chi", phi);
        gv_check_close(c.eta, 1 / chi + 2 * phi + (1 + 8 / M_PI) * phi * phi * chi, 1e-12, 0, what);
        snprintf(what, sizeof what, "e = 1, phi = %g: Enskog's lambda* = (16/pi) phi^2 chi", phi);
        gv_check_close(c.lambda, 16 / M_PI * phi * phi * chi, 1e-12, 0, what);
        /* the gap form, given the same gap */
        const double es[] = {1, 0.9, 0.7};
        for (int k = 0; k < 3; k++) {
            haff_kinetic_coefficients(phi, es[k], phic, 1, &c);
            haff_kinetic_coefficients_gap(phi, (phic - phi) / phic, es[k], phic, 1, &g);
            snprintf(what, sizeof what, "gap form, phi = %g, e = %g: eta*", phi, es[k]);
            gv_check_close(g.eta, c.eta, 1e-13, 0, what);
            snprintf(what, sizeof what, "gap form, phi = %g, e = %g: lambda*", phi, es[k]);
            gv_check_close(g.lambda, c.lambda, 1e-13, 0, what);
            snprintf(what, sizeof what, "gap form, phi = %g, e = %g: chi, P*, kappa*, mu*", phi,
                     es[k]);
            GV_CHECK(fabs(g.chi / c.chi - 1) < 1e-13 && fabs(g.pstar / c.pstar - 1) < 1e-13 &&
                         fabs(g.kappa / c.kappa - 1) < 1e-13 &&
                         fabs(g.mu - c.mu) <= 1e-13 * fabs(c.mu) + 1e-300,
                     what);
            /* dense inelastic: the test's transcription of Garzo-Dufty */
            double eta, lam;
            gd_viscosity(phi, c.chi, a2_vne(es[k]), es[k], 1, &eta, &lam);
            snprintf(what, sizeof what, "Garzo-Dufty eta*, lambda* at phi = %g, e = %g", phi,
                     es[k]);
            GV_CHECK(fabs(c.eta / eta - 1) < 1e-12 && fabs(c.lambda - lam) <= 1e-12 * lam, what);
        }
    }
    /* the dilute gas */
    haff_kinetic_coef c;
    haff_kinetic_coefficients(0.3, 1, phic, 0, &c);
    gv_check_close(c.eta, 1, 1e-13, 0, "dilute elastic: eta* = 1");
    GV_CHECK(c.lambda == 0, "dilute: lambda* = 0");
    double e = 0.9, a2 = a2_vne(e);
    haff_kinetic_coefficients(0.3, e, phic, 0, &c);
    gv_check_close(c.a2, a2, 1e-13, 0, "a2 at e = 0.9 (van Noije and Ernst)");
    double nu = 3.0 / 8 * (7.0 / 3 - e) * (1 + e) * (1 - a2 / 32);
    double zeta = 0.5 * (1 - e * e) * (1 + 3 * a2 / 16);
    gv_check_close(c.eta, 1 / (nu - zeta / 2), 1e-12, 0, "dilute e = 0.9: eta* = 1/(nu - zeta/2)");
    GV_CHECK(c.lambda == 0, "dilute e = 0.9: lambda* = 0");
    printf("viscosity: dilute e = 0.9 eta* = %.6f\n", c.eta);
}

/* ---- 2. the right-hand sides ---- */

/* The model's f(t, y), transcribed from the equations (haff/README.md, Notes 14.5) with the
 * coefficients' public form. n cells, grid grading G. */
/* The mass fraction below face k of n, grid grading G: s - G sin(2 pi s)/(2 pi), s = k/n
 * (this test's transcription of the grid, haff/README.md Notes 14.5). */
static double face_fraction(size_t k, size_t n, double G)
{
    double s = (double)k / (double)n;
    return k == n ? 1 : s - G * sin(2 * M_PI * s) / (2 * M_PI);
}

static void rhs_reference(const haff_model *m, size_t n, double G, double t, const double *y,
                          double *f)
{
    enum { NMAX = 64 };
    double dm[NMAX], mf[NMAX], phi[NMAX], th[NMAX], p[NMAX], visc[NMAX], Kk[NMAX], Kmt[NMAX];
    double gam[NMAX], dy[NMAX], Pi[NMAX + 1], q[NMAX + 1], u[NMAX + 1];
    double phic = m->phi_rest, z0 = 0;
    for (size_t j = 0; j < n; j++) {
        double z1 = face_fraction(j + 1, n, G);
        dm[j] = (z1 - z0) * m->M;
        z0 = z1;
    }
    for (size_t j = 0; j < n; j++) mf[j] = j + 1 < n ? 0.5 * (dm[j] + dm[j + 1]) : 0.5 * dm[j];
    double om = 2 * M_PI * m->f, V = m->A * om * cos(om * t);
    double diss = 1 - m->e_pp * m->e_pp + m->spring_pp;
    double cw = (1 - m->e_w) + m->spring_w / (1 + m->e_w);
    u[0] = V;
    for (size_t j = 0; j < n; j++) {
        phi[j] = phic / (1 + exp(y[2 + 4 * j]));
        th[j] = exp(y[2 + 4 * j + 1]);
        u[j + 1] = y[2 + 4 * j + 2];
        haff_kinetic_coef c;
        haff_kinetic_coefficients(phi[j], m->e_pp, phic, m->enskog, &c);
        double eta, lam;
        gd_viscosity(phi[j], c.chi, c.a2, m->e_pp, m->enskog, &eta, &lam);
        double eta0 = sqrt(M_PI) / 8 * m->rho_p * m->sigma * sqrt(th[j]);
        double K = sqrt(M_PI) / 2 * m->rho_p * m->sigma * sqrt(th[j]);
        p[j] = m->rho_p * phi[j] * th[j] * c.pstar;
        visc[j] = (eta + lam) * eta0;
        Kk[j] = K * c.kappa;
        Kmt[j] = K * c.mu * th[j];
        gam[j] = 4 / sqrt(M_PI) * diss * c.chi * (1 + 3 * c.a2 / 16) * phi[j] * pow(th[j], 1.5) /
                 m->sigma;
        dy[j] = dm[j] / (m->rho_p * phi[j]);
    }
    for (size_t j = 0; j < n; j++) Pi[j] = p[j] - visc[j] * (u[j + 1] - u[j]) / dy[j];
    Pi[n] = 0;
    q[0] = -fmax(Pi[0], 0) * sqrt(2 * th[0] / M_PI) * cw;
    for (size_t k = 1; k < n; k++)
        q[k] = -(0.5 * (Kk[k - 1] + Kk[k]) * (th[k] - th[k - 1]) +
                 0.5 * (Kmt[k - 1] + Kmt[k]) * (log(phi[k]) - log(phi[k - 1]))) /
               (0.5 * (dy[k - 1] + dy[k]));
    q[n] = 0;
    f[0] = Pi[0] * V;
    f[1] = -q[0];
    for (size_t j = 0; j < n; j++) {
        double du = u[j + 1] - u[j];
        f[2 + 4 * j] = du / dy[j] / (1 - phi[j] / phic);
        f[2 + 4 * j + 1] = ((-Pi[j] * du - (q[j + 1] - q[j])) / dm[j] - gam[j]) / th[j];
        f[2 + 4 * j + 2] = -m->g - (Pi[j + 1] - Pi[j]) / mf[j];
        f[2 + 4 * j + 3] = gam[j] * dm[j];
    }
}

static void check_rhs(const haff_model *m, const haff_cycle_opts *o, double t, const double *y,
                      const char *label)
{
    size_t n = o->ncell, nv = 2 + 4 * n;
    double got[2 + 4 * 64], want[2 + 4 * 64];
    int rc = haff_cycle_probe(m, o, t, y, got);
    GV_CHECK(rc == GV_OK, "the probe evaluates the state");
    if (rc) return;
    rhs_reference(m, n, o->grading, t, y, want);
    double worst = 0;
    size_t iw = 0;
    for (size_t i = 0; i < nv; i++) {
        double err = fabs(got[i] - want[i]) / fabs(want[i]);
        if (!(err <= worst)) worst = err, iw = i;
    }
    printf("rhs (%s): worst relative difference %.2e at unknown %zu (of %zu)\n", label, worst, iw,
           nv);
    char what[200];
    snprintf(what, sizeof what,
             "%s: every right-hand side to 1e-10 relative (worst at unknown %zu)", label, iw);
    GV_CHECK(worst < 1e-10, what);
    for (size_t i = 0; i < nv && worst >= 1e-10; i++)
        if (!(fabs(got[i] - want[i]) <= 1e-10 * fabs(want[i])))
            fprintf(stderr, "  unknown %zu: got %.15g want %.15g\n", i, got[i], want[i]);
}

/* The state unknown of probe index i (-1: a quadrature): IDA's layout w, b, u per cell. */
static long state_index(size_t i)
{
    if (i < 2 || (i - 2) % 4 == 3) return -1;
    return (long)(3 * ((i - 2) / 4) + (i - 2) % 4);
}

/* The analytic Jacobian against central differences of the probe's right-hand sides, entry by
 * entry, and the band IDA is given (3 above, 4 below the diagonal in IDA's layout) against the
 * entries the differences find non-zero. */
static void check_jacobian(const haff_model *m, const haff_cycle_opts *o, double t,
                           const double *y, const char *label)
{
    enum { NP = 2 + 4 * 64 };
    size_t n = o->ncell, nv = 2 + 4 * n;
    static double Ja[NP * NP], Jd[NP * NP];
    double yy[NP], fp[NP], fm[NP];
    int rc = haff_cycle_probe_jacobian(m, o, t, y, Ja);
    GV_CHECK(rc == GV_OK, "the Jacobian probe evaluates the state");
    if (rc) return;
    for (size_t k = 0; k < nv; k++) {
        memcpy(yy, y, nv * sizeof *yy);
        double h = 1e-6 * fmax(1, fabs(y[k]));
        yy[k] = y[k] + h;
        int bad = haff_cycle_probe(m, o, t, yy, fp);
        yy[k] = y[k] - h;
        bad |= haff_cycle_probe(m, o, t, yy, fm);
        GV_CHECK(!bad, "the probe evaluates the displaced states");
        for (size_t i = 0; i < nv; i++) Jd[i * nv + k] = (fp[i] - fm[i]) / (2 * h);
    }
    double worst = 0;
    size_t wi = 0, wk = 0, outside = 0;
    for (size_t i = 0; i < nv; i++) {
        long si = state_index(i);
        if (si < 0) continue;
        double rowmax = 0;
        for (size_t k = 0; k < nv; k++)
            if (state_index(k) >= 0) rowmax = fmax(rowmax, fabs(Jd[i * nv + k]));
        for (size_t k = 0; k < nv; k++) {
            long sk = state_index(k);
            if (sk < 0) continue;
            if ((sk - si > 3 || si - sk > 4) && Jd[i * nv + k] != 0) outside++;
            double err = fabs(Ja[i * nv + k] - Jd[i * nv + k]) /
                         (fabs(Jd[i * nv + k]) + 1e-8 * rowmax);
            if (!(err <= worst)) worst = err, wi = i, wk = k;
        }
    }
    printf("jacobian (%s): worst relative difference %.2e at (%zu, %zu) (analytic %.10g, "
           "differences %.10g)\n",
           label, worst, wi, wk, Ja[wi * nv + wk], Jd[wi * nv + wk]);
    char what[200];
    snprintf(what, sizeof what, "%s: every entry of df/dy to 1e-6 of central differences", label);
    GV_CHECK(worst < 1e-6, what);
    snprintf(what, sizeof what, "%s: no dependence outside IDA's band (%zu entries)", label,
             outside);
    GV_CHECK(outside == 0, what);
    /* IDA's system with this Jacobian: the block solver against SUNDIALS' band LU, for a step
     * of a thousandth of a period and for one of a whole period */
    const double cjs[2] = {1e3 * m->f, m->f};
    for (int k = 0; k < 2; k++) {
        double diff = NAN;
        rc = haff_cycle_probe_linear(m, o, t, y, cjs[k], &diff);
        snprintf(what, sizeof what, "%s, c_j = %g/s: block and band LU solve alike (%.1e)", label,
                 cjs[k], diff);
        GV_CHECK(rc == GV_OK && diff < 1e-10, what);
    }
}

/* ---- 2b. the block-tridiagonal solver ---- */

/* A random block-tridiagonal system (nb blocks of bs; pivoting inside a block forced by a zero
 * leading entry of D_0) against Gaussian elimination with partial pivoting on the dense
 * matrix. */
static void check_blocktri(size_t nb, size_t bs, unsigned seed)
{
    enum { NMAX = 60 };
    size_t n = nb * bs, b2 = bs * bs;
    static double A[NMAX * NMAX];
    double x[NMAX], b[NMAX], ref[NMAX];
    hp_blocktri *t = hp_blocktri_new(nb, bs);
    GV_CHECK(t != NULL && n <= NMAX, "blocktri: allocated");
    if (!t || n > NMAX) return;
    memset(A, 0, sizeof A);
    unsigned s = seed;
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; k < n; k++) {
            long bi = (long)(i / bs), bk = (long)(k / bs);
            if (labs(bi - bk) > 1) continue;
            s = s * 1103515245u + 12345u;
            double v = ((s >> 8) & 0xffff) / 65536.0 - 0.5;
            if (i == k) v += bi == 0 && i == 0 ? -v : 2.5; /* D_0 starts with a zero */
            A[i * n + k] = v;
            size_t r = i % bs, c = k % bs, j = (size_t)bi;
            double *dst = bk < bi ? t->L : bk == bi ? t->D : t->U;
            dst[j * b2 + r * bs + c] = v;
        }
    for (size_t i = 0; i < n; i++) b[i] = x[i] = sin(1.0 + (double)i);
    GV_CHECK(hp_blocktri_factor(t) == 0, "blocktri: factorised");
    hp_blocktri_solve(t, x);
    /* dense elimination with partial pivoting on a copy */
    static double M[NMAX * NMAX];
    memcpy(M, A, sizeof M);
    memcpy(ref, b, n * sizeof *ref);
    for (size_t k = 0; k < n; k++) {
        size_t p = k;
        for (size_t i = k + 1; i < n; i++)
            if (fabs(M[i * n + k]) > fabs(M[p * n + k])) p = i;
        for (size_t c = 0; c < n; c++) {
            double tmp = M[k * n + c];
            M[k * n + c] = M[p * n + c];
            M[p * n + c] = tmp;
        }
        double tmp = ref[k];
        ref[k] = ref[p];
        ref[p] = tmp;
        for (size_t i = k + 1; i < n; i++) {
            double l = M[i * n + k] / M[k * n + k];
            for (size_t c = k; c < n; c++) M[i * n + c] -= l * M[k * n + c];
            ref[i] -= l * ref[k];
        }
    }
    for (size_t i = n; i-- > 0;) {
        double acc = ref[i];
        for (size_t c = i + 1; c < n; c++) acc -= M[i * n + c] * ref[c];
        ref[i] = acc / M[i * n + i];
    }
    double worst = 0, res = 0;
    for (size_t i = 0; i < n; i++) {
        worst = fmax(worst, fabs(x[i] - ref[i]) / (1 + fabs(ref[i])));
        double r = -b[i];
        for (size_t k = 0; k < n; k++) r += A[i * n + k] * x[k];
        res = fmax(res, fabs(r));
    }
    char what[160];
    snprintf(what, sizeof what, "blocktri %zu x %zu: the solution to 1e-12 of dense elimination "
             "(%.1e), residual %.1e", nb, bs, worst, res);
    GV_CHECK(worst < 1e-12 && res < 1e-12, what);
    printf("%s\n", what);
    /* a singular block is reported: zero, and of rank bs - 1 (its first two rows equal) */
    memset(t->D, 0, b2 * sizeof *t->D);
    GV_CHECK(hp_blocktri_factor(t) == 1, "blocktri: a zero diagonal block is singular");
    for (size_t r = 0; r < bs; r++)
        for (size_t c = 0; c < bs; c++) t->D[r * bs + c] = r == c || (r == 1 && c == 0);
    if (bs > 1) t->D[1 * bs + 1] = 0;
    GV_CHECK(bs < 2 || hp_blocktri_factor(t) == 1,
             "blocktri: a diagonal block of rank bs - 1 is singular");
    hp_blocktri_free(t);
}

static void test_blocktri(void)
{
    check_blocktri(20, 3, 7u);
    check_blocktri(1, 3, 11u);
    check_blocktri(15, 2, 5u);
    check_blocktri(12, 4, 3u);
    GV_CHECK(hp_blocktri_new(4, 0) == NULL && hp_blocktri_new(0, 3) == NULL &&
                 hp_blocktri_new(2, HP_BLOCK_MAX + 1) == NULL,
             "blocktri: bad sizes refused");
}

static void test_rhs(void)
{
    haff_request rq;
    GV_CHECK(kin_request(&rq, bed) == GV_OK, "scene");
    const haff_model *m = &rq.model;
    GV_CHECK(m->spring_pp > 0 && m->spring_w > 0 && m->enskog,
             "the bed has spring losses and dense terms");
    haff_cycle_opts o;
    haff_cycle_opts_default(&o);
    o.ncell = 8;
    o.grading = 0.5;
    const double phi[8] = {0.6, 0.45, 0.52, 0.3, 0.21, 0.12, 0.08, 0.05};
    const double th[8] = {180, 500, 320, 260, 410, 140, 50, 95};
    const double u[8] = {-3.1, 2.4, -1.7, 5.2, -0.8, 4.4, -6.3, 7.9};
    double y[2 + 4 * 8];
    y[0] = 1.3;
    y[1] = -0.4;
    for (int j = 0; j < 8; j++) {
        y[2 + 4 * j] = log(m->phi_rest / phi[j] - 1);
        y[2 + 4 * j + 1] = log(th[j]);
        y[2 + 4 * j + 2] = u[j];
        y[2 + 4 * j + 3] = 0.1 * j;
    }
    double P = 1 / m->f, t = 0.137 * P; /* V > 0 */
    double f[2 + 4 * 8];
    rhs_reference(m, 8, 0.5, t, y, f);
    GV_CHECK(f[1] > 0 && f[0] > 0,
             "the plate pushes (Pi_0 > 0, V > 0): the loss at the plate is on");
    check_rhs(m, &o, t, y, "plate pushing");
    check_jacobian(m, &o, t, y, "plate pushing");
    /* the bed pulling away from the plate (Pi_0 < 0): no loss; later in the period (V < 0) */
    y[2 + 2] = 60;
    t = 3.61 * P;
    rhs_reference(m, 8, 0.5, t, y, f);
    GV_CHECK(f[1] == 0 && f[0] > 0, "the bed pulls away (Pi_0 < 0, V < 0): no loss at the plate");
    check_rhs(m, &o, t, y, "bed pulling away");
    check_jacobian(m, &o, t, y, "bed pulling away");
    /* equal masses */
    o.grading = 0;
    y[2 + 2] = u[0];
    t = 0.71 * P;
    check_rhs(m, &o, t, y, "equal masses");
    check_jacobian(m, &o, t, y, "equal masses");
    /* a cell past freezing (Torquato's branch of chi and the merging of the two) */
    y[2 + 4 * 2] = log(m->phi_rest / 0.7 - 1);
    y[2 + 4 * 3] = log(m->phi_rest / 0.79 - 1);
    check_rhs(m, &o, t, y, "cells past freezing");
    check_jacobian(m, &o, t, y, "cells past freezing");
}

/* ---- 3. to 6. the periodic state of one bed ---- */

static int solve_bed(const haff_cycle_opts *o, const haff_result *start, haff_cycle_result *r,
                     const char *what)
{
    haff_request rq;
    GV_CHECK(kin_request(&rq, bed) == GV_OK, "scene");
    int rc = haff_cycle_solve(&rq.model, o, start, r);
    char w[200];
    snprintf(w, sizeof w, "%s: a periodic state (%s)", what, rc ? gv_errmsg() : "ok");
    GV_CHECK(rc == GV_OK && r->converged, w);
    snprintf(w, sizeof w, "%s: the change over the last period (%.3g) within tol (%g)", what,
             r->change, o->tol);
    GV_CHECK(rc || r->change <= o->tol, w);
    return rc;
}

static void test_budget(void)
{
    haff_cycle_opts o;
    bed_opts(&o);
    haff_cycle_result r;
    if (!solve_bed(&o, NULL, &r, "budget")) {
        double imb = fabs(r.work - r.wall_loss - r.dissipation) / r.work;
        printf("budget: work %.8g, loss %.8g, dissipation %.8g, dE %.3g (erg/cm): "
               "closes to %.2e, without dE %.2e; %d periods\n",
               r.work, r.wall_loss, r.dissipation, r.dE, r.budget, imb, r.periods);
        GV_CHECK(r.work > 0 && r.wall_loss > 0 && r.dissipation > 0,
                 "work, loss and dissipation positive");
        GV_CHECK(r.budget < 1e-6, "work = loss + dissipation + dE to 1e-6 of the work");
        GV_CHECK(imb < 1e-5, "periodic: work = loss + dissipation to 1e-5 (no net storage)");
    }
    haff_cycle_result_free(&r);
}

static void test_grid(void)
{
    const size_t ns[3] = {12, 24, 48};
    double yx[3] = {NAN, NAN, NAN};
    for (int i = 0; i < 3; i++) {
        haff_cycle_opts o;
        bed_opts(&o);
        o.ncell = ns[i];
        haff_cycle_result r;
        if (!solve_bed(&o, NULL, &r, "grid")) yx[i] = r.y_exp;
        haff_cycle_result_free(&r);
    }
    double d1 = yx[1] - yx[0], d2 = yx[2] - yx[1], order = log(fabs(d1 / d2)) / log(2.0);
    printf("grid: y_exp %.8f, %.8f, %.8f at 12, 24, 48 cells: observed order %.3f "
           "(Richardson estimate %.8f)\n",
           yx[0], yx[1], yx[2], order, yx[2] + d2 / (pow(2, order) - 1));
    GV_CHECK(d1 * d2 > 0, "the differences have one sign (asymptotic range)");
    GV_CHECK(order > 1.5 && order < 2.6, "second-order grid convergence of y_exp");
}

/* IDA's tolerance: the periodic state at rtol 1e-5 .. 1e-7 against rtol 1e-9. Each is reached
 * by 40 plain periods from the rtol 1e-9 periodic state, with no stopping test (the distance
 * left is that of the slowest mode after 40 periods, below 1e-2 of the time error), so the
 * differences are the time integration's, not where a periodicity test happened to stop. They
 * are measured on the state at phase 0 (ln(phi_c/phi - 1), ln T and u/(2 pi A f), largest over
 * the cells); y_exp, a cycle average, is printed beside it. */
static void test_rtol(void)
{
    const double rt[3] = {1e-5, 1e-6, 1e-7};
    haff_request rq;
    GV_CHECK(kin_request(&rq, bed) == GV_OK, "scene");
    haff_cycle_opts o;
    bed_opts(&o);
    o.rtol = 1e-9;
    o.tol = 1e-8;
    haff_cycle_result ref;
    if (solve_bed(&o, NULL, &ref, "rtol 1e-9")) {
        haff_cycle_result_free(&ref);
        return;
    }
    double V0 = 2 * M_PI * rq.model.A * rq.model.f, yx[3] = {NAN, NAN, NAN}, d[3], dy[3];
    for (int i = 0; i < 3; i++) {
        bed_opts(&o);
        o.rtol = rt[i];
        o.method = HAFF_CYCLE_PERIODS;
        o.tol = 1e-300;
        o.max_periods = 40;
        o.warm = ref.state;
        o.nwarm = ref.nstate;
        haff_cycle_result r;
        int rc = haff_cycle_solve(&rq.model, &o, NULL, &r);
        GV_CHECK(rc == GV_ECONV && r.periods == 40 && r.warm_start && r.nstate == ref.nstate,
                 "rtol: 40 periods from the rtol 1e-9 state");
        d[i] = NAN;
        if (r.nstate == ref.nstate) {
            d[i] = 0;
            for (size_t k = 0; k < r.nstate; k++)
                d[i] = fmax(d[i], fabs(r.state[k] - ref.state[k]) / (k % 3 == 2 ? V0 : 1));
        }
        yx[i] = r.y_exp;
        dy[i] = fabs(yx[i] / ref.y_exp - 1);
        haff_cycle_result_free(&r);
    }
    printf("rtol: state at rtol 1e-5 .. 1e-7 against 1e-9: %.2e, %.2e, %.2e (observed order in "
           "rtol %.2f, %.2f); y_exp %.9f, %.9f, %.9f against %.9f (relative %.1e, %.1e, %.1e)\n",
           d[0], d[1], d[2], log10(d[0] / d[1]), log10(d[1] / d[2]), yx[0], yx[1], yx[2],
           ref.y_exp, dy[0], dy[1], dy[2]);
    GV_CHECK(d[0] > 3 * d[1] && d[1] > 3 * d[2],
             "the state's differences from rtol 1e-9 fall with rtol (more than 3x a decade)");
    GV_CHECK(d[2] < 1e-5 && dy[2] < 1e-6, "rtol 1e-7: the state within 1e-5 of rtol 1e-9, "
                                          "y_exp within 1e-6");
    haff_cycle_result_free(&ref);
}

/* IDA's linear solvers: the block-tridiagonal LU and SUNDIALS' band LU reach the same
 * periodic state; so do the analytic and the difference-quotient Jacobians. */
static void test_linear(void)
{
    haff_cycle_opts o;
    bed_opts(&o);
    haff_cycle_result a, b, d;
    int ra = solve_bed(&o, NULL, &a, "block LU");
    o.band_lu = 1;
    int rb = solve_bed(&o, NULL, &b, "band LU");
    o.band_lu = 0;
    o.dq_jacobian = 1;
    int rd = solve_bed(&o, NULL, &d, "difference quotients");
    if (!ra && !rb && !rd) {
        printf("linear: y_exp %.9f (block, analytic), %.9f (band), %.9f (difference "
               "quotients); %d, %d, %d periods\n",
               a.y_exp, b.y_exp, d.y_exp, a.periods, b.periods, d.periods);
        GV_CHECK(fabs(a.y_exp / b.y_exp - 1) < 1e-6, "block and band LU: y_exp to 1e-6");
        GV_CHECK(fabs(a.y_exp / d.y_exp - 1) < 1e-6,
                 "analytic and difference-quotient Jacobians: y_exp to 1e-6");
        GV_CHECK(a.res_evals < d.res_evals, "the analytic Jacobian saves residual evaluations");
    }
    haff_cycle_result_free(&a);
    haff_cycle_result_free(&b);
    haff_cycle_result_free(&d);
}

static void test_start(void)
{
    haff_request rq;
    GV_CHECK(kin_request(&rq, bed) == GV_OK, "scene");
    haff_result st;
    int rc = haff_solve(&rq, &st);
    GV_CHECK(rc == GV_OK && st.converged, "the steady kinetic profile");
    if (rc) return;
    haff_cycle_opts o;
    bed_opts(&o);
    haff_cycle_result a, b, c;
    int ra = solve_bed(&o, &st, &a, "from the steady profile");
    int rb = solve_bed(&o, NULL, &b, "from the isothermal bed");
    o.method = HAFF_CYCLE_PERIODS;
    int rcp = solve_bed(&o, NULL, &c, "plain periods");
    if (!ra && !rb && !rcp) {
        GV_CHECK(a.theta_start == 0 && b.theta_start > 0, "the two starting states differ");
        long ka = bottom_cell(&a), kb = bottom_cell(&b), kc = bottom_cell(&c);
        GV_CHECK(ka >= 0 && kb >= 0 && kc >= 0, "the cell [0, cell_h) exists");
        if (ka >= 0 && kb >= 0 && kc >= 0) {
            printf("start: y_exp %.8f (steady start, %d periods) %.8f (isothermal, %d) %.8f "
                   "(periods, %d); plate cell0 phi %.7f %.7f %.7f, T_int %.6f %.6f %.6f\n",
                   a.y_exp, a.periods, b.y_exp, b.periods, c.y_exp, c.periods, a.lab.phi[ka],
                   b.lab.phi[kb], c.lab.phi[kc], a.plate.T_int[ka], b.plate.T_int[kb],
                   c.plate.T_int[kc]);
            gv_check_close(a.y_exp, b.y_exp, 1e-4, 0, "y_exp independent of the start");
            gv_check_close(a.lab.phi[ka], b.lab.phi[kb], 1e-4, 0,
                           "lab cell0 phi independent of the start");
            gv_check_close(a.plate.T_int[ka], b.plate.T_int[kb], 1e-4, 0,
                           "plate cell0 T_internal independent of the start");
            gv_check_close(c.y_exp, b.y_exp, 1e-4, 0, "y_exp: plain periods = Anderson");
            gv_check_close(c.lab.phi[kc], b.lab.phi[kb], 1e-4, 0,
                           "lab cell0 phi: periods = Anderson");
            gv_check_close(c.plate.T_int[kc], b.plate.T_int[kb], 1e-4, 0,
                           "plate cell0 T_internal: periods = Anderson");
            GV_CHECK(b.periods < c.periods, "Anderson takes fewer periods than plain periods");
        }
    }
    haff_cycle_result_free(&a);
    haff_cycle_result_free(&b);
    haff_cycle_result_free(&c);
    haff_result_free(&st);
}

/* ---- 6b. the dilute, nearly elastic limit: the steady closure given the cycle's input ----
 * Averaged over a period, the cycle's Lagrangian balances are the steady closure's: the mean
 * stress is the weight above (the mean of du/dt vanishes), and the mean energy flux q + Pi u
 * balances the mean dissipation. What is left are means of products of the oscillation,
 * second order in its relative amplitude a = V0/c (V0 = 2 pi A f, c = sqrt(2 T) the gas's
 * sound speed at the plate). With the input ~ rho c V0^2 and the dissipation ~ (1 - e^2)
 * rho^2 T^(3/2) over the bed, T ~ V0^2/((1 - e^2) M), so a^2 ~ (1 - e^2) M: the dilute, nearly
 * elastic limit is a -> 0. The plates differ (the moving-wall input of the steady closure is
 * not the piston's work: haff/README.md, Notes 14.5), so the steady closure is given the
 * cycle's own net input (wall_flux = plate_flux); then nothing but the oscillation separates
 * them. Three beds of 10 grains, e_pp = 0.9, 0.96, 0.99 (a = 0.42, 0.27, 0.12): y_exp and T
 * per Lagrangian cell (the cycle's mean over the period against the steady T at the same
 * mass fraction, the lower 90% of the mass; the largest difference is at the plate, where the
 * piston's work becomes heat) must approach each other at least as a^2 (observed order in a
 * between successive beds above 1.8, as the grid test's order) and agree at the last, a =
 * 0.12, to 1e-3 in y_exp and 2e-3 in T (measured: 1.0e-4 and 1.7e-3). */
static double steady_lnT_at(const haff_result *s, double zeta, double gM)
{
    /* the steady profile is hydrostatic: p = g M (1 - zeta), decreasing with y */
    double pt = gM * (1 - zeta);
    for (size_t i = 0; i + 1 < s->n; i++)
        if (s->p[i] >= pt && s->p[i + 1] <= pt) {
            double w = (s->p[i] - pt) / (s->p[i] - s->p[i + 1]);
            return (1 - w) * s->lnT[i] + w * s->lnT[i + 1];
        }
    return NAN;
}

static void test_steady_limit(void)
{
    const char *const e[3] = {"e_pp=0.9", "e_pp=0.96", "e_pp=0.99"};
    double a[3], dy[3], dT[3];
    for (int i = 0; i < 3; i++) {
        const char *const sets[] = {"N=10",         "W=1",    "A=0.01", "f=200", "e_wall=0.999",
                                    "spring_loss=off", e[i], NULL};
        haff_request rq;
        GV_CHECK(kin_request(&rq, sets) == GV_OK, "steady limit: scene");
        haff_cycle_opts o;
        haff_cycle_opts_default(&o);
        o.ncell = 50;
        o.rtol = 1e-8;
        o.method = HAFF_CYCLE_ANDERSON;
        haff_cycle_result r;
        haff_result s;
        memset(&s, 0, sizeof s);
        a[i] = dy[i] = dT[i] = NAN;
        int rc = haff_cycle_solve(&rq.model, &o, NULL, &r);
        GV_CHECK(rc == GV_OK && r.converged, "steady limit: a periodic state");
        GV_CHECK(r.plate_flux > 0 &&
                     fabs(r.plate_flux / 200 - (r.work - r.wall_loss)) <= 1e-12 * r.work,
                 "steady limit: plate_flux = (work - loss) f");
        rq.model.wall_flux = r.plate_flux;
        if (!rc && haff_solve(&rq, &s) == GV_OK) {
            double gM = rq.model.g * rq.model.M, worst = 0;
            for (size_t j = 0; j < r.ncell; j++) {
                double z0 = face_fraction(j, r.ncell, o.grading);
                double z1 = face_fraction(j + 1, r.ncell, o.grading), lnT = 0;
                if (z1 > 0.9) break;
                for (size_t k = 0; k < r.nsample; k++) lnT += log(r.T[k * r.ncell + j]);
                lnT /= (double)r.nsample;
                double d = lnT - steady_lnT_at(&s, 0.5 * (z0 + z1), gM);
                if (!(fabs(d) <= worst)) worst = fabs(d); /* NaN propagates */
            }
            a[i] = 2 * M_PI * rq.model.A * rq.model.f / sqrt(2 * s.T0);
            dy[i] = r.y_exp / s.y_exp - 1;
            dT[i] = worst;
            printf("steady limit %s: a = %.3f, y_exp %.6f (cycle) %.6f (steady, wall_flux = "
                   "%.6g erg/(cm s)): %+.2e; T per cell, worst |d ln T| %.2e\n",
                   e[i], a[i], r.y_exp, s.y_exp, r.plate_flux, dy[i], dT[i]);
        }
        GV_CHECK(isfinite(dy[i]) && isfinite(dT[i]), "steady limit: the steady closure given "
                                                     "the cycle's input solves");
        haff_cycle_result_free(&r);
        if (s.y) haff_result_free(&s);
    }
    for (int i = 1; i < 3; i++) {
        double la = log(a[i - 1] / a[i]);
        double oy = log(fabs(dy[i - 1] / dy[i])) / la, oT = log(dT[i - 1] / dT[i]) / la;
        printf("steady limit: observed order in a from %s to %s: y_exp %.2f, T %.2f\n", e[i - 1],
               e[i], oy, oT);
        GV_CHECK(oy > 1.8 && oT > 1.8, "steady limit: the difference falls as a^2 (or faster)");
    }
    GV_CHECK(fabs(dy[2]) < 1e-3 && dT[2] < 2e-3,
             "steady limit: at a = 0.12 y_exp within 1e-3, T per cell within 2e-3");
}

/* ---- 7. md like for like ---- */

static void test_md(void)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/data/md/runs/figs1-4/n50_f20_x3", src);
    gv_mdrun lab, pl;
    int rc = gv_mdrun_read_view(dir, "lab", "pooled", &lab);
    int rc2 = gv_mdrun_read_view(dir, "plate", "internal", &pl);
    GV_CHECK(rc == GV_OK && rc2 == GV_OK, "the md run is read in both views");
    gv_scene *sc = haff_scene_alloc();
    haff_request rq;
    memset(&rq, 0, sizeof rq);
    if (!rc && !rc2 && sc) rc = gv_mdrun_apply_scene(&lab, sc);
    if (!rc) rc = gv_scene_set(sc, "closure", "kinetic", "test");
    if (!rc) rc = gv_scene_set(sc, "method", "bvp", "test");
    if (!rc) rc = haff_request_from_scene(sc, &rq);
    GV_CHECK(!rc && !rc2, "md's scene makes a kinetic request");
    if (!rc && !rc2) {
        haff_cycle_opts o;
        haff_cycle_opts_default(&o); /* haff cycle's settings */
        o.ncell = 50;
        o.rtol = 1e-8;
        o.method = HAFF_CYCLE_ANDERSON;
        o.nphase = (int)gv_scene_int(sc, "phase_bins");
        o.cell_h = gv_scene_real(sc, "cell_h");
        GV_CHECK(lab.bottom_lo == 0 && fabs(lab.bottom_hi - o.cell_h) < 1e-12 &&
                     pl.bottom_lo == 0 && fabs(pl.bottom_hi - o.cell_h) < 1e-12,
                 "md's bottom cell is [0, cell_h) in both frames");
        haff_result st;
        rc = haff_solve(&rq, &st);
        GV_CHECK(rc == GV_OK, "the steady kinetic closure on md's scene");
        haff_cycle_result r;
        rc2 = rc ? -1 : haff_cycle_solve(&rq.model, &o, &st, &r);
        GV_CHECK(rc2 == GV_OK && r.converged, "the cycle on md's scene");
        if (!rc && !rc2) {
            long k = bottom_cell(&r);
            GV_CHECK(k >= 0, "the theory's cell [0, cell_h)");
            double ey = r.y_exp / lab.y_exp.mean - 1, es = st.y_exp / lab.y_exp.mean - 1;
            double ep = k >= 0 ? r.plate.phi[k] / pl.rho0.mean - 1 : NAN;
            double et = k >= 0 ? r.plate.T_int[k] / pl.T0.mean - 1 : NAN;
            printf("md n50_f20_x3: y_exp cycle %.4f, steady %.4f, md %.4f +- %.4f (%+.1f%%, "
                   "%+.1f%%); plate cell0 phi %.4f vs %.4f (%+.1f%%), T_internal %.1f vs %.1f "
                   "(%+.1f%%)\n",
                   r.y_exp, st.y_exp, lab.y_exp.mean, lab.y_exp.sem, 100 * ey, 100 * es,
                   k >= 0 ? r.plate.phi[k] : NAN, pl.rho0.mean, 100 * ep,
                   k >= 0 ? r.plate.T_int[k] : NAN, pl.T0.mean, 100 * et);
            GV_CHECK(fabs(ey) < 0.15, "the cycle's y_exp within 15% of md's");
            GV_CHECK(fabs(ep) < 0.10, "the cycle's plate-frame bottom phi within 10% of md's");
            GV_CHECK(fabs(et) < 0.10,
                     "the cycle's plate-frame bottom T_internal within 10% of md's");
            GV_CHECK(fabs(es) > 0.30, "the steady closure misses md's y_exp by more than 30%");
        }
        if (!rc2) haff_cycle_result_free(&r);
        if (!rc) haff_result_free(&st);
    }
    gv_scene_free(sc);
    gv_mdrun_free(&lab);
    gv_mdrun_free(&pl);
}

/* ---- 8. bad input ---- */

static char out_path[4096], err_path[4096], cmdbuf[9000];

static int run(const char *args)
{
    snprintf(cmdbuf, sizeof cmdbuf, "%s cycle %s", haff, args);
    return gv_test_run(cmdbuf, out_path, err_path);
}

/* the fields of one data line (empty: NAN), at most nf; returns the count */
static int split(char *line, char **txt, double *v, int nf)
{
    int k = 0;
    char *p = line;
    while (k < nf) {
        char *c = strchr(p, ',');
        if (c) *c = 0;
        txt[k] = p;
        char *end;
        v[k] = *p ? strtod(p, &end) : NAN;
        if (*p && *end) v[k] = NAN;
        k++;
        if (!c) break;
        p = c + 1;
    }
    return k;
}

/* cycle_cells_phase.csv averaged over the bins against cycle_cells.csv (longer than 80 lines
 * on purpose: both tables read and matched row by row in one pass) */
static void check_tables(const char *dir)
{
    char path[4400];
    snprintf(path, sizeof path, "%s/cycle_cells.csv", dir);
    char *cells = gv_test_data_lines(path);
    snprintf(path, sizeof path, "%s/cycle_cells_phase.csv", dir);
    char *ph = gv_test_data_lines(path);
    GV_CHECK(cells && ph, "the cell tables are read");
    if (!cells || !ph) {
        free(cells);
        free(ph);
        return;
    }
    enum { MAXC = 4096 };
    static char frame[MAXC][8];
    static double ylo[MAXC], phi[MAXC], Ti[MAXC], sphi[MAXC], sphiT[MAXC];
    static int nb[MAXC];
    memset(sphi, 0, sizeof sphi);
    memset(sphiT, 0, sizeof sphiT);
    memset(nb, 0, sizeof nb);
    int nc = 0, header = 1, ok = 1;
    for (char *l = strtok(cells, "\n"); l; l = strtok(NULL, "\n")) {
        if (header) {
            ok &= !strcmp(l, "frame,y_lo,y_hi,phi,vy,T,T_internal");
            header = 0;
            continue;
        }
        char *t[7];
        double v[7];
        if (nc >= MAXC || split(l, t, v, 7) != 7) {
            ok = 0;
            break;
        }
        snprintf(frame[nc], sizeof frame[nc], "%s", t[0]);
        ylo[nc] = v[1];
        phi[nc] = v[3];
        Ti[nc] = v[6];
        nc++;
    }
    GV_CHECK(ok && nc > 10, "cycle_cells.csv: its header and rows");
    header = 1;
    int nrow = 0, nphase = 0;
    for (char *l = strtok(ph, "\n"); l && ok; l = strtok(NULL, "\n")) {
        if (header) {
            ok &= !strcmp(l, "frame,bin,y_lo,y_hi,phi,vy,T,T_internal");
            header = 0;
            continue;
        }
        char *t[8];
        double v[8];
        if (split(l, t, v, 8) != 8) {
            ok = 0;
            break;
        }
        nrow++;
        if ((int)v[1] + 1 > nphase) nphase = (int)v[1] + 1;
        int i = 0;
        while (i < nc && !(strcmp(frame[i], t[0]) == 0 && ylo[i] == v[2])) i++;
        if (i == nc) {
            ok = 0;
            break;
        }
        nb[i]++;
        sphi[i] += v[4];
        if (v[4] > 0) sphiT[i] += v[4] * v[7];
    }
    GV_CHECK(ok && nphase > 1 && nrow == nc * nphase,
             "cycle_cells_phase.csv: every cell in every bin");
    int bad = 0, nT = 0;
    for (int i = 0; ok && i < nc; i++) {
        double pm = sphi[i] / nb[i], T = phi[i] > 0 ? sphiT[i] / sphi[i] : NAN;
        int b = nb[i] != nphase || !(fabs(pm - phi[i]) <= 1e-8 * fabs(phi[i]));
        if (phi[i] > 0) {
            b |= !(fabs(T - Ti[i]) <= 1e-8 * Ti[i]);
            nT++;
        }
        if (b && bad++ < 5)
            fprintf(stderr, "  %s cell at %g: phi %.12g vs %.12g, T_int %.12g vs %.12g\n", frame[i],
                    ylo[i], pm, phi[i], T, Ti[i]);
    }
    printf("cli: %d cells, %d phase bins, %d cells with mass: the bins' average reproduces the "
           "cycle's cells\n",
           nc, nphase, nT);
    GV_CHECK(ok && nT > 5 && bad == 0,
             "the bins' mean phi and mass-weighted T_internal reproduce cycle_cells.csv to 1e-8");
    free(cells);
    free(ph);
}

static void test_bad_input(void)
{
    haff_request rq;
    const char *const xonly[] = {"N=50", "W=1", "x=3", NULL};
    GV_CHECK(kin_request(&rq, xonly) == GV_OK, "scene with x only");
    haff_cycle_opts o;
    haff_cycle_opts_default(&o);
    o.ncell = 12;
    haff_cycle_result r;
    int rc = haff_cycle_solve(&rq.model, &o, NULL, &r);
    GV_CHECK(rc == GV_EINVAL && strstr(gv_errmsg(), "amplitude"),
             "x alone (no A) refused, naming A");
    GV_CHECK(kin_request(&rq, bed) == GV_OK, "scene");
    o.ncell = 7;
    rc = haff_cycle_solve(&rq.model, &o, NULL, &r);
    GV_CHECK(rc == GV_EINVAL && strstr(gv_errmsg(), "cells"), "7 cells refused");
    double y[2 + 4 * 8] = {0}, f[2 + 4 * 8];
    GV_CHECK(haff_cycle_probe(&rq.model, &o, 0, y, f) == GV_EINVAL,
             "the probe refuses 7 cells too");

    if (!haff) return;
    snprintf(out_path, sizeof out_path, "%s/cycle.out", scratch);
    snprintf(err_path, sizeof err_path, "%s/cycle.err", scratch);
    GV_CHECK(run("--help") == 0 && gv_test_file_has(out_path, "--cells") &&
                 gv_test_file_has(out_path, "--method"),
             "haff cycle --help exits 0 and documents its flags");
    GV_CHECK(run("--cells 3") == 2 && gv_test_file_has(err_path, "--cells"),
             "haff cycle --cells 3: exit 2 naming --cells");
    GV_CHECK(run("--method foo") == 2 && gv_test_file_has(err_path, "foo"),
             "haff cycle --method foo: exit 2 naming it");
    GV_CHECK(run("--jacobian exact") == 2 && gv_test_file_has(err_path, "--jacobian exact"),
             "haff cycle --jacobian exact: exit 2 naming it");
    GV_CHECK(run("--linear lapack") == 2 && gv_test_file_has(err_path, "--linear lapack"),
             "haff cycle --linear lapack: exit 2 naming it");
    GV_CHECK(run("--x 3 --cells 12") == 2 && gv_test_file_has(err_path, "amplitude"),
             "haff cycle with x alone: exit 2 naming the amplitude");
    const char *fast = "--cells 12 --rtol 1e-6 --tol 1e-4";
    char args[8600], d[4200];
    snprintf(args, sizeof args, "%s -o /nonexistent/dir/x", fast);
    GV_CHECK(run(args) == 2 && gv_test_file_has(err_path, "/nonexistent/dir") &&
                 !gv_test_exists("/nonexistent/dir/x"),
             "-o /nonexistent/dir/x: exit 2, nothing left");
    snprintf(d, sizeof d, "%s/nodir", scratch);
    snprintf(args, sizeof args, "%s -o %s/x", fast, d);
    GV_CHECK(run(args) == 2 && !gv_test_exists(d),
             "-o into a missing directory: exit 2, nothing made");
    /* a fresh output directory */
    const char *files[4] = {"cycle_phase.csv", "cycle_cells.csv", "cycle_cells_phase.csv",
                            "summary.json"};
    snprintf(d, sizeof d, "%s/out", scratch);
    for (int i = 0; i < 4; i++) {
        char p[4400];
        snprintf(p, sizeof p, "%s/%s", d, files[i]);
        remove(p);
    }
    rmdir(d);
    snprintf(args, sizeof args, "%s -o %s", fast, d);
    GV_CHECK(run(args) == 0, "haff cycle -o DIR on a fast setting exits 0");
    for (int i = 0; i < 4; i++) {
        char p[4400], what[200];
        snprintf(p, sizeof p, "%s/%s", d, files[i]);
        snprintf(what, sizeof what, "-o DIR writes %s", files[i]);
        GV_CHECK(gv_test_exists(p), what);
    }
    check_tables(d);
}

/* ---- 9. haff compare's cycle column is haff cycle's answer ---- */

static double json_path(const cJSON *o, const char *const *keys)
{
    for (; *keys && o; keys++)
        o = cJSON_IsArray(o) ? cJSON_GetArrayItem(o, 0)
                             : cJSON_GetObjectItemCaseSensitive(o, *keys);
    return cJSON_IsNumber(o) ? o->valuedouble : NAN;
}

/* Run cmd (out_path, err_path), check that it exits 0 (what), and parse its standard output as
 * JSON (NULL if it does not run or parse). */
static cJSON *run_json(const char *cmd, const char *what)
{
    GV_CHECK(gv_test_run(cmd, out_path, err_path) == 0, what);
    char *txt = gv_test_slurp(out_path);
    cJSON *o = txt ? cJSON_Parse(txt) : NULL;
    free(txt);
    return o;
}

static void test_compare_column(void)
{
    if (!haff) return;
    char run_dir[4200], cmd[9000];
    snprintf(run_dir, sizeof run_dir, "%s/data/md/runs/figs1-4/n50_f20_x3", src);
    snprintf(out_path, sizeof out_path, "%s/cmp.out", scratch);
    snprintf(err_path, sizeof err_path, "%s/cmp.err", scratch);
    const char *view[2][2] = {{"plate", "internal"}, {"lab", "pooled"}};
    const char *ckey[2][2] = {{"plate_phi_cell0", "plate_T_internal_cell0"},
                              {"lab_phi_cell0", "lab_T_cell0"}};
    snprintf(cmd, sizeof cmd, "%s cycle --md %s --json", haff, run_dir);
    cJSON *cy = run_json(cmd, "haff cycle --md --json");
    for (int v = 0; v < 2 && cy; v++) {
        snprintf(cmd, sizeof cmd,
                 "%s compare --md %s --closure cycle --frame %s --temperature %s --json", haff,
                 run_dir, view[v][0], view[v][1]);
        cJSON *cm = run_json(cmd, "haff compare --closure cycle");
        const char *phi[] = {"runs", "0", "closures", "cycle", "phi_cell0", NULL};
        const char *T[] = {"runs", "0", "closures", "cycle", "T_cell0", NULL};
        const char *y[] = {"runs", "0", "closures", "cycle", "y_exp", NULL};
        const char *cphi[] = {"compare", ckey[v][0], "cycle", NULL};
        const char *cT[] = {"compare", ckey[v][1], "cycle", NULL};
        const char *cy_y[] = {"y_exp", NULL};
        double a[3] = {json_path(cm, phi), json_path(cm, T), json_path(cm, y)};
        double b[3] = {json_path(cy, cphi), json_path(cy, cT), json_path(cy, cy_y)};
        for (int q = 0; q < 3; q++) {
            char what[200];
            snprintf(what, sizeof what,
                     "%s frame, %s T: compare's cycle column = haff cycle's (%d: %.9g, %.9g)",
                     view[v][0], view[v][1], q, a[q], b[q]);
            GV_CHECK(fabs(a[q] / b[q] - 1) < 1e-9, what);
        }
        cJSON_Delete(cm);
    }
    GV_CHECK(cy != NULL, "haff cycle's JSON parses");
    cJSON_Delete(cy);
}

/* ---- 9b. the column 'same input': haff solve given haff cycle's net input ---- */

static void test_same_input(void)
{
    if (!haff) return;
    char cmd[20000], what[200];
    const char *bedk = "--N 10 --A 0.01 --f 200 --e_pp 0.99 --e_wall 0.999 --spring_loss off";
    snprintf(out_path, sizeof out_path, "%s/same.out", scratch);
    snprintf(err_path, sizeof err_path, "%s/same.err", scratch);
    snprintf(cmd, sizeof cmd, "%s cycle %s --cells 12 --rtol 1e-6 --tol 1e-4 --json", haff, bedk);
    cJSON *cy = run_json(cmd, "haff cycle --json (same input)");
    const char *kq[] = {"plate_flux_net", NULL}, *kw[] = {"energy_per_period", "plate_work", NULL};
    const char *kl[] = {"energy_per_period", "plate_loss", NULL};
    const char *ky[] = {"compare", "y_exp", "same_input", NULL}, *ksy[] = {"y_exp", NULL};
    double Q = json_path(cy, kq), W = json_path(cy, kw), L = json_path(cy, kl);
    double ys = json_path(cy, ky);
    cJSON_Delete(cy);
    GV_CHECK(Q > 0 && fabs(Q - 200 * (W - L)) <= 1e-9 * Q,
             "plate_flux_net = (plate work - plate loss) f");
    /* haff solve's own reading of the same bed, given that input, and without it */
    double y[2] = {NAN, NAN};
    for (int i = 0; i < 2; i++) {
        char flux[64] = "";
        if (i == 0) snprintf(flux, sizeof flux, "--wall_flux %.17g", Q);
        snprintf(cmd, sizeof cmd, "%s solve --closure kinetic %s %s --json", haff, bedk, flux);
        cJSON *so = run_json(cmd, "haff solve (same input)");
        y[i] = json_path(so, ksy);
        cJSON_Delete(so);
    }
    snprintf(what, sizeof what,
             "haff solve --wall_flux Q gives the column 'same input' (%.9g, %.9g)", y[0], ys);
    GV_CHECK(fabs(y[0] / ys - 1) < 1e-9, what);
    GV_CHECK(fabs(y[1] / y[0] - 1) > 0.1, "wall_flux replaces the moving wall's input");
    /* md's plate power beside the cycle's input, read where md's run records it; malformed:
     * refused */
    char run_dir[4200], pp[4300];
    snprintf(run_dir, sizeof run_dir, "%s/data/md/runs/figs1-4/n50_f20_x3", src);
    snprintf(pp, sizeof pp, "%s/pp", scratch);
    const char *val[2] = {"{\"mean\": 900.5, \"sem\": 10}", "{\"mean\": \"hot\", \"sem\": 1}"};
    for (int i = 0; i < 2; i++) {
        snprintf(cmd, sizeof cmd,
                 "rm -rf '%s' && cp -r '%s' '%s' && sed -i '1s/^{/{\"plate_power\": %s,/' "
                 "'%s/summary.json'",
                 pp, run_dir, pp, val[i], pp);
        GV_CHECK(system(cmd) == 0, "a copy of n50_f20_x3 with plate_power");
        snprintf(cmd, sizeof cmd, "%s cycle --md %s --cells 12 --rtol 1e-6 --tol 1e-4 --json",
                 haff, pp);
        if (i == 0) {
            cJSON *o = run_json(cmd, "haff cycle --md RUN (plate_power recorded)");
            const char *km[] = {"md_plate_power", "mean", NULL};
            GV_CHECK(json_path(o, km) == 900.5, "haff cycle reports md's plate_power");
            cJSON_Delete(o);
        } else {
            GV_CHECK(gv_test_run(cmd, out_path, err_path) == 2 &&
                         gv_test_file_has(err_path, "plate_power"),
                     "a plate_power that is not {mean, sem}: exit 2 naming it");
        }
    }
    snprintf(cmd, sizeof cmd, "%s cycle %s --wall_flux 5", haff, bedk);
    GV_CHECK(gv_test_run(cmd, out_path, err_path) == 2 && gv_test_file_has(err_path, "wall_flux"),
             "haff cycle --wall_flux: exit 2 naming it (the cycle's input is the plate's work)");
    const char *bad[3] = {"0", "-1", "1e400"};
    for (int i = 0; i < 3; i++) {
        snprintf(cmd, sizeof cmd, "%s solve --closure kinetic --wall_flux %s", haff, bad[i]);
        snprintf(what, sizeof what, "haff solve --wall_flux %s: exit 2 naming wall_flux", bad[i]);
        GV_CHECK(gv_test_run(cmd, out_path, err_path) == 2 &&
                     gv_test_file_has(err_path, "wall_flux"),
                 what);
    }
}

/* ---- 10. phase by phase against md's phase-resolved fields ---- */

/* haff cycle --md n50_f20_x3 --phase --json: the bins' values are md's phase.csv as read and
 * the theory's own per-bin cells, and the model follows md through the cycle: the plate-frame
 * bottom T_internal within 10% rms over the bins (measured 5.1%), the lab-frame bottom vy (the
 * layer riding the plate, +-19 cm/s) within 20% of md's rms (14.8%), and the bins' y_cm average
 * is the cycle's y_cm. */
static void test_phase(void)
{
    if (!haff) return;
    char run_dir[4200], cmd[9000];
    snprintf(run_dir, sizeof run_dir, "%s/data/md/runs/figs1-4/n50_f20_x3", src);
    snprintf(out_path, sizeof out_path, "%s/phase.out", scratch);
    snprintf(err_path, sizeof err_path, "%s/phase.err", scratch);
    snprintf(cmd, sizeof cmd, "%s cycle --md %s --phase --json", haff, run_dir);
    cJSON *o = run_json(cmd, "haff cycle --md --phase --json");
    GV_CHECK(o != NULL, "its JSON parses");
    if (!o) return;
    const char *ti[] = {"phase", "plate", "T_internal_cell0", "rms", NULL};
    const char *vy[] = {"phase", "lab", "vy_cell0", "rms", NULL};
    double rti = json_path(o, ti), rvy = json_path(o, vy);
    char what[200];
    snprintf(what, sizeof what,
             "plate-frame bottom T_internal within 10%% rms over the bins (%.3f)", rti);
    GV_CHECK(rti < 0.10, what);
    snprintf(what, sizeof what, "lab-frame bottom vy within 20%% of md's rms (%.3f)", rvy);
    GV_CHECK(rvy < 0.20, what);
    /* the bins' y_cm (lab: above the rest pile) average to the cycle's y_exp */
    cJSON *yc = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(o, "phase"), "lab"),
            "y_cm"),
        "cycle");
    double sum = 0;
    int n = cJSON_GetArraySize(yc);
    for (int b = 0; b < n; b++) sum += cJSON_GetArrayItem(yc, b)->valuedouble;
    const char *ye[] = {"y_exp", NULL};
    snprintf(what, sizeof what, "the %d bins' y_cm average to y_exp (%.9g, %.9g)", n, sum / n,
             json_path(o, ye));
    GV_CHECK(n == 20 && fabs(sum / n - json_path(o, ye)) < 1e-9, what);
    /* md's column is phase.csv as gv_mdrun_phase reads it */
    gv_mdphase ph;
    GV_CHECK(gv_mdrun_phase(run_dir, &ph) == GV_OK, "md's phase tables read");
    cJSON *mt = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(
            cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(o, "phase"), "plate"),
            "T_internal_cell0"),
        "md");
    int same = cJSON_GetArraySize(mt) == (int)ph.nbin;
    for (size_t b = 0; same && b < ph.nbin; b++)
        same = fabs(cJSON_GetArrayItem(mt, (int)b)->valuedouble - ph.T0_internal[1][b].mean) <=
               1e-12 * fabs(ph.T0_internal[1][b].mean);
    GV_CHECK(same, "the md column is phase.csv's plate-frame T0_internal");
    gv_mdphase_free(&ph);
    printf("phase n50_f20_x3: rms over bins, plate T_internal %.3f, lab vy %.3f\n", rti, rvy);
    cJSON_Delete(o);
    /* haff compare --phase gives the same comparison (the cycle column's model per run) */
    snprintf(cmd, sizeof cmd, "%s compare --md %s --closure cycle --phase --json", haff, run_dir);
    o = run_json(cmd, "haff compare --closure cycle --phase --json");
    const char *cti[] = {"runs", "0", "phase", "plate", "T_internal_cell0", "rms", NULL};
    double crti = json_path(o, cti);
    snprintf(what, sizeof what, "haff compare --phase's rms is haff cycle --phase's (%.9g, %.9g)",
             crti, rti);
    GV_CHECK(fabs(crti / rti - 1) < 1e-9, what);
    cJSON_Delete(o);
    snprintf(cmd, sizeof cmd, "%s compare --md %s --closure kinetic --phase", haff, run_dir);
    GV_CHECK(gv_test_run(cmd, out_path, err_path) == 2 && gv_test_file_has(err_path, "cycle"),
             "haff compare --phase without the cycle column: exit 2 naming it");
}

/* ---- 11. a sweep in x continues from each point's periodic state ---- */

/* y_exp of the last data line of a CSV (column 4: x,A,f,y_exp,...), or of summary.json */
static double sweep_yexp(const char *csv, int last)
{
    FILE *f = fopen(csv, "r");
    char line[2048];
    double y = NAN;
    int k = 0;
    while (f && fgets(line, sizeof line, f)) {
        if (line[0] == '#' || line[0] == 'x') continue;
        double x, A, F, ye;
        if (sscanf(line, "%lf,%lf,%lf,%lf", &x, &A, &F, &ye) == 4 && (last || k++ == 0)) y = ye;
    }
    if (f) fclose(f);
    return y;
}

static void test_sweep(void)
{
    if (!haff) return;
    const char *fast = "--cells 12 --rtol 1e-8 --tol 1e-6 --N 50 --f 50";
    char args[9000], d[4200], csv[4300], what[300];
    snprintf(out_path, sizeof out_path, "%s/sweep.out", scratch);
    snprintf(err_path, sizeof err_path, "%s/sweep.err", scratch);
    snprintf(d, sizeof d, "%s/sweep", scratch);
    snprintf(csv, sizeof csv, "%s/cycle_sweep.csv", d);
    remove(csv);
    rmdir(d);
    snprintf(args, sizeof args, "%s --A 0.04 --x-to 3 --points 3 -o %s", fast, d);
    GV_CHECK(run(args) == 0 && gv_test_exists(csv),
             "haff cycle --x-to 3 --points 3 -o DIR writes cycle_sweep.csv");
    double first = sweep_yexp(csv, 0), last = sweep_yexp(csv, 1);
    /* the same points alone, from the steady start */
    double single[2];
    const char *A[2] = {"0.04", "0.06"};
    for (int i = 0; i < 2; i++) {
        char dd[4300], js[4400];
        snprintf(dd, sizeof dd, "%s/single%d", scratch, i);
        snprintf(args, sizeof args, "%s --A %s -o %s", fast, A[i], dd);
        GV_CHECK(run(args) == 0, "haff cycle at one of the sweep's points");
        snprintf(js, sizeof js, "%s/summary.json", dd);
        char *txt = gv_test_slurp(js);
        cJSON *o = txt ? cJSON_Parse(txt) : NULL;
        free(txt);
        const char *ye[] = {"y_exp", NULL};
        single[i] = json_path(o, ye);
        cJSON_Delete(o);
    }
    snprintf(what, sizeof what, "the sweep's first point is the single solve (%.10g, %.10g)", first,
             single[0]);
    GV_CHECK(fabs(first / single[0] - 1) < 1e-9, what); /* the CSV has 10 digits */
    snprintf(
        what, sizeof what,
        "its last point, continued from x = 2.5, is the cold solve's periodic state (%.8g, %.8g)",
        last, single[1]);
    GV_CHECK(fabs(last / single[1] - 1) < 1e-4, what);
    GV_CHECK(run("--x-to 3") == 2 && gv_test_file_has(err_path, "--points"),
             "--x-to without --points: exit 2");
    GV_CHECK(run("--plot") == 2 && gv_test_file_has(err_path, "-o"), "--plot without -o: exit 2");
    snprintf(args, sizeof args, "--cells 12 -o %s", csv); /* a file, not a directory */
    GV_CHECK(run(args) == 2 && gv_test_file_has(err_path, "not a directory"),
             "-o onto an existing file: exit 2 before any work");
    GV_CHECK(run("--phase") == 2 && gv_test_file_has(err_path, "--md"),
             "--phase without --md: exit 2");
    if (system("command -v gnuplot >/dev/null 2>&1") == 0) {
        char dd[4300], png[4400];
        snprintf(dd, sizeof dd, "%s/plot", scratch);
        snprintf(args, sizeof args, "%s --A 0.04 -o %s --plot", fast, dd);
        snprintf(png, sizeof png, "%s/cycle.png", dd);
        char *img = run(args) == 0 ? gv_test_slurp(png) : NULL;
        GV_CHECK(img && !memcmp(img, "\x89PNG", 4), "--plot -o DIR writes cycle.png, a PNG");
        free(img);
    }
    GV_CHECK(run("--x-to 3 --points 3 --md x") == 2, "a sweep with --md: exit 2");
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: test_cycle SOURCE_DIR HAFF SCRATCH_DIR\n");
        return 2;
    }
    src = argv[1];
    haff = argv[2];
    scratch = argv[3];
    test_viscosity();
    test_rhs();
    test_blocktri();
    test_budget();
    test_grid();
    test_rtol();
    test_linear();
    test_start();
    test_steady_limit();
    test_md();
    test_bad_input();
    test_compare_column();
    test_same_input();
    test_phase();
    test_sweep();
    return gv_test_summary("test_cycle");
}
