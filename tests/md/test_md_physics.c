/* test_md_physics.c: energy conservation in the elastic limit, Coulomb saturation of the
 * tangential force, the periodic seam, completeness of the neighbour list, the shear history
 * across list rebuilds, and blow-up detection. */
#include "gv_util.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "gv_error.h"
#include "gv_test.h"
#include "md_test_util.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Largest |E(t) - E(0)| / KE(0) over 0.1 s of 20 elastic particles (gamma_n = 0, mu = 0) in a
 * box of width 1 under gravity with fixed plates, inserted at random positions (seed) with
 * velocities of 50 cm/s. Returns NaN on failure. */
static double energy_drift(const md_integrator_type *integ, double dt, uint64_t seed)
{
    md_params p = test_params(20);
    p.width = 1;
    p.gravity = 981;
    p.gamma_n = 0;
    p.dt = dt;
    p.integrator = integ;
    p.top_gap = 3; /* the plates bound the gas: many particle-wall and pair collisions */
    md_system *sys = md_system_alloc(&p);
    if (!sys || md_system_insert(sys, seed)) {
        md_system_free(sys);
        return NAN;
    }
    for (size_t i = 0; i < sys->n; i++) {
        double a = 2 * M_PI * (double)(i * 7 % 20) / 20.0;
        sys->vx[i] = 50 * cos(a + 0.3);
        sys->vy[i] = 50 * sin(a + 0.3);
    }
    double worst = NAN;
    if (integ->init(sys)) goto done;
    double ke0 = 0;
    for (size_t i = 0; i < sys->n; i++)
        ke0 += 0.5 * sys->m[i] * (sys->vx[i] * sys->vx[i] + sys->vy[i] * sys->vy[i]);
    double e0 = md_system_energy(sys);
    long steps = (long)llround(0.1 / dt);
    worst = 0;
    for (long s = 0; s < steps; s++) {
        if (integ->step(sys)) {
            worst = NAN;
            goto done;
        }
        if (s % 16 == 0) {
            /* Verlet's velocity is the full-step one after step(), as is Gear's */
            double de = fabs(md_system_energy(sys) - e0) / ke0;
            if (de > worst) worst = de;
        }
    }
done:
    md_system_free(sys);
    return worst;
}

/* Energy error against dt, both integrators: E(dt) = the mean over the 8 insertions of seeds
 * 1001 .. 1008 of energy_drift, at dt = 5e-6, 2.5e-6, 1.25e-6, 6.25e-7 (dt/5e-6 = 2^-j).
 * A single insertion is a poor measure: the gas is chaotic, so another toolchain follows
 * another trajectory, and over 96 insertions the error of one varies 9-fold (Gear, dt = 5e-6:
 * 1.1e-2 .. 9.7e-2). Measured table (mean over the 96 insertions of seeds 1001 .. 1096):
 *
 *     dt        5e-6     2.5e-6   1.25e-6  6.25e-7   least-squares fit C (dt/5e-6)^p
 *     Gear      3.66e-2  5.78e-3  1.35e-3  3.45e-4   C = 3.20e-2, p = 2.23
 *     Verlet    2.46e-2  6.13e-3  1.52e-3  4.05e-4   C = 2.43e-2, p = 1.98
 *
 * Over the 12 disjoint groups of 8 insertions the group mean lay at most 1.74 (Gear), 1.39
 * (Verlet) times above the fit, and its fitted order was 2.03 .. 2.41 (Gear), 1.81 .. 2.15
 * (Verlet). Asserted: E(dt) <= margin C (dt/5e-6)^p at every dt with margin = 1.5 x the
 * worst group (Gear 2.6, Verlet 2.1), and an observed order (least-squares slope of log E
 * against log dt over the four dts) of at least 1.75 (Gear), 1.5 (Verlet). In 20000 random
 * groups of 8 of the 96 insertions neither bound was crossed (largest ratio 2.15, 1.82;
 * 0.1% quantile of the order 1.88, 1.69). */
