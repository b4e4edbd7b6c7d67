/* test_qi.c: the quasi-incompressible Haff solution: the closed form against its own
 * equations, the paper's printed formulas against the exact solution, the BVP against the
 * closed form, and the hard cases (H/l from 1 to 1e4, x -> 0 and 30, e_w -> 0 and 1, poor guesses).
 *
 * Reference values: none are typed in. The closed form is checked against the ODE and the
 * boundary condition it must satisfy (finite differences), GSL's Bessel functions are the
 * reference for the asymptotic series, and the closed form is the reference for the BVP.
 */
#include "gv_util.h"
#include "gv_error.h"
#include "gv_test.h"
#include "haff_solve.h"
#include "qi_exact.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_math.h>
#include <gsl/gsl_sf_bessel.h>

/* A bed with unremarkable constants (not all 1), so that no factor can hide in a 1. */
static haff_qi_params bed(double z0, double x)
{
    haff_qi_params p = {x, 0, 0.83, 1.3, 0.7, 1.9, 0.83, 0.2, 3, 981, 0.8};
    p.H = z0 * haff_qi_l(&p);
    return p;
}

static double T_of(const haff_qi_params *p, double y)
{
    return exp(haff_qi_lnT(p, y));
}

/* 1. The asymptotic series of I0 against GSL, with the error claimed in the README. */
static void test_i0_asymptotics(void)
{
    /* z >= 10: the n-term truncation (n <= 4) errs low, by less than 1.3x the first omitted
     * term a_n / z^n; z >= 5: by less than 2x. Leading term: -14% at z = 1, -2.8% at z = 5,
     * -1.3% at z = 10, +39% at z = 0.1 (the README quotes these). */
    for (double z = 5; z <= 700; z *= 1.07) {
        double ref = gsl_sf_bessel_I0_scaled(z);
        double a = 1;
        for (int n = 1; n <= 4; n++) {
            a *= (2.0 * n - 1) * (2.0 * n - 1) / (8.0 * n); /* a_n */
            double err = haff_i0_asym_scaled(z, n) / ref - 1;
            double next = a / pow(z, n), bound = (z >= 10 ? 1.3 : 2.0) * next;
            char what[96];
            snprintf(what, sizeof what, "I0 asymptotic, %d terms, z = %.4g: error < 0", n, z);
            GV_CHECK(err < 0, what);
            snprintf(what, sizeof what, "I0 asymptotic, %d terms, z = %.4g: |error| bound", n, z);
            GV_CHECK(fabs(err) <= bound, what);
        }
    }
    struct {
        double z, lo, hi;
    } lead[] = {
        {0.1, 0.38, 0.40}, {1, -0.145, -0.142}, {5, -0.0285, -0.0275}, {10, -0.0132, -0.0130}};
    for (size_t i = 0; i < sizeof lead / sizeof lead[0]; i++) {
        double err = haff_i0_asym_scaled(lead[i].z, 1) / gsl_sf_bessel_I0_scaled(lead[i].z) - 1;
        GV_CHECK(err > lead[i].lo && err < lead[i].hi, "leading-term error at the quoted z");
    }
    /* in [1, 5) the leading term errs low by 2.8% to 14.4% */
    for (double z = 1; z < 5; z += 0.01) {
        double err = haff_i0_asym_scaled(z, 1) / gsl_sf_bessel_I0_scaled(z) - 1;
        GV_CHECK(err < -0.0279 && err > -0.1436, "leading-term error in [1, 5)");
    }
}

/* 2. The closed form solves the paper's Eq. (st1) for u = sqrt(T) and the wall condition
 * Eq. (bc) with the sign derived in qi_exact.h. */
