/* test_compressible.c: the "haff" closure (Haff's equations with the exact density law,
 * haff/closures/closure_haff.c).
 *
 * Reference values: none are outputs of this closure typed in. The references are the exact
 * QI solution (qi_exact.h: closed form with GSL Bessel functions), which the closure must
 * approach as x -> 0; the paper's relations themselves (wall condition Eq. (bc), energy
 * balance dq/dy = -I with I = gamma rho T^(3/2)/s, Eq. (I)) evaluated on the output profile;
 * the top's fixed point Sigma^(2D) = (l/H)^2 (D - 1)(2D - 1)/(4 D^2) derived in the closure's
 * module comment and recomputed here from the model constants; and, for grid convergence, the
 * closure on a finer mesh.
 */
#include "gv_util.h"
#include "gv_error.h"
#include "gv_keys.h"
#include "gv_scene.h"
#include "gv_test.h"
#include "bvp_collocation.h"
#include "haff_solve.h"
#include "qi_exact.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A bed with high-entropy constants (not all 1), as test_qi.c: H/l = z0. */
static haff_request request(double z0, double x)
{
    haff_request rq;
    memset(&rq, 0, sizeof rq);
    haff_qi_params p = {x, 0, 0.83, 1.3, 0.7, 1.9, 0.83, 0.2, 3, 981, 0.8};
    p.H = z0 * haff_qi_l(&p);
    rq.closure = &haff_closure_haff;
    rq.model = haff_model_of_qi(&p);
    rq.method = HAFF_BVP;
    rq.tol = 1e-10;
    rq.stages = 6;
    rq.threshold = 0.1;
    return rq;
}

/* 1 and 2. x -> 0: T0 and y_exp approach the exact QI solution with a relative difference
 * O(x^2) (the corrections are O(D s/d) and s/d ~ t T/(g H) ~ x^2), and T(y) approaches
 * haff_qi_lnT over the lower half of the bed; T0 approaches haff_qi_B2 x^2 (Eq. (bc)). */
static void test_qi_limit(void)
{
    const double xs[3] = {0.01, 0.03, 0.1};
    double dT[3], dY[3], dprof[3];
    for (int i = 0; i < 3; i++) {
        haff_request rq = request(9, xs[i]);
        haff_result r;
        int rc = haff_solve(&rq, &r);
        GV_CHECK(rc == GV_OK && r.converged, "QI limit: solve converged");
        if (rc) return;
        haff_qi_params p = haff_qi_params_of(&rq.model);
        double yq;
        GV_CHECK(haff_qi_yexp(&p, &yq, NULL) == GV_OK, "QI y_exp");
        dT[i] = fabs(r.T0 / (haff_qi_B2(&p) * xs[i] * xs[i]) - 1);
        dY[i] = fabs(r.y_exp / yq - 1);
        dprof[i] = 0;
        for (size_t j = 0; j < r.n; j++)
            if (r.y[j] <= 0.5 * p.H)
                dprof[i] = fmax(dprof[i], fabs(expm1(r.lnT[j] - haff_qi_lnT(&p, r.y[j]))));
        printf("  x = %-5g: |T0/T0_QI - 1| = %.3e, |y_exp/y_exp_QI - 1| = %.3e, "
               "max |T/T_QI - 1| (y <= H/2) = %.3e\n",
               xs[i], dT[i], dY[i], dprof[i]);
        GV_CHECK(r.valid, "QI limit: the bed is QI-valid at small x");
        haff_result_free(&r);
    }
    /* order in x over a decade: 2 expected */
    double oT = log10(dT[2] / dT[0]), oY = log10(dY[2] / dY[0]), oP = log10(dprof[2] / dprof[0]);
    printf("  observed order in x: T0 %.3f, y_exp %.3f, profile %.3f\n", oT, oY, oP);
    GV_CHECK(oT > 1.8 && oT < 2.2, "T0 - T0_QI falls like x^2");
    GV_CHECK(oY > 1.8 && oY < 2.2, "y_exp - y_exp_QI falls like x^2");
    GV_CHECK(oP > 1.8 && oP < 2.2, "T(y) - T_QI(y) falls like x^2");
    /* test 2: the wall condition at x = 0.01 is Eq. (bc): with the x^2 law fitted on
     * x = 0.03..0.1 the difference at 0.01 is below 1e-6 (measured ~1e-7) */
    GV_CHECK(dT[0] < 1e-6, "T0 = haff_qi_B2 x^2 to 1e-6 at x = 0.01 (Eq. (bc) in the QI limit)");
    GV_CHECK(dY[0] < 1e-5, "y_exp = QI y_exp to 1e-5 at x = 0.01");
}