static void test_energy(void)
{
    const md_integrator_type *integ[2] = {&md_integrator_gear, &md_integrator_verlet};
    const double C[2] = {3.20e-2, 2.43e-2}, p[2] = {2.23, 1.98}, margin[2] = {2.6, 2.1},
                 p_min[2] = {1.75, 1.5};
    enum { NDT = 4, NSEED = 8 };
    printf("# elastic limit: max |E - E0| / KE0 over 0.1 s, 20 particles, W = 1, mean of %d "
           "insertions\n",
           NSEED);
    for (int g = 0; g < 2; g++) {
        double err[NDT], lx[NDT], ly[NDT];
        int ok = 1;
        for (int d = 0; d < NDT; d++) {
            double dt = 5e-6 / (double)(1 << d), sum = 0;
            for (int k = 0; k < NSEED; k++) sum += energy_drift(integ[g], dt, 1001 + (uint64_t)k);
            err[d] = sum / NSEED;
            ok &= isfinite(err[d]) && err[d] > 0;
            lx[d] = -(double)d;
            ly[d] = log2(err[d]);
        }
        GV_CHECK(ok, "elastic runs completed");
        if (!ok) continue;
        double mx = 0, my = 0, sxy = 0, sxx = 0;
        for (int d = 0; d < NDT; d++) {
            mx += lx[d] / NDT;
            my += ly[d] / NDT;
        }
        for (int d = 0; d < NDT; d++) {
            sxy += (lx[d] - mx) * (ly[d] - my);
            sxx += (lx[d] - mx) * (lx[d] - mx);
        }
        double order = sxy / sxx;
        printf("  %-7s", integ[g]->name);
        for (int d = 0; d < NDT; d++) printf("  %.3e", err[d]);
        printf("   observed order %.2f\n", order);
        char what[160];
        for (int d = 0; d < NDT; d++) {
            double dt = 5e-6 / (double)(1 << d), bound = margin[g] * C[g] * pow(0.5, d * p[g]);
            snprintf(what, sizeof what,
                     "%s: energy error at dt = %.3g below %.2g x %.3g "
                     "(dt/5e-6)^%.2f = %.3g",
                     integ[g]->name, dt, margin[g], C[g], p[g], bound);
            GV_CHECK(err[d] <= bound, what);
        }
        snprintf(what, sizeof what, "%s: observed order of the energy error %.2f >= %.2f",
                 integ[g]->name, order, p_min[g]);
        GV_CHECK(order >= p_min[g], what);
    }
}

/* Eq. (fs) in isolation: below the cap the spring -k_s ds, above it -sign(ds) mu |F_n|. */
static void test_single(void)
{
    md_params p = md_params_default();
    double me = 1.7e-3, ds = 0, fn, fs;
    /* static: ds = vs dt = 2e-6, k_s ds = 0.02 < mu F_n */
    md_contact_single(&p, 1e-5, 0, 0.4, me, &ds, &fn, &fs);
    gv_check_close(ds, 0.4 * p.dt, 1e-15, 0, "ds accumulates vs dt");
    gv_check_close(fn, p.kn * 1e-5, 1e-15, 0, "F_n = k_n overlap at vn = 0");
    gv_check_close(fs, -p.ks * 0.4 * p.dt, 1e-15, 0, "F_s = -k_s ds below the cap");
    /* sliding: ds = 0.01, k_s ds = 100 > mu F_n = 10 */
    ds = 0.01 - 0.4 * p.dt;
    md_contact_single(&p, 1e-5, 0, 0.4, me, &ds, &fn, &fs);
    gv_check_close(fs, -p.mu * fabs(fn), 1e-15, 0, "F_s = -mu |F_n| when saturated");
    gv_check_close(ds, 0.01, 1e-12, 0, "total rule keeps the whole ds");
    /* negative ds, and damping that makes F_n negative: the cap uses |F_n| */
    ds = -0.01;
    md_contact_single(&p, 1e-7, 2.0, 0, me, &ds, &fn, &fs);
    GV_CHECK(fn < 0, "F_n < 0 when the dashpot dominates (paper's Eq. (fn) as written)");
    gv_check_close(fs, p.mu * fabs(fn), 1e-15, 0, "F_s = +mu |F_n| for ds < 0");
    /* rescale rule clips ds to the cap */
    p.shear_rule = MD_SHEAR_RESCALE;
    ds = 0.01;
    md_contact_single(&p, 1e-5, 0, 0, me, &ds, &fn, &fs);
    gv_check_close(ds, p.mu * fabs(fn) / p.ks, 1e-14, 0, "rescale: ds = mu |F_n| / k_s");
    /* frictionless: no history, only gamma_s */
    p.mu = 0;
    p.gamma_s = 50;
    ds = 0;
    md_contact_single(&p, 1e-5, 0, 3.0, me, &ds, &fn, &fs);
    gv_check_close(fs, -50 * me * 3.0, 1e-15, 0, "mu = 0: F_s = -gamma_s m_e vs");
    GV_CHECK(ds == 0, "mu = 0: no shear history");
}

/* A particle resting on the plate (overlap m g / k_n) slides with vx0 = 5 cm/s. Once the
 * spring saturates (after ~2 steps) the friction mu m g decelerates it at mu g, so
 * vx(t) = vx0 - mu g t to within the loading time. The total rule then pulls the particle
 * back after it stops (ds stays large), the rescale rule leaves it near rest. */
