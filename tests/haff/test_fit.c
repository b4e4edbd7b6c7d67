/* test_fit.c: haff fit's least squares (haff/analysis/fit.c) recovers known QI constants.
 *
 * Synthetic md data: the QI theory's own bottom-cell area fraction, mass-weighted T and y_exp
 * at x = 0.5 ... 3 for known constants (t = 1.5, l/d = 4, r d/a = 0.05 cm; the paper's N = 50
 * bed: d = 0.2 cm, H = 1.8 cm, e_w = 0.9684), with relative noise of 2% (a fixed Gaussian
 * sequence: Box-Muller on a linear congruential generator) and sems of 2%. The fit must
 * return each constant within 3 of its reported standard errors of the truth, a chi^2 per
 * degree of freedom compatible with 1 (0.3 ... 2), and the noise-free data back to 1e-6.
 * The theory itself is checked against the closed forms: T0 over a thin cell tends to
 * B^2 x^2 and the area fraction to phi_rest rho(0)/rho_rest.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "gv_test.h"
#include "fit.h"

static uint64_t lcg = 12345; /* the synthetic data's seed (gv_test_gauss) */

static haff_fit_point base(double x)
{
    haff_fit_point q;
    haff_qi_params p = {x, 1.8, 1, 1, 1, 1, 0.9684, 0.2, 3, 981, 1};
    q.p = p;
    q.phi_rest = 0.83;
    q.lo = 0;
    q.hi = 0.2;
    return q;
}

int main(void)
{
    const double t = 1.5, lam = 4, c = 0.05;
    enum { NX = 8 };
    const double xs[NX] = {0.5, 0.75, 1, 1.25, 1.5, 2, 2.5, 3};
    haff_fit_point exact[NX], noisy[NX];
    for (int i = 0; i < NX; i++) {
        haff_fit_point q = base(xs[i]);
        double p0, T0, ye;
        GV_CHECK(haff_fit_theory(&q, t, lam, c, &p0, &T0, &ye) == 0, "theory evaluates");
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
    /* the cell average against the closed form: over a thin cell T0 -> B^2 x^2 */
    {
        haff_fit_point q = base(2);
        q.hi = 1e-6;
        double p0, T0, ye;
        haff_fit_theory(&q, t, lam, c, &p0, &T0, &ye);
        haff_qi_params p = q.p;
        p.t = t;
        p.r = 1;
        p.gamma = 1 / (lam * lam);
        p.a = p.d / c;
        gv_check_close(T0, haff_qi_B2(&p) * 4, 1e-5, 0, "thin-cell T0 = B^2 x^2");
        double lnT0 = haff_qi_lnT(&p, 0), s0 = exp(haff_qi_ln_s(&p, lnT0, 0));
        gv_check_close(p0, 0.83 * haff_qi_rho(&p, s0), 1e-5, 0, "thin-cell phi0 = phi_rest rho(0)");
    }
    const double guess[3] = {1, 1, 0.2};
    haff_fit_result r;
    int rc = haff_fit_qi(exact, NX, guess, &r);
    GV_CHECK(rc == 0, "noise-free fit converges");
    gv_check_close(r.t, t, 1e-6, 0, "noise-free: t recovered");
    gv_check_close(r.lambda, lam, 1e-6, 0, "noise-free: l/d recovered");
    gv_check_close(r.c, c, 1e-6, 0, "noise-free: r d/a recovered");
    GV_CHECK(r.chi2 < 1e-8, "noise-free: chi^2 ~ 0");
    rc = haff_fit_qi(noisy, NX, guess, &r);
    GV_CHECK(rc == 0, "noisy fit converges");
    printf("  noisy fit: t = %.4g +- %.2g, l/d = %.4g +- %.2g, r d/a = %.4g +- %.2g, "
           "chi2/dof = %.3g\n",
           r.t, r.t_se, r.lambda, r.lambda_se, r.c, r.c_se, r.chi2_dof);
    GV_CHECK(fabs(r.t - t) < 3 * r.t_se && r.t_se > 0 && r.t_se < 0.2 * t,
             "noisy: t within 3 standard errors");
    GV_CHECK(fabs(r.lambda - lam) < 3 * r.lambda_se && r.lambda_se > 0,
             "noisy: l/d within 3 standard errors");
    GV_CHECK(fabs(r.c - c) < 3 * r.c_se && r.c_se > 0, "noisy: r d/a within 3 standard errors");
    GV_CHECK(r.chi2_dof > 0.3 && r.chi2_dof < 2 && r.dof == 3 * NX - 3,
             "noisy: chi^2/dof compatible with 1");
    GV_CHECK(haff_fit_qi(noisy, 1, guess, &r) != 0, "one point is too few");
    const double bad[3] = {-1, 1, 1};
    GV_CHECK(haff_fit_qi(noisy, NX, bad, &r) != 0, "a negative guess is refused");
    return gv_test_summary("test_fit");
}
