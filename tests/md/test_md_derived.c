/* test_md_derived.c: derived quantities and integrator details checked against references
 * computed here, independently of md's own output:
 *  - the wall dashpot: the force of a plate contact, F_n = k_n ov - gamma_n m (v - v_plate)
 *    (paper Eq. (fn) with the wall as a particle of infinite mass moving with the plate),
 *    compared with the contact law's compute() on one particle with the plate state set;
 *  - N_p/N and y_exp of a tiny protocol run, against a replay of the same deterministic run
 *    in which the test counts the overlapping pairs and computes y_cm from the positions
 *    itself (its own loops, not md_ycm or sys->contacts);
 *  - the order of the Gear integrator on a smooth trajectory (a disk squeezed between the two
 *    plates: a damped harmonic oscillator with a closed-form solution);
 *  - the plate velocity that velocity Verlet feeds the dashpot (the half step): the same
 *    squeezed disk between vibrating plates, a forced damped oscillator, against an RK4
 *    reference integrated here with a step 100 times finer; second order in dt.
 */
#include "gv_util.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <cjson/cJSON.h>

#include "gv_error.h"
#include "gv_test.h"
#include "md_test_util.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* The bottom and top plate forces of one particle against Eq. (fn) written out here:
 * bottom overlap ov = r - (y - y_b), F_y = k_n ov - gamma_n m (v_y - v_b); top overlap
 * ov = r - (y_b + gap - y), F_y = -(k_n ov + gamma_n m (v_y - v_b)); plus gravity -m g.
 * The plate velocity v_b = 7 cm/s is set by hand; a dashpot that ignored it would be off by
 * gamma_n m v_b = 1e3 * 2.1e-3 * 7 = 15 dyn against a force of about 5e3 dyn. */
static void test_wall_dashpot(void)
{
    for (int top = 0; top < 2; top++) {
        md_params p = test_params(1);
        p.gravity = 981;
        p.top_gap = 10;
        p.amp = 0.5;
        md_system *sys = md_system_alloc(&p);
        GV_CHECK(sys != NULL, "alloc");
        if (!sys) return;
        const double r = 0.1, yb = 0.3, vb = 7, vy = -2, ov = 1e-3;
        md_system_set_particle(sys, 0, r);
        sys->x[0] = 5;
        sys->y[0] = top ? yb + p.top_gap - r + ov : yb + r - ov;
        sys->vy[0] = vy;
        /* the plate lists take in particles within the amplitude of the plates' rest
         * positions: amp = 0.5 covers yb = 0.3 */
        int rc = md_neighbor_rebuild(sys);
        sys->wall_y = yb;
        sys->wall_v = vb;
        if (!rc) rc = sys->law->compute(sys);
        GV_CHECK(rc == GV_OK, "compute");
        double m = sys->m[0];
        double want = top ? -(p.kn * ov + p.gamma_n * m * (vy - vb)) - m * p.gravity
                          : p.kn * ov - p.gamma_n * m * (vy - vb) - m * p.gravity;
        size_t i = pid(sys, 0);
        gv_check_close(sys->fy[i], want, 1e-12, 0,
                       top ? "top plate: F = -(k ov + gamma_n m (v - v_b)) - m g"
                           : "bottom plate: F = k ov - gamma_n m (v - v_b) - m g");
        gv_check_close(sys->fx[i], 0, 0, 1e-12, "no tangential force (vx = 0, frictionless)");
        md_system_free(sys);
    }
}

/* Mass-weighted mean height of the particles, computed here from y and m. */
static double my_ycm(const md_system *sys)
{
    double sm = 0, smy = 0;
    for (size_t i = 0; i < sys->n; i++) {
        sm += sys->m[i];
        smy += sys->m[i] * sys->y[i];
    }
    return smy / sm;
}