static void test_closed_form_equations(void)
{
    double zs[] = {0.7, 3, 12};
    for (size_t iz = 0; iz < 3; iz++) {
        haff_qi_params p = bed(zs[iz], 1.7);
        double l = haff_qi_l(&p), H = p.H, h = 1e-4 * l;
        double worst = 0;
        for (double y = 0.05 * H; y < 0.9 * H; y += 0.05 * H) {
            double um = sqrt(T_of(&p, y - h)), u0 = sqrt(T_of(&p, y)), up = sqrt(T_of(&p, y + h));
            double d2 = (up - 2 * u0 + um) / (h * h), d1 = (up - um) / (2 * h);
            double res = d2 - d1 / (H - y) - u0 / (l * l);
            double scale = fabs(d2) + u0 / (l * l);
            if (fabs(res) / scale > worst) worst = fabs(res) / scale;
        }
        GV_CHECK(worst < 1e-6, "closed form satisfies u'' - u'/(H-y) - u/l^2 = 0");
        /* Eq. (bc): (1 - e^2) T - (1 + e)^2 x^2 = (r d / a) dT/dy at y = 0 */
        double T0 = T_of(&p, 0), dT = T0 * haff_qi_dlnT(&p, 0);
        double lhs = (1 - p.e_w * p.e_w) * T0 - (1 + p.e_w) * (1 + p.e_w) * p.x * p.x;
        gv_check_close(lhs, p.r * p.d / p.a * dT, 1e-13, 0, "Eq. (bc) holds for the exact A^2");
        /* the analytic derivative agrees with a one-sided difference at the plate */
        double fd = (T_of(&p, h) - T_of(&p, 0)) / h;
        gv_check_close(dT, fd, 1e-3, 0, "dT/dy at the plate");
        /* energy flows from the plate into the bed: dT/dy < 0 at y = 0 */
        GV_CHECK(dT < 0, "conductive flux at the plate is upward (dT/dy(0) < 0)");
        /* regular at the surface: dT/dy -> 0 as y -> H, T finite */
        GV_CHECK(fabs(haff_qi_dlnT(&p, H * (1 - 1e-9))) < 1e-6 / l, "T' -> 0 at the surface");
        GV_CHECK(isfinite(haff_qi_lnT(&p, H)), "T finite at the surface");
    }
}

/* 2b. The closed form against the paper's original equations, not the reduced Eq. (st1):
 * hydrostatics dp/dy = -rho g with p = t d rho T/s (Eqs. (nmom), (intp)), and the energy
 * balance (1/2) rho d/dy[K dT/dy] = I with K = r d^2 sqrt(T)/s, I = gamma rho T^(3/2)/s
 * (Eqs. (nenergy), (K), (I)), rho = rho0 under QI. This checks the reduction itself. */
static void test_closed_form_original_equations(void)
{
    haff_qi_params p = bed(4, 2.3);
    double H = p.H, h = 1e-4 * haff_qi_l(&p), rho = p.rho_rest;
    double worst_p = 0, worst_e = 0;
    for (double y = 0.1 * H; y < 0.85 * H; y += 0.05 * H) {
#define S_OF(yy) exp(haff_qi_ln_s(&p, haff_qi_lnT(&p, (yy)), (yy)))
#define P_OF(yy) (p.t * p.d * rho * T_of(&p, (yy)) / S_OF(yy))
#define FLUX(yy)                                                                                   \
    (p.r * p.d * p.d * sqrt(T_of(&p, (yy))) / S_OF(yy) * T_of(&p, (yy)) * haff_qi_dlnT(&p, (yy)))
        double dp = (P_OF(y + h) - P_OF(y - h)) / (2 * h);
        worst_p = fmax(worst_p, fabs(dp + rho * p.g) / (rho * p.g));
        double lhs = 0.5 * rho * (FLUX(y + h) - FLUX(y - h)) / (2 * h);
        double rhs = p.gamma * rho * pow(T_of(&p, y), 1.5) / S_OF(y);
        worst_e = fmax(worst_e, fabs(lhs - rhs) / rhs);
#undef S_OF
#undef P_OF
#undef FLUX
    }
    GV_CHECK(worst_p < 1e-8, "closed form satisfies hydrostatics dp/dy = -rho g");
    GV_CHECK(worst_e < 1e-6, "closed form satisfies (1/2) rho (K T')' = I");
}