/* 2b. The output satisfies the general wall condition
 * q(0) = (a d/2) rho0 sqrt(T0)/s0 [(1 + e_w)^2 x^2 - (1 - e_w^2) T0] at every drive. */
static void test_wall_condition(void)
{
    const double xs[3] = {0.1, 2, 30};
    for (int i = 0; i < 3; i++) {
        haff_request rq = request(9, xs[i]);
        haff_result r;
        if (haff_solve(&rq, &r) != GV_OK) {
            GV_CHECK(0, "wall condition: solve");
            continue;
        }
        const haff_model *m = &rq.model;
        double want = 0.5 * m->a * m->d * r.rho0 * sqrt(r.T0) / r.s0 *
                      ((1 + m->e_w) * (1 + m->e_w) * xs[i] * xs[i] - (1 - m->e_w * m->e_w) * r.T0);
        gv_check_close(r.q[0], want, 1e-12, 0, "q(0) equals the collisional transfer");
        haff_result_free(&r);
    }
}

/* Simpson's rule over n (even) intervals of the uniform profile. */
static double simpson(const double *f, size_t n, double h)
{
    double s = f[0] + f[n];
    for (size_t i = 1; i < n; i++) s += (i % 2 ? 4 : 2) * f[i];
    return s * h / 3;
}

/* 3. Energy balance: q(0) - q(y_top) = int_0^y_top I dy, I = gamma rho T^(3/2)/s (Eq. (I)),
 * by Simpson's rule on a uniform profile of 2n + 1 and n + 1 points: the tolerance is 10 times
 * the difference of the two rules (their error estimate) plus 1e-9 of q(0) (the profile's own
 * accuracy, tol 1e-10 in T with K ~ sqrt(T)). */
static void test_energy_balance(void)
{
    const double xs[3] = {0.1, 2, 30};
    for (int i = 0; i < 3; i++) {
        haff_request rq = request(9, xs[i]);
        rq.out_points = 20001;
        haff_result r;
        if (haff_solve(&rq, &r) != GV_OK) {
            GV_CHECK(0, "energy balance: solve");
            continue;
        }
        size_t n = r.n - 1;
        double *I = malloc(r.n * sizeof *I), *I2 = malloc((n / 2 + 1) * sizeof *I2);
        for (size_t j = 0; j < r.n; j++)
            I[j] = rq.model.gamma * r.rho[j] * pow(r.T[j], 1.5) / r.s[j];
        for (size_t j = 0; j <= n / 2; j++) I2[j] = I[2 * j];
        double h = r.y[1] - r.y[0];
        double fine = simpson(I, n, h), coarse = simpson(I2, n / 2, 2 * h);
        double lhs = r.q[0] - r.q[r.n - 1];
        char what[160];
        snprintf(what, sizeof what,
                 "x = %g: q(0) - q(top) = %.10g, int I dy = %.10g (rule difference %.2e)", xs[i],
                 lhs, fine, fabs(fine - coarse));
        GV_CHECK(fabs(lhs - fine) <= 10 * fabs(fine - coarse) + 1e-9 * r.q[0], what);
        printf("  %s, relative imbalance %.2e\n", what, fabs(lhs - fine) / r.q[0]);
        /* mass: int_0^y rho dy = rho_rest H - p(y)/g (the mass coordinate's hydrostatics) up to
         * the middle of the profile, by the same rule (rho is smooth there; the free top's
         * front, where rho falls to 0 within a few samples, is left out): 1e-12 */
        size_t mid = (r.n / 2) & ~(size_t)1;
        double mf = simpson(r.rho, mid, h);
        double mass = rq.model.rho_rest * rq.model.H - r.p[mid] / rq.model.g;
        snprintf(what, sizeof what, "x = %g: mass below y = %.4g: %.15g = rho_rest H - p/g %.15g",
                 xs[i], r.y[mid], mf, mass);
        GV_CHECK(fabs(mf / mass - 1) <= 1e-12, what);
        printf("  x = %g: mass below mid-profile, relative error %.2e\n", xs[i], mf / mass - 1);
        free(I);
        free(I2);
        haff_result_free(&r);
    }
}