/* Number of particle pairs whose disks overlap (minimum image in x), by brute force. */
static long my_overlaps(const md_system *sys)
{
    const double W = sys->p.width;
    long k = 0;
    for (size_t i = 0; i < sys->n; i++)
        for (size_t j = i + 1; j < sys->n; j++) {
            double dx = fmod(sys->x[i] - sys->x[j], W), dy = sys->y[i] - sys->y[j];
            if (dx > 0.5 * W) dx -= W;
            if (dx < -0.5 * W) dx += W;
            double rs = sys->r[i] + sys->r[j];
            k += dx * dx + dy * dy < rs * rs;
        }
    return k;
}

/* The parameters of the tiny protocol run (velocity Verlet: its force, and so the contact
 * count, is evaluated at the positions the step ends with). */
static md_params tiny_protocol(void)
{
    md_params p = md_params_default();
    p.n = 12;
    p.runs = 2;
    p.integrator = &md_integrator_verlet;
    p.relax_steps = 100000;
    p.relax_tol = 0;
    p.transient_cycles = 0.5;
    p.measure_cycles = 1;
    p.sample_interval = 50;
    p.n = 30;
    p.amp = 0.01; /* Gamma = 1: the bed stays dense, with contacts to count */
    return p;
}

/* Replay run k of the protocol step by step (the same deterministic sequence as
 * md_protocol_single: insertion with the run's seed, init, relaxation, vibration, transient,
 * measurement) and compute y_cm at rest, the mean y_cm and the mean number of overlapping
 * pairs per particle over the samples with the test's own loops. Returns 0 on success. */
static int replay(const md_params *p, long k, double *ycm_rest, double *ycm_vib, double *np)
{
    md_system *sys = md_system_alloc(p);
    if (!sys) return 1;
    int rc = md_system_insert(sys, md_run_seed(p->seed, k));
    if (!rc) rc = p->integrator->init(sys);
    for (long s = 0; !rc && s < p->relax_steps; s++) rc = p->integrator->step(sys);
    *ycm_rest = my_ycm(sys);
    md_system_start_vibration(sys);
    long ntr = md_cycle_steps(p, p->transient_cycles), nme = md_cycle_steps(p, p->measure_cycles);
    for (long s = 0; !rc && s < ntr; s++) rc = p->integrator->step(sys);
    double sy = 0, sc = 0;
    long ns = 0;
    for (long s = 1; !rc && s <= nme; s++) {
        rc = p->integrator->step(sys);
        if (!rc && s % p->sample_interval == 0) {
            sy += my_ycm(sys);
            sc += (double)my_overlaps(sys);
            ns++;
        }
    }
    md_system_free(sys);
    if (rc || ns == 0) return 1;
    *ycm_vib = sy / (double)ns;
    *np = sc / (double)ns / (double)p->n;
    return 0;
}

/* N_p/N, y_cm and y_exp of md_protocol_run and of the summary JSON against the replay. The
 * reference numbers: N_p/N = (overlapping pairs counted here, summed over samples) /
 * (samples N); y_exp = mean over runs of (replayed mean y_cm - replayed y_cm at rest). */
