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
    double rho[10], fvx[10], fvy[10], T[10], Ts[10], Ti[10];
    md_observer_fields(&ob, &p, MD_FRAME_LAB, rho, fvx, fvy, T, Ts, Ti);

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
    double rho[10], fvx[10], fvy[10], T[10], Ts[10], Ti[10];
    md_observer_fields(&ob, &p, MD_FRAME_LAB, rho, fvx, fvy, T, Ts, Ti);
    const double m[3] = {sys->m[0], sys->m[1], sys->m[2]};
    GV_CHECK(ob.samples == 4 && ob.lab.outside == 0, "4 samples, none outside the cells");

    /* c0: samples 0 and 3 hold p0, p1; sample 1 p0 alone (T = 0); sample 2 nothing */
    double t0 = temp_of(m, vx[0], vy[0], 2), t3 = temp_of(m, vx[3], vy[3], 2);
    GV_CHECK(ob.lab.tsnap_n[0] == 3, "c0 occupied in 3 of 4 samples");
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
    GV_CHECK(ob.lab.tsnap_n[1] == 2, "c1 occupied in 2 of 4 samples");
    gv_check_close(Ts[1], (0 + temp_of(m01, vx[2], vy[2], 2)) / 2, 1e-13, 0,
                   "c1: T_snapshot = mean over its 2 samples, the lone particle's 0 included");
    gv_check_close(rho[1], (a1 + a0 + a1) / (0.2 * 4), 1e-14, 0, "c1: rho over all 4 samples");
    /* c2: p2 alone in samples 0, 1, 3: T_snapshot 0, pooled T its velocity variance */
    double m2[3] = {m[2], m[2], m[2]}, v2x[3] = {vx[0][2], vx[1][2], vx[3][2]},
           v2y[3] = {vy[0][2], vy[1][2], vy[3][2]};
    GV_CHECK(ob.lab.tsnap_n[2] == 3, "c2 occupied in 3 of 4 samples");
    gv_check_close(Ts[2], 0, 0, 1e-13,
                   "c2: a lone particle in every occupied sample: T_snapshot = 0");
    gv_check_close(T[2], temp_of(m2, v2x, v2y, 3), 1e-13, 0,
                   "c2: pooled T = p2's velocity variance");
    gv_check_close(rho[2], 3 * a2 / (0.2 * 4), 1e-14, 0, "c2: rho = 3/4 of one particle's");
    /* c3: one sample, one particle */
    GV_CHECK(ob.lab.tsnap_n[3] == 1, "c3 occupied in 1 of 4 samples");
    gv_check_close(Ts[3], 0, 0, 1e-13, "c3: one sample of one particle: T_snapshot = 0");
    gv_check_close(T[3], 0, 0, 1e-13, "c3: one sample of one particle: pooled T = 0");
    gv_check_close(rho[3], a2 / (0.2 * 4), 1e-14, 0, "c3: rho = 1/4 of one particle's");
    gv_check_close(fvx[3], vx[2][2], 1e-15, 0, "c3: vx = the particle's");
    /* c4 .. c9: never occupied */
    int empty_ok = 1;
    for (int c = 4; c < 10; c++)
        empty_ok &= rho[c] == 0 && isnan(T[c]) && isnan(Ts[c]) && isnan(fvx[c]) && isnan(fvy[c]) &&
                    ob.lab.tsnap_n[c] == 0;
    GV_CHECK(empty_ok, "never-occupied cells: rho = 0, T = T_snapshot = vx = vy = NaN, count 0");
    md_observer_free(&ob);
    md_system_free(sys);
}

/* The plate frame and the internal temperature on a hand-built vibrating system.
 * A = 0.05, f = 50, phase_bins = 4, cells of h = 0.2 (lab cells from k = -1), two samples in
 * each quarter of the cycle (phases 1/8 and 3/8 of the bin's width ahead of its start). Particles
 * 0 and 1 ride on the plate (y = y_b(t) + 0.1, 0.15; vy = v_b(t) + thermal part), particle 2
 * sits still at lab height 0.21. Expected, from the definitions (md_observe.c):
 *  lab frame: cell 0 holds particles 0 and 1 at every sample; pooled T over their 16
 *    particle-samples with lab velocities; T_internal = sum over bins of (bin mass) x (pooled T
 *    of the bin's 4 particle-samples) / total mass;
 *  plate frame: the same particles with vy - v_b(t); particle 2 at y' = 0.21 - y_b(t), in cell
 *    floor(y'/h) (cell 0 when the plate is above 0.01).
 * The coherent plate motion (V = 2 pi A f = 15.7 cm/s) dominates the lab pooled T of cell 0;
 * the internal and plate-frame temperatures hold only the thermal part. */