static void test_sliding(md_shear_rule rule, const md_integrator_type *integ)
{
    md_params p = test_params(1);
    p.gravity = 981;
    p.mu = 0.2;
    p.shear_rule = rule;
    p.integrator = integ;
    md_system *sys = md_system_alloc(&p);
    GV_CHECK(sys != NULL, "alloc");
    if (!sys) return;
    md_system_set_particle(sys, 0, 0.1);
    double m = sys->m[0], g = p.gravity, v0 = 5;
    sys->x[0] = 5;
    sys->y[0] = 0.1 - m * g / p.kn;
    sys->vx[0] = v0;
    int rc = integ->init(sys);
    long n1 = (long)llround(0.01 / p.dt), n2 = (long)llround(0.04 / p.dt);
    double v_at_1 = NAN, fs_max = 0;
    for (long s = 1; !rc && s <= n2; s++) {
        rc = integ->step(sys);
        if (s == n1) v_at_1 = sys->vx[0];
        if (s > 10 && s < n1) {
            /* saturated: |F_x| = mu |F_y + m g| (the plate's normal force) */
            double fnorm = fabs(sys->fy[0] + m * g);
            double ratio = fabs(sys->fx[0]) / (p.mu * fnorm);
            if (fabs(ratio - 1) > fs_max) fs_max = fabs(ratio - 1);
        }
    }
    GV_CHECK(rc == GV_OK, "sliding run");
    const char *name = rule == MD_SHEAR_TOTAL ? "total" : "rescale";
    char what[160];
    snprintf(what, sizeof what, "%s/%s: |F_s| = mu |F_n| while sliding", name, integ->name);
    gv_check_close(fs_max, 0, 0, 1e-12, what);
    /* loading takes ~ mu m g / (k_s v0) = 8e-6 s, shifting v by < mu g 8e-6 = 1.6e-3 */
    snprintf(what, sizeof what, "%s/%s: vx(0.01 s) = v0 - mu g t", name, integ->name);
    gv_check_close(v_at_1, v0 - p.mu * g * 0.01, 0, 2e-3, what);
    /* stop at t = v0/(mu g) = 0.0255 s; at 0.04 s the total rule has pulled it back at about
     * mu g for 0.0145 s (vx ~ -2.8), the rescale rule leaves a spring oscillation of
     * amplitude mu g / sqrt(k_s/m) ~ 0.09 cm/s */
    snprintf(what, sizeof what, "%s/%s: motion after the stop", name, integ->name);
    if (rule == MD_SHEAR_TOTAL)
        GV_CHECK(sys->vx[0] < -2, what);
    else
        GV_CHECK(fabs(sys->vx[0]) < 0.2, what);
    md_system_free(sys);
}

/* Periodic seam: a particle crosses x = W and comes back in at x = 0; two particles that
 * overlap across the seam repel along x with k_n overlap. Both with one cell column (W = 1)
 * and many (W = 10). */
static void test_seam(double W)
{
    md_params p = test_params(2);
    p.width = W;
    md_system *sys = md_system_alloc(&p);
    GV_CHECK(sys != NULL, "alloc");
    if (!sys) return;
    md_system_set_particle(sys, 0, 0.1);
    md_system_set_particle(sys, 1, 0.1);
    /* pair across the seam: centre distance 0.05 + 0.1 = 0.15, overlap 0.05 */
    sys->x[0] = 0.05;
    sys->x[1] = W - 0.1;
    sys->y[0] = sys->y[1] = 3;
    int rc = p.integrator->init(sys);
    GV_CHECK(rc == GV_OK, "init");
    size_t a = pid(sys, 0), b = pid(sys, 1);
    char what[96];
    snprintf(what, sizeof what, "W = %g: seam pair pushes particle 0 to +x", W);
    gv_check_close(sys->fx[a], p.kn * 0.05, 1e-12, 0, what);
    snprintf(what, sizeof what, "W = %g: seam pair pushes particle 1 to -x", W);
    gv_check_close(sys->fx[b], -p.kn * 0.05, 1e-12, 0, what);
    GV_CHECK(sys->contacts == 1, "one contact across the seam");
    md_system_free(sys);

    /* a free particle crossing the seam */
    p = test_params(1);
    p.width = W;
    sys = md_system_alloc(&p);
    if (!sys) return;
    md_system_set_particle(sys, 0, 0.1);
    sys->x[0] = W - 0.01;
    sys->y[0] = 3;
    sys->vx[0] = 30;
    rc = p.integrator->init(sys);
    long steps = 20000; /* 0.1 s: 3 cm travelled */
    for (long s = 0; !rc && s < steps; s++) rc = p.integrator->step(sys);
    md_neighbor_rebuild(sys); /* x is brought into [0, W) at a rebuild */
    double want = fmod(W - 0.01 + 30 * 0.1, W);
    snprintf(what, sizeof what, "W = %g: free particle wraps around the seam", W);
    gv_check_close(sys->x[0], want, 0, 1e-9, what);
    GV_CHECK(sys->x[0] >= 0 && sys->x[0] < W, "x in [0, W) after a rebuild");
    md_system_free(sys);
}

/* Brute-force count of overlapping pairs (minimum image). */
static long brute_contacts(const md_system *sys)
{
    long c = 0;
    double W = sys->p.width;
    for (size_t i = 0; i < sys->n; i++)
        for (size_t j = i + 1; j < sys->n; j++) {
            double dx = sys->x[i] - sys->x[j], dy = sys->y[i] - sys->y[j];
            dx -= W * floor(dx / W + 0.5);
            double rs = sys->r[i] + sys->r[j];
            if (dx * dx + dy * dy < rs * rs) c++;
        }
    return c;
}