/* 3. The paper's printed formulas: decide each departure with a test. */
static void test_paper_printed_forms(void)
{
    haff_qi_params p = bed(10, 2.0);
    double l = haff_qi_l(&p);
    /* (a) sign before 2rd/(al) in A^2: the printed minus violates Eq. (bc) and, for e_w near
     * 1, gives a negative T(0); the plus sign satisfies it (test 2). */
    double B2p = haff_qi_paper_B2_printed(&p), B2c = haff_qi_paper_B2(&p);
    double z0 = p.H / l, ratio = 1 - 1 / (2 * z0); /* asymptotic I1/I0 of the paper */
    double T0 = B2p * p.x * p.x, dT = -2.0 / l * ratio * T0;
    double res =
        (1 - p.e_w * p.e_w) * T0 - (1 + p.e_w) * (1 + p.e_w) * p.x * p.x - p.r * p.d / p.a * dT;
    GV_CHECK(fabs(res) > 0.5 * (1 + p.e_w) * (1 + p.e_w) * p.x * p.x,
             "printed minus sign violates Eq. (bc) by O(drive)");
    T0 = B2c * p.x * p.x;
    dT = -2.0 / l * ratio * T0;
    res = (1 - p.e_w * p.e_w) * T0 - (1 + p.e_w) * (1 + p.e_w) * p.x * p.x - p.r * p.d / p.a * dT;
    GV_CHECK(fabs(res) < 1e-12 * (1 + p.e_w) * (1 + p.e_w) * p.x * p.x,
             "corrected plus sign satisfies Eq. (bc) with the asymptotic I1/I0");
    haff_qi_params q = p;
    q.e_w = 0.97;
    GV_CHECK(haff_qi_paper_B2_printed(&q) < 0, "printed form gives T(0) < 0 for e_w = 0.97");
    /* (b) Eq. (tsol) printed sqrt(y/(y0-y)) vanishes at the plate, contradicting
     * T(0) = B^2 v_w^2; sqrt(y0/(y0-y)) gives it, and matches the exact solution at large z. */
    double printed_T0 = B2c * p.x * p.x * (0.0 / (p.H - 0.0));
    GV_CHECK(printed_T0 == 0 && T_of(&p, 0) > 0, "printed sqrt(y/(y0-y)) gives T(0) = 0");
    gv_check_close(exp(haff_qi_paper_lnT(&p, 0)), B2c * p.x * p.x, 1e-14, 0,
                   "corrected Eq. (tsol) gives T(0) = B^2 v_w^2");
    /* (c) the corrected asymptotic form converges to the exact solution as H/l grows, at
     * fixed y/l, with error O(l/H) */
    double prev = 1;
    for (double z = 20; z <= 2000; z *= 10) {
        haff_qi_params r = bed(z, 2.0);
        double yl = 2 * haff_qi_l(&r);
        double err = fabs(expm1(haff_qi_paper_lnT(&r, yl) - haff_qi_lnT(&r, yl)));
        GV_CHECK(err < prev / 5, "paper form converges to exact as H/l grows");
        prev = err;
    }
    /* (d) the blow-up at y -> y0 is an artefact: exact T stays finite, the paper's diverges */
    GV_CHECK(isinf(haff_qi_paper_lnT(&p, p.H)) && isfinite(haff_qi_lnT(&p, p.H)),
             "paper T diverges at y0, exact does not");
    /* (e) y_exp: the paper's Eq. (ts) counts (1/d) int s dy near the plate; the centre-of-mass
     * expansion of the mass coordinate is D times that for H >> l */
    haff_qi_params w = bed(400, 2.0);
    double ye;
    GV_CHECK(haff_qi_yexp(&w, &ye, NULL) == GV_OK, "y_exp quadrature");
    gv_check_close(ye / haff_qi_paper_yexp(&w), w.D, 0.02, 0, "exact y_exp / Eq. (ts) -> D");
}

/* 4. Scaling of the expansion: y_exp ~ x^2 exactly, ~ 1/H for H >> l. */
static void test_yexp_scaling(void)
{
    haff_qi_params p = bed(10, 1.0);
    double y1, y2, y4;
    haff_qi_yexp(&p, &y1, NULL);
    p.x = 2;
    haff_qi_yexp(&p, &y2, NULL);
    p.x = 4;
    haff_qi_yexp(&p, &y4, NULL);
    gv_check_close(y2 / y1, 4, 1e-12, 0, "y_exp(2x)/y_exp(x) = 4");
    gv_check_close(y4 / y1, 16, 1e-12, 0, "y_exp(4x)/y_exp(x) = 16");
    /* 1/H: at fixed l, doubling H halves y_exp up to O(l/H) */
    for (double z = 25; z <= 400; z *= 4) {
        haff_qi_params a = bed(z, 1.5), b = bed(2 * z, 1.5);
        double ya, yb;
        haff_qi_yexp(&a, &ya, NULL);
        haff_qi_yexp(&b, &yb, NULL);
        gv_check_close(yb / ya, 0.5, 2.0 / z, 0, "y_exp ~ 1/H for H >> l");
    }
    /* the quadrature against an independent composite Simpson rule on exp(ln T) */
    haff_qi_params s = bed(7, 1.3);
    double yq, err;
    haff_qi_yexp(&s, &yq, &err);
    int n = 20000;
    double h = s.H / n, sum = T_of(&s, 0) + T_of(&s, s.H);
    for (int i = 1; i < n; i++) sum += (i % 2 ? 4 : 2) * T_of(&s, i * h);
    double simpson = s.D * s.t / (s.g * s.H) * sum * h / 3;
    gv_check_close(yq, simpson, 1e-10, 0, "y_exp quadrature against Simpson");
    GV_CHECK(err < 1e-12, "GSL quadrature error estimate");
}