static void test_plate_internal(void)
{
    md_params p = test_params(3);
    p.width = 1;
    p.cell_h = 0.2;
    p.profile_top = 2;
    p.amp = 0.05;
    p.freq = 50;
    p.phase_bins = 4;
    md_system *sys = md_system_alloc(&p);
    md_observer ob;
    int rc = md_observer_init(&ob, &p);
    GV_CHECK(sys && rc == 0, "alloc");
    if (!sys || rc) {
        md_system_free(sys);
        return;
    }
    GV_CHECK(ob.k_first == -1 && ob.nphase == 4, "lab cells from k = -1; 4 phase bins");
    const double r[3] = {0.1, 0.08, 0.12};
    for (int i = 0; i < 3; i++) {
        md_system_set_particle(sys, (size_t)i, r[i]);
        sys->x[i] = 0.2 + 0.3 * i;
    }
    md_system_start_vibration(sys); /* t_vib0 = 0 */
    const double w = 2 * M_PI * p.freq;
    /* thermal velocities of particles 0 and 1 at sample s (8 samples) */
    const double dvx[8][2] = {{1, -2}, {3, 0.5}, {-1, 2}, {0, 1}, {2, -3}, {-1.5, 1}, {0.5, 0.5}, {4, -1}};
    const double dvy[8][2] = {{0.5, -1}, {2, 1}, {-2, 0}, {1, 3}, {-1, 1}, {0, -2}, {3, 1}, {-0.5, 0.5}};
    double m[3], lvx[8][2], lvy[8][2], pvy[8][2];
    int cell2[8];
    for (int s = 0; s < 8; s++) {
        int b = s / 2;
        double t = (b + (s % 2 ? 0.75 : 0.25)) / (4 * p.freq); /* inside bin b */
        sys->t = t;
        double yb = p.amp * sin(w * t), vb = p.amp * w * cos(w * t);
        sys->y[0] = yb + 0.1;
        sys->y[1] = yb + 0.15;
        sys->y[2] = 0.21;
        for (int i = 0; i < 2; i++) {
            sys->vx[i] = lvx[s][i] = dvx[s][i];
            sys->vy[i] = lvy[s][i] = vb + dvy[s][i];
            pvy[s][i] = dvy[s][i];
        }
        sys->vx[2] = sys->vy[2] = 0;
        cell2[s] = (int)floor((0.21 - yb) / 0.2);
        md_observer_sample(&ob, sys);
    }
    for (int i = 0; i < 3; i++) m[i] = sys->m[i];
    size_t nc = ob.ncell;
    double rho[16], fvx[16], fvy[16], T[16], Ts[16], Ti[16];
    double prho[16], pfvx[16], pfvy[16], pT[16], pTs[16], pTi[16];
    GV_CHECK(nc <= 16, "cells fit");
    if (nc > 16) goto done;
    md_observer_fields(&ob, &p, MD_FRAME_LAB, rho, fvx, fvy, T, Ts, Ti);
    md_observer_fields(&ob, &p, MD_FRAME_PLATE, prho, pfvx, pfvy, pT, pTs, pTi);
    /* expected values: the particle-samples of cell 0 in each frame (particle 2 joins the
     * plate frame's when the plate is above 0.01, with velocity (0, -v_b)), pooled and per
     * bin; and the coherent part (1/2) sum_b (M_b/M) |u_b - u|^2, which must be the
     * difference of the pooled and the internal T */
    double am[2][24], ax[2][24], ay[2][24];
    int nb[2][4] = {{0}}, n[2] = {0, 0};
    for (int s = 0; s < 8; s++) {
        double t = (s / 2 + (s % 2 ? 0.75 : 0.25)) / (4 * p.freq);
        double vb = p.amp * w * cos(w * t);
        for (int i = 0; i < 3; i++)
            for (int f = 0; f < 2; f++) {
                if (i == 2 && (f == 0 || cell2[s] != 0)) continue;
                am[f][n[f]] = m[i];
                ax[f][n[f]] = i < 2 ? lvx[s][i] : 0;
                ay[f][n[f]] = i < 2 ? (f ? pvy[s][i] : lvy[s][i]) : -vb;
                n[f]++;
                nb[f][s / 2]++;
            }
    }
    double Tp[2], Tint[2], coh[2];
    for (int f = 0; f < 2; f++) {
        Tp[f] = temp_of(am[f], ax[f], ay[f], n[f]);
        double M = 0, Mx = 0, My = 0, ub[4][3];
        for (int k = 0; k < n[f]; k++) {
            M += am[f][k];
            Mx += am[f][k] * ax[f][k];
            My += am[f][k] * ay[f][k];
        }
        Tint[f] = coh[f] = 0;
        for (int bb = 0, k0 = 0; bb < 4; k0 += nb[f][bb], bb++) {
            double mb = 0, mx = 0, my = 0;
            for (int k = k0; k < k0 + nb[f][bb]; k++) {
                mb += am[f][k];
                mx += am[f][k] * ax[f][k];
                my += am[f][k] * ay[f][k];
            }
            ub[bb][0] = mb;
            ub[bb][1] = mx / mb;
            ub[bb][2] = my / mb;
            Tint[f] += mb * temp_of(am[f] + k0, ax[f] + k0, ay[f] + k0, nb[f][bb]);
        }
        Tint[f] /= M;
        for (int bb = 0; bb < 4; bb++) {
            double dx = ub[bb][1] - Mx / M, dy = ub[bb][2] - My / M;
            coh[f] += 0.5 * ub[bb][0] / M * (dx * dx + dy * dy);
        }
    }
    size_t c0 = 1; /* array index of the cell [0, h): k_first = -1 */
    gv_check_close(T[c0], Tp[0], 1e-12, 0, "lab frame: pooled T of the riding layer");
    gv_check_close(Ti[c0], Tint[0], 1e-12, 0, "lab frame: internal T, per phase bin");
    gv_check_close(pT[c0], Tp[1], 1e-12, 0, "plate frame: pooled T with v - v_b");
    gv_check_close(pTi[c0], Tint[1], 1e-12, 0, "plate frame: internal T");
    gv_check_close(T[c0] - Ti[c0], coh[0], 1e-10, 0,
                   "lab: pooled - internal = the kinetic energy of the bins' mean motion");
    gv_check_close(pT[c0] - pTi[c0], coh[1], 1e-10, 0, "plate: the same identity");
    const double V = p.amp * w;
    GV_CHECK(coh[0] > 0.8 * V * V / 4,
             "lab: the bins' mean motion carries most of the plate's V^2/4 (4 bins)");
    /* particle 2 (area a2): lab cell k = 1 always; plate cell from y' = 0.21 - y_b */
    double a01 = M_PI * (r[0] * r[0] + r[1] * r[1]), a2 = M_PI * r[2] * r[2];
    gv_check_close(rho[c0], a01 / 0.2, 1e-13, 0, "lab rho of cell 0: particles 0 and 1");
    gv_check_close(rho[c0 + 1], a2 / 0.2, 1e-13, 0, "lab rho of cell 1: particle 2");
    double n0 = 0, n1 = 0;
    for (int s = 0; s < 8; s++) {
        n0 += cell2[s] == 0;
        n1 += cell2[s] == 1;
    }
    GV_CHECK(n0 > 0 && n1 > 0 && n0 + n1 == 8, "particle 2 visits plate cells 0 and 1");
    gv_check_close(prho[c0], (a01 * 8 + a2 * n0) / (0.2 * 8), 1e-13, 0,
                   "plate rho of cell 0: the riding pair plus particle 2 when the plate is high");
    gv_check_close(prho[c0 + 1], a2 * n1 / (0.2 * 8), 1e-13, 0, "plate rho of cell 1");
    GV_CHECK(prho[0] == 0 && isnan(pT[0]), "plate frame: nothing below the plate");
    GV_CHECK(ob.plate.outside == 0 && ob.lab.outside == 0, "nothing outside the cells");
done:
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
    test_plate_internal();
    test_ycenter();
    return gv_test_summary("test_md_observe");
}