/* The Verlet list misses no contact: after the force evaluation of many steps of a dense,
 * vibrated bed, the list's contact count equals the brute-force count. W = 3 (9 columns) and
 * W = 1 (one column, the paper's box). */
static void test_list_complete(double W, long n)
{
    md_params p = md_params_default();
    p.n = n;
    p.width = W;
    p.amp = 0.1;
    p.freq = 30;
    md_system *sys = md_system_alloc(&p);
    GV_CHECK(sys != NULL, "alloc");
    if (!sys) return;
    int rc = md_system_insert(sys, 777);
    if (!rc) rc = p.integrator->init(sys);
    long bad = 0, checked = 0;
    for (long s = 1; !rc && s <= 60000; s++) {
        if (s == 30000) md_system_start_vibration(sys);
        rc = p.integrator->step(sys);
        /* re-evaluate the forces at the current state so the count refers to it (this also
         * advances the shear history once more, which does not matter for this check) */
        if (!rc && s % 997 == 0) {
            rc = sys->law->compute(sys);
            if (brute_contacts(sys) != sys->contacts) bad++;
            checked++;
        }
    }
    char what[96];
    snprintf(what, sizeof what, "W = %g: run ok", W);
    GV_CHECK(rc == GV_OK, what);
    snprintf(what, sizeof what, "W = %g: list contacts == brute force at %ld checks", W, checked);
    GV_CHECK(bad == 0 && checked > 50, what);
    md_system_free(sys);
}

/* Shear displacement of the listed pair (id a, id b), or NaN if the pair is not listed. */
static double pair_ds(const md_system *sys, uint32_t ida, uint32_t idb)
{
    size_t a = pid(sys, ida), b = pid(sys, idb);
    if (a > b) {
        size_t t = a;
        a = b;
        b = t;
    }
    for (size_t k = sys->nl.start[a]; k < sys->nl.start[a + 1]; k++)
        if (sys->nl.j[k] == b) return sys->nl.ds[k];
    return NAN;
}

/* The shear history survives rebuilds (keyed by the pair, not by list position or particle
 * index): in a settling pile with friction, every pair's ds is the same after a forced
 * rebuild (which renumbers the particles) as before it. */
static void test_history_rebuild(void)
{
    md_params p = md_params_default();
    p.n = 40;
    p.width = 1;
    md_system *sys = md_system_alloc(&p);
    int rc = sys ? md_system_insert(sys, 4242) : 1;
    if (!rc) rc = p.integrator->init(sys);
    /* 0.75 s: the pile is at rest (the contacts persist) by then */
    for (long s = 1; !rc && s <= 150000; s++) rc = p.integrator->step(sys);
    GV_CHECK(rc == GV_OK, "settling run");
    if (rc) {
        md_system_free(sys);
        return;
    }
    size_t n = sys->n, nonzero = 0, bad = 0;
    double *before = malloc(n * n * sizeof *before);
    if (!before) {
        md_system_free(sys);
        return;
    }
    for (uint32_t a = 0; a < n; a++)
        for (uint32_t b = a + 1; b < n; b++) before[a * n + b] = pair_ds(sys, a, b);
    rc = md_neighbor_rebuild(sys);
    GV_CHECK(rc == GV_OK, "forced rebuild");
    for (uint32_t a = 0; a < n; a++)
        for (uint32_t b = a + 1; b < n; b++) {
            double d0 = before[a * n + b], d1 = pair_ds(sys, a, b);
            if (isfinite(d0) && d0 != 0) {
                nonzero++;
                if (d1 != d0) bad++;
            }
        }
    printf("# history test: %zu pairs with ds != 0 at the forced rebuild\n", nonzero);
    GV_CHECK(nonzero >= 20, "the pile has sheared contacts (>= 20 pairs with ds != 0)");
    GV_CHECK(bad == 0, "every pair keeps its ds (bit for bit) across a rebuild");
    free(before);
    md_system_free(sys);
}

/* The shear history of a pair is zero whenever the pair is out of contact, and every nonzero
 * history is on the live list (md.h): checked against the distance of every list entry after
 * every step of a vibrated frictional bed, with Verlet (its force is evaluated at the state
 * the step returns), through thousands of contacts that form and break and many rebuilds. A
 * stale history would give a new contact a spurious tangential spring. */
