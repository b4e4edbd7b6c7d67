/* test_md_observe.c: the cell statistics (paper Eqs. defrho, defavg, defvel, defgrt) on a
 * hand-built configuration whose answers are computed here from the definitions, the two
 * temperature definitions, y_cm and y_center.
 *
 * Three particles (radii 0.1, 0.08, 0.12; sphere mass), cells of h = 0.2 in a box W = 1:
 * particles 0 and 1 in cell [0, 0.2), particle 2 alone in [0.4, 0.6); two samples with
 * different velocities and the same positions. Expected values:
 *  pooled T = (1/2) sum_c [S(m v_c^2)/S(m) - (S(m v_c)/S(m))^2] over both samples;
 *  snapshot T = mean over the two samples of the same expression per sample;
 *  a cell with one particle has snapshot T = 0 but pooled T = its velocity variance.
 * test_empty_samples: four samples in which cells are empty in some samples (T_snapshot over
 * the occupied samples only, their count, rho over all samples, never-occupied cells).
 */
#include "gv_util.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gv_test.h"
#include "md_test_util.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Mass-weighted (1/2)(var vx + var vy) of n particles. */
static double temp_of(const double *m, const double *vx, const double *vy, int n)
{
    double sm = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
    for (int i = 0; i < n; i++) {
        sm += m[i];
        sx += m[i] * vx[i];
        sy += m[i] * vy[i];
        sxx += m[i] * vx[i] * vx[i];
        syy += m[i] * vy[i] * vy[i];
    }
    return 0.5 * (sxx / sm - (sx / sm) * (sx / sm) + syy / sm - (sy / sm) * (sy / sm));
}

/* Fields of two samples of three particles against the definitions. */
static void test_cells(void)
{
    md_params p = test_params(3);
    p.width = 1;
    p.cell_h = 0.2;
    p.profile_top = 2;
    md_system *sys = md_system_alloc(&p);
    md_observer ob;
    int rc = md_observer_init(&ob, &p);
    GV_CHECK(sys && rc == 0, "alloc");
    if (!sys || rc) return;
    const double r[3] = {0.1, 0.08, 0.12}, y[3] = {0.05, 0.15, 0.45};
    const double vx[2][3] = {{1, 3, 5}, {-1, 2, 4}}, vy[2][3] = {{2, -1, 5}, {0, 2, 6}};
    for (int i = 0; i < 3; i++) {
        md_system_set_particle(sys, (size_t)i, r[i]);
        sys->x[i] = 0.2 + 0.3 * i;
        sys->y[i] = y[i];
    }
    GV_CHECK(ob.k_first == 0 && ob.ncell == 10, "cells [0, 2) of 0.2 with A = 0");
    for (int s = 0; s < 2; s++) {
        for (int i = 0; i < 3; i++) {
            sys->vx[i] = vx[s][i];
            sys->vy[i] = vy[s][i];
        }
        md_observer_sample(&ob, sys);
    }
    double rho[10], fvx[10], fvy[10], T[10], Ts[10];
    md_observer_fields(&ob, &p, rho, fvx, fvy, T, Ts);

    double m[3] = {sys->m[0], sys->m[1], sys->m[2]};
    gv_check_close(m[1], 0.5 * 4.0 / 3.0 * M_PI * 0.08 * 0.08 * 0.08, 1e-15, 0, "sphere mass");
    /* cell 0: pooled over the 4 particle-samples */
    double pm[4] = {m[0], m[1], m[0], m[1]};
    double pvx[4] = {vx[0][0], vx[0][1], vx[1][0], vx[1][1]};
    double pvy[4] = {vy[0][0], vy[0][1], vy[1][0], vy[1][1]};
    double T_pool = temp_of(pm, pvx, pvy, 4);
    double T_snap = 0.5 * (temp_of(m, vx[0], vy[0], 2) + temp_of(m, vx[1], vy[1], 2));
    double sm = 2 * (m[0] + m[1]);
    double ux = (m[0] * (1 - 1) + m[1] * (3 + 2)) / sm;
    gv_check_close(rho[0], M_PI * (0.01 + 0.0064) / (1 * 0.2), 1e-14, 0, "rho = sum pi r^2/(W h)");
    gv_check_close(fvx[0], ux, 1e-14, 0, "mass-weighted vx, pooled");
    gv_check_close(T[0], T_pool, 1e-13, 0, "pooled T of cell 0");
    gv_check_close(Ts[0], T_snap, 1e-13, 0, "snapshot T of cell 0");
    GV_CHECK(Ts[0] < T[0], "snapshot T below pooled T here (between-sample variance)");
    /* cell 2: one particle */
    gv_check_close(Ts[2], 0, 0, 1e-14, "single particle: snapshot T = 0");
    double T2 = 0.5 * (0.5 * (25 + 16) - 4.5 * 4.5 + 0.5 * (25 + 36) - 5.5 * 5.5);
    gv_check_close(T[2], T2, 1e-13, 0, "single particle: pooled T = its velocity variance");
    gv_check_close(rho[2], M_PI * 0.0144 / 0.2, 1e-14, 0, "rho of cell 2");
    /* empty cells */
    GV_CHECK(rho[1] == 0 && isnan(T[1]) && isnan(Ts[1]) && isnan(fvx[1]), "empty cell");
    /* y_cm, y_center (the (N/2)-th = 1st lowest of 3) */
    double ycm = (m[0] * 0.05 + m[1] * 0.15 + m[2] * 0.45) / (m[0] + m[1] + m[2]);
    gv_check_close(ob.sum_ycm / 2, ycm, 1e-14, 0, "mass-weighted y_cm");
    gv_check_close(ob.sum_ycenter / 2, 0.05, 0, 0, "y_center for N = 3");
    md_observer_free(&ob);
    md_system_free(sys);
}