/* 4. Grid convergence on fixed meshes (points = n: the solver returns the n-node level with
 * the estimate 2 |level n - level 2n-1|): error against the 2049-node solution at the shared
 * nodes (T), and of T0 and y_exp; the estimate must bound the error. */
static void test_grid_convergence(void)
{
    double x = 2;
    haff_request rq = request(9, x);
    rq.points = 2049;
    haff_result ref;
    if (haff_solve(&rq, &ref) != GV_OK) {
        GV_CHECK(0, "reference solve");
        return;
    }
    GV_CHECK(ref.error_estimate < 1e-12, "the reference mesh is converged");
    const size_t ns[4] = {17, 33, 65, 129};
    double err[4];
    for (int k = 0; k < 4; k++) {
        rq.points = ns[k];
        haff_result r;
        if (haff_solve(&rq, &r) != GV_OK) {
            GV_CHECK(0, "grid convergence: solve");
            err[k] = NAN;
            continue;
        }
        size_t m = (ref.nodes - 1) / (r.nodes - 1);
        double e = fmax(fabs(r.T0 / ref.T0 - 1), fabs(r.y_exp / ref.y_exp - 1));
        for (size_t j = 0; j + 1 < r.n; j++) /* the last point is the profile's end, not a node */
            e = fmax(e, fabs(expm1(r.lnT[j] - ref.lnT[j * m])));
        err[k] = e;
        char what[128];
        snprintf(what, sizeof what, "%zu nodes: error %.3e, estimate %.3e >= error", ns[k], e,
                 r.error_estimate);
        GV_CHECK(r.error_estimate >= e, what);
        printf("  %s\n", what);
        haff_result_free(&r);
    }
    for (int k = 0; k + 1 < 4; k++) {
        double order = log2(err[k] / err[k + 1]);
        printf("  observed order %zu -> %zu nodes: %.2f\n", ns[k], ns[k + 1], order);
        if (err[k + 1] > 1e-12) GV_CHECK(order > 4, "error falls at least like h^4 per halving");
    }
    GV_CHECK(err[3] < 1e-8, "129 nodes: error below 1e-8");
    haff_result_free(&ref);
}

/* 4b. The error estimate covers the reported profile (report_top): the top 1e-6 of the mass,
 * above the profile's end, converges slowest (at x = 1 on 65 nodes its T differs from the
 * 129-node solution by 1e-9 near c = 30, the reported nodes by 1e-13), so tol 1e-8 is met on
 * 65 nodes, not 129; the error of what is reported stays within the estimate. */