static void test_protocol_scalars(void)
{
    md_params p = tiny_protocol();
    md_result res;
    int rc = md_protocol_run(&p, &res, NULL);
    GV_CHECK(rc == GV_OK, "tiny protocol run");
    if (rc) return;
    double yexp_sum = 0, np_sum = 0;
    for (long k = 0; k < p.runs; k++) {
        double yr = NAN, yv = NAN, np = NAN;
        GV_CHECK(replay(&p, k, &yr, &yv, &np) == 0, "replay of the run");
        printf("# run %ld: N_p/N %.6f (replay %.6f), y_cm rest %.6f vib %.6f (replay %.6f %.6f)\n",
               k, res.run[k].np_over_n, np, res.run[k].y_cm_rest, res.run[k].y_cm_vib, yr, yv);
        GV_CHECK(np > 0.02, "the bed has contacts to count");
        gv_check_close(res.run[k].np_over_n, np, 1e-12, 0, "N_p/N = counted overlapping pairs / N");
        gv_check_close(res.run[k].y_cm_rest, yr, 1e-12, 0, "y_cm at rest from the positions");
        gv_check_close(res.run[k].y_cm_vib, yv, 1e-12, 0, "mean y_cm from the positions");
        yexp_sum += yv - yr;
        np_sum += np;
    }
    gv_provenance pv = {"test_md_derived", 0, NULL, NULL, 0};
    cJSON *o = md_summary_json(&res, &pv);
    GV_CHECK(o != NULL, "summary JSON");
    if (o) {
        cJSON *ye = cJSON_GetObjectItem(cJSON_GetObjectItem(o, "y_exp"), "mean");
        cJSON *npj = cJSON_GetObjectItem(cJSON_GetObjectItem(o, "np_over_n"), "mean");
        GV_CHECK(cJSON_IsNumber(ye) && cJSON_IsNumber(npj), "y_exp and np_over_n are numbers");
        if (cJSON_IsNumber(ye) && cJSON_IsNumber(npj)) {
            printf("# y_exp %.6g (replay %.6g)\n", ye->valuedouble, yexp_sum / (double)p.runs);
            GV_CHECK(fabs(yexp_sum) > 1e-4, "the bed expands measurably");
            gv_check_close(ye->valuedouble, yexp_sum / (double)p.runs, 1e-9, 0,
                           "summary y_exp = mean of (y_cm vib - y_cm rest)");
            gv_check_close(npj->valuedouble, np_sum / (double)p.runs, 1e-9, 0,
                           "summary N_p/N = mean over runs");
        }
        cJSON_Delete(o);
    }
    md_result_free(&res);
}

/* A disk of radius 0.1 squeezed between the plates (gap 2 r - 2 d0, overlap d0 with each):
 * u = y - y_b - gap/2 obeys u'' = -w0^2 u - 2 gamma_n u' - a_b(t), w0^2 = 2 k_n/m, as long
 * as |u| < d0. Returns the system (plates fixed unless `vib`), NULL on failure. */
static md_system *squeezed(const md_integrator_type *integ, double dt, double gamma_n, int vib,
                           double amp, double freq, double u0, double du0)
{
    const double r = 0.1, d0 = 1e-3;
    md_params p = test_params(1);
    p.dt = dt;
    p.integrator = integ;
    p.gamma_n = gamma_n;
    p.top_gap = 2 * r - 2 * d0;
    p.amp = amp;
    p.freq = freq;
    md_system *sys = md_system_alloc(&p);
    if (!sys) return NULL;
    md_system_set_particle(sys, 0, r);
    sys->x[0] = 5;
    if (vib) md_system_start_vibration(sys);
    double yb, vb;
    md_wall_state(sys, 0, &yb, &vb);
    sys->y[0] = yb + 0.5 * p.top_gap + u0;
    sys->vy[0] = vb + du0;
    if (integ->init(sys)) {
        md_system_free(sys);
        return NULL;
    }
    return sys;
}

/* Gear's signed relative error of u at T = 2e-4 s (2.2 periods) on the free damped oscillator
 * (gamma_n = 1e3, u0 = d0/2, u'0 = 0), against the closed form
 * u = exp(-b t) (u0 cos(w t) + (b u0/w) sin(w t)), b = gamma_n, w = sqrt(w0^2 - b^2). */