/* Solve with the driver and return the max relative error of T against the closed form. */
static double bvp_error(const haff_request *rq, haff_result *res)
{
    if (haff_solve(rq, res) != GV_OK) return INFINITY;
    double e = 0;
    haff_qi_params p = haff_qi_params_of(&rq->model);
    for (size_t i = 0; i < res->n; i++) {
        double d = fabs(expm1(res->lnT[i] - haff_qi_lnT(&p, res->y[i])));
        if (d > e) e = d;
    }
    return e;
}

static haff_request request(double z0, double x, haff_method m)
{
    haff_request rq;
    memset(&rq, 0, sizeof rq);
    haff_qi_params p = bed(z0, x);
    rq.closure = &haff_closure_qi;
    rq.model = haff_model_of_qi(&p);
    rq.method = m;
    rq.tol = 1e-10;
    rq.stages = 6;
    rq.threshold = 0.1;
    return rq;
}

/* 5. The BVP against the closed form to 1e-10 relative in T, and an honest estimate. */
static void test_bvp_accuracy(void)
{
    double zs[] = {2, 10, 40, 200};
    for (int i = 0; i < 4; i++) {
        haff_request rq = request(zs[i], 1.7, HAFF_BVP);
        haff_result res;
        double e = bvp_error(&rq, &res);
        char what[128];
        snprintf(what, sizeof what, "BVP at H/l = %g: max rel error %.2e <= 1e-10", zs[i], e);
        GV_CHECK(e <= 1e-10, what);
        snprintf(what, sizeof what, "BVP at H/l = %g: converged and estimate >= actual error",
                 zs[i]);
        GV_CHECK(res.converged && res.error_estimate >= e, what);
        /* expansion from the BVP's Gauss rule against the closed form's quadrature */
        double ye;
        haff_qi_params qp = haff_qi_params_of(&rq.model);
        haff_qi_yexp(&qp, &ye, NULL);
        gv_check_close(res.y_exp, ye, 1e-9, 0, "BVP y_exp against closed form");
        haff_result_free(&res);
    }
    /* error control costs one check solve: at H/l = 10 the first level is the mesh predicted
     * for 1e-10 (11 nodes from the closure's 9 nodes at 1e-9, order 12), and the pair 11/21
     * meets tol, so 21 nodes are returned (without the prediction: 9, 17 and 33) */
    {
        haff_request rq = request(10, 1.0, HAFF_BVP);
        haff_result res;
        double e = bvp_error(&rq, &res);
        char what[128];
        snprintf(what, sizeof what, "H/l = 10, tol 1e-10: %zu nodes (one pair: 21), error %.2e",
                 res.nodes, e);
        GV_CHECK(res.nodes == 21 && res.converged && e <= 1e-10, what);
        haff_result_free(&res);
    }
    /* the estimate never undercuts the actual error, on any fixed mesh */
    double zz[] = {2, 10, 40, 200};
    size_t pts[] = {3, 5, 9, 17, 33};
    for (int i = 0; i < 4; i++)
        for (int m = 0; m < 5; m++) {
            haff_request rq = request(zz[i], 0.9, HAFF_BVP);
            rq.points = pts[m];
            haff_result res;
            double e = bvp_error(&rq, &res);
            char what[128];
            snprintf(what, sizeof what, "H/l = %g, %zu nodes: estimate %.3g >= error %.3g", zz[i],
                     pts[m], res.error_estimate, e);
            GV_CHECK(res.error_estimate >= e && res.converged == (res.error_estimate <= 1e-10),
                     what);
            haff_result_free(&res);
        }
    /* a fixed coarse mesh misses 1e-10 and must say so */
    haff_request rq = request(40, 1.7, HAFF_BVP);
    rq.points = 5;
    haff_result res;
    double e = bvp_error(&rq, &res);
    GV_CHECK(e > 1e-10 && !res.converged, "coarse mesh: not converged");
    GV_CHECK(res.error_estimate >= 0.5 * e && res.error_estimate <= 1e3 * e,
             "coarse mesh: estimate tracks the actual error");
    haff_result_free(&res);
}