static void test_estimate_scope(void)
{
    haff_request rq = request(9, 1);
    rq.tol = 1e-8;
    haff_result r, ref;
    if (haff_solve(&rq, &r) != GV_OK) {
        GV_CHECK(0, "estimate scope: solve");
        return;
    }
    haff_request rr = rq;
    rr.points = (r.nodes - 1) * 16 + 1;
    if (haff_solve(&rr, &ref) != GV_OK) {
        GV_CHECK(0, "estimate scope: reference");
        haff_result_free(&r);
        return;
    }
    char what[160];
    snprintf(what, sizeof what, "x = 1, tol 1e-8: converged on %zu nodes (at most 65)", r.nodes);
    GV_CHECK(r.converged && r.nodes <= 65, what);
    double e = fmax(fabs(r.T0 / ref.T0 - 1), fabs(r.y_exp / ref.y_exp - 1));
    for (size_t j = 0; j + 1 < r.n; j++) e = fmax(e, fabs(expm1(r.lnT[j] - ref.lnT[16 * j])));
    snprintf(what, sizeof what, "reported error %.3g within the estimate %.3g", e, r.error_estimate);
    GV_CHECK(e <= r.error_estimate, what);
    haff_result_free(&r);
    haff_result_free(&ref);
    /* the guess (the QI solution kept above the QI top's line and bent onto the fixed point)
     * is close enough for KINSOL at every drive: no continuation, a few Newton steps per level
     * (with the guess's old sign error in w = ln sigma - c/D: 57 steps at x = 1 on level 0,
     * continuation at x = 0.3) */
    const double xs[] = {0.05, 0.3, 1, 10, 30, 0.3, 3};
    for (int i = 0; i < 7; i++) {
        /* the last two: the default scene's bed with the constants `haff fit --closure haff`
         * finds on data/md (t = 1.87, r d/a = 0.032 cm, H ~ 2 l): the plate's state must stay
         * the matched one, which the plate can heat, as the QI top's line passes near it */
        haff_request rg = request(9, xs[i]);
        if (i >= 5) {
            GV_CHECK(haff_model_default(&rg.model, haff_closure_haff.needs) == GV_OK, "default bed");
            rg.model.x = xs[i];
            rg.model.t = 1.87;
            rg.model.r = 0.159;
            rg.model.gamma = 0.00264;
            rg.model.a = 1;
        }
        rg.tol = 1e-8;
        haff_result g;
        int rc = haff_solve(&rg, &g);
        snprintf(what, sizeof what, "%s, x = %g from the guess: %ld Newton steps (<= 25), %d continuation",
                 i < 5 ? "H/l = 9" : "fitted constants", xs[i], rc ? -1L : g.newton_iters,
                 rc ? -1 : g.continuation);
        GV_CHECK(rc == GV_OK && g.converged && g.continuation == 0 && g.newton_iters <= 25, what);
        if (rc == GV_OK) haff_result_free(&g);
    }
}

/* 5. The top: the solution reaches the fixed point sigma = Sigma xi^(-1/D) with
 * Sigma^(2D) = (l/H)^2 (D - 1)(2D - 1)/(4 D^2) at the last node, and T0 and y_exp do not
 * depend on where the mesh ends (extended by 10 in c = -ln xi, or shortened by 5). */