static void test_history_reset(void)
{
    md_params p = md_params_default();
    p.n = 120;
    p.width = 3;
    p.amp = 0.08;
    p.freq = 30;
    p.integrator = &md_integrator_verlet;
    md_system *sys = md_system_alloc(&p);
    GV_CHECK(sys != NULL, "alloc");
    if (!sys) return;
    int rc = md_system_insert(sys, 99);
    if (!rc) rc = p.integrator->init(sys);
    long stale = 0, unlisted = 0, nonzero = 0, breaks = 0, prev = -1;
    const double W = p.width;
    for (long s = 1; !rc && s <= 40000; s++) {
        if (s == 20000) md_system_start_vibration(sys);
        rc = p.integrator->step(sys);
        if (rc || s < 20000) continue;
        for (size_t i = 0; i < sys->n; i++)
            for (size_t k = sys->nl.start[i]; k < sys->nl.start[i + 1]; k++) {
                size_t j = sys->nl.j[k];
                double dx = sys->x[i] - sys->x[j], dy = sys->y[i] - sys->y[j];
                dx -= W * floor(dx / W + 0.5);
                double rs = sys->r[i] + sys->r[j];
                int in = dx * dx + dy * dy < rs * rs;
                if (sys->nl.ds[k] == 0) continue;
                nonzero++;
                if (!in) stale++;
                int listed = 0;
                for (size_t a = 0; a < sys->nl.n_live && !listed; a++) listed = sys->nl.live[a] == k;
                if (!listed) unlisted++;
            }
        if (prev >= 0 && sys->contacts < prev) breaks += prev - sys->contacts;
        prev = sys->contacts;
    }
    printf("# history reset: %ld nonzero histories checked, >= %ld contacts broke, %ld rebuilds\n",
           nonzero, breaks, sys->nl.rebuilds);
    GV_CHECK(rc == GV_OK, "vibrated frictional run");
    GV_CHECK(nonzero > 1000 && breaks > 100, "the run makes and breaks many sheared contacts");
    GV_CHECK(stale == 0, "no pair out of contact keeps a shear history");
    GV_CHECK(unlisted == 0, "every nonzero history is on the live list");
    md_system_free(sys);
}

/* Blow-up detection: a huge initial overlap, and a NaN velocity. */
static void test_blowup(void)
{
    md_params p = test_params(2);
    md_system *sys = md_system_alloc(&p);
    if (!sys) return;
    md_system_set_particle(sys, 0, 0.1);
    md_system_set_particle(sys, 1, 0.1);
    sys->x[0] = 3;
    sys->x[1] = 3.05; /* overlap 0.15 = 1.5 radii */
    sys->y[0] = sys->y[1] = 3;
    int rc = p.integrator->init(sys);
    GV_CHECK(rc == GV_EUNSTABLE, "overlap beyond half a radius -> GV_EUNSTABLE");
    sys->x[1] = 3.5;
    rc = p.integrator->init(sys);
    GV_CHECK(rc == GV_OK, "separated again -> ok");
    /* a state changed by hand is re-initialised (Gear keeps a prediction) */
    sys->vx[0] = NAN;
    rc = p.integrator->init(sys);
    for (int s = 0; s < 10 && rc == GV_OK; s++) rc = p.integrator->step(sys);
    GV_CHECK(rc == GV_EUNSTABLE, "NaN velocity -> GV_EUNSTABLE within a few steps (gear)");
    md_system_free(sys);
    /* Verlet: a NaN velocity set between steps is caught at the next displacement test */
    p.integrator = &md_integrator_verlet;
    sys = md_system_alloc(&p);
    if (!sys) return;
    md_system_set_particle(sys, 0, 0.1);
    md_system_set_particle(sys, 1, 0.1);
    sys->x[0] = 3;
    sys->x[1] = 3.5;
    sys->y[0] = sys->y[1] = 3;
    rc = p.integrator->init(sys);
    sys->vx[1] = NAN;
    for (int s = 0; s < 10 && rc == GV_OK; s++) rc = p.integrator->step(sys);
    GV_CHECK(rc == GV_EUNSTABLE, "NaN velocity -> GV_EUNSTABLE within a few steps (verlet)");
    md_system_free(sys);
}

/* Moving plates: the plate velocity enters v. A plate of infinite mass moving at V hits a
 * particle at rest; afterwards the particle moves at (1 + e_w) V (restitution of the relative
 * normal speed, e_w = exp(-gamma_n t_c/2) with m_e = m). With A = 1 cm, f = 5 Hz the plate
 * speed is V = 2 pi f A = 31.4 cm/s and changes by A (2 pi f)^2 t_c = 0.05 cm/s (0.15%) during
 * the contact, so the stated accuracy is 1% (plate acceleration + the integrators' 5e-3 in e).
 * The top plate, top_gap above, moves with it: a particle rising at 100 cm/s into it leaves at
 * V - e_w (100 - V). */
