/* test_fit_haff.c: `haff fit --closure haff` (haff/analysis/fit.c): the haff closure's constants
 * from md-like data, through the real solver.
 *
 * 1. Invariance (fit.h's derivation): the haff solution depends on (t, r, gamma, a) only
 *    through t, l/d = sqrt(r/gamma) and c = r d/a. Three constant sets with the same
 *    combinations (r = 1; r, gamma, a all 7.3 times larger; the fit's own normalisation,
 *    haff_fit_haff_constants) must give the same profile at every node, y_exp and bottom-cell
 *    averages to the solver's tolerance (tol = 1e-10); changing r alone by 1% (so l/d and c
 *    change) must move T0 by far more than that (the check can fail).
 * 2. The bottom-cell average on the solution's nodes (cubic Hermite, haff_fit_haff_cell): a thin
 *    cell gives the plate values (phi_rest rho0/rho_rest, T0); the cell [0, 0.2) agrees with
 *    the same average on a fixed mesh of 2049 nodes (interpolation error ~h^4: 16^4 times
 *    smaller there) and with an independent average, the trapezoid rule of haff compare on the
 *    closure's dense output at 2001 and 4001 uniform points, Richardson-extrapolated.
 * 3. Recovery: synthetic "md" data from the haff closure itself at t = 1.5, l/d = 4,
 *    r d/a = 0.05 cm (the paper's N = 50 bed: d = 0.2 cm, H = 1.8 cm, e_w = 0.9684), x = 0.5
 *    ... 3, cell [0, 0.2): noise-free, the fit started from the QI fit of the same data returns
 *    the constants to 1e-6 with chi^2 ~ 0; with 2% relative noise (a fixed Gaussian sequence)
 *    and 2% sems, each constant lies within 3 of its reported standard errors of the truth
 *    and chi^2/dof is compatible with 1 (0.3 ... 2, 21 dof).
 * 4. Runs without a solution: a run whose bed the closure refuses (D = 1: the haff closure
 *    needs D > 1) is left out with the solver's reason and the others are fitted; with one
 *    solvable run left the fit is refused (GV_EINVAL).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"
#include "gv_test.h"
#include "fit.h"
#include "haff_solve.h"

static const double T_TRUE = 1.5, LAM_TRUE = 4, C_TRUE = 0.05, D_BED = 0.2;

static uint64_t lcg = 424242; /* the synthetic data's seed (gv_test_gauss) */

/* The N = 50 bed of test_fit.c with the haff closure at drive x (constants set per solve). */
static haff_request request(double x)
{
    haff_request rq;
    memset(&rq, 0, sizeof rq);
    haff_qi_params p = {x, 1.8, 1, 1, 1, 1, 0.9684, D_BED, 3, 981, 1};
    rq.closure = &haff_closure_haff;
    rq.model = haff_model_of_qi(&p);
    rq.model.phi_rest = 0.83;
    rq.method = HAFF_BVP;
    rq.tol = 1e-10;
    rq.stages = 6;
    rq.threshold = 0.1;
    return rq;
}

static haff_fit_point point(double x)
{
    haff_fit_point q;
    memset(&q, 0, sizeof q);
    q.rq = request(x);
    q.p = haff_qi_params_of(&q.rq.model);
    q.phi_rest = 0.83;
    q.lo = 0;
    q.hi = 0.2;
    return q;
}

/* Solve rq with constants k = {t, r, gamma, a}. */
static int solve_with(haff_request rq, const double k[4], haff_result *res)
{
    rq.model.t = k[0];
    rq.model.r = k[1];
    rq.model.gamma = k[2];
    rq.model.a = k[3];
    return haff_solve(&rq, res);
}

