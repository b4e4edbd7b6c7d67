/* test_md_collision.c: binary head-on collisions (pair and plate) against the closed-form
 * spring-dashpot solution, for both integrators, and their convergence with dt.
 *
 * Reference (derived here, not taken from the code under test): the overlap x of a head-on
 * contact obeys m_e x'' = -k_n x - gamma_n m_e x' (paper Eq. (fn) along n), so
 * x(t) = (v0/w) exp(-gamma_n t/2) sin(w t), w = sqrt(k_n/m_e - gamma_n^2/4); the contact ends at
 * x = 0 after t_c = pi/w with normal speed ratio e = exp(-gamma_n t_c/2). For r = 0.1 and
 * sphere mass (m = 0.5 * 4/3 pi r^3) the brief quotes t_c = 4.55e-5 s, e_pp = 0.9775 and
 * e_w = 0.9684; those are checked to their printed digits as a cross-check of the formulas.
 *
 * Accuracy: the force switches on inside a step, so on impacts both integrators converge
 * only at first order in dt/t_c, with an error that depends on where in a step the contact
 * begins; three such phases are tried. Tolerances: at each of the four dt, for t_c (relative)
 * and e (absolute), both integrators and both cases, 1.5 x the measured worst error over the
 * phases (table `measured` in main; the collision of two bodies is not chaotic, so another
 * toolchain changes these errors only at the rounding level). At the paper's dt = 5e-6 that
 * is |de| < 6.4e-3 (Gear pair) .. 2.7e-3 (Verlet pair, Gear wall), at dt = 6.25e-7
 * |de| < 1.8e-4 .. 7.1e-4, against the 3.3e-3 (pair) and 4.6e-3 (wall) by which a dashpot
 * 15% too strong (gamma_n x 1.15) moves e. Planted in the pair or in the plate dashpot of
 * md_force.c, x 1.15 fails the e tolerance at all four dt for both integrators, x 1.05 at
 * dt <= 1.25e-6 (pair) and at all four (plate); the former single bound |de| < 5e-3 at
 * dt = 5e-6 (22% of 1 - e_pp) missed x 1.15 in Verlet's pair (|de| = 4.6e-3) and x 1.05
 * everywhere (other checks caught some of these). Convergence: reducing dt 8-fold reduces
 * the worst error over the phases at least 2-fold (first order would give 8; the phase
 * dependence makes single values irregular). The table on stdout is the speed-against-error
 * table of md/README.md.
 */
#include "gv_util.h"
#include <math.h>
#include <stdio.h>

#include "gv_test.h"
#include "md_test_util.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct {
    double tc, e;
} collision;

/* Simulate one head-on collision at relative speed v0 (cm/s): wall = 0 two particles of
 * radius 0.1, wall = 1 one particle onto the fixed bottom plate. Contact start and end are
 * located by linear interpolation of the overlap between steps. Returns 0 on success. */
static int collide_r(const md_integrator_type *integ, double r, double dt, int wall, double phase,
                     collision *out)
{
    const double v0 = 20;
    md_params p = test_params(wall ? 1 : 2);
    p.dt = dt;
    p.integrator = integ;
    md_system *sys = md_system_alloc(&p);
    if (!sys) return 1;
    /* the gap makes the contact begin `phase` of a step after a step boundary */
    double gap = (2 + phase) * dt * v0;
    for (size_t i = 0; i < sys->n; i++) md_system_set_particle(sys, i, r);
    if (wall) {
        sys->x[0] = 5;
        sys->y[0] = r + gap;
        sys->vy[0] = -v0;
    } else {
        sys->x[0] = 3;
        sys->x[1] = 3 + 2 * r + gap;
        sys->y[0] = sys->y[1] = 5;
        sys->vx[0] = 0.5 * v0;
        sys->vx[1] = -0.5 * v0;
    }
    int rc = integ->init(sys);
    double prev = -gap, t_start = NAN, t_end = NAN, speed = NAN;
    for (long s = 0; !rc && s < 100000; s++) {
        rc = integ->step(sys);
        if (rc) break;
        double ov, vrel;
        if (wall) {
            ov = r - sys->y[0];
            vrel = sys->vy[0];
        } else {
            size_t a = pid(sys, 0), b = pid(sys, 1);
            ov = 2 * r - (sys->x[b] - sys->x[a]);
            vrel = sys->vx[b] - sys->vx[a];
        }
        double t = sys->t;
        if (prev <= 0 && ov > 0) t_start = t - dt * ov / (ov - prev);
        if (prev > 0 && ov <= 0) t_end = t - dt * ov / (ov - prev);
        if (isfinite(t_end) && ov < -1e-3) {
            speed = vrel;
            break;
        }
        prev = ov;
    }
    md_system_free(sys);
    out->tc = t_end - t_start;
    out->e = speed / v0;
    return rc || !isfinite(out->tc) || !isfinite(out->e);
}