static void test_plates(const md_integrator_type *integ)
{
    md_params p = test_params(1);
    p.amp = 1;
    p.freq = 5;
    p.top_gap = 10;
    p.integrator = integ;
    double tc_w = 0, e_w = 0;
    for (int top = 0; top < 2; top++) {
        md_system *sys = md_system_alloc(&p);
        if (!sys) return;
        md_system_set_particle(sys, 0, 0.1);
        double m = sys->m[0];
        tc_w = md_contact_time(p.kn, p.gamma_n, m);
        e_w = exp(-0.5 * p.gamma_n * tc_w);
        double V = 2 * M_PI * p.freq * p.amp;
        sys->x[0] = 5;
        sys->y[0] = top ? p.top_gap - 0.1 - 0.002 : 0.1 + 0.001;
        sys->vy[0] = top ? 100 : 0;
        md_system_start_vibration(sys);
        int rc = integ->init(sys);
        for (long s = 0; !rc && s < 2000; s++) rc = integ->step(sys); /* 0.01 s */
        GV_CHECK(rc == GV_OK, "plate collision run");
        double want = top ? V - e_w * (100 - V) : (1 + e_w) * V;
        char what[96];
        snprintf(what, sizeof what, "%s plate at %.1f cm/s: v after = %s (%s)",
                 top ? "top" : "bottom", V, top ? "V - e_w (100 - V)" : "(1 + e_w) V", integ->name);
        gv_check_close(sys->vy[0], want, 1e-2, 0, what);
        md_system_free(sys);
    }
}

/* Disk mass: m = density pi r^2; the restitution that follows from the closed form, checked
 * against the values quoted in the project notes for r = 0.1 (e_pp = 0.9396, e_w = 0.9157). */
static void test_disk_mass(void)
{
    md_params p = md_params_default();
    p.mass = MD_MASS_DISK;
    double m = md_particle_mass(&p, 0.1);
    gv_check_close(m, 0.5 * M_PI * 0.01, 1e-15, 0, "disk mass = density pi r^2");
    double w_pp = sqrt(p.kn / (0.5 * m) - 0.25 * p.gamma_n * p.gamma_n);
    double w_w = sqrt(p.kn / m - 0.25 * p.gamma_n * p.gamma_n);
    gv_check_close(md_restitution(p.kn, p.gamma_n, 0.5 * m), exp(-0.5 * p.gamma_n * M_PI / w_pp),
                   1e-14, 0, "disk e_pp from the closed form");
    gv_check_close(md_restitution(p.kn, p.gamma_n, 0.5 * m), 0.9396, 0, 5e-5, "disk e_pp = 0.9396");
    gv_check_close(md_restitution(p.kn, p.gamma_n, m), exp(-0.5 * p.gamma_n * M_PI / w_w), 1e-14, 0,
                   "disk e_w from the closed form");
    gv_check_close(md_restitution(p.kn, p.gamma_n, m), 0.9157, 0, 5e-5, "disk e_w = 0.9157");
}

/* md_params_validate rejects p with GV_EINVAL and a message containing `needle`. */
static void rejects(const md_params *p, const char *needle, const char *what)
{
    int rc = md_params_validate(p);
    char buf[512];
    snprintf(buf, sizeof buf, "%s (exit 2, message names '%s'; got: %s)", what, needle,
             rc ? gv_errmsg() : "accepted");
    GV_CHECK(rc == GV_EINVAL && strstr(gv_errmsg(), needle) != NULL, buf);
}

/* Combinations that used to fail, or produce a biased or empty result, only at the end of a
 * run are rejected before it. */
static void test_validate_late(void)
{
    md_params p = md_params_default();
    p.relax_steps = 0; /* with relax_tol = 1e-4: used to skip the relaxation, "settled" */
    rejects(&p, "relax_steps = 0", "relax_steps = 0 with relax_tol > 0 rejected");
    p.relax_tol = 0;
    GV_CHECK(md_params_validate(&p) == GV_OK, "relax_steps = 0 with relax_tol = 0 accepted");
    p = md_params_default();
    p.relax_max_steps = p.relax_steps + 2 * md_relax_chunk(&p) - 1;
    rejects(&p, "relax_max_steps", "relax_max_steps without room for two chunks rejected");
    p.relax_max_steps++;
    GV_CHECK(md_params_validate(&p) == GV_OK, "relax_max_steps = relax_steps + 2 chunks accepted");
    p = md_params_default();
    p.measure_cycles = 0.002; /* 8 steps at f = 50, dt = 5e-6: fewer than sample_interval = 20 */
    rejects(&p, "measure_cycles", "measure window without a sample rejected");
    p.measure_cycles = 0.005; /* exactly 20 steps: one sample */
    GV_CHECK(md_params_validate(&p) == GV_OK, "a window of one sample accepted");
    p = md_params_default();
    p.sample_interval = 5000000;
    rejects(&p, "sample_interval", "sample_interval longer than the window rejected");
    p = md_params_default();
    p.runs = MD_RUNS_MAX + 1; /* the statistics over runs hold MD_RUNS_MAX values */
    rejects(&p, "runs", "runs above MD_RUNS_MAX rejected");
    p = md_params_default();
    p.fill_fraction = 0;
    rejects(&p, "fill_fraction", "fill_fraction = 0 rejected");
    p = md_params_default();
    p.amp = 60;
    p.cell_h = 1e-4; /* (50 + 60)/1e-4 = 1.1e6 cells */
    rejects(&p, "cell_h", "more than 1e6 observation cells (amplitude included) rejected");
}