static double gear_error(double dt)
{
    const double gn = 1e3, u0 = 5e-4, T = 2e-4;
    md_system *sys = squeezed(&md_integrator_gear, dt, gn, 0, 0, 0, u0, 0);
    if (!sys) return NAN;
    double w0sq = 2 * sys->p.kn / sys->m[0], b = gn, w = sqrt(w0sq - b * b);
    /* start from the exact predicted state at t = dt (init sets q3..q5 = 0, an O(dt^3)
     * start error): u and u' from the closed form, higher derivatives from the ODE,
     * u^(k+2) = -w0^2 u^(k) - 2 b u^(k+1) */
    double d[6], e0 = exp(-b * dt), c = cos(w * dt), sn = sin(w * dt), fac = dt;
    d[0] = e0 * (u0 * c + b * u0 / w * sn);
    d[1] = e0 * (-u0 * w * sn + b * u0 * c) - b * d[0];
    for (int k = 2; k < 6; k++) d[k] = -w0sq * d[k - 2] - 2 * b * d[k - 1];
    sys->gear.py[0] = 0.5 * sys->p.top_gap + d[0];
    sys->gear.pvy[0] = d[1];
    for (int k = 2; k < 6; k++) {
        fac *= dt / k;
        sys->gear.gy[k - 2][0] = fac * d[k];
    }
    long nsteps = lround(T / dt);
    int rc = 0;
    for (long s = 0; !rc && s < nsteps; s++) rc = sys->p.integrator->step(sys);
    double t = sys->t;
    double want = exp(-b * t) * (u0 * cos(w * t) + b * u0 / w * sin(w * t));
    double got = sys->y[0] - 0.5 * sys->p.top_gap;
    md_system_free(sys);
    return rc ? NAN : (got - want) / u0;
}

/* The Gear predictor-corrector with the coefficients for velocity-dependent forces is fifth
 * order in the global error on this smooth trajectory (measured, signed relative errors at
 * dt = 2e-6, 1e-6, 5e-7, 2.5e-7 s: -7.85e-6, -1.97e-7, -5.25e-9, -1.49e-10, orders 5.3, 5.2,
 * 5.1). A wrong corrector coefficient adds a term of lower order (C1 = 250/360 adds one
 * growing like dt^4 of the opposite sign: 5.25e-9 and 5.17e-10 at the two smallest dt), so
 * the order over each of the two finest halvings must exceed 4.5. */
static void test_gear_order(void)
{
    double e1 = gear_error(1e-6), e2 = gear_error(5e-7), e3 = gear_error(2.5e-7);
    double o12 = log2(fabs(e1 / e2)), o23 = log2(fabs(e2 / e3));
    printf("# Gear squeezed oscillator: signed rel. error %.3e %.3e %.3e at dt 1e-6 5e-7 2.5e-7, "
           "orders %.2f %.2f\n", e1, e2, e3, o12, o23);
    GV_CHECK(isfinite(e1) && isfinite(e2) && isfinite(e3), "Gear runs");
    GV_CHECK(o12 > 4.5, "Gear: order above 4.5 from dt 1e-6 to 5e-7");
    GV_CHECK(o23 > 4.5, "Gear: order above 4.5 from dt 5e-7 to 2.5e-7");
    GV_CHECK(fabs(e1) < 1e-6, "Gear: relative error below 1e-6 at dt = 1e-6");
}

/* Right-hand side of the forced damped oscillator u'' = -w0sq u - 2 g u' + A w^2 sin(w t). */
static void forced_rhs(double t, const double s[2], double d[2], double w0sq, double g, double A,
                       double w)
{
    d[0] = s[1];
    d[1] = -w0sq * s[0] - 2 * g * s[1] + A * w * w * sin(w * t);
}

/* RK4 solution of forced_rhs from u = u' = 0 at t = 0 to T in n steps (the reference). */
static double forced_rk4(double T, long n, double w0sq, double g, double A, double w)
{
    double s[2] = {0, 0}, h = T / (double)n;
    for (long k = 0; k < n; k++) {
        double t = (double)k * h, k1[2], k2[2], k3[2], k4[2], q[2];
        forced_rhs(t, s, k1, w0sq, g, A, w);
        for (int c = 0; c < 2; c++) q[c] = s[c] + 0.5 * h * k1[c];
        forced_rhs(t + 0.5 * h, q, k2, w0sq, g, A, w);
        for (int c = 0; c < 2; c++) q[c] = s[c] + 0.5 * h * k2[c];
        forced_rhs(t + 0.5 * h, q, k3, w0sq, g, A, w);
        for (int c = 0; c < 2; c++) q[c] = s[c] + h * k3[c];
        forced_rhs(t + h, q, k4, w0sq, g, A, w);
        for (int c = 0; c < 2; c++) s[c] += h / 6 * (k1[c] + 2 * k2[c] + 2 * k3[c] + k4[c]);
    }
    return s[0];
}