/* The r = 0.1 collision of the accuracy table. */
static int collide(const md_integrator_type *integ, double dt, int wall, double phase,
                   collision *out)
{
    return collide_r(integ, 0.1, dt, wall, phase, out);
}

/* The bound on the smallest pair (md_integrator_type.min_contact_steps). Two disks of radius
 * radius_mean - 2 radius_sd = 0.06 (t_c = 2.11e-5 s, e = 0.9895; 4.23 steps at dt = 5e-6) collide
 * head-on at dt = t_c/q, at 64 phases of the contact start within a step. Below some q the
 * restitution averaged over the phases exceeds 1: the integration then feeds energy into the
 * bed at every contact of such pairs, whatever the physical e. Measured crossing: q = 4.03
 * (Gear), 2.89 (Verlet). Asserted: mean e < 1 at the bound and at the paper's 4.23, > 1 at
 * 0.2 below the bound, so the bound sits just above the crossing. */
static void test_smallest_pair(void)
{
    md_params p = md_params_default();
    const double r = p.radius_mean - 2 * p.radius_sd;
    double me = 0.5 * p.density * 4.0 / 3.0 * M_PI * r * r * r;
    double tc = md_contact_time(p.kn, p.gamma_n, me), e = md_restitution(p.kn, p.gamma_n, me);
    const md_integrator_type *integ[2] = {&md_integrator_gear, &md_integrator_verlet};
    printf("# smallest pair r = %.3g: t_c = %.4g s (t_c/dt = %.3f at dt = 5e-6), e = %.4f; 64 "
           "contact phases\n# %-7s %7s %10s %10s %10s\n",
           r, tc, tc / 5e-6, e, "integ", "t_c/dt", "mean e", "max e", "max|de|");
    for (int g = 0; g < 2; g++) {
        double bound = integ[g]->min_contact_steps;
        const double qs[8] = {2.5, 3, bound - 0.2, bound, tc / 5e-6, 5, 6, 9};
        double mean_e[8];
        for (int k = 0; k < 8; k++) {
            double sum = 0, emax = 0, derr = 0;
            int bad = 0;
            for (int ph = 0; ph < 64; ph++) {
                collision c = {NAN, NAN};
                bad |= collide_r(integ[g], r, tc / qs[k], 0, (ph + 0.5) / 64, &c);
                sum += c.e;
                emax = fmax(emax, c.e);
                derr = fmax(derr, fabs(c.e - e));
            }
            GV_CHECK(!bad, "smallest-pair collision simulated");
            mean_e[k] = sum / 64;
            printf("  %-7s %7.3f %10.4f %10.4f %10.3e\n", integ[g]->name, qs[k], mean_e[k], emax,
                   derr);
        }
        char what[160];
        snprintf(what, sizeof what, "%s: smallest pair, mean e > 1 at t_c/dt = %.2f (bound - 0.2)",
                 integ[g]->name, bound - 0.2);
        GV_CHECK(mean_e[2] > 1, what);
        snprintf(what, sizeof what, "%s: smallest pair, mean e < 1 at the bound t_c/dt = %.2f",
                 integ[g]->name, bound);
        GV_CHECK(mean_e[3] < 1, what);
        snprintf(what, sizeof what, "%s: smallest pair, mean e < 1 at the paper's dt",
                 integ[g]->name);
        GV_CHECK(mean_e[4] < 1, what);
        snprintf(what, sizeof what, "%s: the paper's dt satisfies the bound", integ[g]->name);
        GV_CHECK(tc / 5e-6 >= bound, what);
    }
}

/* Relative velocity under damping alone (k_n = 0, so nothing but gamma acts), after each of
 * `steps` steps; v[0] = 1 is the start. Normal (gamma_n): two overlapping disks approaching
 * along their line of centres. Tangential (gamma_s, mu = 0): one disk overlapping the fixed
 * plate and sliding along it (the contact normal stays vertical, so v_s = vx exactly; in a
 * sliding pair the turning line of centres would feed the undamped normal component into
 * v_s at the 1e-10 level). Built by hand (no validation). */