/* 6. Order of convergence: error falls like h^(2k) under mesh halving. */
static void test_bvp_order(void)
{
    for (int k = 2; k <= 4; k++) {
        haff_qi_params p = bed(10, 1.0);
        double errs[2];
        size_t ns[2] = {9, 17};
        for (int m = 0; m < 2; m++) {
            haff_bvp *b = haff_bvp_alloc(&haff_closure_qi, ns[m], k);
            double *mesh = malloc(ns[m] * sizeof *mesh), *lnT = malloc(ns[m] * sizeof *lnT);
            GV_CHECK(b && mesh && lnT && haff_qi_bvp_once(b, &p, mesh, lnT, NULL) == GV_OK,
                     "BVP solve");
            errs[m] = 0;
            for (size_t j = 0; b && mesh && lnT && j < ns[m]; j++)
                errs[m] = fmax(errs[m], fabs(expm1(lnT[j] - haff_qi_lnT(&p, mesh[j]))));
            haff_bvp_free(b);
            free(mesh);
            free(lnT);
        }
        double order = log2(errs[0] / errs[1]);
        char what[96];
        snprintf(what, sizeof what, "order with %d stages: %.2f (expected about %d)", k, order,
                 2 * k);
        GV_CHECK(order > 2 * k - 1.0 && order < 2 * k + 1.5, what);
    }
}

/* 6b. Exact Newton through the condensing linear solver: quadratic convergence from the
 * closure's guess needs few iterations; a wrong Jacobian or a wrong elimination of the stages
 * would fall back to linear convergence (tens of iterations) or fail. */
static void test_newton_quadratic(void)
{
    double zs[] = {2, 10, 40, 200};
    for (int i = 0; i < 4; i++) {
        haff_qi_params p = bed(zs[i], 1.0);
        size_t n = 17;
        haff_bvp *b = haff_bvp_alloc(&haff_closure_qi, n, 6);
        double *mesh = malloc(n * sizeof *mesh), *lnT = malloc(n * sizeof *lnT);
        long iters = -1;
        GV_CHECK(b && mesh && lnT && haff_qi_bvp_once(b, &p, mesh, lnT, &iters) == GV_OK, "solve");
        char what[96];
        snprintf(what, sizeof what, "H/l = %g: %ld Newton iterations (<= 5)", zs[i], iters);
        GV_CHECK(iters >= 1 && iters <= 5, what);
        haff_bvp_free(b);
        free(mesh);
        free(lnT);
    }
}

/* 7. Collocation coefficients: simplifying conditions B(k), C(k) of Gauss methods. */
static void test_collocation_coefficients(void)
{
    for (int k = 1; k <= HAFF_BVP_MAXSTAGES; k++) {
        double c[HAFF_BVP_MAXSTAGES], b[HAFF_BVP_MAXSTAGES];
        double a[HAFF_BVP_MAXSTAGES * HAFF_BVP_MAXSTAGES];
        GV_CHECK(haff_gauss_collocation(k, c, b, a) == GV_OK, "coefficients");
        for (int q = 1; q <= 2 * k; q++) { /* B(2k): sum b c^(q-1) = 1/q */
            double s = 0;
            for (int i = 0; i < k; i++) s += b[i] * pow(c[i], q - 1);
            gv_check_close(s, 1.0 / q, 1e-13, 0, "Gauss quadrature condition B(2k)");
        }
        for (int i = 0; i < k; i++) /* C(k), q = 1: row sums of A are c */
        {
            double s = 0;
            for (int m = 0; m < k; m++) s += a[i * k + m];
            gv_check_close(s, c[i], 1e-13, 1e-15, "row sums of A equal c");
        }
    }
    GV_CHECK(haff_gauss_collocation(0, NULL, NULL, NULL) == GV_EINVAL, "k = 0 rejected");
}

/* 8. The closure's analytic Jacobians against finite differences. */
static void test_closure_jacobian(void)
{
    haff_qi_params p = bed(6, 1.3);
    haff_qi_bvp_par bp;
    GV_CHECK(haff_qi_bvp_setup(&p, &bp) == GV_OK, "setup");
    double Y[2] = {-1.3, 0.61}, f[2], J[4], fp[2], Jd[4], h = 1e-7;
    double y = 0.37 * p.H;
    haff_closure_qi.rhs(&bp, y, Y, f, J);
    for (int j = 0; j < 2; j++) {
        double Yp[2] = {Y[0], Y[1]};
        Yp[j] += h;
        haff_closure_qi.rhs(&bp, y, Yp, fp, Jd);
        for (int i = 0; i < 2; i++)
            gv_check_close(J[i * 2 + j], (fp[i] - f[i]) / h, 1e-5, 1e-6, "rhs Jacobian");
    }
    double res[2], dres[4], resp[2], dd[4];
    haff_closure_qi.bc(&bp, 0, Y, res, dres);
    for (int j = 0; j < 2; j++) {
        double Yp[2] = {Y[0], Y[1]};
        Yp[j] += h;
        haff_closure_qi.bc(&bp, 0, Yp, resp, dd);
        gv_check_close(dres[j], (resp[0] - res[0]) / h, 1e-5, 1e-6, "bc Jacobian");
    }
}

