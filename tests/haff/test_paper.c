/* test_paper.c: the rules of `haff paper` (paper.c) on hand-built inputs whose answers
 * are known here:
 *  - the local maximum of T(y): a dip, a rise and a fall each beyond twice the combined sem
 *    is a maximum; the same profile with sems too large to resolve it, a monotone profile, a
 *    maximum in the bottom cell only, and a maximum in cells too dilute to count are not;
 *  - the scaling fit: y = C x^alpha N^-beta with known exponents and 2% noise is recovered
 *    within 3 of its reported standard errors, and exactly (1e-10) without noise.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gv_test.h"
#include "gv_util.h"
#include "paper.h"

#define NC 12

static void profile(double *y_lo, double *rho, double *T, double *sem, const double *t,
                    double s, double rho_top)
{
    for (int c = 0; c < NC; c++) {
        y_lo[c] = 0.2 * c;
        rho[c] = c < NC - 2 ? 0.6 - 0.03 * c : rho_top;
        T[c] = t[c];
        sem[c] = s;
    }
}

static void test_tmax(void)
{
    double y[NC], rho[NC], T[NC], sem[NC];
    /* bottom 100 (cell 0, left out), a dip to 60, a rise to 90 at cell 6, a fall to 40 */
    const double bump[NC] = {100, 80, 70, 60, 65, 80, 90, 85, 70, 55, 45, 40};
    profile(y, rho, T, sem, bump, 3, 0.3);
    GV_CHECK(haff_paper_has_tmax(y, rho, T, sem, NC, 0.2) == 1, "dip, rise, fall: a maximum");
    profile(y, rho, T, sem, bump, 15, 0.3); /* 2 sqrt(2) 15 = 42 > 30 */
    GV_CHECK(haff_paper_has_tmax(y, rho, T, sem, NC, 0.2) == 0,
             "the same bump within the sems: no maximum");
    profile(y, rho, T, sem, bump, 10, 0.3); /* 2 sqrt(2) 10 = 28.3 < 30 (rise 60 -> 90) */
    GV_CHECK(haff_paper_has_tmax(y, rho, T, sem, NC, 0.2) == 1,
             "a rise of 30 against 2 x 14.1 combined: a maximum");
    const double mono[NC] = {100, 95, 90, 85, 80, 75, 70, 65, 60, 55, 50, 45};
    profile(y, rho, T, sem, mono, 1, 0.3);
    GV_CHECK(haff_paper_has_tmax(y, rho, T, sem, NC, 0.2) == 0, "monotone decay: none");
    const double bottom[NC] = {300, 60, 58, 56, 54, 52, 50, 48, 46, 44, 42, 40};
    profile(y, rho, T, sem, bottom, 1, 0.3);
    GV_CHECK(haff_paper_has_tmax(y, rho, T, sem, NC, 0.2) == 0,
             "a hot bottom cell alone is not a maximum (the plate's layer is left out)");
    /* a bump in the two top cells, which are too dilute (rho < a tenth of the largest) */
    const double top[NC] = {100, 95, 90, 85, 80, 75, 70, 65, 60, 55, 90, 40};
    profile(y, rho, T, sem, top, 1, 0.03);
    GV_CHECK(haff_paper_has_tmax(y, rho, T, sem, NC, 0.2) == 0,
             "a bump in cells below a tenth of the largest density: none");
    profile(y, rho, T, sem, top, 1, 0.3);
    GV_CHECK(haff_paper_has_tmax(y, rho, T, sem, NC, 0.2) == 1, "the same bump in the bed: one");
}

static void test_scaling(void)
{
    double x[24], N[24], yv[24], s[24], out[5];
    uint64_t st = 99;
    size_t n = 0;
    for (int a = 0; a < 8; a++)
        for (int b = 0; b < 3; b++) {
            x[n] = 0.5 + 0.5 * a;
            N[n] = 50.0 * (b + 1);
            double exact = 0.3 * pow(x[n], 1.45) * pow(N[n], -1.1);
            double g = gv_test_gauss(&st); /* 2% Gaussian noise */
            yv[n] = exact * (1 + 0.02 * g);
            s[n] = 0.02 * exact;
            n++;
        }
    GV_CHECK(haff_paper_fit_scaling(x, N, yv, s, n, out) == 0, "the noisy fit runs");
    GV_CHECK(fabs(out[0] - 1.45) < 3 * out[1] && out[1] > 0 && out[1] < 0.05,
             "alpha = 1.45 within 3 reported standard errors");
    GV_CHECK(fabs(out[2] - 1.1) < 3 * out[3] && out[3] > 0 && out[3] < 0.1,
             "beta = 1.1 within 3 reported standard errors");
    GV_CHECK(out[4] > 0.3 && out[4] < 2, "chi^2/dof near 1 for noise at the stated sems");
    for (size_t i = 0; i < n; i++) yv[i] = 0.3 * pow(x[i], 1.45) * pow(N[i], -1.1);
    GV_CHECK(haff_paper_fit_scaling(x, N, yv, s, n, out) == 0, "the exact fit runs");
    gv_check_close(out[0], 1.45, 1e-10, 0, "exact data: alpha");
    gv_check_close(out[2], 1.1, 1e-10, 0, "exact data: beta");
    GV_CHECK(haff_paper_fit_scaling(x, N, yv, s, 3, out) != 0, "3 points: refused");
}

int main(void)
{
    gv_init();
    test_tmax();
    test_scaling();
    return gv_test_summary("test_paper");
}
