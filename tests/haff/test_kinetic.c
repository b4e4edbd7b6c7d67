/* test_kinetic.c: the kinetic closure (haff/closures/closure_kinetic.h): its transport coefficients in the
 * limits the literature gives, the exact phase-averaged plate flux against direct quadrature,
 * the dilute isothermal bed against its closed form, conservation of mass and energy, grid
 * convergence with an honest error estimate, the hard cases, a 60-point sweep, and the scene
 * derivations shared with md.
 *
 * Reference values and where they come from:
 *  - dilute disks at e = 0.9: kappa* = 1.0205, mu* = 0.1625 (first Sonine approximation with
 *    the a2 correction; the d-dimensional dilute results of Brey, Dufty, Kim and Santos,
 *    Phys. Rev. E 58, 4638 (1998) as generalised by Garzo and Dufty (1999), at d = 2);
 *  - elastic disks: mu* = 0 and the Enskog conductivity kappa* = 1/chi + 3 phi + (9/4 + 4/pi)
 *    phi^2 chi, the e = 1 limit of Garzo and Dufty's kappa* (whose three-dimensional analogue is
 *    Chapman and Cowling's Enskog result);
 *  - e = 0.9 dense values at phi = 0.1, 0.3, 0.5 (Henderson chi): an independent Python
 *    transcription of the same first-Sonine formulas, itself checked against the d = 3
 *    Garzo-Dufty routine of MFiX and against numerical Chapman-Enskog projections for disks;
 *  - the plate flux: direct GSL quadrature of its defining integral;
 *  - the dilute isothermal bed: the closed form derived in the test's comment.
 */
#include "gv_util.h"
#include "gv_error.h"
#include "gv_grain.h"
#include "gv_keys.h"
#include "gv_test.h"
#include "bvp_collocation.h"
#include "closure_kinetic.h"
#include "relax_mol.h"
#include "haff_solve.h"
#include "kinetic_request.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_randist.h>


/* 1. Transport coefficients in their known limits. */
static void test_coefficients(void)
{
    haff_kinetic_coef c;
    /* dilute, e = 0.9 */
    haff_kinetic_coefficients(0, 0.9, 0.83, 1, &c);
    gv_check_close(c.kappa, 1.0205, 0, 5e-5, "dilute kappa* at e = 0.9");
    gv_check_close(c.mu, 0.1625, 0, 5e-5, "dilute mu* at e = 0.9");
    double e = 0.9, a2 = 16 * (1 - e) * (1 - 2 * e * e) / (9 + 48 - e * (41 - 16) + 30 * (1 - e) * e * e);
    gv_check_close(c.a2, a2, 1e-14, 0, "a2 of van Noije and Ernst at d = 2");
    gv_check_close(c.a2, -0.026862, 0, 5e-7, "a2(0.9) = -0.026862");
    haff_kinetic_coefficients(0, 0.9, 0.83, 0, &c);
    gv_check_close(c.kappa, 1.0205, 0, 5e-5, "Boltzmann mode: dilute kappa*");
    GV_CHECK(c.chi == 1 && c.pstar == 1, "Boltzmann mode: chi = 1, P* = 1");
    /* elastic: Enskog disks */
    double phis[] = {0.1, 0.3, 0.5};
    for (int i = 0; i < 3; i++) {
        haff_kinetic_coefficients(phis[i], 1, 0.83, 1, &c);
        double ref = 1 / c.chi + 3 * phis[i] + (2.25 + 4 / M_PI) * phis[i] * phis[i] * c.chi;
        gv_check_close(c.kappa, ref, 1e-13, 0, "elastic kappa* = Enskog disks");
        gv_check_close(c.mu, 0, 0, 1e-15, "elastic mu* = 0");
        gv_check_close(c.pstar, 1 + 2 * phis[i] * c.chi, 1e-14, 0, "P* = 1 + (1+e) phi chi");
        /* below freezing chi is Henderson's (the logistic weight is < 1e-7 there) */
        double ph = phis[i], chiH = (1 - 7 * ph / 16) / ((1 - ph) * (1 - ph));
        gv_check_close(c.chi, chiH, 1e-6, 0, "chi = Henderson below freezing");
    }
    /* e = 0.9, dense: the independent transcription's values (header) */
    struct {
        double phi, kappa, mu;
    } tab[] = {{0.1, 1.151647, 0.194720}, {0.3, 1.779187, 0.324569}, {0.5, 3.751446, 0.756851}};
    for (int i = 0; i < 3; i++) {
        haff_kinetic_coefficients(tab[i].phi, 0.9, 0.83, 1, &c);
        char what[96];
        snprintf(what, sizeof what, "e = 0.9, phi = %.1f: kappa* %.6f", tab[i].phi, c.kappa);
        gv_check_close(c.kappa, tab[i].kappa, 0, 2e-6, what);
        snprintf(what, sizeof what, "e = 0.9, phi = %.1f: mu* %.6f", tab[i].phi, c.mu);
        gv_check_close(c.mu, tab[i].mu, 0, 2e-6, what);
    }
    /* near close packing chi diverges like chi_f (phi_c - phi_f)/(phi_c - phi) */
    double phic = 0.83, chif = (1 - 7 * 0.69 / 16) / (0.31 * 0.31);
    for (double gap = 1e-2; gap > 1e-7; gap /= 10) {
        haff_kinetic_coefficients(phic - gap, 0.9, phic, 1, &c);
        gv_check_close(c.chi * gap, chif * (phic - 0.69), 1e-4, 0, "chi ~ 1/(phi_c - phi)");
    }
    /* chi increases and d ln chi/d phi is its logarithmic derivative (central differences) */
    double prev = 0;
    for (double ph = 0.01; ph < 0.829; ph += 0.004) {
        haff_kinetic_coef a, b;
        haff_kinetic_coefficients(ph, 0.9, phic, 1, &c);
        haff_kinetic_coefficients(ph - 1e-7, 0.9, phic, 1, &a);
        haff_kinetic_coefficients(ph + 1e-7, 0.9, phic, 1, &b);
        GV_CHECK(c.chi > prev, "chi increases with phi");
        gv_check_close(c.dlnchi, (log(b.chi) - log(a.chi)) / 2e-7, 1e-5, 1e-5, "d ln chi/d phi");
        prev = c.chi;
    }
}