/* 9. Hard cases. */
static void test_hard_cases(void)
{
    /* H/l from 1 to 1e4: closed form finite everywhere, no overflow (I0(1e4) ~ e^1e4) */
    double zs[] = {1, 200, 1000, 1e4};
    for (int i = 0; i < 4; i++) {
        haff_qi_params p = bed(zs[i], 3.0);
        int finite = 1;
        for (int j = 0; j <= 100; j++) finite &= isfinite(haff_qi_lnT(&p, p.H * j / 100));
        GV_CHECK(finite, "closed-form ln T finite for H/l up to 1e4");
        /* ln T falls by ~2 H/l from plate to surface: relative precision kept in logs */
        double drop = haff_qi_lnT(&p, 0) - haff_qi_lnT(&p, p.H);
        GV_CHECK(drop > 2 * zs[i] - log(2 * M_PI * zs[i]) - 2 && drop < 2 * zs[i] + 1,
                 "ln T drop ~ 2 H/l");
        double ye;
        GV_CHECK(haff_qi_yexp(&p, &ye, NULL) == GV_OK && isfinite(ye) && ye > 0, "y_exp finite");
    }
    /* the BVP at H/l = 1 and 1e3 */
    double zb[] = {1, 1000};
    for (int i = 0; i < 2; i++) {
        haff_request rq = request(zb[i], 3.0, HAFF_BVP);
        haff_result res;
        double e = bvp_error(&rq, &res);
        GV_CHECK(e <= 1e-10 && res.converged, "BVP at H/l = 1 and 1e3");
        haff_result_free(&res);
    }
    /* e_w -> 1 and e_w = 0 */
    double es[] = {0, 0.999999};
    for (int i = 0; i < 2; i++) {
        haff_request rq = request(10, 1.0, HAFF_BVP);
        rq.model.e_w = es[i];
        haff_result res;
        double e = bvp_error(&rq, &res);
        GV_CHECK(e <= 1e-10 && res.converged, "BVP at e_w = 0 and 0.999999");
        haff_qi_params qp = haff_qi_params_of(&rq.model);
        gv_check_close(res.T0, exp(haff_qi_lnT(&qp, 0)), 1e-10, 0, "T0");
        haff_result_free(&res);
    }
    /* x -> 0: T ~ x^2 down to x = 1e-8; x = 0 is the rest state */
    haff_request rq = request(10, 1e-8, HAFF_BVP);
    haff_result res;
    double e = bvp_error(&rq, &res);
    GV_CHECK(e <= 1e-10, "BVP at x = 1e-8");
    haff_qi_params qp = haff_qi_params_of(&rq.model);
    gv_check_close(res.T0 / 1e-16, haff_qi_B2(&qp), 1e-10, 0, "T0 = B^2 x^2 at x = 1e-8");
    haff_result_free(&res);
    rq = request(10, 0, HAFF_BVP);
    GV_CHECK(haff_solve(&rq, &res) == GV_OK && res.T0 == 0 && res.y_exp == 0 && res.s0 == 0,
             "x = 0: rest state");
    haff_result_free(&res);
    /* x up to 30: QI breaks down and the result says so */
    rq = request(10, 30, HAFF_BVP);
    GV_CHECK(haff_solve(&rq, &res) == GV_OK && !res.valid && res.nwarn > 0,
             "x = 30: QI invalid, with a warning");
    haff_result_free(&res);
    /* a solve started from a poor guess (ln T = 0, chi = 0 everywhere) */
    haff_qi_params p = bed(40, 2.0);
    haff_qi_bvp_par bp;
    haff_qi_bvp_setup(&p, &bp);
    size_t n = 33;
    haff_bvp *b = haff_bvp_alloc(&haff_closure_qi, n, 5);
    double *mesh = malloc(n * sizeof *mesh), *guess = calloc(2 * n, sizeof *guess);
    haff_qi_mesh(&p, n, mesh);
    haff_bvp_stats st;
    int rc = haff_bvp_solve(b, &bp, mesh, guess, 1e-11, &st);
    GV_CHECK(rc == GV_OK, "poor initial guess still converges");
    double err = 0;
    const double *Y = haff_bvp_node_values(b);
    for (size_t j = 0; rc == GV_OK && j < n; j++)
        err = fmax(err, fabs(expm1(Y[2 * j] - haff_qi_lnT(&p, mesh[j]))));
    GV_CHECK(err < 1e-8, "poor guess: same solution");
    haff_bvp_free(b);
    free(mesh);
    free(guess);
    /* bad parameters are rejected by the library with GV_EINVAL */
    rq = request(10, 1, HAFF_BVP);
    rq.model.H = -1;
    GV_CHECK(haff_solve(&rq, &res) == GV_EINVAL && strstr(gv_errmsg(), "H"), "H < 0 rejected");
    rq = request(10, 1, HAFF_BVP);
    rq.model.e_w = 1;
    GV_CHECK(haff_solve(&rq, &res) == GV_EINVAL && strstr(gv_errmsg(), "e_wall"),
             "e_w = 1 rejected");
    rq = request(10, 1, HAFF_BVP);
    rq.model.gamma = 0;
    GV_CHECK(haff_solve(&rq, &res) == GV_EINVAL && strstr(gv_errmsg(), "gamma"),
             "gamma = 0 rejected");
}