/* Cells that are empty in some samples. Three particles (radii 0.1, 0.08, 0.12), cells of
 * h = 0.2 in W = 1, four samples with these cells (c0 = [0, 0.2), c1 = [0.2, 0.4), ...):
 *     sample 0: p0 c0, p1 c0, p2 c2        sample 2: p0 c1, p1 c1, p2 c3
 *     sample 1: p0 c0, p1 c1, p2 c2        sample 3: p0 c0, p1 c0, p2 c2
 * Expected, from the definitions (md.h): T_snapshot of a cell = the mean of Eq. (defgrt) over
 * the samples in which it holds a particle (a lone particle counts, with T = 0); the count of
 * those samples; rho = the area in the cell summed over samples / (W h * all 4 samples),
 * empty samples included; a cell never occupied (c5) has T = T_snapshot = NaN and rho = 0. */
static void test_empty_samples(void)
{
    md_params p = test_params(3);
    p.width = 1;
    p.cell_h = 0.2;
    p.profile_top = 2;
    md_system *sys = md_system_alloc(&p);
    md_observer ob;
    int rc = md_observer_init(&ob, &p);
    GV_CHECK(sys && rc == 0, "alloc");
    if (!sys || rc) {
        md_system_free(sys);
        return;
    }
    const double r[3] = {0.1, 0.08, 0.12};
    const double y[4][3] = {
        {0.05, 0.15, 0.45}, {0.05, 0.25, 0.45}, {0.25, 0.35, 0.65}, {0.05, 0.12, 0.45}};
    const double vx[4][3] = {{1, 3, 5}, {-2, 1, 4}, {0.5, -1.5, 2}, {2, -1, 6}};
    const double vy[4][3] = {{2, -1, 5}, {1, 3, 6}, {-2, 2.5, 1}, {0, 4, 5}};
    for (int i = 0; i < 3; i++) {
        md_system_set_particle(sys, (size_t)i, r[i]);
        sys->x[i] = 0.2 + 0.3 * i;
    }
    for (int s = 0; s < 4; s++) {
        for (int i = 0; i < 3; i++) {
            sys->y[i] = y[s][i];
            sys->vx[i] = vx[s][i];
            sys->vy[i] = vy[s][i];
        }
        md_observer_sample(&ob, sys);
    }
    double rho[10], fvx[10], fvy[10], T[10], Ts[10];
    md_observer_fields(&ob, &p, rho, fvx, fvy, T, Ts);
    const double m[3] = {sys->m[0], sys->m[1], sys->m[2]};
    GV_CHECK(ob.samples == 4 && ob.outside == 0, "4 samples, none outside the cells");

    /* c0: samples 0 and 3 hold p0, p1; sample 1 p0 alone (T = 0); sample 2 nothing */
    double t0 = temp_of(m, vx[0], vy[0], 2), t3 = temp_of(m, vx[3], vy[3], 2);
    GV_CHECK(ob.tsnap_n[0] == 3, "c0 occupied in 3 of 4 samples");
    gv_check_close(Ts[0], (t0 + 0 + t3) / 3, 1e-13, 0,
                   "c0: T_snapshot = mean over the 3 occupied samples");
    double pm[5] = {m[0], m[1], m[0], m[0], m[1]};
    double pvx[5] = {vx[0][0], vx[0][1], vx[1][0], vx[3][0], vx[3][1]};
    double pvy[5] = {vy[0][0], vy[0][1], vy[1][0], vy[3][0], vy[3][1]};
    gv_check_close(T[0], temp_of(pm, pvx, pvy, 5), 1e-13, 0,
                   "c0: pooled T over its 5 particle-samples");
    double a0 = M_PI * r[0] * r[0], a1 = M_PI * r[1] * r[1], a2 = M_PI * r[2] * r[2];
    gv_check_close(rho[0], (2 * (a0 + a1) + a0) / (1 * 0.2 * 4), 1e-14, 0,
                   "c0: rho averaged over all 4 samples (the empty one included)");
    /* c1: sample 1 p1 alone, sample 2 p0 and p1 */
    double m01[2] = {m[0], m[1]};
    GV_CHECK(ob.tsnap_n[1] == 2, "c1 occupied in 2 of 4 samples");
    gv_check_close(Ts[1], (0 + temp_of(m01, vx[2], vy[2], 2)) / 2, 1e-13, 0,
                   "c1: T_snapshot = mean over its 2 samples, the lone particle's 0 included");
    gv_check_close(rho[1], (a1 + a0 + a1) / (0.2 * 4), 1e-14, 0, "c1: rho over all 4 samples");
    /* c2: p2 alone in samples 0, 1, 3: T_snapshot 0, pooled T its velocity variance */
    double m2[3] = {m[2], m[2], m[2]}, v2x[3] = {vx[0][2], vx[1][2], vx[3][2]},
           v2y[3] = {vy[0][2], vy[1][2], vy[3][2]};
    GV_CHECK(ob.tsnap_n[2] == 3, "c2 occupied in 3 of 4 samples");
    gv_check_close(Ts[2], 0, 0, 1e-13,
                   "c2: a lone particle in every occupied sample: T_snapshot = 0");
    gv_check_close(T[2], temp_of(m2, v2x, v2y, 3), 1e-13, 0,
                   "c2: pooled T = p2's velocity variance");
    gv_check_close(rho[2], 3 * a2 / (0.2 * 4), 1e-14, 0, "c2: rho = 3/4 of one particle's");
    /* c3: one sample, one particle */
    GV_CHECK(ob.tsnap_n[3] == 1, "c3 occupied in 1 of 4 samples");
    gv_check_close(Ts[3], 0, 0, 1e-13, "c3: one sample of one particle: T_snapshot = 0");
    gv_check_close(T[3], 0, 0, 1e-13, "c3: one sample of one particle: pooled T = 0");
    gv_check_close(rho[3], a2 / (0.2 * 4), 1e-14, 0, "c3: rho = 1/4 of one particle's");
    gv_check_close(fvx[3], vx[2][2], 1e-15, 0, "c3: vx = the particle's");
    /* c4 .. c9: never occupied */
    int empty_ok = 1;
    for (int c = 4; c < 10; c++)
        empty_ok &= rho[c] == 0 && isnan(T[c]) && isnan(Ts[c]) && isnan(fvx[c]) && isnan(fvy[c]) &&
                    ob.tsnap_n[c] == 0;
    GV_CHECK(empty_ok, "never-occupied cells: rho = 0, T = T_snapshot = vx = vy = NaN, count 0");
    md_observer_free(&ob);
    md_system_free(sys);
}