static void damped(const md_integrator_type *integ, double gdt, int tang, int steps, double *v)
{
    md_params p = md_params_default();
    p.n = tang ? 1 : 2;
    p.width = 10;
    p.gravity = 0;
    p.mu = 0;
    p.amp = 0;
    p.kn = 0;
    p.integrator = integ;
    p.gamma_n = tang ? 0 : gdt / p.dt;
    p.gamma_s = tang ? gdt / p.dt : 0;
    md_system *sys = md_system_alloc(&p);
    for (int k = 0; k <= steps; k++) v[k] = NAN;
    if (!sys) return;
    for (size_t i = 0; i < sys->n; i++) md_system_set_particle(sys, i, 0.1);
    if (tang) {
        sys->x[0] = 5;
        sys->y[0] = 0.09; /* overlap 0.01 cm with the plate */
        sys->vx[0] = 1;
    } else {
        sys->x[0] = 3;
        sys->x[1] = 3.19; /* overlap 0.01 cm; the damped motion moves them < 1e-4 cm */
        sys->y[0] = sys->y[1] = 5;
        sys->vx[0] = -0.5;
        sys->vx[1] = 0.5;
    }
    int rc = integ->init(sys);
    v[0] = 1;
    for (int k = 1; !rc && k <= steps; k++) {
        rc = integ->step(sys);
        size_t a = pid(sys, 0), b = tang ? a : pid(sys, 1);
        v[k] = tang ? sys->vx[a] : sys->vx[b] - sys->vx[a];
    }
    md_system_free(sys);
}

/* The bound on gamma dt (md_integrator_type.max_damping_dt). Damping alone makes the relative
 * velocity of a contact decay at the rate gamma (m_e (1/m_i + 1/m_j) = 1). Verlet, derived:
 * the half-step velocity is multiplied by 1 - gamma dt per step, in (0, 1) iff gamma dt < 1.
 * Gear, from its corrector's amplification matrix (md.h): its dominant root is the decay
 * exp(-gamma dt) up to gamma dt = 0.1265, then a negative parasitic root (the velocity flips
 * sign every step), which grows beyond 0.1633. Checked here on both damping terms: the decay
 * factor per step over a late window, at and beyond each bound. */
static void test_damping_bound(void)
{
    double v[401];
    for (int tang = 0; tang < 2; tang++) {
        const char *term = tang ? "gamma_s" : "gamma_n";
        char what[160];
        /* Verlet: exactly 1 - gamma dt */
        const double xv[3] = {0.5, 0.99, 1.1};
        for (int k = 0; k < 3; k++) {
            damped(&md_integrator_verlet, xv[k], tang, 12, v);
            double fac = v[12] / v[11];
            printf("# damping %s verlet gamma dt = %.3g: factor per step %.6f (1 - gamma dt = "
                   "%.6f)\n",
                   term, xv[k], fac, 1 - xv[k]);
            snprintf(what, sizeof what, "verlet %s: factor 1 - gamma dt at gamma dt = %.3g", term,
                     xv[k]);
            gv_check_close(fac, 1 - xv[k], 1e-6, 1e-9, what);
        }
        GV_CHECK(md_integrator_verlet.max_damping_dt <= 1, "verlet bound within (0, 1) region");
        /* Gear: at its bound the late factor is exp(-gamma dt); above 0.1265 negative; above
         * 0.1633 growing */
        double xb = md_integrator_gear.max_damping_dt;
        damped(&md_integrator_gear, xb, tang, 400, v);
        double fac = pow(fabs(v[400] / v[300]), 0.01), sgn = v[400] / v[399];
        printf("# damping %s gear gamma dt = %.3g: factor %.6f (exp %.6f), last step %.6f\n", term,
               xb, fac, exp(-xb), sgn);
        snprintf(what, sizeof what, "gear %s: at gamma dt = %.3g the factor is exp(-gamma dt) > 0",
                 term, xb);
        GV_CHECK(sgn > 0 && fabs(fac - exp(-xb)) < 1e-3, what);
        damped(&md_integrator_gear, 0.14, tang, 400, v);
        sgn = v[400] / v[399];
        printf("# damping %s gear gamma dt = 0.14: last step factor %.6f\n", term, sgn);
        snprintf(what, sizeof what, "gear %s: at gamma dt = 0.14 the factor is negative", term);
        GV_CHECK(sgn < 0, what);
        damped(&md_integrator_gear, 0.2, tang, 60, v);
        fac = pow(fabs(v[60] / v[40]), 0.05);
        printf("# damping %s gear gamma dt = 0.2: |factor| %.4f\n", term, fac);
        snprintf(what, sizeof what, "gear %s: at gamma dt = 0.2 the velocity grows", term);
        GV_CHECK(fac > 1, what);
    }
}