/* 10. The three methods agree where they should: exact = bvp; paper -> exact at large H/l. */
static void test_methods_agree(void)
{
    haff_request rq = request(9, 1.0, HAFF_EXACT);
    haff_result ex, pa;
    GV_CHECK(haff_solve(&rq, &ex) == GV_OK, "exact");
    rq.method = HAFF_PAPER;
    GV_CHECK(haff_solve(&rq, &pa) == GV_OK, "paper");
    GV_CHECK(ex.converged && !pa.converged, "exact converged, paper approximate");
    double ratio = pa.T0 / ex.T0;
    GV_CHECK(ratio > 0.9 && ratio < 1.1, "paper T0 within 10% at H/l = 9");
    gv_check_close(ex.y0, rq.model.H, 0, 0, "y0 = H");
    haff_result_free(&ex);
    haff_result_free(&pa);
}

/* 10a. --method paper samples the heights of --method exact, less the top y = H where the
 * paper's T diverges (Eq. (tsol)), so that every value it reports is finite; its
 * error_estimate is its measured error against the exact T over those heights, and its
 * warnings say where it holds (within 1e-2 below haff_qi_paper_holds_below's height, on the
 * exact method's grid) and that the top is left out. */
static void test_paper_method_grid(void)
{
    size_t outs[] = {0, 11};
    for (int k = 0; k < 2; k++) {
        haff_request rq = request(9, 1.0, HAFF_EXACT);
        rq.out_points = outs[k];
        haff_result ex, pa;
        GV_CHECK(haff_solve(&rq, &ex) == GV_OK, "exact");
        rq.method = HAFF_PAPER;
        GV_CHECK(haff_solve(&rq, &pa) == GV_OK, "paper");
        haff_qi_params p = haff_qi_params_of(&rq.model);
        size_t n = outs[k] ? outs[k] : 101;
        GV_CHECK(ex.n == n && pa.n == n - 1 && ex.y[n - 1] == p.H,
                 "paper: the exact method's n heights less the top");
        int same = 1, finite = 1;
        double emax = 0, ediff = 0;
        for (size_t i = 0; i < pa.n; i++) {
            same &= pa.y[i] == ex.y[i];
            finite &= isfinite(pa.lnT[i]) && isfinite(pa.T[i]) && isfinite(pa.s[i]) &&
                      isfinite(pa.rho[i]);
            emax = fmax(emax, fabs(haff_qi_paper_relerr(&p, pa.y[i])));
            ediff = fmax(ediff, fabs(expm1(pa.lnT[i] - ex.lnT[i])));
        }
        GV_CHECK(same && finite, "paper: the same y as exact below the top, every value finite");
        gv_check_close(pa.error_estimate, emax, 1e-14, 0, "paper: error_estimate = measured max");
        gv_check_close(pa.error_estimate, ediff, 1e-10, 0, "paper: error against exact's profile");
        GV_CHECK(!pa.converged, "paper: misses tol (exit 3)");
        double yh = haff_qi_paper_holds_below(&p, n, 1e-2), ysaid = -1;
        int left_out = 0;
        for (int w = 0; w < pa.nwarn; w++) {
            const char *at = strstr(pa.warnings[w], "of the exact T below y = ");
            if (at) ysaid = strtod(at + strlen("of the exact T below y = "), NULL);
            left_out |= strstr(pa.warnings[w], "left out") != NULL;
        }
        char what[160];
        snprintf(what, sizeof what, "paper's warning: holds (1e-2) below y = %.4g (said %.4g)", yh,
                 ysaid);
        GV_CHECK(yh > 0 && fabs(ysaid - yh) <= 5e-4 * yh, what);
        GV_CHECK(left_out, "paper's warning: the top is left out");
        haff_result_free(&ex);
        haff_result_free(&pa);
    }
}

/* 10b. Tiny drives: ln T = 2 ln x + ... stays finite where x^2 underflows (x = 1e-200, 1e-300),
 * and B2 = T0/x^2 is the same as at x = 1. */