/* The defining integral of the plate flux at one phase (closure_kinetic.h):
 * int_0^inf phi(w - a) [(1 + e) a w^2 - (1 - e^2) w^3/2 - s w] dw. */
struct flux_ctx {
    double a, e, s;
};

static double flux_integrand(double w, void *p)
{
    const struct flux_ctx *c = p;
    double ph = gsl_ran_ugaussian_pdf(w - c->a);
    return ph * ((1 + c->e) * c->a * w * w - 0.5 * (1 - c->e * c->e) * w * w * w - c->s * w);
}

/* 2. The plate flux: closed-form moments against quadrature, phase convergence, and the
 * small-amplitude limit rho_w sqrt(theta/(2 pi)) [(1+e)(1+3e)/2 <V^2> - (1-e^2) theta]. */
static void test_wall_flux(void)
{
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(200);
    double e = 0.9684, s = 0.0098;
    /* one phase (nphase = 1 puts the single midpoint at psi = pi/2, cos = 0): use a0 cos(pi/2)
     * = 0 there, so check the moments at explicit amplitudes through the average of nphase
     * points against the average of quadratures at the same points */
    double a0s[] = {0.1, 0.7, 2.0, 5.0};
    for (int i = 0; i < 4; i++) {
        int np = 8;
        double S, M2, ref = 0;
        haff_kinetic_wall_moments(a0s[i], e, s, np, &S, &M2);
        for (int k = 0; k < np; k++) {
            struct flux_ctx c = {a0s[i] * cos(M_PI * (k + 0.5) / np), e, s};
            gsl_function F = {flux_integrand, &c};
            double val, err;
            gsl_integration_qagiu(&F, 0, 1e-13, 1e-13, 200, w, &val, &err);
            ref += val / np;
        }
        gv_check_close(S, ref, 1e-11, 1e-14, "phase-averaged flux moments against quadrature");
        /* the midpoint rule in the phase converges: 32 points (the closure's) vs 256 */
        double S32, S256, m;
        haff_kinetic_wall_moments(a0s[i], e, s, 32, &S32, &m);
        haff_kinetic_wall_moments(a0s[i], e, s, 256, &S256, &m);
        gv_check_close(S32, S256, 1e-12, 1e-14, "32 phase points are converged");
    }
    gsl_integration_workspace_free(w);
    /* small amplitude: S -> [ (1+e)(1+3e)/2 <a^2> - (1 - e^2) ]/sqrt(2 pi), <a^2> = a0^2/2, and
     * the relative error falls like a0^2 */
    double err_prev = 0;
    for (double a0 = 0.2; a0 > 0.005; a0 /= 2) {
        double S, M2;
        haff_kinetic_wall_moments(a0, e, 0, 32, &S, &M2);
        double small = (0.5 * (1 + e) * (1 + 3 * e) * 0.5 * a0 * a0 - (1 - e * e)) / sqrt(2 * M_PI);
        double err = fabs(S / small - 1);
        if (err_prev > 0) GV_CHECK(err < 0.3 * err_prev, "small-amplitude limit, error ~ a0^2");
        err_prev = err;
        gv_check_close(M2, 0.5 + 0.25 * a0 * a0, 0, a0 * a0 * a0 * a0, "<M2> = 1/2 + <a^2>/2");
    }
    GV_CHECK(err_prev < 1e-3, "small-amplitude limit reached");
}

/* 3. The dilute, nearly isothermal bed. With chi = 1, theta uniform and phi = phi0
 * exp(-g y/theta), the bed's dissipation is int Gamma dy = (2/sqrt(pi)) (1-e^2) sqrt(theta)
 * M^2 g/(rho_p sigma) and the plate delivers (gas density at the wall, small amplitude)
 * (M g/theta) sqrt(theta/(2 pi)) [(1+e_w)(1+3e_w)/2 <V^2> - (1-e_w^2) theta]; equating them,
 * with N_L = 4 M/(pi rho_p sigma) layers,
 *     theta = [(1+e_w)(1+3e_w)/2] <V^2> / [(1 - e_w^2) + (pi/sqrt 2) (1 - e^2) N_L],
 * and the centre of mass of an isothermal atmosphere sits theta/g above the wall. The theory
 * approaches it as e, e_w -> 1 (conduction then outruns dissipation): the error must fall. */
static void test_dilute_isothermal(void)
{
    const char *es[] = {"0.99", "0.999"};
    double errs[2] = {1, 1};
    for (int i = 0; i < 2; i++) {
        char epp[32], ew[32];
        snprintf(epp, sizeof epp, "e_pp=%s", es[i]);
        snprintf(ew, sizeof ew, "e_wall=%s", es[i]);
        const char *sets[] = {"N=4", "x=5", epp, ew, "spring_loss=off", "enskog=off",
                              "wall_rate=gas", NULL};
        haff_request rq;
        GV_CHECK(kin_request(&rq, sets) == GV_OK, "dilute scene");
        haff_result r;
        int rc = haff_solve(&rq, &r);
        GV_CHECK(rc == GV_OK && r.converged, "dilute bed solves");
        if (rc) continue;
        const haff_model *m = &rq.model;
        double e = m->e_pp, ew2 = m->e_w, V2 = 2 * M_PI * M_PI * m->x * m->x;
        double NL = 4 * m->M / (M_PI * m->rho_p * m->sigma);
        double th = 0.5 * (1 + ew2) * (1 + 3 * ew2) * V2 / ((1 - ew2 * ew2) + M_PI / M_SQRT2 * (1 - e * e) * NL);
        errs[i] = fabs(r.T0 / th - 1);
        double ycm = r.y_exp + 0.5 * m->H; /* the theory's centre of mass above its wall */
        char what[128];
        snprintf(what, sizeof what, "e = %s: T0 %.6g against the isothermal %.6g", es[i], r.T0, th);
        GV_CHECK(errs[i] < (i ? 0.003 : 0.03), what);
        gv_check_close(ycm, th / m->g, i ? 0.005 : 0.05, 0, "centre of mass theta/g above the wall");
        haff_result_free(&r);
    }
    GV_CHECK(errs[1] < 0.2 * errs[0], "closer to isothermal as e -> 1");
}