/* 1. */
static void test_invariance(void)
{
    const double xs[3] = {0.5, 2, 3};
    for (int i = 0; i < 3; i++) {
        haff_request rq = request(xs[i]);
        double sets[3][4], t = T_TRUE, lam = LAM_TRUE, c = C_TRUE;
        /* r = 1: gamma = 1/lambda^2, a = d/c; then everything times 7.3; then the fit's */
        sets[0][0] = t, sets[0][1] = 1, sets[0][2] = 1 / (lam * lam), sets[0][3] = D_BED / c;
        for (int k = 1; k < 4; k++) sets[1][k] = 7.3 * sets[0][k];
        sets[1][0] = t;
        haff_fit_haff_constants(t, lam, c, D_BED, sets[2]);
        GV_CHECK(sets[2][3] == 1 && fabs(sets[2][1] * D_BED / sets[2][3] / c - 1) < 1e-15 &&
                     fabs(sqrt(sets[2][1] / sets[2][2]) / lam - 1) < 1e-15,
                 "haff_fit_haff_constants: r d/a = c, sqrt(r/gamma) = l/d, a = 1 here");
        haff_result r[3];
        double p0[3], T0[3];
        int ok = 1;
        for (int k = 0; k < 3; k++) {
            int rc = solve_with(rq, sets[k], &r[k]);
            ok = ok && rc == GV_OK && r[k].converged;
            double kk[4] = {sets[k][0], sets[k][1], sets[k][2], sets[k][3]};
            rq.model.r = kk[1];
            rq.model.d = D_BED;
            if (rc == GV_OK)
                ok = ok && haff_fit_haff_cell(&rq.model, &r[k], 0.83, 0, 0.2, &p0[k], &T0[k]) ==
                               GV_OK;
        }
        GV_CHECK(ok, "invariance: the three constant sets solve");
        if (!ok) return;
        double dmax = 0, dy = 0, dcell = 0;
        int same_n = r[0].n == r[1].n && r[0].n == r[2].n;
        for (int k = 1; k < 3 && same_n; k++) {
            for (size_t j = 0; j < r[0].n; j++) {
                dmax = fmax(dmax, fabs(expm1(r[k].lnT[j] - r[0].lnT[j])));
                dmax = fmax(dmax, fabs(r[k].y[j] / fmax(r[0].y[j], 1e-300) - 1) *
                                      (r[0].y[j] > 0));
                dmax = fmax(dmax, fabs(r[k].rho[j] / r[0].rho[j] - 1));
            }
            dy = fmax(dy, fabs(r[k].y_exp / r[0].y_exp - 1));
            dcell = fmax(dcell, fmax(fabs(p0[k] / p0[0] - 1), fabs(T0[k] / T0[0] - 1)));
        }
        printf("  x = %g: equal combinations: max relative difference of T, y, rho at the %zu "
               "nodes %.2e, of y_exp %.2e, of the cell averages %.2e\n",
               xs[i], r[0].n, dmax, dy, dcell);
        GV_CHECK(same_n, "invariance: the same mesh");
        GV_CHECK(dmax <= rq.tol && dy <= rq.tol && dcell <= rq.tol,
                 "invariance: the same solution to the solver's tolerance");
        /* the negative control: r alone 1% larger changes l/d and c */
        double k4[4] = {sets[0][0], 1.01 * sets[0][1], sets[0][2], sets[0][3]};
        haff_result r4;
        if (solve_with(rq, k4, &r4) == GV_OK) {
            double d4 = fabs(r4.T0 / r[0].T0 - 1);
            printf("  x = %g: r alone 1%% larger: T0 moves by %.2e\n", xs[i], d4);
            GV_CHECK(d4 > 1e4 * rq.tol, "a different combination gives a different solution");
            haff_result_free(&r4);
        } else {
            GV_CHECK(0, "the control set solves");
        }
        for (int k = 0; k < 3; k++) haff_result_free(&r[k]);
    }
}

/* Trapezoid means (haff compare's cell_mean) of phi and phi T over [lo, hi) on a profile. */
static void trapezoid(const haff_result *r, double phi_rest, double rho_rest, double lo,
                      double hi, double *pm, double *tm)
{
    double m = 0, mt = 0;
    for (size_t i = 0; i + 1 < r->n; i++) {
        double a = r->y[i] > lo ? r->y[i] : lo, b = r->y[i + 1] < hi ? r->y[i + 1] : hi;
        if (!(b > a)) continue;
        double h = r->y[i + 1] - r->y[i], wa = (a - r->y[i]) / h, wb = (b - r->y[i]) / h;
        double f0 = phi_rest * r->rho[i] / rho_rest, f1 = phi_rest * r->rho[i + 1] / rho_rest;
        double g0 = f0 * r->T[i], g1 = f1 * r->T[i + 1];
        m += 0.5 * ((f0 + wa * (f1 - f0)) + (f0 + wb * (f1 - f0))) * (b - a);
        mt += 0.5 * ((g0 + wa * (g1 - g0)) + (g0 + wb * (g1 - g0))) * (b - a);
    }
    *pm = m / (hi - lo);
    *tm = mt / m;
}