static void test_tiny_drive(void)
{
    double xs[] = {1e-200, 1e-300};
    for (int i = 0; i < 2; i++) {
        haff_method ms[] = {HAFF_EXACT, HAFF_BVP};
        for (int m = 0; m < 2; m++) {
            haff_request rq = request(9, xs[i], ms[m]);
            haff_result r;
            int rc = haff_solve(&rq, &r);
            GV_CHECK(rc == GV_OK && r.converged, "tiny x solves");
            if (rc) continue;
            int finite = 1;
            for (size_t j = 0; j < r.n; j++) finite &= isfinite(r.lnT[j]);
            GV_CHECK(finite, "ln T finite at tiny x");
            haff_qi_params p = haff_qi_params_of(&rq.model);
            gv_check_close(r.B2, haff_qi_B2(&p), 1e-10, 0, "B2 at tiny x");
            gv_check_close(r.lnT[0], 2 * log(xs[i]) + log(haff_qi_B2(&p)), 1e-12, 0,
                           "ln T0 = 2 ln x + ln B2");
            haff_result_free(&r);
        }
    }
}

/* 11. rho(s), s(y), y_fail and `valid` against hand computation: rho = rho_rest (d/(d+s))^D
 * (Eq. (sandr)); s = t d T/(g (H - y)) (Eq. (solts)); y_fail where s/d first equals the
 * threshold; valid = s(0)/d <= threshold and y_fail >= H/2. */
static void test_validity_rules(void)
{
    haff_qi_params p = bed(9, 1.0);
    double d = p.d;
    gv_check_close(haff_qi_rho(&p, 0.1 * d), p.rho_rest / (1.1 * 1.1 * 1.1), 1e-14, 0,
                   "rho(s = d/10) = rho_rest/1.331 at D = 3");
    gv_check_close(haff_qi_rho(&p, 0), p.rho_rest, 1e-15, 0, "rho(0) = rho_rest");
    double y = 0.3 * p.H, lnT = haff_qi_lnT(&p, y);
    gv_check_close(exp(haff_qi_ln_s(&p, lnT, y)), p.t * d * exp(lnT) / (p.g * (p.H - y)), 1e-13, 0,
                   "s = t d T/(g (H - y))");
    /* scan x for a bed whose QI fails between H/4 and H/2 above a valid plate. s/d ~ I0(z)^2/z
     * (z = (H - y)/l) has its minimum at z = 1.07 (2 z I1 = I0), so y_fail can sit below H/2
     * only in a shallow bed, H < 2.14 l: H/l = 1.2 */
    int found = 0;
    for (double x = 1; x < 60 && !found; x *= 1.01) {
        haff_request rq = request(1.2, x, HAFF_EXACT);
        rq.threshold = 0.3;
        haff_result r;
        if (haff_solve(&rq, &r) != GV_OK) continue;
        haff_qi_params q = haff_qi_params_of(&rq.model);
        if (r.y_fail > 0.25 * q.H && r.y_fail < 0.45 * q.H && r.s0_over_d < 0.3) {
            found = 1;
            double sd = exp(haff_qi_ln_s(&q, haff_qi_lnT(&q, r.y_fail), r.y_fail)) / q.d;
            gv_check_close(sd, 0.3, 1e-9, 0, "s/d = threshold at y_fail");
            double below = exp(haff_qi_ln_s(&q, haff_qi_lnT(&q, 0.9 * r.y_fail), 0.9 * r.y_fail)) / q.d;
            GV_CHECK(below < 0.3, "s/d below the threshold under y_fail");
            GV_CHECK(!r.valid, "QI failing below H/2 is not valid");
            GV_CHECK(r.nwarn > 0, "with a warning");
        }
        haff_result_free(&r);
    }
    GV_CHECK(found, "a bed failing between H/4 and H/2 exists in the scan");
    /* and a bed valid everywhere is valid */
    haff_request rq = request(9, 1.0, HAFF_EXACT);
    haff_result r;
    GV_CHECK(haff_solve(&rq, &r) == GV_OK && r.valid && r.y_fail >= 0.5 * rq.model.H, "x = 1 valid");
    haff_result_free(&r);
}

int main(void)
{
    gv_init();
    test_i0_asymptotics();
    test_closed_form_equations();
    test_closed_form_original_equations();
    test_paper_printed_forms();
    test_yexp_scaling();
    test_bvp_accuracy();
    test_bvp_order();
    test_newton_quadratic();
    test_collocation_coefficients();
    test_closure_jacobian();
    test_hard_cases();
    test_methods_agree();
    test_paper_method_grid();
    test_validity_rules();
    test_tiny_drive();
    return gv_test_summary("test_qi");
}