/* y_center against a full sort for N = 50 and 51 pseudo-random heights. */
static void test_ycenter(void)
{
    for (long n = 50; n <= 51; n++) {
        md_params p = test_params(n);
        md_system *sys = md_system_alloc(&p);
        double *scratch = malloc((size_t)n * sizeof *scratch);
        double *sorted = malloc((size_t)n * sizeof *sorted);
        if (!sys || !scratch || !sorted) {
            GV_CHECK(0, "alloc");
            md_system_free(sys);
            free(scratch);
            free(sorted);
            return;
        }
        unsigned long s = 12345;
        for (long i = 0; i < n; i++) {
            s = s * 6364136223846793005ul + 1442695040888963407ul;
            sys->y[i] = (double)(s >> 11) / 9007199254740992.0;
            sys->y[i] = i % 7 == 0 ? 0.5 : sys->y[i]; /* ties */
            sorted[i] = sys->y[i];
        }
        for (long a = 1; a < n; a++)
            for (long b = a; b > 0 && sorted[b - 1] > sorted[b]; b--) {
                double t = sorted[b];
                sorted[b] = sorted[b - 1];
                sorted[b - 1] = t;
            }
        char what[64];
        snprintf(what, sizeof what, "y_center = sorted[N/2 - 1] for N = %ld", n);
        GV_CHECK(md_ycenter(sys, scratch) == sorted[n / 2 - 1], what);
        md_system_free(sys);
        free(scratch);
        free(sorted);
    }
}

/* Runs the observer checks. */
int main(void)
{
    gv_init();
    test_cells();
    test_empty_samples();
    test_ycenter();
    return gv_test_summary("test_md_observe");
}