/* Composite Simpson of v over y for points uniform in y (n odd; the spacing is taken from
 * the end points and each step is checked against it), NAN if they are not. */
static double simpson(const double *y, const double *v, size_t n)
{
    if (n < 3 || n % 2 == 0) return NAN;
    double h = (y[n - 1] - y[0]) / (double)(n - 1), s = v[0] + v[n - 1];
    for (size_t i = 1; i + 1 < n; i++) {
        if (fabs(y[i] - y[0] - (double)i * h) > 1e-9 * h) return NAN;
        s += (i % 2 ? 4 : 2) * v[i];
    }
    return s * h / 3;
}


/* 4. Conservation: the mass under the profile and the energy balance q(0) = int Gamma dy,
 * by quadrature of the output sampled on npts points uniform in y (composite Simpson: its
 * error (h/L)^4/180 is below 1e-13 on 20001 points for profiles that vary on scales L of a
 * few grains or more), for the bed of the settings `sets` (NULL-ended). Gamma is computed
 * here from the coefficients' public form, not by the closure's right-hand side. */
static void check_conservation(const char *const *sets, size_t npts, const char *what)
{
    haff_request rq;
    GV_CHECK(kin_request(&rq, sets) == GV_OK, "scene");
    rq.out_points = npts;
    haff_result r;
    char msg[160];
    snprintf(msg, sizeof msg, "%s: solve for conservation", what);
    if (haff_solve(&rq, &r) != GV_OK) {
        GV_CHECK(0, msg);
        return;
    }
    const haff_model *m = &rq.model;
    size_t n = r.n;
    double *rho = malloc(n * sizeof *rho), *gam = malloc(n * sizeof *gam);
    haff_kinetic_coef c;
    haff_kinetic_coefficients(0, m->e_pp, m->phi_rest, 1, &c);
    double a2 = c.a2, diss = 1 - m->e_pp * m->e_pp + m->spring_pp;
    for (size_t j = 0; j < n; j++) {
        haff_kinetic_coefficients(r.phi[j], m->e_pp, m->phi_rest, 1, &c);
        double phichi = r.phi[j] * c.chi;
        /* within 1e-6 of close packing (a cold dense layer) phi no longer resolves the gap:
         * phi chi from the equation of state p = rho_p phi T [1 + (1 + e) phi chi] instead */
        if (r.phi[j] > (1 - 1e-6) * m->phi_rest)
            phichi = (r.p[j] / (m->rho_p * r.phi[j] * r.T[j]) - 1) / (1 + m->e_pp);
        rho[j] = m->rho_p * r.phi[j];
        gam[j] = 4 / sqrt(M_PI) * diss * phichi * (1 + 3 * a2 / 16) * m->rho_p * r.phi[j] *
                 pow(r.T[j], 1.5) / m->sigma;
    }
    /* mass below the top of the profile: p = g (M - m) there */
    double mass = simpson(r.y, rho, n), want = m->M - r.p[n - 1] / m->g;
    snprintf(msg, sizeof msg, "%s: mass under the profile = M - p_top/g", what);
    gv_check_close(mass, want, 1e-12, 0, msg);
    snprintf(msg, sizeof msg, "%s: p(0) = g M (hydrostatics)", what);
    gv_check_close(r.p[0], m->g * m->M, 1e-14, 0, msg);
    double dq = simpson(r.y, gam, n);
    printf("  %s: mass %.2e, energy %.2e (relative, Simpson on %zu points)\n", what, mass / want - 1, dq / (r.q[0] - r.q[n - 1]) - 1, n);
    snprintf(msg, sizeof msg, "%s: energy: q(0) - q(top) = int Gamma dy", what);
    gv_check_close(dq, r.q[0] - r.q[n - 1], 1e-11, 0, msg);
    snprintf(msg, sizeof msg, "%s: heat flows up and vanishes at the top", what);
    GV_CHECK(r.q[0] > 0 && fabs(r.q[n - 1]) < 1e-3 * r.q[0], msg);
    free(rho);
    free(gam);
    haff_result_free(&r);
}

static void test_conservation(void)
{
    const char *x1[] = {"x=1", NULL}, *x5[] = {"x=5", NULL};
    check_conservation(x1, 20001, "x = 1");
    check_conservation(x5, 20001, "x = 5");
}

/* 5. Grid convergence against a fine mesh, and an estimate that never undercuts the error. */
static void test_convergence(void)
{
    const char *xs[] = {"x=1", "x=3", "x=10", NULL};
    for (int i = 0; xs[i]; i++) {
        const char *sets[] = {xs[i], NULL};
        haff_request rq;
        GV_CHECK(kin_request(&rq, sets) == GV_OK, "scene");
        rq.points = 1025;
        haff_result ref;
        if (haff_solve(&rq, &ref) != GV_OK) {
            GV_CHECK(0, "reference solve");
            continue;
        }
        double prev = 0;
        size_t ns[] = {17, 33, 65};
        for (int k = 0; k < 3; k++) {
            rq.points = ns[k];
            haff_result r;
            if (haff_solve(&rq, &r) != GV_OK) {
                GV_CHECK(0, "solve");
                continue;
            }
            size_t step = (1025 - 1) / (ns[k] - 1);
            double err = fabs(r.y_exp / ref.y_exp - 1);
            for (size_t j = 0; j < r.n; j++) err = fmax(err, fabs(expm1(r.lnT[j] - ref.lnT[j * step])));
            char what[160];
            snprintf(what, sizeof what, "%s, %zu nodes: estimate %.3g >= error %.3g", xs[i], ns[k],
                     r.error_estimate, err);
            GV_CHECK(r.error_estimate >= err, what);
            if (prev > 0 && err > 1e-12) {
                double order = log2(prev / err);
                /* pre-asymptotic on these meshes (measured 4.9 to 6.5 between 17, 33 and 65
                 * nodes; the collocation order 12 needs finer meshes near the top) */
                snprintf(what, sizeof what, "%s: observed order %.1f at %zu nodes (>= 4)", xs[i],
                         order, ns[k]);
                GV_CHECK(order >= 4, what);
            }
            prev = err;
            haff_result_free(&r);
        }
        haff_result_free(&ref);
    }
}