/* Verlet on the squeezed disk between plates vibrating with A = 0.01 cm, f = 1000 Hz,
 * gamma_n = 2e4 1/s, starting at rest relative to the plates (u = u' = 0): the relative error
 * of u at T = 7.5e-4 s (3/4 of a period: the plate acceleration is largest there) against forced_rk4 with a step of dt/100, relative to the amplitude of
 * the forced response A w^2/w0^2. The size of the error that a wrong plate velocity makes
 * (derived here): the dashpot compares the half-step particle velocity v(t + dt/2) with the
 * plate velocity; taken at t + dt instead of t + dt/2 the plate velocity is off by
 * a_b dt/2, a force error 2 gamma_n m a_b dt/2 on both plates together, which displaces u by
 * about gamma_n a_b dt/w0^2, a relative error of gamma_n dt = 2e-2 at dt = 1e-6. With the
 * right plate velocity the remaining error is the half-step velocity's lag in the dashpot,
 * gamma_n u'' dt with u'' of order (w/w0)^2 a_b, about 100 times smaller. */
static double verlet_forced_error(double dt)
{
    const double gn = 2e4, A = 0.01, f = 1000, T = 7.5e-4;
    md_system *sys = squeezed(&md_integrator_verlet, dt, gn, 1, A, f, 0, 0);
    if (!sys) return NAN;
    long nsteps = lround(T / dt);
    int rc = 0;
    for (long s = 0; !rc && s < nsteps; s++) rc = sys->p.integrator->step(sys);
    double w = 2 * M_PI * f, t = sys->t, yb = A * sin(w * t);
    double w0sq = 2 * sys->p.kn / sys->m[0];
    double want = forced_rk4(t, 100 * nsteps, w0sq, gn, A, w);
    double got = sys->y[0] - yb - 0.5 * sys->p.top_gap;
    md_system_free(sys);
    /* relative to the amplitude of the forced response A w^2 / w0^2 */
    return rc ? NAN : fabs(got - want) / (A * w * w / w0sq);
}

/* Velocity Verlet with the plate velocity at the half step: the error of the forced squeezed
 * disk is far below the 2e-2 a plate velocity a half step late would give (measured: 1.7e-4
 * at dt = 1e-6, and 2.0e-2 with the plate velocity taken at t + dt), and it converges
 * (halving dt about halves it: the dashpot with the half-step velocity is first order in dt,
 * measured ratio 2.02). */
static void test_verlet_plate_velocity(void)
{
    double e1 = verlet_forced_error(1e-6), e2 = verlet_forced_error(5e-7);
    printf("# Verlet forced squeezed oscillator: rel. error %.3e %.3e at dt 1e-6 5e-7, order %.2f\n",
           e1, e2, log2(e1 / e2));
    GV_CHECK(isfinite(e1) && isfinite(e2), "Verlet runs");
    GV_CHECK(e1 < 1e-3, "Verlet on vibrating plates: error below 1e-3 at dt = 1e-6 (2e-2 if the "
                        "plate velocity were a half step late)");
    GV_CHECK(e1 / e2 > 1.7, "Verlet on vibrating plates: the error falls with dt (ratio > 1.7)");
}

/* Runs the checks. */
int main(void)
{
    gv_init();
    test_wall_dashpot();
    test_gear_order();
    test_verlet_plate_velocity();
    test_protocol_scalars();
    return gv_test_summary("test_md_derived");
}