/* 2. */
static void test_cell(void)
{
    haff_request rq = request(2);
    double k[4];
    haff_fit_haff_constants(T_TRUE, LAM_TRUE, C_TRUE, D_BED, k);
    rq.model.t = k[0], rq.model.r = k[1], rq.model.gamma = k[2], rq.model.a = k[3];
    haff_result r, rf, r1, r2;
    GV_CHECK(haff_solve(&rq, &r) == GV_OK, "cell: the adaptive solve");
    haff_request rqf = rq;
    rqf.points = 2049;
    GV_CHECK(haff_solve(&rqf, &rf) == GV_OK, "cell: the solve on 2049 nodes");
    haff_request rq1 = rq, rq2 = rq;
    rq1.out_points = 2001;
    rq2.out_points = 4001;
    GV_CHECK(haff_solve(&rq1, &r1) == GV_OK && haff_solve(&rq2, &r2) == GV_OK,
             "cell: the dense output on 2001 and 4001 points");
    /* a thin cell: the plate values */
    double p0, T0;
    GV_CHECK(haff_fit_haff_cell(&rq.model, &r, 0.83, 0, 1e-7, &p0, &T0) == GV_OK,
             "thin cell averages");
    gv_check_close(p0, 0.83 * r.rho[0] / rq.model.rho_rest, 1e-6, 0,
                   "thin cell: phi0 = phi_rest rho(0)/rho_rest");
    gv_check_close(T0, r.T0, 1e-6, 0, "thin cell: T0 = T(0)");
    /* [0, 0.2) on the adaptive nodes, on 2049 nodes and by the trapezoids */
    double pa = NAN, ta = NAN, pf = NAN, tf = NAN, p1, t1, p2, t2; /* NAN if a call fails */
    GV_CHECK(haff_fit_haff_cell(&rq.model, &r, 0.83, 0, 0.2, &pa, &ta) == GV_OK &&
                 haff_fit_haff_cell(&rq.model, &rf, 0.83, 0, 0.2, &pf, &tf) == GV_OK,
             "cell averages on both meshes");
    trapezoid(&r1, 0.83, rq.model.rho_rest, 0, 0.2, &p1, &t1);
    trapezoid(&r2, 0.83, rq.model.rho_rest, 0, 0.2, &p2, &t2);
    double pR = (4 * p2 - p1) / 3, tR = (4 * t2 - t1) / 3; /* O(h^2) removed */
    printf("  cell [0, 0.2) at x = 2: %zu nodes: phi0 %.12g T0 %.12g; 2049 nodes: %.12g %.12g; "
           "trapezoids 4001: %.12g %.12g, extrapolated %.12g %.12g\n",
           r.n, pa, ta, pf, tf, p2, t2, pR, tR);
    /* the extrapolated trapezoids against the 2049 nodes: two independent averages of (to
     * 1e-10) the same solution; their own errors, the O(h^4) left by the extrapolation and the
     * kink of the linear interpolation at y = 0.2, measured at ~6e-10 */
    gv_check_close(pf, pR, 1e-9, 0, "cell phi0 on 2049 nodes = haff compare's trapezoids");
    gv_check_close(tf, tR, 1e-9, 0, "cell T0 on 2049 nodes = haff compare's trapezoids");
    /* the interpolation's order on fixed meshes of 33 ... 513 nodes, against 2049: 4 (cubic
     * Hermite with the exact derivatives; a wrong derivative leaves 2). The cell's top falls
     * at a different place in its interval on each mesh, so the single ratios scatter (7 ...
     * 24 measured); their mean over four halvings is the order. */
    double e33[2] = {NAN, NAN}, e513[2] = {NAN, NAN};
    for (size_t np2 = 33; np2 <= 513; np2 = 2 * np2 - 1) {
        haff_request rqn = rq;
        rqn.points = np2;
        haff_result rn;
        double pn, tn;
        if (haff_solve(&rqn, &rn) == GV_OK &&
            haff_fit_haff_cell(&rq.model, &rn, 0.83, 0, 0.2, &pn, &tn) == GV_OK) {
            printf("   %zu nodes (%zu in the profile): phi0 error %.3e, T0 error %.3e\n", np2,
                   rn.n, pn / pf - 1, tn / tf - 1);
            double *e = np2 == 33 ? e33 : np2 == 513 ? e513 : NULL;
            if (e) e[0] = fabs(pn / pf - 1), e[1] = fabs(tn / tf - 1);
        }
        haff_result_free(&rn);
    }
    double ord_p = log2(e33[0] / e513[0]) / 4, ord_T = log2(e33[1] / e513[1]) / 4;
    printf("  observed order: phi0 %.2f, T0 %.2f\n", ord_p, ord_T);
    GV_CHECK(ord_p > 3.5 && ord_T > 3.5, "the cell average converges at fourth order");
    /* the solver's own (adaptive) nodes, as the fit uses them: 1.3e-8 measured for T0 at 99
     * nodes, 1e-6 of md's 1% sem floor */
    gv_check_close(pa, pf, 5e-8, 0, "cell phi0 on the solver's nodes");
    gv_check_close(ta, tf, 5e-8, 0, "cell T0 on the solver's nodes");
    GV_CHECK(haff_fit_haff_cell(&rq.model, &r, 0.83, 0, 1e6, &p0, &T0) == GV_EINVAL,
             "a cell above the profile is refused");
    haff_result_free(&r);
    haff_result_free(&rf);
    haff_result_free(&r1);
    haff_result_free(&r2);
}