/* 5b. The adaptive path's mesh adapts to the contact value's merging zone (kin_adapt): tol
 * 1e-8 takes 65 nodes at x = 0.3 and 33 at x = 1 (129 and 65 on the closure's own mesh), the
 * actual error against the same mesh family's 4e-12 solution is within the estimate and tol,
 * and y_exp and T0 agree with a 2049-node solve on the unadapted mesh (another family). */
static void test_adapted_mesh(void)
{
    const char *xs[] = {"x=0.3", "x=1"};
    const size_t most[] = {65, 33};
    for (int i = 0; i < 2; i++) {
        const char *sets[] = {xs[i], NULL};
        haff_request rq;
        GV_CHECK(kin_request(&rq, sets) == GV_OK, "scene");
        haff_result r, fam, ind;
        int rc = haff_solve(&rq, &r);
        haff_request rf = rq, ri = rq;
        rf.tol = 4e-12;
        ri.points = 2049;
        int rcf = rc ? rc : haff_solve(&rf, &fam);
        int rci = rcf ? rcf : haff_solve(&ri, &ind);
        if (rc || rcf || rci) {
            GV_CHECK(0, "adapted mesh: solves");
            if (!rc) haff_result_free(&r);
            if (!rc && !rcf) haff_result_free(&fam);
            continue;
        }
        char what[200];
        snprintf(what, sizeof what, "%s, tol 1e-8: converged on %zu nodes (at most %zu)", xs[i],
                 r.nodes, most[i]);
        GV_CHECK(r.converged && r.nodes <= most[i], what);
        size_t step = (fam.nodes - 1) / (r.nodes - 1);
        GV_CHECK((fam.nodes - 1) % (r.nodes - 1) == 0, "the finer solution's mesh contains it");
        double err = fabs(r.y_exp / fam.y_exp - 1);
        for (size_t j = 0; j < r.n && j * step < fam.n; j++) {
            err = fmax(err, fabs(expm1(r.lnT[j] - fam.lnT[j * step])));
            if (j == r.n / 2) /* the meshes are nested: a node of r is a node of fam */
                gv_check_close(r.y[j], fam.y[j * step], 1e-9, 0, "nested nodes at the same height");
        }
        snprintf(what, sizeof what, "%s: error %.3g within the estimate %.3g and tol", xs[i], err,
                 r.error_estimate);
        GV_CHECK(err <= r.error_estimate && err <= 1e-8, what);
        gv_check_close(r.y_exp, ind.y_exp, 1e-9, 0, "y_exp as on the unadapted mesh");
        gv_check_close(r.T0, ind.T0, 1e-9, 0, "T0 as on the unadapted mesh");
        haff_result_free(&r);
        haff_result_free(&fam);
        haff_result_free(&ind);
    }
}

/* 5b. The plate's flux in the solution is the wall model's: q(0) against the phase average of
 * haff_kinetic_wall_moments (itself checked against quadrature) with the wall density of each
 * wall rate: momentum rho_w = g M/((1 + e_w) theta0 <M2>), contact rho_w = g M/theta0, gas
 * rho_w = rho_p phi0. And the
 * bed at x -> 0 is the rest pile: y_exp -> 0+. */
static void test_wall_rates(void)
{
    const char *rates[] = {"wall_rate=momentum", "wall_rate=contact"};
    for (int i = 0; i < 2; i++) {
        const char *sets[] = {"x=3", rates[i], NULL};
        haff_request rq;
        GV_CHECK(kin_request(&rq, sets) == GV_OK, "scene");
        haff_result r;
        if (haff_solve(&rq, &r) != GV_OK) {
            GV_CHECK(0, "solve");
            continue;
        }
        const haff_model *m = &rq.model;
        double a0 = 2 * M_PI * m->x / sqrt(r.T0), S, M2;
        haff_kinetic_wall_moments(a0, m->e_w, m->spring_w, 4096, &S, &M2);
        double rho_w = m->g * m->M / r.T0 / (i == 0 ? (1 + m->e_w) * M2 : 1);
        gv_check_close(r.q[0], rho_w * pow(r.T0, 1.5) * S, 1e-10, 0, "q(0) = the plate's flux");
        haff_result_free(&r);
    }
    /* the gas density at the wall, rho_w = rho_p phi0: its beds freeze (T0 ~ 1e-3 at x = 0.5,
     * phi within 1e-6 of close packing, y_exp ~ 1e-6 H, a0 = V0/sqrt(T0) ~ 100 at the plate);
     * they converge to 1e-10 (kin_yexp integrates the gap, not a difference of two numbers
     * of size H) and the plate's flux is the phase average resolved at that a0 */
    const char *gx[] = {"x=0.5", "x=3"};
    for (int i = 0; i < 2; i++) {
        const char *sets[] = {gx[i], "wall_rate=gas", NULL};
        haff_request rq;
        GV_CHECK(kin_request(&rq, sets) == GV_OK, "scene");
        rq.tol = 1e-10;
        haff_result r;
        char what[128];
        int rc = haff_solve(&rq, &r);
        snprintf(what, sizeof what, "wall_rate = gas, %s: converged to 1e-10 (estimate %.2g)",
                 gx[i], rc ? NAN : r.error_estimate);
        GV_CHECK(rc == GV_OK && r.converged, what);
        if (rc) continue;
        const haff_model *m = &rq.model;
        double a0 = 2 * M_PI * m->x / sqrt(r.T0), S, M2;
        haff_kinetic_wall_moments(a0, m->e_w, m->spring_w, 4096, &S, &M2);
        snprintf(what, sizeof what, "wall_rate = gas, %s: q(0) = rho_p phi0 T0^1.5 S", gx[i]);
        gv_check_close(r.q[0], m->rho_p * r.phi[0] * pow(r.T0, 1.5) * S, 1e-10, 0, what);
        if (i == 0) GV_CHECK(r.T0 < 1e-2 && r.y_exp < 1e-5 * m->H, "wall_rate = gas, x = 0.5: frozen");
        haff_result_free(&r);
    }
    const char *small[] = {"x=0.05", NULL};
    haff_request rq;
    haff_result r;
    GV_CHECK(kin_request(&rq, small) == GV_OK && haff_solve(&rq, &r) == GV_OK, "x = 0.05");
    GV_CHECK(r.y_exp > 0 && r.y_exp < 1e-3 * rq.model.H, "x -> 0: y_exp -> 0+ (the rest pile)");
    haff_result_free(&r);
}