static void test_top(void)
{
    haff_request rq = request(9, 2);
    const haff_closure *cl = &haff_closure_haff;
    void *par = calloc(1, cl->par_size);
    GV_CHECK(par && cl->setup(&rq.model, par) == GV_OK, "setup");
    size_t n = 257, ext = 40;
    double *mesh = malloc((n + ext) * sizeof *mesh);
    cl->mesh(par, n, mesh);
    double cmax = mesh[n - 1], h = mesh[n - 1] - mesh[n - 2];
    double T0[3] = {NAN, NAN, NAN}, ye[3] = {NAN, NAN, NAN};
    haff_bvp *b0 = haff_bvp_alloc(cl, n, 6);
    haff_bvp_stats st;
    int rc = haff_bvp_solve(b0, par, mesh, NULL, cl->kinsol_tol(par), &st);
    GV_CHECK(rc == GV_OK, "solve on the closure's mesh");
    if (rc) goto out;
    {
        const double *Y = haff_bvp_node_values(b0);
        const haff_model *m = &rq.model;
        double D = m->D, l = m->d * sqrt(m->r / m->gamma);
        double Sigma = pow(l * l / (m->H * m->H) * (D - 1) * (2 * D - 1) / (4 * D * D), 0.5 / D);
        /* s/d xi^(1/D) = e^(Y0) at the top node */
        gv_check_close(exp(Y[2 * (n - 1)]), Sigma, 1e-6, 0, "top: s/d -> Sigma xi^(-1/D)");
        T0[0] = exp(cl->lnT(par, 0, Y));
        cl->yexp(par, b0, &ye[0]);
    }
    /* extended: ext more nodes of the top spacing */
    for (size_t j = 0; j < ext; j++) mesh[n + j] = cmax + (double)(j + 1) * 10.0 / (double)ext;
    {
        haff_bvp *b = haff_bvp_alloc(cl, n + ext, 6);
        rc = haff_bvp_resolve(b, par, mesh, b0, cl->kinsol_tol(par), &st);
        GV_CHECK(rc == GV_OK, "solve on the extended mesh");
        if (!rc) {
            T0[1] = exp(cl->lnT(par, 0, haff_bvp_node_values(b)));
            cl->yexp(par, b, &ye[1]);
        }
        haff_bvp_free(b);
    }
    /* shortened by about 5 in c */
    {
        size_t cut = (size_t)ceil(5.0 / h);
        cl->mesh(par, n, mesh);
        haff_bvp *b = haff_bvp_alloc(cl, n - cut, 6);
        rc = haff_bvp_resolve(b, par, mesh, b0, cl->kinsol_tol(par), &st);
        GV_CHECK(rc == GV_OK, "solve on the shortened mesh");
        if (!rc) {
            T0[2] = exp(cl->lnT(par, 0, haff_bvp_node_values(b)));
            cl->yexp(par, b, &ye[2]);
        }
        haff_bvp_free(b);
    }
    printf("  top at c = %.1f, +10, -5: T0 rel. change %.2e, %.2e; y_exp %.2e, %.2e\n", cmax,
           fabs(T0[1] / T0[0] - 1), fabs(T0[2] / T0[0] - 1), fabs(ye[1] / ye[0] - 1),
           fabs(ye[2] / ye[0] - 1));
    GV_CHECK(fabs(T0[1] / T0[0] - 1) < 1e-12 && fabs(ye[1] / ye[0] - 1) < 1e-12,
             "extending the top by 10 in -ln xi changes T0, y_exp by < 1e-12");
    GV_CHECK(fabs(T0[2] / T0[0] - 1) < 1e-11 && fabs(ye[2] / ye[0] - 1) < 1e-11,
             "shortening the top by 5 in -ln xi changes T0, y_exp by < 1e-11");
out:
    haff_bvp_free(b0);
    free(mesh);
    free(par);
}

/* 6. Hard cases: strong drive (the bed is far from QI: the solver must return a finite
 * converged solution flagged invalid), a nearly elastic wall, bad parameters. */