/* Reference values from the closed form, then the table and the accuracy checks. */
int main(void)
{
    gv_init();
    md_params p = md_params_default();
    const double r = 0.1;
    double m = p.density * 4.0 / 3.0 * M_PI * r * r * r;
    double me[2] = {0.5 * m, m}; /* pair, wall */
    double tc_ref[2], e_ref[2];
    for (int w = 0; w < 2; w++) {
        double om = sqrt(p.kn / me[w] - 0.25 * p.gamma_n * p.gamma_n);
        tc_ref[w] = M_PI / om;
        e_ref[w] = exp(-0.5 * p.gamma_n * tc_ref[w]);
    }
    /* the brief's printed values, to their digits */
    gv_check_close(tc_ref[0], 4.55e-5, 0, 0.005e-5, "t_c pair = 4.55e-5 s (brief)");
    gv_check_close(e_ref[0], 0.9775, 0, 0.00005, "e pair = 0.9775 (brief)");
    gv_check_close(e_ref[1], 0.9684, 0, 0.00005, "e wall = 0.9684 (brief)");
    /* the library's closed forms agree with the derivation above */
    gv_check_close(md_contact_time(p.kn, p.gamma_n, me[0]), tc_ref[0], 1e-14, 0, "md_contact_time");
    gv_check_close(md_restitution(p.kn, p.gamma_n, me[1]), e_ref[1], 1e-14, 0, "md_restitution");

    const md_integrator_type *integ[2] = {&md_integrator_gear, &md_integrator_verlet};
    const double dts[4] = {5e-6, 2.5e-6, 1.25e-6, 6.25e-7};
    const double phases[3] = {0.13, 0.5, 0.87};
    /* measured worst errors over the 3 phases, [integrator][pair, wall][dt]: relative error
     * of t_c, then absolute error of e (GCC 12.2, x86-64; the tolerances are 1.5 x these) */
    static const double measured_tc[2][2][4] = {
        {{7.877e-4, 1.027e-4, 1.380e-5, 1.356e-6}, {1.781e-4, 3.047e-5, 6.305e-6, 4.640e-7}},
        {{6.315e-3, 1.893e-3, 6.289e-4, 2.347e-4}, {3.867e-3, 1.264e-3, 4.710e-4, 1.956e-4}}};
    static const double measured_e[2][2][4] = {
        {{4.289e-3, 2.848e-3, 9.554e-4, 4.518e-4}, {1.797e-3, 1.849e-3, 7.718e-4, 1.178e-4}},
        {{1.786e-3, 3.383e-3, 9.278e-4, 4.513e-4}, {2.327e-3, 1.931e-3, 7.437e-4, 4.707e-4}}};
    const double margin = 1.5;
    printf("# head-on collisions, r = 0.1, sphere mass, paper kn and gamma_n; worst of 3 "
           "contact phases\n");
    printf("# %-7s %-5s %9s %8s %14s %12s\n", "integ", "case", "dt", "t_c/dt", "max|rel_err_tc|",
           "max|err_e|");
    for (int g = 0; g < 2; g++) {
        for (int w = 0; w < 2; w++) {
            double err_tc[4], err_e[4];
            for (int d = 0; d < 4; d++) {
                err_tc[d] = err_e[d] = 0;
                for (int ph = 0; ph < 3; ph++) {
                    collision c = {NAN, NAN};
                    int bad = collide(integ[g], dts[d], w, phases[ph], &c);
                    GV_CHECK(!bad, "collision simulated");
                    err_tc[d] = fmax(err_tc[d], fabs(c.tc - tc_ref[w]) / tc_ref[w]);
                    err_e[d] = fmax(err_e[d], fabs(c.e - e_ref[w]));
                }
                printf("  %-7s %-5s %9.3g %8.2f %14.3e %12.3e\n", integ[g]->name,
                       w ? "wall" : "pair", dts[d], tc_ref[w] / dts[d], err_tc[d], err_e[d]);
            }
            char what[160];
            for (int d = 0; d < 4; d++) {
                double tol_tc = margin * measured_tc[g][w][d], tol_e = margin * measured_e[g][w][d];
                snprintf(what, sizeof what,
                         "%s %s dt = %.3g: |t_c error|/t_c = %.3e <= 1.5 x measured %.3e",
                         integ[g]->name, w ? "wall" : "pair", dts[d], err_tc[d],
                         measured_tc[g][w][d]);
                GV_CHECK(err_tc[d] <= tol_tc, what);
                snprintf(what, sizeof what,
                         "%s %s dt = %.3g: |e error| = %.3e <= 1.5 x measured %.3e", integ[g]->name,
                         w ? "wall" : "pair", dts[d], err_e[d], measured_e[g][w][d]);
                GV_CHECK(err_e[d] <= tol_e, what);
            }
            snprintf(what, sizeof what, "%s %s: t_c error falls 2-fold for dt / 8", integ[g]->name,
                     w ? "wall" : "pair");
            GV_CHECK(err_tc[3] <= 0.5 * err_tc[0], what);
            snprintf(what, sizeof what, "%s %s: e error falls 2-fold for dt / 8", integ[g]->name,
                     w ? "wall" : "pair");
            GV_CHECK(err_e[3] <= 0.5 * err_e[0], what);
        }
    }
    test_smallest_pair();
    test_damping_bound();
    return gv_test_summary("test_md_collision");
}