/* Standard errors of (t, l/d, r d/a) computed here, independently of the fit's covariance:
 * J_ik = d r_i/d ln v_k by central differences (step 1e-4: truncation ~1e-8, solver noise
 * ~1e-12/1e-4) of r_i = theory_i/sem_i (sems floored at 1% of |md|, as the fit), then
 * se_k = v_k sqrt([(J^T J)^-1]_kk) max(1, sqrt(chi^2/dof)) (3 x 3 inverse by cofactors). */
static int independent_se(const haff_fit_point *pts, int n, const double v[3], double chi2_dof,
                          double se[3])
{
    double JtJ[3][3] = {{0}};
    const double h = 1e-4;
    for (int i = 0; i < n; i++) {
        double g[3][3]; /* g[k][obs] */
        const haff_fit_point *q = &pts[i];
        double md[3] = {q->phi0, q->T0, q->yexp}, sm[3] = {q->phi0_sem, q->T0_sem, q->yexp_sem};
        for (int o = 0; o < 3; o++)
            if (!(sm[o] > 0.01 * fabs(md[o]))) sm[o] = 0.01 * fabs(md[o]);
        for (int k = 0; k < 3; k++) {
            double vp[3] = {v[0], v[1], v[2]}, vm[3] = {v[0], v[1], v[2]}, op[3], om[3];
            vp[k] *= exp(h);
            vm[k] *= exp(-h);
            if (haff_fit_theory_haff(q, vp[0], vp[1], vp[2], &op[0], &op[1], &op[2]) ||
                haff_fit_theory_haff(q, vm[0], vm[1], vm[2], &om[0], &om[1], &om[2]))
                return -1;
            for (int o = 0; o < 3; o++) g[k][o] = (op[o] - om[o]) / (2 * h) / sm[o];
        }
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                for (int o = 0; o < 3; o++) JtJ[a][b] += g[a][o] * g[b][o];
    }
    double (*A)[3] = JtJ;
    double c00 = A[1][1] * A[2][2] - A[1][2] * A[2][1], c11 = A[0][0] * A[2][2] - A[0][2] * A[2][0],
           c22 = A[0][0] * A[1][1] - A[0][1] * A[1][0];
    double det = A[0][0] * c00 - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                 A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    double scale = chi2_dof > 1 ? sqrt(chi2_dof) : 1, inv[3] = {c00 / det, c11 / det, c22 / det};
    for (int k = 0; k < 3; k++) se[k] = v[k] * scale * sqrt(inv[k]);
    return 0;
}