/* The stability bounds of md_integrator_type (justified in test_md_collision): t_c/dt of the
 * smallest pair and gamma dt of both damping terms, per integrator; the paper's scene passes. */
static void test_validate_bounds(void)
{
    md_params p = md_params_default();
    GV_CHECK(md_params_validate(&p) == GV_OK, "paper defaults accepted (gear)");
    p.integrator = &md_integrator_verlet;
    GV_CHECK(md_params_validate(&p) == GV_OK, "paper defaults accepted (verlet)");
    p = md_params_default();
    p.dt = 6e-6; /* mean pair 7.6 steps (>= 5), smallest pair 3.52 (< 4.1) */
    rejects(&p, "smallest pair", "gear: smallest pair below 4.1 steps rejected");
    rejects(&p, "dt = 6e-06", "gear: the smallest-pair message names dt");
    p.integrator = &md_integrator_verlet;
    GV_CHECK(md_params_validate(&p) == GV_OK, "verlet: smallest pair at 3.52 steps accepted");
    p.dt = 7.5e-6; /* 2.82 steps */
    rejects(&p, "smallest pair", "verlet: smallest pair below 3 steps rejected");
    p = md_params_default();
    p.radius_sd = 0.03; /* r_min = 0.04: t_c = 1.15e-5 s = 2.3 steps at dt = 5e-6 */
    rejects(&p, "radius_mean - 2 radius_sd", "wide radius distribution rejected at the paper's dt");
    p = md_params_default();
    p.gamma_s = 3e4; /* gamma_s dt = 0.15 > 0.12 */
    rejects(&p, "gamma_s", "gear: gamma_s dt above 0.12 rejected");
    p.integrator = &md_integrator_verlet;
    GV_CHECK(md_params_validate(&p) == GV_OK, "verlet: gamma_s dt = 0.15 accepted");
    p.gamma_s = 2.1e5; /* 1.05 */
    rejects(&p, "gamma_s", "verlet: gamma_s dt above 1 rejected");
    p = md_params_default();
    p.gamma_n = 1.3e5; /* not overdamped for the mean pair (limit 1.38e5), t_c/5 > dt */
    p.dt = 1e-6;       /* gamma_n dt = 0.13 > 0.12 */
    rejects(&p, "gamma_n", "gear: gamma_n dt above 0.12 rejected");
    p.dt = 5e-7; /* 0.065 */
    GV_CHECK(md_params_validate(&p) == GV_OK, "gear: gamma_n dt = 0.065 accepted");
}

/* Without validation (a hand-built md_params), relax_steps = 0 with relax_tol > 0 relaxes in
 * chunks: the loop no longer skips the settling test and reports an unrelaxed pile settled. */
static void test_relax_zero_protocol(void)
{
    md_params p = md_params_default();
    p.n = 20;
    p.runs = 1;
    p.relax_steps = 0;
    p.relax_max_steps = 20000;
    p.transient_cycles = 0;
    p.measure_cycles = 0.05;
    long k0;
    size_t nc = md_observer_ncell(&p, &k0);
    md_run_result r;
    int rc = md_protocol_single(&p, 7, &r, nc);
    GV_CHECK(rc == GV_OK, "hand-built relax_steps = 0 run succeeds");
    if (rc) return;
    printf("# relax_steps = 0, relax_tol = 1e-4 (unvalidated): %ld steps, settled %d\n",
           r.relax_steps, r.relax_settled);
    GV_CHECK(r.relax_steps >= 2000 || !r.relax_settled,
             "relax_steps = 0: settled only after two chunks of relaxation");
    GV_CHECK(r.relax_steps > 0, "relax_steps = 0: the settling chunks are run");
    md_run_result_free(&r);
}

/* Parameter validation of the combinations. */
static void test_validate(void)
{
    md_params p = md_params_default();
    GV_CHECK(md_params_validate(&p) == GV_OK, "paper defaults are valid");
    p.dt = 1e-5; /* t_c/5 = 9.1e-6 */
    GV_CHECK(md_params_validate(&p) == GV_EINVAL, "dt > t_c/5 rejected");
    p = md_params_default();
    p.radius_sd = 0.05;
    GV_CHECK(md_params_validate(&p) == GV_EINVAL, "radius_sd >= radius_mean/2 rejected");
    p = md_params_default();
    p.gamma_n = 1e6;
    GV_CHECK(md_params_validate(&p) == GV_EINVAL, "overdamped contact rejected");
    p = md_params_default();
    p.width = 0.5;
    GV_CHECK(md_params_validate(&p) == GV_EINVAL, "W below two cut-offs rejected");
}