/* 5c. The depth continuation's transfer (kin_depth_transfer) at no change of depth is the
 * identity: the solution's own dense output at every node and stage of its mesh, to rounding
 * (its two mappings, by mass from the plate and from the top, both reduce to zeta there). */
static void test_depth_transfer(void)
{
    const char *sets[] = {"N=100", "W=1", "x=2", NULL};
    haff_request rq;
    GV_CHECK(kin_request(&rq, sets) == GV_OK, "scene");
    const haff_closure *cl = &haff_closure_kinetic;
    void *par = calloc(1, cl->par_size), *par2 = calloc(1, cl->par_size);
    size_t n = 65;
    double *mesh = malloc(n * sizeof *mesh);
    haff_bvp *b = haff_bvp_alloc(cl, n, 6);
    if (!par || !par2 || !mesh || !b || cl->setup(&rq.model, par)) {
        GV_CHECK(0, "transfer: set-up");
        goto out;
    }
    cl->mesh(par, n, mesh);
    if (haff_bvp_solve(b, par, mesh, NULL, cl->kinsol_tol(par), NULL)) {
        GV_CHECK(0, "transfer: N = 100 from the guess");
        goto out;
    }
    memcpy(par2, par, cl->par_size);
    double worst = 0;
    for (size_t j = 0; j + 1 < n; j++)
        for (int s = 0; s <= 6; s++) {
            double c = mesh[j] + (mesh[j + 1] - mesh[j]) * s / 6.0, Y[2], Z[2];
            haff_bvp_eval(b, c, Y);
            cl->depth_transfer(par2, par, b, 1, &c, Z);
            worst = fmax(worst, fmax(fabs(Z[0] - Y[0]) / (1 + fabs(Y[0])), fabs(Z[1] - Y[1])));
        }
    char what[128];
    snprintf(what, sizeof what, "transfer to the same depth = the dense output (%.2g)", worst);
    GV_CHECK(worst < 1e-12, what);
out:
    haff_bvp_free(b);
    free(mesh);
    free(par);
    free(par2);
}

/* 5d. y_exp (kin_yexp, H int xi E dzeta) against its textbook form (1/g) int theta P* dzeta -
 * H/2 with theta P* = g M xi (1 + E)/(rho_p phi_c), E = phi_c/phi - 1 from the dense output
 * (E = exp(u - (1 + c_top) ln xi), c_top from the public dilute coefficients), by a 16-point
 * Gauss-Legendre rule in ln xi per mesh interval (the closure's own rule has 8 points), on
 * the default bed at x = 1 and 5, a dilute one, and at e_pp = 0.8. The bed above the
 * domain's top xi_t = 1e-12 (which kin_yexp adds in closed form from u at the top node) is
 * found here by extrapolation: the integral up to a cut at xi_c behaves like I - A xi_c^(1 -
 * c_top), so its values at xi_c = 1e-10 and xi_t give I. At e_pp = 0.8 (c_top = 0.49) that
 * part is 5e-10 of y_exp. */
static double yexp_range(const haff_bvp *b, const double *mesh, size_t n, double ctop,
                         double zlo, double zhi, gsl_integration_glfixed_table *t)
{
    double acc = 0;
    for (size_t j = 0; j + 1 < n; j++) {
        double za = fmax(mesh[j], zlo), zb = fmin(mesh[j + 1], zhi);
        if (!(zb > za)) continue;
        double ta = -log1p(-za), tb = -log1p(-zb);
        for (size_t g = 0; g < 16; g++) {
            double tt, w, Y[2];
            gsl_integration_glfixed_point(ta, tb, g, &tt, &w, t);
            double xi = exp(-tt);
            haff_bvp_eval(b, 1 - xi, Y);
            double E = exp(Y[0] - (1 + ctop) * log(xi));
            acc += w * xi * (1 + E) * xi; /* d zeta = xi dt */
        }
    }
    return acc;
}

static void test_yexp_form(void)
{
    const char *xs[4][3] = {{"x=1", NULL}, {"x=5", NULL}, {"N=10", "x=10"}, {"e_pp=0.8", "x=2"}};
    for (int i = 0; i < 4; i++) {
        haff_request rq;
        GV_CHECK(kin_request(&rq, xs[i]) == GV_OK, "scene");
        const haff_closure *cl = &haff_closure_kinetic;
        const haff_model *m = &rq.model;
        void *par = calloc(1, cl->par_size);
        size_t n = 129;
        double *mesh = malloc(n * sizeof *mesh), ye = NAN;
        haff_bvp *b = haff_bvp_alloc(cl, n, 6);
        gsl_integration_glfixed_table *t = gsl_integration_glfixed_table_alloc(16);
        int ok = par && mesh && b && t && !cl->setup(m, par);
        if (ok) {
            cl->mesh(par, n, mesh);
            ok = !haff_bvp_solve(b, par, mesh, NULL, cl->kinsol_tol(par), NULL) &&
                 !cl->yexp(par, b, &ye);
        }
        GV_CHECK(ok, "y_exp form: solve");
        if (ok) {
            haff_kinetic_coef c0;
            haff_kinetic_coefficients(0, m->e_pp, m->phi_rest, 0, &c0);
            double ctop = c0.mu / (c0.kappa - c0.mu), xt = 1 - mesh[n - 1], xc = 1e-10;
            double full = yexp_range(b, mesh, n, ctop, 0, mesh[n - 1], t);
            double upper = yexp_range(b, mesh, n, ctop, 1 - xc, mesh[n - 1], t);
            double beta = 1 - ctop, A = upper / (pow(xc, beta) - pow(xt, beta));
            /* minus the whole rest pile's H/2 (= H int_0^1 xi dzeta; the closure subtracts its
             * part above 1 - xi_t, xi_t^2/2, from its int xi E) */
            double want = m->H * (full + A * pow(xt, beta)) - 0.5 * m->H;
            char what[200];
            snprintf(what, sizeof what,
                     "%s%s%s: y_exp %.15g = (1/g) int theta P* - H/2 = %.15g (top part %.1e)",
                     xs[i][0], xs[i][1] ? ", " : "", xs[i][1] ? xs[i][1] : "", ye, want,
                     m->H * A * pow(xt, beta) / want);
            GV_CHECK(fabs(ye / want - 1) < 1e-11, what);
            printf("  %s (relative %.1e)\n", what, ye / want - 1);
        }
        gsl_integration_glfixed_table_free(t);
        haff_bvp_free(b);
        free(mesh);
        free(par);
    }
}