/* 3. */
static void test_recovery(void)
{
    enum { NX = 8 };
    const double xs[NX] = {0.5, 0.75, 1, 1.25, 1.5, 2, 2.5, 3};
    haff_fit_point exact[NX], noisy[NX];
    haff_fit_excl ex[NX];
    for (int i = 0; i < NX; i++) {
        haff_fit_point q = point(xs[i]);
        double p0, T0, ye;
        int rc = haff_fit_theory_haff(&q, T_TRUE, LAM_TRUE, C_TRUE, &p0, &T0, &ye);
        GV_CHECK(rc == GV_OK, "the haff theory evaluates at the true constants");
        if (rc) return;
        q.phi0 = p0;
        q.T0 = T0;
        q.yexp = ye;
        q.phi0_sem = 0.02 * p0;
        q.T0_sem = 0.02 * T0;
        q.yexp_sem = 0.02 * ye;
        exact[i] = q;
        q.phi0 *= 1 + 0.02 * gv_test_gauss(&lcg);
        q.T0 *= 1 + 0.02 * gv_test_gauss(&lcg);
        q.yexp *= 1 + 0.02 * gv_test_gauss(&lcg);
        noisy[i] = q;
    }
    const char *what[2] = {"noise-free", "noisy"};
    for (int pass = 0; pass < 2; pass++) {
        haff_fit_point *pts = pass ? noisy : exact;
        /* the start: the QI fit of the same data (as haff fit does) */
        haff_fit_result qi, r;
        const double g0[3] = {1, 1, 0.2};
        int rq = haff_fit_qi(pts, NX, g0, &qi);
        GV_CHECK(rq == GV_OK, "the QI fit of the haff data converges (the start)");
        const double start[3] = {qi.t, qi.lambda, qi.c};
        int rc = haff_fit_haff(pts, NX, start, &r, ex);
        char msg[200];
        snprintf(msg, sizeof msg, "%s: the haff fit converges", what[pass]);
        GV_CHECK(rc == GV_OK, msg);
        printf("  %s: QI start t = %.4g, l/d = %.4g, r d/a = %.4g; haff fit t = %.6g +- %.2g, "
               "l/d = %.6g +- %.2g, r d/a = %.6g +- %.2g, chi2/dof = %.3g, %d iterations, "
               "edge %d\n",
               what[pass], qi.t, qi.lambda, qi.c, r.t, r.t_se, r.lambda, r.lambda_se, r.c,
               r.c_se, r.chi2_dof, r.iterations, r.at_edge);
        int none_left_out = 1;
        for (int i = 0; i < NX; i++) none_left_out = none_left_out && !ex[i].excluded;
        GV_CHECK(none_left_out && r.fitted == NX && !r.at_edge,
                 "every run fitted, no edge of the closure's solutions met");
        /* the reported standard errors against this test's own (the fit's Jacobian is
         * forward differences of step 1e-6: ~1e-6 relative from this one's) */
        double se[3], v[3] = {r.t, r.lambda, r.c};
        GV_CHECK(independent_se(pts, NX, v, r.chi2_dof, se) == 0, "independent errors");
        printf("  %s: standard errors here: %.6g %.6g %.6g\n", what[pass], se[0], se[1], se[2]);
        snprintf(msg, sizeof msg, "%s: the standard errors are (J^T J)^-1's, scaled", what[pass]);
        GV_CHECK(fabs(r.t_se / se[0] - 1) < 1e-3 && fabs(r.lambda_se / se[1] - 1) < 1e-3 &&
                     fabs(r.c_se / se[2] - 1) < 1e-3,
                 msg);
        if (pass == 0) {
            gv_check_close(r.t, T_TRUE, 1e-6, 0, "noise-free: t recovered");
            gv_check_close(r.lambda, LAM_TRUE, 1e-6, 0, "noise-free: l/d recovered");
            gv_check_close(r.c, C_TRUE, 1e-6, 0, "noise-free: r d/a recovered");
            GV_CHECK(r.chi2 < 1e-8, "noise-free: chi^2 ~ 0");
        } else {
            GV_CHECK(fabs(r.t - T_TRUE) < 3 * r.t_se && r.t_se > 0 && r.t_se < 0.2 * T_TRUE,
                     "noisy: t within 3 standard errors");
            GV_CHECK(fabs(r.lambda - LAM_TRUE) < 3 * r.lambda_se && r.lambda_se > 0,
                     "noisy: l/d within 3 standard errors");
            GV_CHECK(fabs(r.c - C_TRUE) < 3 * r.c_se && r.c_se > 0,
                     "noisy: r d/a within 3 standard errors");
            GV_CHECK(r.chi2_dof > 0.3 && r.chi2_dof < 2 && r.dof == 3 * NX - 3,
                     "noisy: chi^2/dof compatible with 1");
        }
    }
    /* 4. a run the closure refuses, among three */
    haff_fit_point three[3] = {noisy[1], noisy[4], noisy[6]};
    three[1].rq.model.D = 1;
    haff_fit_result r;
    const double start[3] = {1.4, 3.5, 0.06};
    int rc = haff_fit_haff(three, 3, start, &r, ex);
    printf("  left out: %s\n", ex[1].why);
    GV_CHECK(rc == GV_OK && r.fitted == 2 && r.dof == 3 && !ex[0].excluded && ex[1].excluded &&
                 !ex[2].excluded && strstr(ex[1].why, "D = 1"),
             "a run without a solution is left out, named with the solver's reason");
    three[2].rq.model.D = 1;
    rc = haff_fit_haff(three, 3, start, &r, ex);
    GV_CHECK(rc == GV_EINVAL && ex[1].excluded && ex[2].excluded &&
                 strstr(gv_errmsg(), "at least 2"),
             "one run with a solution: refused");
    const double bad[3] = {1, -1, 1};
    GV_CHECK(haff_fit_haff(noisy, NX, bad, &r, ex) == GV_EINVAL, "a negative guess is refused");
}

int main(void)
{
    printf("test 1: invariance under equal t, sqrt(r/gamma), r d/a\n");
    test_invariance();
    printf("test 2: the bottom-cell average\n");
    test_cell();
    printf("test 3: recovery of known constants; 4: runs without a solution\n");
    test_recovery();
    return gv_test_summary("test_fit_haff");
}