/* Runs the physics checks (fast ones first). */
/* The plate's power (md_plate_power): its integral over a run is the particles' energy change.
 * With gravity and pair forces conservative, d/dt (kinetic + potential + pair elastic energy)
 * = sum over plate contacts of F . v_i, so the trapezoid integral of md_plate_power over the
 * steps equals that energy's change up to the quadrature's O(dt^2) (a contact lasts ~9 steps at
 * dt = 5e-6). The plate vibrates at A = 0.02 cm, f = 50 Hz. Two cases, each at dt and dt/4:
 * (a) one disk striking the plate at 60 deg with friction (mu = 0.2, ks = 1e4) and the
 * paper's damping: the contact dissipates, the tangential spring too, and the plate moves;
 * (b) 20 elastic disks (gamma_n = 0, mu = 0), on which the plate works (its elastic energy is left out of
 * md_system_energy's total: it is not the particles'). Returns |int P dt - dE| / |dE|.
 * md_plate_power takes the force of the step's evaluation and the velocity after the step.
 * Measured (Gear, Verlet): (a) 6.6e-5, 2e-13 at dt = 5e-6 and 1.6e-6, 3e-13 at 1.25e-6
 * (velocity Verlet's kicks make the trapezoid of F . v its energy change exactly); (b)
 * 5.2e-2, 3.3e-2 and 2.1e-3, 2.9e-3, the integrators' own energy error included
 * (test_energy). Asserted: below 1e-2 at dt/4, and at least 3 times below the error at dt
 * (first order at least: a damped contact's force jumps where it begins) unless at
 * rounding. */
static double plate_power_error(int many, double dt, const md_integrator_type *integ)
{
    md_params p = test_params(many ? 20 : 1);
    p.width = 1;
    p.gravity = 981;
    p.dt = dt;
    p.integrator = integ;
    p.top_gap = 20;
    p.amp = 0.02;
    p.freq = 50;
    if (many) {
        p.gamma_n = 0;
    } else {
        p.mu = 0.2;
        p.ks = 1e4;
    }
    md_system *sys = md_system_alloc(&p);
    if (!sys) return NAN;
    double err = NAN;
    if (many) {
        if (md_system_insert(sys, 77)) goto done;
        md_system_start_vibration(sys);
    } else {
        md_system_set_particle(sys, 0, 0.1);
        sys->x[0] = 0.5;
        sys->y[0] = 0.1 + 0.01;
        sys->vx[0] = 50 * cos(M_PI / 3);
        sys->vy[0] = -50 * sin(M_PI / 3);
        md_system_start_vibration(sys); /* the plate meets it 0.2 ms on, moving up */
    }
    if (integ->init(sys)) goto done;
    /* the particles' energy: md_system_energy less the plates' elastic energy */
    double e0 = NAN, work = 0, P0 = md_plate_power(sys);
    long steps = (long)llround((many ? 0.04 : 0.002) / dt);
    for (long s = 0; s <= steps; s++) {
        if (s > 0) {
            if (integ->step(sys)) goto done;
            double P1 = md_plate_power(sys);
            work += 0.5 * dt * (P0 + P1);
            P0 = P1;
        }
        double yb, vb, e = md_system_energy(sys);
        md_wall_state(sys, sys->t, &yb, &vb);
        for (size_t i = 0; i < sys->n; i++) {
            double ob = sys->r[i] - (sys->y[i] - yb);
            if (ob > 0) e -= 0.5 * p.kn * ob * ob;
        }
        if (s == 0) e0 = e;
        if (s == steps) err = fabs(work - (e - e0)) / fabs(e - e0);
    }
done:
    md_system_free(sys);
    return err;
}

static void test_plate_power(void)
{
    const md_integrator_type *integ[2] = {&md_integrator_gear, &md_integrator_verlet};
    for (int g = 0; g < 2; g++)
        for (int many = 0; many < 2; many++) {
            double e1 = plate_power_error(many, 5e-6, integ[g]);
            double e4 = plate_power_error(many, 1.25e-6, integ[g]);
            char what[160];
            snprintf(what, sizeof what,
                     "plate power, %s, %s: |int P dt - dE|/|dE| = %.3g (dt 5e-6), %.3g (1.25e-6)",
                     many ? "20 elastic disks, vibrating plate" : "one disk, oblique, friction",
                     integ[g]->name, e1, e4);
            printf("%s\n", what);
            /* first order at least (a damped contact's force jumps where it begins), unless
             * already at rounding (Verlet's single disk: its trapezoid is its energy change) */
            GV_CHECK(e4 < 1e-2 && (e4 < e1 / 3 || e1 < 1e-10), what);
        }
}

int main(void)
{
    gv_init();
    test_single();
    test_sliding(MD_SHEAR_TOTAL, &md_integrator_gear);
    test_sliding(MD_SHEAR_TOTAL, &md_integrator_verlet);
    test_sliding(MD_SHEAR_RESCALE, &md_integrator_gear);
    test_seam(1);
    test_seam(10);
    test_blowup();
    test_validate();
    test_validate_late();
    test_validate_bounds();
    test_relax_zero_protocol();
    test_disk_mass();
    test_plates(&md_integrator_gear);
    test_plates(&md_integrator_verlet);
    test_history_rebuild();
    test_history_reset();
    test_list_complete(3, 150);
    test_list_complete(1, 50);
    test_energy();
    test_plate_power();
    return gv_test_summary("test_md_physics");
}