/* 6. Hard cases. */
static void test_hard_cases(void)
{
    struct {
        const char *set[4];
        const char *what;
    } cases[] = {
        {{"x=0.05", NULL}, "x = 0.05 (plate phi near close packing)"},
        {{"x=30", NULL}, "x = 30"},
        {{"N=10", "x=2", NULL}, "N = 10"},
        {{"N=200", "x=2", NULL}, "N = 200 at W = 1 (T falls 1500-fold up the bed)"},
        {{"N=300", "x=2", NULL}, "N = 300 at W = 1 (60 layers, by continuation in depth)"},
        {{"e_wall=0.999", "x=2", NULL}, "e_w = 0.999"},
        {{"x=3", "wall_rate=contact", NULL}, "contact wall rate"},
        {{"x=3", "wall=contact", NULL}, "wall at the contact plane"},
        {{"x=3", "mu=0", NULL}, "frictionless (no spring loss)"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        haff_request rq;
        GV_CHECK(kin_request(&rq, cases[i].set) == GV_OK, cases[i].what);
        haff_result r;
        int rc = haff_solve(&rq, &r);
        char what[160];
        snprintf(what, sizeof what, "%s: converged to 1e-8 (estimate %.2g)", cases[i].what,
                 rc ? NAN : r.error_estimate);
        GV_CHECK(rc == GV_OK && r.converged, what);
        if (rc) continue;
        int finite = 1;
        for (size_t j = 0; j < r.n; j++)
            finite &= isfinite(r.T[j]) && r.T[j] > 0 && r.phi[j] > 0 && r.phi[j] < rq.model.phi_rest;
        GV_CHECK(finite, "profile finite, 0 < phi < phi_rest");
        if (i == 0)
            GV_CHECK(r.rho0 > 0.99 * rq.model.phi_rest, "x = 0.05: bottom within 1% of phi_rest");
        if (i == 6 || i == 7) {
            /* the same bed with the defaults */
            const char *def[] = {"x=3", NULL};
            haff_request r0;
            haff_result b;
            kin_request(&r0, def);
            if (haff_solve(&r0, &b) == GV_OK) {
                if (i == 7) {
                    gv_check_close(r.y_exp, b.y_exp, 1e-9, 0, "the wall position cancels in y_exp");
                    gv_check_close(r.y[0], 0.5 * rq.model.sigma, 1e-12, 0, "contact wall at sigma/2");
                } else {
                    GV_CHECK(fabs(r.T0 / b.T0 - 1) > 0.01, "the wall rate changes T0");
                }
                haff_result_free(&b);
            }
        }
        if (i == 8) GV_CHECK(rq.model.spring_pp == 0 && rq.model.spring_w == 0, "mu = 0: no spring loss");
        haff_result_free(&r);
    }
    /* N = 2000 at W = 1 (400 layers, x = 2): a hot layer of a few grains at the plate under a
     * cold bed whose temperature falls by ~40 orders of magnitude and whose gap to close
     * packing (phi_c - phi)/phi_c reaches 1e-40. It is reached by continuation in the bed's
     * depth and needs the gap carried exactly (kin_state_at): computed as phi_c - phi, the
     * contact value loses its digits in the cold layer and KINSOL stalls near 67 layers. */
    {
        const char *deep[] = {"N=2000", "W=1", "x=2", NULL};
        haff_request rq;
        haff_result r, f;
        GV_CHECK(kin_request(&rq, deep) == GV_OK, "deep scene");
        int rc = haff_solve(&rq, &r);
        char what[160];
        snprintf(what, sizeof what, "N = 2000 at W = 1: converged to 1e-8 (estimate %.2g)",
                 rc ? NAN : r.error_estimate);
        GV_CHECK(rc == GV_OK && r.converged, what);
        /* each step of the depth continuation starts from the closure's transfer of the
         * shallower bed (kin_depth_transfer): 47 Newton steps in all (1169 from the dense
         * output in zeta, whose steps took 100-190 damped iterations each) */
        snprintf(what, sizeof what, "N = 2000: %d continuation steps, %ld Newton steps (<= 150)",
                 rc ? -1 : r.continuation, rc ? -1L : r.newton_iters);
        GV_CHECK(rc == GV_OK && r.continuation > 0 && r.newton_iters <= 150, what);
        /* the same bed on the closure's own (unadapted) 257-node mesh: a second discretisation */
        rq.points = 257;
        int rf = haff_solve(&rq, &f);
        GV_CHECK(rf == GV_OK && f.nodes == 257, "N = 2000 on a fixed 257-node mesh");
        if (!rc && !rf) {
            gv_check_close(f.T0, r.T0, 1e-9, 0, "N = 2000: T0 on the two meshes");
            gv_check_close(f.y_exp, r.y_exp, 1e-9, 0, "N = 2000: y_exp on the two meshes");
            int mono = 1, inside = 1;
            for (size_t j = 0; j < r.n; j++) {
                /* below the top 1% of the mass (at the free top the mu* term makes T rise
                 * again like (1 - zeta)^(-c_top), as in every bed) */
                if (j && r.p[j] > 0.01 * r.p[0]) mono &= r.T[j] < r.T[j - 1];
                inside &= r.phi[j] > 0 && r.phi[j] <= rq.model.phi_rest; /* the top rounds to phi_c */
            }
            GV_CHECK(mono && inside, "N = 2000: T falls up the bottom 99% of the mass, 0 < phi <= phi_c");
            GV_CHECK(r.T[r.n - 1] < 1e-30 * r.T0, "N = 2000: the top is frozen (T < 1e-30 T0)");
            /* the expansion is that of the hot layer: below that of a 40-layer bed */
            const char *shallow[] = {"N=200", "W=1", "x=2", NULL};
            haff_request r2;
            haff_result s2;
            if (kin_request(&r2, shallow) == GV_OK && haff_solve(&r2, &s2) == GV_OK) {
                GV_CHECK(r.y_exp > 0 && r.y_exp < s2.y_exp, "N = 2000 expands less than N = 200");
                haff_result_free(&s2);
            }
        }
        if (!rc) haff_result_free(&r);
        if (!rf) haff_result_free(&f);
        check_conservation(deep, 20001, "N = 2000 at W = 1");
    }
    /* N = 6000 at W = 1 (1200 layers): the cold layer's gap falls below 1e-123, where the
     * right-hand side's products of coefficients (~gap^-2.5) overflowed as first written; now
     * formed from ratios (kin_rhs, coef_eval, chi_dual), it converges */
    {
        const char *deeper[] = {"N=6000", "W=1", "x=2", NULL};
        haff_request rq;
        haff_result r;
        GV_CHECK(kin_request(&rq, deeper) == GV_OK, "N = 6000 scene");
        int rc = haff_solve(&rq, &r);
        char what[160];
        snprintf(what, sizeof what, "N = 6000 at W = 1: converged to 1e-8 (estimate %.2g), top T %.2g",
                 rc ? NAN : r.error_estimate, rc ? NAN : r.T[r.n - 1]);
        GV_CHECK(rc == GV_OK && r.converged && r.T[r.n - 1] < 1e-120 * r.T0, what);
        if (!rc) haff_result_free(&r);
    }
    /* A bed the closure cannot solve must be reported, not returned: at e_pp = 0.4 (c_top = 13,
     * the top's temperature growing like (1 - zeta)^-13) every method fails, and the solver
     * says so (GV_ECONV, "no solution from the closure's guess: ...; continuation in x: ...")
     * rather than passing on what KINSOL stopped at */
    {
        const char *hard[] = {"e_pp=0.4", "x=2", NULL};
        haff_request rq;
        haff_result r;
        GV_CHECK(kin_request(&rq, hard) == GV_OK, "e_pp = 0.4 scene");
        int rc = haff_solve(&rq, &r);
        GV_CHECK(rc == GV_ECONV && strstr(gv_errmsg(), "no solution from the closure's guess") &&
                     strstr(gv_errmsg(), "continuation in x"),
                 "e_pp = 0.4: a clear failure (GV_ECONV) naming the guess and each method tried");
        if (rc == GV_OK) haff_result_free(&r);
    }
    /* A fixed mesh is honoured when the solve needs continuation (N = 300 at W = 1 is grown
     * from a 20-layer bed on the closure's ladder of levels, then solved on the requested mesh) */
    {
        const char *mid[] = {"N=300", "W=1", "x=2", NULL};
        haff_request rq;
        haff_result r, a;
        GV_CHECK(kin_request(&rq, mid) == GV_OK, "N = 300 scene");
        int ra = haff_solve(&rq, &a);
        rq.points = 33;
        int rc = haff_solve(&rq, &r);
        GV_CHECK(rc == GV_OK && r.nodes == 33 && r.continuation > 0,
                 "N = 300, --points 33: continuation, then the 33-node mesh");
        if (!rc && !ra)
            GV_CHECK(fabs(r.T0 / a.T0 - 1) <= r.error_estimate,
                     "N = 300, --points 33: T0 within its estimate of the adaptive solution");
        if (!rc) haff_result_free(&r);
        if (!ra) haff_result_free(&a);
    }
    /* bad closure parameters */
    struct {
        const char *set[3];
        const char *needle;
    } bad[] = {{{"e_pp=0", NULL}, "e_pp"},
               {{"phi_rest=0.6", NULL}, "phi_rest"},
               {{"x=0", NULL}, "x"},
               {{"gamma_n=1e9", NULL}, "gamma_n"},
               {{"e_pp=1", "spring_loss=off"}, "dissipation"},
               {{"e_pp=0.3", NULL}, "0.345"}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        haff_request rq;
        haff_result r;
        int rc = kin_request(&rq, bad[i].set);
        if (!rc) rc = haff_solve(&rq, &r);
        char what[96];
        snprintf(what, sizeof what, "bad parameter rejected, naming %s", bad[i].needle);
        GV_CHECK(rc == GV_EINVAL && strstr(gv_errmsg(), bad[i].needle), what);
        if (rc == GV_OK) haff_result_free(&r);
    }
}

/* 7. A 60-point sweep from x = 0.05 to 30 by continuation: every point converges, T0 and y_exp
 * grow with x, and each point equals a cold solve at the same x. */
static void test_sweep(void)
{
    const char *sets[] = {"x=0.05", NULL};
    haff_request rq;
    GV_CHECK(kin_request(&rq, sets) == GV_OK, "scene");
    int rc;
    haff_solver *s = haff_solver_new(&rq, &rc);
    GV_CHECK(s != NULL, "solver");
    if (!s) return;
    double prevT = 0, prevY = -1;
    int all = 1, mono = 1;
    for (int k = 0; k < 60; k++) {
        double x = 0.05 * pow(30 / 0.05, k / 59.0);
        haff_result r;
        if (haff_solver_solve(s, x, &r) != GV_OK) {
            all = 0;
            continue;
        }
        all &= r.converged;
        mono &= r.T0 > prevT && r.y_exp > prevY;
        prevT = r.T0;
        prevY = r.y_exp;
        if (k == 37) {
            haff_request r1 = rq;
            r1.model.x = x;
            haff_result c;
            if (haff_solve(&r1, &c) == GV_OK) {
                gv_check_close(r.T0, c.T0, 1e-8, 0, "sweep point = cold solve");
                haff_result_free(&c);
            }
        }
        haff_result_free(&r);
    }
    GV_CHECK(all, "60-point sweep: every point converged");
    GV_CHECK(mono, "T0 and y_exp increase with x");
    haff_solver_free(s);
}

/* Variance factor of the truncated standard normal, from GSL. */
static double trunc_var(void)
{
    return 1 - 4 * gsl_ran_ugaussian_pdf(2) / (2 * gsl_cdf_ugaussian_P(2) - 1);
}

/* 8. The scene derivations shared with md: restitution of md's contact law, rest height. */
static void test_scene_derivations(void)
{
    const char *mono[] = {"radius_sd=0", NULL};
    haff_request rq;
    GV_CHECK(kin_request(&rq, mono) == GV_OK, "monodisperse scene");
    double m = 0.5 * 4.0 / 3.0 * M_PI * 1e-3; /* density 0.5, r = 0.1, sphere mass */
    gv_check_close(rq.model.m, m, 1e-14, 0, "sphere mass");
    gv_check_close(rq.model.e_pp, gv_restitution(5e6, 1e3, 0.5 * m), 1e-14, 0, "e_pp = md's pair");
    gv_check_close(rq.model.e_w, gv_restitution(5e6, 1e3, m), 1e-14, 0, "e_w = md's wall");
    /* md's values quoted in data/md (t_c = 4.55e-5 s, e = 0.9775 pair; 0.9684 wall) */
    gv_check_close(rq.model.e_pp, 0.97752, 0, 1e-5, "e_pp = 0.97752");
    gv_check_close(rq.model.e_w, 0.96836, 0, 1e-5, "e_w = 0.96836");
    /* the spring: beta = cos(sqrt(k_s/m_e) t_c) below the Coulomb cap */
    double tc = gv_contact_time(5e6, 1e3, 0.5 * m), b = cos(sqrt(1e4 / (0.5 * m)) * tc);
    gv_check_close(rq.model.spring_pp, 0.5 * (1 - b * b), 1e-12, 0, "spring loss (1 - beta^2)/2");
    gv_check_close(rq.model.H, 50 * M_PI * 0.01 / 0.83, 1e-13, 0, "H = N pi r^2/(W phi_rest)");
    /* the polydisperse default: <r^2> = r^2 + v sd^2, v the truncated variance factor */
    GV_CHECK(kin_request(&rq, NULL) == GV_OK, "default scene");
    double r2 = 0.01 + trunc_var() * 0.0004;
    gv_check_close(rq.model.sigma, 2 * sqrt(r2), 1e-10, 0, "sigma = 2 sqrt(<r^2>)");
    gv_check_close(rq.model.H, 50 * M_PI * r2 / 0.83, 1e-10, 0, "H from <r^2>");
    GV_CHECK(fabs(rq.model.e_pp - 0.97752) < 0.003, "averaged e_pp near the mean pair's");
}

/* 9. Time relaxation (IDA, method of lines) reaches the steady state KINSOL finds for the same
 * cells, to 1e-8 in ln T, and the cell solution converges to the collocation solution as the
 * cells are refined (first order: the wall flux takes the first cell's state). */
static void test_relax(void)
{
    const char *sets[] = {"x=2", NULL};
    haff_request rq;
    GV_CHECK(kin_request(&rq, sets) == GV_OK, "scene");
    void *par = calloc(1, haff_closure_kinetic.par_size);
    GV_CHECK(par && haff_closure_kinetic.setup(&rq.model, par) == GV_OK, "setup");
    haff_relax_state st;
    int rc = haff_relax(&haff_closure_kinetic, par, 100, &st);
    GV_CHECK(rc == GV_OK, "IDA relaxes to a steady state");
    if (!rc) {
        char what[128];
        snprintf(what, sizeof what, "IDA's steady state = KINSOL's on the same cells (%.2g)",
                 st.ida_vs_kinsol);
        GV_CHECK(st.ida_vs_kinsol < 1e-8, what);
        GV_CHECK(st.t_steady > 0 && st.ida_steps > 10, "a real time integration");
        haff_relax_free(&st);
    }
    free(par);
    /* the cell solutions approach the collocation y_exp, the error halving per doubling */
    haff_result ref;
    GV_CHECK(haff_solve(&rq, &ref) == GV_OK, "collocation reference");
    double prev = 0;
    size_t ns[] = {100, 200, 400};
    for (int i = 0; i < 3; i++) {
        haff_request r2 = rq;
        r2.method = HAFF_RELAX;
        r2.points = ns[i];
        r2.tol = 1;
        haff_result r;
        if (haff_solve(&r2, &r) != GV_OK) {
            GV_CHECK(0, "relax solve");
            continue;
        }
        double err = fabs(r.y_exp / ref.y_exp - 1);
        char what[128];
        snprintf(what, sizeof what, "relax, %zu cells: y_exp error %.3g <= estimate %.3g", ns[i], err,
                 r.error_estimate);
        GV_CHECK(err <= r.error_estimate, what);
        if (prev > 0) GV_CHECK(err < 0.7 * prev, "relax converges with the cells");
        prev = err;
        haff_result_free(&r);
    }
    haff_result_free(&ref);
}

/* 10. The exact Jacobian-vector product KINSOL uses (bvp_collocation.c) against a difference of the
 * residual, for the kinetic and the QI closures; and no residual sweeps for it: a solve costs
 * one residual evaluation per Newton iteration (plus the first). */
static void test_jtimes(void)
{
    const char *sets[] = {"x=2", NULL};
    haff_request rq;
    GV_CHECK(kin_request(&rq, sets) == GV_OK, "scene");
    void *par = calloc(1, haff_closure_kinetic.par_size);
    haff_closure_kinetic.setup(&rq.model, par);
    size_t n = 17;
    double mesh[17], Y[34];
    haff_closure_kinetic.mesh(par, n, mesh);
    for (size_t j = 0; j < n; j++) haff_closure_kinetic.guess(par, mesh[j], Y + 2 * j);
    haff_bvp *b = haff_bvp_alloc(&haff_closure_kinetic, n, 6);
    double e = b ? haff_bvp_jtimes_error(b, par, mesh, Y) : NAN;
    char what[96];
    snprintf(what, sizeof what, "kinetic: exact J v against differences (%.2g)", e);
    GV_CHECK(e < 1e-5, what);
    haff_bvp_stats st;
    GV_CHECK(b && haff_bvp_solve(b, par, mesh, NULL, 1e-12, &st) == GV_OK, "kinetic solve");
    snprintf(what, sizeof what, "%ld residual evaluations for %ld Newton iterations", st.fevals,
             st.newton_iters);
    GV_CHECK(st.fevals <= st.newton_iters + 1 + 2, what);
    haff_bvp_free(b);
    free(par);
}

int main(void)
{
    gv_init();
    test_coefficients();
    test_wall_flux();
    test_dilute_isothermal();
    test_conservation();
    test_convergence();
    test_adapted_mesh();
    test_wall_rates();
    test_depth_transfer();
    test_yexp_form();
    test_hard_cases();
    test_sweep();
    test_scene_derivations();
    test_relax();
    test_jtimes();
    return gv_test_summary("test_kinetic");
}