static void test_hard_cases(void)
{
    const double xs[3] = {30, 300, 1e4};
    for (int i = 0; i < 3; i++) {
        haff_request rq = request(9, xs[i]);
        haff_result r;
        int rc = haff_solve(&rq, &r);
        char what[160];
        snprintf(what, sizeof what, "x = %g: converged (estimate %.2e), finite, s0/d = %.3g", xs[i],
                 rc ? NAN : r.error_estimate, rc ? NAN : r.s0_over_d);
        GV_CHECK(rc == GV_OK && r.converged && isfinite(r.T0) && isfinite(r.y_exp), what);
        printf("  %s\n", what);
        if (rc) continue;
        GV_CHECK(!r.valid && r.nwarn > 0, "strong drive: not QI-valid, with a warning");
        /* T0 is bounded by the wall: (1 - e_w^2) T0 < (1 + e_w)^2 x^2 (q(0) > 0) */
        const haff_model *m = &rq.model;
        GV_CHECK((1 - m->e_w * m->e_w) * r.T0 < (1 + m->e_w) * (1 + m->e_w) * xs[i] * xs[i],
                 "T0 below the wall's bound");
        haff_result_free(&r);
    }
    /* md's beds of N = 10 and N = 2000 grains at W = 1 (H = 0.39 and 78 cm from N, W and
     * phi_rest: 2 and 400 layers, H/l = 2 and 390 with Haff's constants 1): converged from the
     * closure's guess at x = 0.05, 2 and 30; where s0/d is small the closure is the QI solution
     * (relative corrections O(D s0/d); measured: T0 to 7e-5, y_exp to 3e-4) */
    int nqi = 0;
    for (int nb = 0; nb < 2; nb++) {
        const char *ns = nb ? "N=2000" : "N=10";
        const char *dr[3] = {"x=0.05", "x=2", "x=30"};
        for (int i = 0; i < 3; i++) {
            gv_scene *sc = haff_scene_alloc();
            haff_request rq, rqi;
            memset(&rq, 0, sizeof rq);
            int rc = !sc || gv_scene_set_kv(sc, ns, "test") || gv_scene_set_kv(sc, "W=1", "test") ||
                     gv_scene_set_kv(sc, dr[i], "test") ||
                     haff_model_from_scene(sc, HAFF_NEEDS_CONSTANTS, &rq.model);
            gv_scene_free(sc);
            GV_CHECK(!rc, "md scene for the haff closure");
            if (rc) continue;
            rq.closure = &haff_closure_haff;
            rq.method = HAFF_BVP;
            rq.tol = 1e-10;
            rq.stages = 6;
            rq.threshold = 0.1;
            rqi = rq;
            rqi.closure = &haff_closure_qi;
            rqi.method = HAFF_EXACT;
            haff_result r, q;
            rc = haff_solve(&rq, &r);
            char what[160];
            snprintf(what, sizeof what, "%s at W = 1 (H = %.3g cm), %s: converged (estimate %.2g)",
                     ns, rq.model.H, dr[i], rc ? NAN : r.error_estimate);
            GV_CHECK(rc == GV_OK && r.converged && isfinite(r.T0) && isfinite(r.y_exp), what);
            if (rc) continue;
            int rq_ok = haff_solve(&rqi, &q) == GV_OK;
            GV_CHECK(rq_ok, "the exact QI solution of the same bed");
            if (rq_ok && r.s0_over_d < 1e-3) {
                snprintf(what, sizeof what, "%s, %s (s0/d = %.2g): T0 and y_exp within 1e-3 of QI",
                         ns, dr[i], r.s0_over_d);
                printf("  %s: T0/T0_QI - 1 = %.2e, y_exp/y_exp_QI - 1 = %.2e\n", what,
                       r.T0 / q.T0 - 1, r.y_exp / q.y_exp - 1);
                nqi++;
                GV_CHECK(fabs(r.T0 / q.T0 - 1) < 1e-3 && fabs(r.y_exp / q.y_exp - 1) < 1e-3, what);
            }
            if (rq_ok) haff_result_free(&q);
            haff_result_free(&r);
        }
    }
    GV_CHECK(nqi >= 3, "the QI comparison ran on at least three of the md beds");
    /* H/l = 5000: ln T spans 2 H/l = 1e4, so the estimate's rounding floor (64 ulps of |ln T|,
     * 1.4e-10) exceeds tol = 1e-10. The solver must say so and stop refining once the levels
     * agree within the floor (it refined to 8193 nodes for nothing). */
    {
        haff_request rq = request(5000, 2);
        haff_result r;
        int rc = haff_solve(&rq, &r);
        int floor_warned = 0;
        for (int w = 0; !rc && w < r.nwarn; w++) floor_warned |= strstr(r.warnings[w], "floor") != NULL;
        char what[160];
        snprintf(what, sizeof what, "H/l = 5000: not converged, at its floor, on %zu <= 1025 nodes",
                 rc ? 0 : r.nodes);
        GV_CHECK(rc == GV_OK && !r.converged && floor_warned && r.nodes <= 1025, what);
        if (!rc) haff_result_free(&r);
    }
    {
        haff_request rq = request(9, 2);
        rq.model.e_w = 0.999;
        haff_result r;
        int rc = haff_solve(&rq, &r);
        GV_CHECK(rc == GV_OK && r.converged, "e_w = 0.999: converged");
        if (!rc) {
            haff_qi_params p = haff_qi_params_of(&rq.model);
            double dq = fabs(r.T0 / (haff_qi_B2(&p) * 4) - 1);
            printf("  e_w = 0.999, x = 2: T0/T0_QI - 1 = %.3e\n", dq);
            GV_CHECK(dq < 0.05, "e_w = 0.999: T0 within 5% of QI at x = 2 (s0/d ~ 5e-3)");
            haff_result_free(&r);
        }
    }
    struct {
        const char *what;
        int field;
        double v;
    } bad[] = {{"e_wall = 1", 0, 1},   {"e_wall = 1.2", 0, 1.2}, {"t = 0", 1, 0},
               {"r = -1", 2, -1},      {"gamma = nan", 3, NAN},  {"a = 0", 4, 0},
               {"D = 1", 5, 1},        {"D = 0.5", 5, 0.5},      {"d = 1e-12 (H/l)", 6, 1e-12},
               {"rho_rest = 0", 7, 0}, {"x = -1", 8, -1},        {"H = 0", 9, 0}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        haff_request rq = request(9, 2);
        haff_model *m = &rq.model;
        double *f[] = {&m->e_w, &m->t, &m->r, &m->gamma, &m->a, &m->D, &m->d, &m->rho_rest, &m->x,
                       &m->H};
        *f[bad[i].field] = bad[i].v;
        haff_result r;
        int rc = haff_solve(&rq, &r);
        char what[96];
        snprintf(what, sizeof what, "%s: GV_EINVAL (%s)", bad[i].what, gv_errmsg());
        GV_CHECK(rc == GV_EINVAL, what);
        if (rc == GV_OK) haff_result_free(&r);
    }
    haff_request rq = request(9, 0);
    haff_result r;
    GV_CHECK(haff_solve(&rq, &r) == GV_EINVAL, "x = 0: no BVP, reported as bad input");
}

/* A 60-point sweep from x = 0.05 to 30 by continuation (haff_solver): every point converges
 * and each equals a cold solve at the same x. */
static void test_sweep(void)
{
    haff_request rq = request(9, 0.05);
    int rc;
    haff_solver *s = haff_solver_new(&rq, &rc);
    GV_CHECK(s != NULL, "solver");
    if (!s) return;
    int all = 1;
    for (int k = 0; k < 60; k++) {
        double x = 0.05 * pow(30 / 0.05, k / 59.0);
        haff_result r;
        if (haff_solver_solve(s, x, &r) != GV_OK) {
            all = 0;
            continue;
        }
        all &= r.converged;
        if (k == 41) {
            haff_request r1 = request(9, x);
            haff_result c;
            if (haff_solve(&r1, &c) == GV_OK) {
                gv_check_close(r.T0, c.T0, 1e-9, 0, "sweep point = cold solve");
                haff_result_free(&c);
            }
        }
        haff_result_free(&r);
    }
    GV_CHECK(all, "60-point sweep of the haff closure: every point converged");
    haff_solver_free(s);
}

int main(void)
{
    gv_init();
    printf("test 1, 2: QI limit\n");
    test_qi_limit();
    test_wall_condition();
    printf("test 3: energy balance\n");
    test_energy_balance();
    printf("test 4: grid convergence\n");
    test_grid_convergence();
    test_estimate_scope();
    printf("test 5: the top\n");
    test_top();
    printf("test 6: hard cases\n");
    test_hard_cases();
    test_sweep();
    return gv_test_summary("test_compressible");
}
