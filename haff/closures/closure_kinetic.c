/* closure_kinetic.c: the revised-Enskog closure of the vibrated bed: its coefficients, the
 * plate flux averaged over the phase, the system on the mass coordinate and its table
 * (closure_kinetic.h; the derivations: haff/README.md, Notes 14.2). */
#include "closure_kinetic.h"
#include "gv_error.h"
#include "gv_util.h"
#include "bvp_collocation.h"
#include "dual.h"
#include "quadrature.h"
#include "haff_result.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#ifndef M_SQRT2
#define M_SQRT2 1.41421356237309504880
#endif


/* ---- contact value ---- */
#define PHI_FREEZE 0.69   /* Torquato (1995): freezing of hard disks */
#define LOGISTIC_W 0.0111 /* Luding (2001): width of the merging function */

/* The relative gap (phi_c - phi)/phi_c of a phi given as a value: by subtraction, exact to
 * rounding in phi. The BVP's state carries it exactly instead (kin_state_at): in a cold dense
 * layer the gap falls to 1e-40 (N = 2000 at W = 1) and the subtraction would leave none of
 * its digits. */
static dual gap_of(dual phi, double phi_c) { return dscale(daddc(dscale(phi, -1), phi_c), 1 / phi_c); }

/* a2 of the homogeneous cooling state (van Noije and Ernst 1998) at d = 2:
 * 16 (1 - e)(1 - 2 e^2) / (9 + 24 d - e (41 - 8 d) + 30 (1 - e) e^2). */
static double a2_of(double e)
{
    return 16 * (1 - e) * (1 - 2 * e * e) / (57 - 25 * e + 30 * (1 - e) * e * e);
}

/* The coefficients twice from one definition (kinetic_coef_body.h): as duals (chi_dual,
 * coef_eval_dual, viscosity_dual) and as plain values (chi_val, coef_eval_val,
 * viscosity_val). */
#define NAME(x) x##_dual
#define T dual
#define C_(v) dc(v)
#define ADD dadd
#define SUB dsub
#define MUL dmul
#define SCALE dscale
#define ADDC daddc
#define DIV ddiv
#define EXP dexp
#define VAL(a) ((a).v)
#include "kinetic_coef_body.h"
#define NAME(x) x##_val
#define T double
#define C_(v) (v)
#define ADD(a, b) ((a) + (b))
#define SUB(a, b) ((a) - (b))
#define MUL(a, b) ((a) * (b))
#define SCALE(a, s) ((a) * (s))
#define ADDC(a, c) ((a) + (c))
#define DIV(a, b) ((a) / (b))
#define EXP(a) exp(a)
#define VAL(a) (a)
#include "kinetic_coef_body.h"

/* The values (part v of each dual) or the derivatives (part d) of the coefficients. */
static void coef_part(const coef_dual *d, dual phi, double e, int dense, int part,
                      haff_kinetic_coef *c)
{
#define GV_PART(x) (part ? (x).d : (x).v)
    double a2 = a2_of(e);
    dual eta, lambda;
    viscosity_dual(phi, d->chi, e, dense, &eta, &lambda);
    c->chi = GV_PART(d->chi);
    c->dlnchi = GV_PART(d->dlnchi);
    c->pstar = GV_PART(d->pstar);
    c->kappa = GV_PART(d->kappa);
    c->mu = GV_PART(d->mu);
    c->a2 = part ? 0 : a2;
    c->zeta_fac = (1 - e * e) * GV_PART(d->chi) * (1 + 3 * a2 / 16);
    c->eta = GV_PART(eta);
    c->lambda = GV_PART(lambda);
#undef GV_PART
}

/* The values alone (the plain instance of the same definition). */
static void coef_values(const coef_val *d, double phi, double e, int dense, haff_kinetic_coef *c)
{
    double a2 = a2_of(e);
    c->chi = d->chi;
    c->dlnchi = d->dlnchi;
    c->pstar = d->pstar;
    c->kappa = d->kappa;
    c->mu = d->mu;
    c->a2 = a2;
    c->zeta_fac = (1 - e * e) * d->chi * (1 + 3 * a2 / 16);
    viscosity_val(phi, d->chi, e, dense, &c->eta, &c->lambda);
}

void haff_kinetic_coefficients(double phi, double e, double phi_c, int dense, haff_kinetic_coef *c)
{
    coef_val d;
    coef_eval_val(phi, gap_of(dc(phi), phi_c).v, e, phi_c, dense, &d);
    coef_values(&d, phi, e, dense, c);
}

void haff_kinetic_coefficients_gap(double phi, double gap_rel, double e, double phi_c, int dense,
                                   haff_kinetic_coef *c)
{
    coef_val d;
    coef_eval_val(phi, gap_rel, e, phi_c, dense, &d);
    coef_values(&d, phi, e, dense, c);
}

void haff_kinetic_coefficients_dir(double phi, double dphi, double gap_rel, double dgap,
                                   double e, double phi_c, int dense, haff_kinetic_coef *c,
                                   haff_kinetic_coef *dcoef)
{
    coef_dual d;
    dual p = {phi, dphi};
    coef_eval_dual(p, (dual){gap_rel, dgap}, e, phi_c, dense, &d);
    coef_part(&d, p, e, dense, 0, c);
    coef_part(&d, p, e, dense, 1, dcoef);
}

/* ---- the wall ---- */

/* Phase average over psi in (0, pi) by the midpoint rule of S and <M_2> (README Notes 14.2) and
 * their derivatives with respect to ln theta (a = a0 cos psi, da/d ln theta = -a/2). */
static void wall_avg(double a0, double e, double s, int nphase, const double *cosk, double *S,
                     double *dS, double *M2, double *dM2)
{
    double sS = 0, sdS = 0, sM2 = 0, sdM2 = 0;
    for (int k = 0; k < nphase; k++) {
        /* cosk: cos(pi (k + 1/2)/nphase) tabulated by the caller, or NULL */
        double a = a0 * (cosk ? cosk[k] : cos(M_PI * (k + 0.5) / nphase));
        double Phi = 0.5 * erfc(-a / M_SQRT2), ph = exp(-0.5 * a * a) / sqrt(2 * M_PI);
        double m0 = Phi, m1 = a * Phi + ph, m2 = (1 + a * a) * Phi + a * ph;
        double m3 = (a * a * a + 3 * a) * Phi + (a * a + 2) * ph;
        double F = (1 + e) * a * m2 - 0.5 * (1 - e * e) * m3 - s * m1;
        double dFda = (1 + e) * (m2 + 2 * a * m1) - 1.5 * (1 - e * e) * m2 - s * m0;
        sS += F;
        sdS += dFda * (-0.5 * a);
        sM2 += m2;
        sdM2 += 2 * m1 * (-0.5 * a);
    }
    *S = sS / nphase;
    *dS = sdS / nphase;
    *M2 = sM2 / nphase;
    *dM2 = sdM2 / nphase;
}

void haff_kinetic_wall_moments(double a0, double e, double s, int nphase, double *S, double *M2)
{
    double dS, dM2;
    wall_avg(a0, e, s, nphase, NULL, S, &dS, M2, &dM2);
}

/* ---- the closure's parameters ---- */
#define XI_MIN 1e-12
/* the depth (layers) from which the closure's guess converges (measured: haff/README.md,
 * Notes 14.4): deeper beds start from this depth */
#define DEPTH_EASY 20.0 /* the top condition q = 0 is applied at 1 - zeta = XI_MIN */
#define NPHASE 32

typedef struct {
    double x, V0, theta_s, q_s;        /* drive and scales */
    double M, g, rho_p, sigma, phi_c;  /* bed */
    double d;                          /* mean diameter 2 radius_mean (for s/d) */
    double e, diss;                    /* pair restitution, 1 - e^2 + s_pp */
    double e_w, s_w;                   /* wall restitution and tangential loss */
    double q_given;                    /* > 0: the net wall flux, given (haff_model.wall_flux) */
    int dense, rate;                   /* enskog on; wall_rate */
    double c_top;                      /* mu*_0/(kappa*_0 - mu*_0) */
    double y_wall, H;                  /* position of the theory's wall; rest height */
    double theta_iso;                  /* dilute isothermal estimate (guess) */
    double M_full;                     /* the real bed's mass per width (set_depth) */
    double t_tr;                       /* centre of the mesh's transition zone (kin_mesh) */
    double c_diss;                     /* -M (4/sqrt(pi)) diss (1 + 3 a2/16)/(sigma q_s) */
    double q_guess;                    /* the guess's wall flux / q_s (kin_guess) */
    double t_chi, w_chi;               /* the merging zone of chi in t (w_chi = 0: none) */
    double c_tr[2], c_chi[2];          /* the mesh zones' CDF at the ends (zone_ends) */
    double tmax, eb;                   /* the mesh's t = -ln(1 - zeta) range: -ln XI_MIN, 1 - XI_MIN */
    double cos_ph[NPHASE];             /* cos(pi (k + 1/2)/NPHASE): the phases of wall_avg */
} kin_par;

/* Z(phi) = phi P*(phi) and Z'(phi). */
static double Z_of(const kin_par *k, double phi, double *dZ)
{
    dual chi, dl, ph = {phi, 1};
    chi_dual(ph, gap_of(ph, k->phi_c), k->phi_c, &chi, &dl);
    dual Z = dmul(ph, daddc(dscale(dmul(ph, chi), 1 + k->e), 1));
    *dZ = Z.d;
    return Z.v;
}

/* phi from Z(phi) = Pi (Z increases from 0 to infinity on (0, phi_c)): Newton from the
 * better of the dilute (phi = Pi/(1 + (1+e) Pi)) and the dense (Z ~ (1+e) phi_c^2 chi_T)
 * asymptotic roots, kept inside a bisection bracket, to full precision; Z' in *dZ. */
static double solve_phi(const kin_par *k, double Pi, double *dZ)
{
    if (!k->dense) {
        *dZ = 1;
        return Pi;
    }
    double lo = 0, hi = k->phi_c;
    double chif = (1 - 7 * PHI_FREEZE / 16) / ((1 - PHI_FREEZE) * (1 - PHI_FREEZE));
    double Ac = (1 + k->e) * k->phi_c * k->phi_c * chif * (k->phi_c - PHI_FREEZE);
    double g_dil = Pi / (1 + (1 + k->e) * Pi), g_den = k->phi_c - Ac / Pi;
    double phi = g_den > PHI_FREEZE ? g_den : fmin(g_dil, 0.99 * k->phi_c);
    double Z = Z_of(k, phi, dZ);
    for (int it = 0; it < 100; it++) {
        double F = Z - Pi;
        if (F > 0)
            hi = phi;
        else
            lo = phi;
        double next = phi - F / *dZ;
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        double dphi = fabs(next - phi);
        phi = next;
        Z = Z_of(k, phi, dZ);
        /* converged to rounding: the Newton step or the residual at a few ulps */
        if (dphi <= 8 * DBL_EPSILON * phi || fabs(Z - Pi) <= 8 * DBL_EPSILON * Pi ||
            hi - lo <= 8 * DBL_EPSILON * hi)
            break;
    }
    return phi;
}

/* The local state at zeta for Y (theta, phi and the coefficients as duals in u = Y0). */
typedef struct {
    double xi, p;
    dual theta, phi;
    dual gap; /* (phi_c - phi)/phi_c */
    coef_dual c;
    dual w, wm1; /* w = d ln(phi P*)/d ln phi, and w - 1 */
} kin_state;

static int kin_state_at(const kin_par *k, double zeta, const double *Y, kin_state *st)
{
    double xi = 1 - zeta;
    if (!(xi > 0)) xi = XI_MIN;
    st->xi = xi;
    st->p = k->g * k->M * xi;
    /* phi = phi_c/(1 + E), E = e^a, a = u - (1 + c_top) ln xi, in logs (E may overflow);
     * gap = (phi_c - phi)/phi_c = E/(1 + E); d phi/du = -phi gap */
    double a = Y[0] - (1 + k->c_top) * log(xi);
    if (!isfinite(a)) return 1;
    double ea = exp(-fabs(a)), phi, gap; /* e^-|a| in (0, 1]: no overflow */
    if (a > 0) {
        phi = k->phi_c * ea / (1 + ea);
        gap = 1 / (1 + ea);
    } else {
        phi = k->phi_c / (1 + ea);
        gap = ea / (1 + ea);
    }
    if (!(phi > 0) || !(gap > 0)) return 1;
    st->phi = (dual){phi, -phi * gap};
    st->gap = (dual){gap, gap * (1 - gap)}; /* d gap/du = d/du [E/(1+E)] = gap (1 - gap) */
    coef_eval_dual(st->phi, st->gap, k->e, k->phi_c, k->dense, &st->c);
    /* theta = p/(rho_p phi P*), as a dual in u */
    st->theta = dscale(ddiv(dc(1), dmul(st->phi, st->c.pstar)), st->p / k->rho_p);
    if (!(st->theta.v > 0) || !isfinite(st->theta.v)) return 1;
    /* w = phi Z'/Z with w - 1 = (1+e) phi chi (1 + phi chi')/P* (no cancellation) */
    if (k->dense) {
        dual pc = dmul(st->phi, st->c.chi); /* (pc/P*) first: each factor grows like 1/gap */
        st->wm1 = dscale(dmul(ddiv(pc, st->c.pstar), daddc(dmul(st->phi, st->c.dlnchi), 1)),
                         1 + k->e);
    } else {
        st->wm1 = dc(0);
    }
    st->w = daddc(st->wm1, 1);
    return 0;
}

/* dY/dzeta (README Notes 14.2) with its Jacobian: Y = (u, q/q_s) with
 *   u = ln(phi_c/phi - 1) + (1 + c_top) ln xi,   xi = 1 - zeta,
 * so that phi = phi_c/(1 + e^u xi^-(1+c_top)) lies in (0, phi_c) for every u (a Newton step
 * cannot leave the domain, however close the bed is to close packing) and theta =
 * g M xi/(rho_p phi P*) is explicit (no equation of state to invert); a change of the drive
 * x keeps the density profile of the last solution. With A = phi_c/(phi_c - phi) and
 * d ln phi/dzeta = (-1/xi - d ln theta/dzeta)/w (hydrostatics through the equation of state),
 * and the flux law written as d ln theta/dzeta = (c_top + D)/xi,
 *   D = [-q P* /(K g) + mu* /w - c_top (kappa* - mu* /w)] / (kappa* - mu* /w),
 *   du/dzeta = -A d ln phi/dzeta - (1 + c_top)/xi
 *            = [(1 + c_top)(phi/(phi_c - phi) - (w - 1)) + A D] / (w xi),
 * every term of which vanishes at the top like a power of xi and is computed without
 * cancellation. */
static int kin_rhs(const void *par, double zeta, const double *Y, double *f, double *J)
{
    const kin_par *k = par;
    kin_state s;
    if (kin_state_at(k, zeta, Y, &s)) return 1;
    double q = Y[1] * k->q_s;
    dual K = dscale(dsqrt(s.theta), 0.5 * sqrt(M_PI) * k->rho_p * k->sigma);
    /* In a cold dense layer chi, P*, kappa*, mu_k*, w and A grow like 1/gap and mu* like
     * gap^-2: every product below is formed from ratios of such terms (O(1)) so that nothing
     * overflows before the gap itself underflows (the products as written in the comment
     * above overflowed at a gap of 1e-123, a cold layer ~1070 grains deep). */
    dual muw = dmul(s.c.mk, ddiv(s.c.fac, s.w)); /* mu* /w = mu_k* (fac/w) */
    dual den = dsub(s.c.kappa, muw);             /* kappa* - mu* /w > 0 */
    if (!(den.v > 0)) return 1;
    dual pd = ddiv(s.c.pstar, den);              /* P* over (kappa* - mu* /w) */
    dual qd = ddiv(dscale(pd, -q / k->g), K);    /* -q P* /(K g) over den */
    dual D = daddc(dadd(qd, ddiv(muw, den)), -k->c_top);
    dual Aw = ddiv(dc(1), dmul(s.gap, s.w));     /* A/w, A = phi_c/(phi_c - phi) */
    dual r = ddiv(s.phi, dscale(s.gap, k->phi_c)); /* phi/(phi_c - phi) */
    dual numw = dadd(dscale(ddiv(dsub(r, s.wm1), s.w), 1 + k->c_top), dmul(Aw, D));
    dual f0 = dscale(numw, 1 / s.xi);
    /* d f0/d Y1: only qd (in D) depends on q */
    double df0dq = Aw.v * (-k->q_s * pd.v / (k->g * K.v)) / s.xi;
    /* dq/dzeta = -M Gamma/rho = -M (4/sqrt(pi)) diss chi (1 + 3a2/16) phi theta^(3/2)/sigma */
    dual th32 = dmul(s.theta, dsqrt(s.theta));
    dual g1 = dmul(dmul(s.c.chi, s.phi), th32);
    f[0] = f0.v;
    f[1] = k->c_diss * g1.v;
    J[0] = f0.d;
    J[1] = df0dq;
    J[2] = k->c_diss * g1.d;
    J[3] = 0;
    return isfinite(f[0]) && isfinite(f[1]) ? 0 : 1;
}

/* Energy flux into the bed at wall temperature theta0 (and phi0 for rate = gas), and its
 * derivative with respect to ln theta0. */
static void wall_flux(const kin_par *k, double theta0, double phi0, double dlnphi0, double *Q,
                      double *dQ)
{
    if (k->q_given > 0) { /* given: the full bed's, the same per mass at a continuation depth */
        *Q = k->q_given * k->M / k->M_full;
        *dQ = 0;
        return;
    }
    double a0 = k->V0 / sqrt(theta0), S, dS, M2, dM2;
    int nphase = NPHASE; /* the points the phase average needs (README Notes 14.2) */
    while (nphase < 4 * a0 && nphase < 4096) nphase *= 2;
    wall_avg(a0, k->e_w, k->s_w, nphase, nphase == NPHASE ? k->cos_ph : NULL, &S, &dS, &M2, &dM2);
    double r = k->g * k->M * sqrt(theta0); /* rho_w theta^(3/2) with rho_w = g M/theta */
    switch (k->rate) {
    case HAFF_RATE_MOMENTUM: { /* rho_w = g M/((1 + e_w) theta <M2>) */
        double c = r / ((1 + k->e_w) * M2);
        *Q = c * S;
        *dQ = *Q * (0.5 - dM2 / M2) + c * dS;
        break;
    }
    case HAFF_RATE_CONTACT:
        *Q = r * S;
        *dQ = 0.5 * *Q + r * dS;
        break;
    default: { /* rho_w = rho_p phi0 */
        double c = k->rho_p * phi0 * theta0 * sqrt(theta0);
        *Q = c * S;
        *dQ = *Q * (1.5 + dlnphi0) + c * dS;
        break;
    }
    }
}

static int kin_bc(const void *par, int top, const double *Y, double *res, double *J)
{
    const kin_par *k = par;
    if (top) { /* no flux through the free surface */
        res[0] = Y[1];
        J[0] = 0;
        J[1] = 1;
        return 0;
    }
    kin_state s;
    if (kin_state_at(k, 0, Y, &s)) return 1;
    /* wall_flux gives dQ/d ln theta along u (d ln theta/du = theta.d/theta, d ln phi/du = -1) */
    double dlnth = s.theta.d / s.theta.v, Q, dQ;
    wall_flux(k, s.theta.v, s.phi.v, -1 / dlnth, &Q, &dQ);
    res[0] = Y[1] - Q / k->q_s;
    J[0] = -dQ * dlnth / k->q_s;
    J[1] = 1;
    return isfinite(res[0]) ? 0 : 1;
}

/* Guess: the dilute isothermal bed (theta_iso, haff_kinetic_setup) with the top's
 * (1 - zeta)^(-c_top) built in, and a flux falling linearly from the wall input to 0. */
static void kin_guess(const void *par, double zeta, double *Y)
{
    const kin_par *k = par;
    double xi = fmax(1 - zeta, XI_MIN), dZ;
    double theta = k->theta_iso * pow(xi, -k->c_top);
    double phi = solve_phi(k, k->g * k->M * xi / (k->rho_p * theta), &dZ);
    Y[0] = log(k->phi_c / phi - 1) + (1 + k->c_top) * log(xi);
    Y[1] = k->q_guess * (1 - zeta);
}

/* Mesh on zeta in [0, 1 - XI_MIN] through t = -ln(1 - zeta) in [0, t_max]: node j sits at
 * U(t_j) = j/(n - 1) with the cumulative node density
 *   U(t) = F_B (1 - e^-t)/(1 - e^-tmax)                      uniform in zeta: the dense bulk
 *        + F_TR [Phi((t - t_tr)/W_TR) - Phi(-t_tr/W_TR)]/norm  the dense-to-dilute transition
 *        + F_TOP t/t_max                                     geometric in 1 - zeta: the top
 * t_tr = ln(g M/(rho_p theta_iso)) is where p/(rho_p theta) = 1 (phi drops from dense to dilute
 * there) for the closure's estimate of the temperature. On the adaptive path U becomes
 * (1 - F_CHI) U + F_CHI [a Gaussian zone at the contact value's merging] once the first
 * level's solution has located it (kin_adapt). U depends on the parameters only, so meshes of
 * 2n - 1 nodes contain those of n. Fractions chosen by measurement (`haff bench`). */
#define F_B 0.3
#define F_TR 0.5
#define F_TOP 0.2
#define W_TR 4.0
/* The zone of the contact value's merging (chi_dual: Henderson to Torquato across phi_f, width
 * LOGISTIC_W in phi) where the solution crosses it: F_CHI of the nodes, spread like a Gaussian
 * over the t where |phi - phi_f| < W_CHI (kin_adapt). Chosen by measurement: of F_CHI = 0.1,
 * 0.15, 0.2, 0.25, 0.35 and widths 0.7 to 3 times this one, the fewest nodes for tol 1e-8 and
 * 1e-10 over x = 0.1 .. 10 (65 instead of 129-257 nodes at x <= 0.7, 33 instead of 65 at x = 1). */
#define F_CHI 0.15
#define W_CHI (3 * LOGISTIC_W)

/* A Gaussian zone of the node density on [0, tmax]: centre tc, width w, normalised by its
 * CDF at the ends, c0 and c1 (zone_ends). */
static void zone_ends(double tc, double w, double tmax, double *c)
{
    c[0] = 0.5 * erfc(tc / (w * M_SQRT2));
    c[1] = 0.5 * erfc(-(tmax - tc) / (w * M_SQRT2));
}

static void kin_set_x(void *par, double x)
{
    kin_par *k = par;
    k->x = x;
    k->V0 = 2 * M_PI * x;
    k->w_chi = 0; /* the mesh's chi zone belongs to one drive's solution (kin_adapt) */
    k->theta_s = 0.5 * k->V0 * k->V0;
    k->q_s = k->M * k->g * sqrt(k->theta_s);
    k->c_diss = -k->M * 4 / sqrt(M_PI) * k->diss * (1 + 3 * a2_of(k->e) / 16) / (k->sigma * k->q_s);
    /* dilute, nearly isothermal bed (chi = 1, N_L layers; closure_kinetic.h, tests):
     * theta = [(1 + e_w)(1 + 3 e_w)/2] <V^2> / [(1 - e_w^2) + (pi/sqrt 2) diss N_L] */
    double NL = 4 * k->M / (M_PI * k->rho_p * k->sigma);
    k->theta_iso = 0.5 * (1 + k->e_w) * (1 + 3 * k->e_w) * k->theta_s /
                   ((1 - k->e_w * k->e_w) + M_PI / M_SQRT2 * k->diss * NL);
    k->t_tr = log(k->g * k->M / (k->rho_p * k->theta_iso));
    zone_ends(k->t_tr, W_TR, k->tmax, k->c_tr);
    /* the guess's flux: the wall input at theta_iso, falling linearly to 0 (kin_guess) */
    double Q, dQ;
    wall_flux(k, k->theta_iso, 0.5, 0, &Q, &dQ);
    k->q_guess = (Q > 0 ? Q : 0.1 * k->q_s) / k->q_s;
}

/* The bed depth for continuation: a fraction of the real bed's mass (and rest height). */
static void kin_set_depth(void *par, double frac)
{
    kin_par *k = par;
    k->M = frac * k->M_full;
    k->H = k->M / (k->rho_p * k->phi_c);
    kin_set_x(k, k->x);
}

/* The continuation in depth from a bed of mass M_o (par_from, solution `from`) to one of mass
 * M > M_o (par): the dense output at the same zeta = m/M would put the hot layer at the plate
 * M/M_o times too deep in mass and the cold bed above it too hot by a factor e^(|s| (M - M_o)),
 * s = d ln theta/dm in the cold layer, and KINSOL took 100-190 damped steps to undo that. The
 * starting iterate here keeps the shallower bed's states where they belong:
 *   m <= m_s = M_o/2 (mass from the plate):  theta and q of the shallower bed at the same m;
 *   mass above m <= M_o/2 (from the top):  its states at the same mass above, theta and q
 *      lowered by the decay across the added mass, e^(s (M - M_o)) and e^(s (M - M_o)/2)
 *      (q ~ sqrt(theta) in a cold dense layer: q ~ K dtheta/dy with K ~ chi sqrt(theta) and
 *      chi ~ p/theta);
 *   in between (the added mass): theta decaying as e^(s (m - m_s)) from its value at m_s,
 *      with s the shallower bed's d ln theta/dm there (at most 0).
 * At a given theta, E = phi_c/phi - 1 scales like theta/p in the dense (E ~ gap ~ theta/p)
 * and in the dilute limit (phi ~ p/theta), so ln E is carried as ln E_o + ln(theta/theta_o) +
 * ln(p_o/p); u follows from ln E at the deeper bed's xi. */
/* The shallower bed's state at zeta: a = u - (1 + c_top) ln xi (= ln E), and q. */
static void kin_old_state(const kin_par *k, const haff_bvp *b, double zeta, double *a, double *q)
{
    double Y[2], xi = 1 - zeta;
    if (!(xi > 0)) xi = XI_MIN;
    haff_bvp_eval(b, zeta, Y);
    *a = Y[0] - (1 + k->c_top) * log(xi);
    *q = Y[1] * k->q_s;
}

/* ln theta of the shallower bed at zeta (NAN outside the closure's domain). */
static double kin_old_lnth(const kin_par *k, const haff_bvp *b, double zeta)
{
    double Y[2];
    haff_bvp_eval(b, zeta, Y);
    kin_state st;
    return kin_state_at(k, zeta, Y, &st) ? NAN : log(st.theta.v);
}

static void kin_depth_transfer(const void *par, const void *par_from, const haff_bvp *from,
                               size_t n, const double *c, double *Yall)
{
    const kin_par *k = par, *o = par_from;
    double M = k->M, Mo = o->M, ms = 0.5 * Mo, added = M - Mo, dz = 1e-3;
    /* the decay rate d ln theta/dm of the shallower bed at m_s, once for all points */
    double s = (kin_old_lnth(o, from, 0.5 + dz) - kin_old_lnth(o, from, 0.5 - dz)) / (2 * dz * Mo);
    if (!(s < 0)) s = 0;
    double r = M / Mo; /* zo below is zeta exactly when the depth is unchanged */
    for (size_t i = 0; i < n; i++) {
        double zeta = c[i], *Y = Yall + 2 * i, m = zeta * M;
        double xi = 1 - zeta; /* as kin_state_at */
        if (!(xi > 0)) xi = XI_MIN;
        double a, q, zo, shift = 0;
        if (m <= ms) {
            zo = zeta * r;
        } else if (M * xi <= Mo - ms) {
            zo = zeta * r - added / Mo; /* the same mass above */
            shift = s * added;
        } else {
            zo = 0.5;
            shift = s * (m - ms);
        }
        kin_old_state(o, from, zo, &a, &q);
        double xio = 1 - zo;
        if (!(xio > 0)) xio = XI_MIN;
        double lnE = a + shift + log(o->g * Mo * xio) - log(k->g * M * xi);
        Y[0] = lnE + (1 + k->c_top) * log(xi);
        Y[1] = q * exp(0.5 * shift) / k->q_s;
        if (!isfinite(Y[0]) || !isfinite(Y[1])) haff_bvp_eval(from, zeta, Y);
    }
}

/* Beds deeper than DEPTH_EASY layers start from a bed of DEPTH_EASY layers (see the define). */
static double kin_depth_start(const void *par)
{
    const kin_par *k = par;
    double NL = 4 * k->M_full / (M_PI * k->rho_p * k->sigma);
    return NL > DEPTH_EASY ? DEPTH_EASY / NL : 1;
}

static int kin_setup(const haff_model *m, void *par)
{
    kin_par *k = par;
    memset(k, 0, sizeof *k);
    if (!(m->e_pp > 0 && m->e_pp <= 1))
        return GV_FAIL(GV_EINVAL, "e_pp = %g: the kinetic closure needs 0 < e_pp <= 1", m->e_pp);
    if (!(m->e_w >= 0 && m->e_w < 1))
        return GV_FAIL(GV_EINVAL, "e_wall = %g: must be in [0, 1) (an elastic plate gives no "
                                  "dissipation at the wall)",
                       m->e_w);
    if (!(m->phi_rest > PHI_FREEZE + 0.02))
        return GV_FAIL(GV_EINVAL,
                       "phi_rest = %g: the kinetic closure's contact value diverges there and "
                       "needs phi_rest > %g (the freezing point of disks plus 0.02)",
                       m->phi_rest, PHI_FREEZE + 0.02);
    if (!(m->M > 0 && m->rho_p > 0 && m->sigma > 0))
        return GV_FAIL(GV_EINVAL, "the bed needs N, W, radii and density > 0");
    k->M = k->M_full = m->M;
    k->g = m->g;
    k->rho_p = m->rho_p;
    k->sigma = m->sigma;
    k->d = m->d;
    k->phi_c = m->phi_rest;
    k->e = m->e_pp;
    k->diss = 1 - m->e_pp * m->e_pp + m->spring_pp;
    if (!(k->diss > 0))
        return GV_FAIL(GV_EINVAL, "e_pp = 1 with no spring loss: no dissipation in the bed, no "
                                  "steady state");
    k->e_w = m->e_w;
    k->s_w = m->spring_w;
    k->dense = m->enskog;
    k->rate = (int)m->wall_rate;
    k->q_given = m->wall_flux;
    for (int i = 0; i < NPHASE; i++) k->cos_ph[i] = cos(M_PI * (i + 0.5) / NPHASE);
    k->tmax = -log(XI_MIN);
    k->eb = -expm1(-k->tmax);
    haff_kinetic_coef c0;
    haff_kinetic_coefficients(0, k->e, k->phi_c, 0, &c0);
    k->c_top = c0.mu / (c0.kappa - c0.mu);
    /* the first Sonine approximation gives mu*_0 >= kappa*_0 below e_pp = 0.3449 (dilute
     * limit): the free top's theta ~ (1 - zeta)^(-c_top) has no meaning there (c_top < 0 or
     * infinite), nor has the flux law's kappa* - mu* / w in the dilute gas (test_kinetic) */
    if (!(c0.kappa > c0.mu && k->c_top >= 0))
        return GV_FAIL(GV_EINVAL,
                       "e_pp = %g: below e_pp = 0.345 the kinetic closure's dilute "
                       "coefficients (first Sonine approximation, Garzo and Dufty 1999) give "
                       "mu* >= kappa*, and the bed's free top has no solution",
                       k->e);
    k->y_wall = m->wall == HAFF_WALL_CONTACT ? 0.5 * m->sigma : 0;
    k->H = m->M / (m->rho_p * m->phi_rest);
    if (!(m->x > 0))
        return GV_FAIL(GV_EINVAL, "x = %g: the kinetic closure needs a drive x = A f > 0", m->x);
    if (m->x < 1e-100)
        return GV_FAIL(GV_EINVAL,
                       "x = %g: below 1e-100 cm/s the kinetic closure's scales (x^2) underflow; "
                       "the bed is at rest",
                       m->x);
    kin_set_x(k, m->x);
    return GV_OK;
}

static double zone_U(double t, double tc, double w, const double *c, double *dU)
{
    double z = (t - tc) / w;
    *dU = exp(-0.5 * z * z) / (sqrt(2 * M_PI) * w * (c[1] - c[0]));
    return (0.5 * erfc(-z / M_SQRT2) - c[0]) / (c[1] - c[0]);
}

static double mesh_U(const kin_par *k, double t, double *dU)
{
    double tmax = k->tmax, eb = k->eb, dtr, dch = 0;
    double Utr = zone_U(t, k->t_tr, W_TR, k->c_tr, &dtr);
    double U = F_B * (-expm1(-t)) / eb + F_TR * Utr + F_TOP * t / tmax;
    *dU = F_B * exp(-t) / eb + F_TR * dtr + F_TOP / tmax;
    if (k->w_chi > 0) { /* the contact value's merging zone, found by kin_adapt */
        double Uch = zone_U(t, k->t_chi, k->w_chi, k->c_chi, &dch);
        U = (1 - F_CHI) * U + F_CHI * Uch;
        *dU = (1 - F_CHI) * *dU + F_CHI * dch;
    }
    return U;
}

static void kin_mesh(const void *par, size_t n, double *mesh)
{
    const kin_par *k = par;
    double tmax = k->tmax, t = 0;
    mesh[0] = 0;
    for (size_t j = 1; j + 1 < n; j++) {
        double u = (double)j / (double)(n - 1), lo = t, hi = tmax, dU;
        /* Newton on the increasing U, safeguarded by bisection */
        for (int it = 0; it < 60; it++) {
            double F = mesh_U(k, t, &dU) - u;
            if (fabs(F) <= 2 * DBL_EPSILON) break; /* U(t) = u to its rounding */
            if (F > 0)
                hi = t;
            else
                lo = t;
            double next = t - F / dU;
            if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
            if (fabs(next - t) < 1e-14 * (1 + t)) {
                t = next;
                break;
            }
            t = next;
        }
        mesh[j] = -expm1(-t);
    }
    mesh[n - 1] = 1 - XI_MIN;
}

/* ln theta at a node, for the error estimate. */
static double kin_lnT(const void *par, double zeta, const double *Y)
{
    kin_state s;
    if (kin_state_at(par, zeta, Y, &s)) return NAN;
    return log(s.theta.v);
}

/* Residual tolerance: near rounding (the rows are O(1)); deep beds carry larger terms in the
 * flux rows of their hot bottom layer (measured: the attainable residual grows like the
 * square of the number of layers beyond DEPTH_EASY). */
static double kin_kinsol_tol(const void *par)
{
    const kin_par *k = par;
    double NL = 4 * k->M / (M_PI * k->rho_p * k->sigma), r = fmax(1, NL / DEPTH_EASY);
    return 2e-14 * r * r;
}

/* Integrals over zeta of g(state) on the dense output: per mesh interval, Gauss-Legendre
 * (quadrature.h) in t = ln(1 - zeta) (smooth near the top, where integrands behave like
 * (1 - zeta)^-c). */

/* The integrands over zeta at zeta: which = 0, xi E with E = phi_c/phi - 1 (y_exp, kin_yexp);
 * which = 1, dy/dzeta = M/(rho_p phi) = theta P* /(g xi). */
static double integrand(const kin_par *k, const haff_bvp *b, double zeta, int which)
{
    double Y[2];
    haff_bvp_eval(b, zeta, Y);
    double xi = 1 - zeta;
    if (!which) /* xi E = xi e^a = e^u xi^(-c_top) (kin_state_at), exact where phi ~ phi_c */
        return exp(Y[0] - k->c_top * log(xi));
    kin_state s;
    if (kin_state_at(k, zeta, Y, &s)) return NAN;
    return s.theta.v * s.c.pstar.v / (k->g * s.xi);
}

/* int over [za, zb] of integrand `which` dzeta. */
static double interval_integral(const kin_par *k, const haff_bvp *b, double za, double zb,
                                int which)
{
    double ta = log1p(-za), tb = log1p(-zb); /* ta > tb */
    double mid = 0.5 * (ta + tb), half = 0.5 * (ta - tb), acc = 0;
    for (int g = 0; g < 4; g++)
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            double t = mid + sgn * half * haff_gl8_x[g], xi = exp(t);
            acc += haff_gl8_w[g] * integrand(k, b, 1 - xi, which) * xi;
        }
    return half * acc;
}

/* y_exp = (1/g) int_0^1 theta P* dzeta - H/2 with theta P* = g M xi/(rho_p phi) and H/2 =
 * (M/(rho_p phi_c)) int_0^1 xi dzeta is
 *     y_exp = H int_0^1 xi (phi_c/phi - 1) dzeta = H int_0^1 xi E dzeta,
 * the expansion as the integral of the gap, with no difference of two numbers of size H (a
 * frozen bed expands by 1e-6 H: the difference lost six digits). The domain ends at
 * xi = XI_MIN: the rest pile's H XI_MIN^2/2 above it is subtracted, the bed's part above it
 * added in closed form (below). */
static double yexp_interval(const void *par, const haff_bvp *b, double za, double zb)
{
    return interval_integral(par, b, za, zb, 0);
}

static int kin_yexp(const void *par, const haff_bvp *b, double *yexp)
{
    const kin_par *k = par;
    size_t n = haff_bvp_nodes(b);
    const double *mesh = haff_bvp_mesh(b);
    double acc = haff_mesh_integral(k, b, yexp_interval);
    /* the mass above the domain's top, 1 - zeta < xi_t: there u tends to a constant u_t (its
     * slope vanishes like a power of xi, kin_rhs) and xi E = e^u xi^(-c_top), so that part of
     * the integral is e^(u_t) xi_t^(1 - c_top)/(1 - c_top) for c_top < 1 (with it y_exp does
     * not depend on where the domain ends: README Notes 14.4). For c_top >= 1 the
     * integral diverges at the top (e_pp < 0.695): no tail is added and kin_finish warns. */
    double tail = 0;
    if (k->c_top < 1) {
        const double *Yt = haff_bvp_node_values(b) + (n - 1) * 2;
        double xt = 1 - mesh[n - 1];
        tail = exp(Yt[0]) * pow(xt, 1 - k->c_top) / (1 - k->c_top);
    }
    *yexp = k->H * (acc + tail - 0.5 * XI_MIN * XI_MIN);
    if (!isfinite(*yexp)) return GV_FAIL(GV_ECONV, "y_exp is not finite");
    return GV_OK;
}

/* Fill one profile point at zeta (height y given). */
static void fill_point(const kin_par *k, const haff_bvp *b, double zeta, double y, haff_result *r,
                       size_t i)
{
    double Y[2];
    haff_bvp_eval(b, zeta, Y);
    kin_state s;
    kin_state_at(k, zeta, Y, &s);
    r->y[i] = y;
    r->T[i] = s.theta.v;
    r->lnT[i] = log(s.theta.v);
    r->phi[i] = s.phi.v;
    r->rho[i] = s.phi.v;
    /* the paper's gap: s/d = (phi_rest/phi)^(1/2) - 1 for disks in the plane */
    r->s[i] = k->sigma * (sqrt(k->phi_c / s.phi.v) - 1);
    r->p[i] = s.p;
    r->q[i] = Y[1] * k->q_s;
}

/* Knudsen number lambda g/theta with the Enskog mean free path of disks
 * lambda = 1/(2 sqrt(2) n sigma chi) = pi sigma/(8 sqrt(2) phi chi). */
static double knudsen(const haff_result *r, size_t i, double sigma, double g, double phi_c, int dense)
{
    haff_kinetic_coef c;
    haff_kinetic_coefficients(r->phi[i], 1, phi_c, dense, &c);
    double lambda = M_PI * sigma / (8 * M_SQRT2 * r->phi[i] * c.chi);
    return lambda * g / r->T[i];
}

#define ZETA_OUT_TOP 0.9999 /* profiles end where 1e-4 of the mass is left above */

/* The mesh's chi zone from a converged solution: where phi crosses phi_f +- W_CHI, from the
 * dense output sampled 16 times per interval (phi falls up the bed). Returns 1 if the zone
 * moved by more than a tenth of its width (the solver then solves again on the new mesh). */
static int kin_adapt(void *par, const haff_bvp *b)
{
    kin_par *k = par;
    if (!k->dense) return 0;
    size_t n = haff_bvp_nodes(b);
    const double *mesh = haff_bvp_mesh(b);
    double t_hi = NAN, t_f = NAN, t_lo = NAN, prev_phi = NAN, prev_t = 0;
    for (size_t j = 0; j + 1 < n && isnan(t_lo); j++)
        for (int q = 0; q < 16; q++) {
            double z = mesh[j] + (mesh[j + 1] - mesh[j]) * q / 16.0, Y[2], t = -log1p(-z);
            kin_state st;
            haff_bvp_eval(b, z, Y);
            if (kin_state_at(k, z, Y, &st)) continue;
            double phi = st.phi.v;
            /* the first crossings of phi_f + W_CHI (t_hi side: denser) and phi_f - W_CHI */
            if (!isnan(prev_phi)) {
                double a = PHI_FREEZE + W_CHI, c = PHI_FREEZE - W_CHI, f = PHI_FREEZE;
                if (isnan(t_hi) && prev_phi >= a && phi < a)
                    t_hi = prev_t + (t - prev_t) * (prev_phi - a) / (prev_phi - phi);
                if (isnan(t_f) && prev_phi >= f && phi < f)
                    t_f = prev_t + (t - prev_t) * (prev_phi - f) / (prev_phi - phi);
                if (isnan(t_lo) && prev_phi >= c && phi < c)
                    t_lo = prev_t + (t - prev_t) * (prev_phi - c) / (prev_phi - phi);
            }
            prev_phi = phi;
            prev_t = t;
            if (!isnan(t_lo)) break;
        }
    double w_old = k->w_chi, t_old = k->t_chi;
    if (isnan(t_lo)) { /* the bed never reaches phi_f - W_CHI from above it: no zone */
        k->w_chi = 0;
        return w_old != 0;
    }
    /* centred on phi = phi_f (at the plate if the plate is below it), half-width from the
     * crossings of phi_f +- W_CHI (the upper one alone if the plate is inside the zone) */
    if (isnan(t_f)) t_f = 0;
    double w = isnan(t_hi) ? t_lo - t_f : 0.5 * (t_lo - t_hi);
    k->t_chi = t_f;
    k->w_chi = fmax(w, 1e-6);
    zone_ends(k->t_chi, k->w_chi, k->tmax, k->c_chi);
    return !(w_old > 0 && fabs(k->t_chi - t_old) < 0.1 * w_old && fabs(k->w_chi - w_old) < 0.1 * w_old);
}

/* The profile's last node (kin_finish): the nodes above it, in the top 1e-4 of the mass, where
 * the gas turns ballistic, are neither reported nor in the error estimate (their T differs
 * between meshes by up to 200x more than that of the reported nodes: x = 10, 33 nodes). */
static double kin_report_top(const void *par)
{
    (void)par;
    return ZETA_OUT_TOP;
}

/* zeta(y) for a height y in [yn[0], ytop] of the profile (yn: the node heights, nout of
 * them): bisection on the node heights, then the root of the increasing F(z) = y(z) - y on
 * the interval by the Illinois variant of regula falsi (superlinear, always bracketed; a few
 * quadratures a point where bisection to 1e-15 takes many), ending when the bracket or F is
 * at rounding level. */
static double zeta_at(const kin_par *k, const haff_bvp *b, const double *yn, size_t nout,
                      double ytop, double y)
{
    const double *mesh = haff_bvp_mesh(b);
    size_t lo = gv_bracket(yn, nout, y);
    double za = mesh[lo], zb = mesh[lo + 1];
    double fa = yn[lo] - y, fb = yn[lo + 1] - y, z = 0.5 * (za + zb);
    const double ftol = 4 * DBL_EPSILON * (fabs(y) + fabs(ytop));
    if (fa >= 0) return za;
    if (fb <= 0) return zb;
    int side = 0;
    for (int it = 0; it < 100 && zb - za > 1e-15 * (1 + zb); it++) {
        z = (za * fb - zb * fa) / (fb - fa);
        if (!(z > za && z < zb)) z = 0.5 * (za + zb);
        double fz = yn[lo] + interval_integral(k, b, mesh[lo], z, 1) - y;
        if (fabs(fz) <= ftol) break;
        if (fz < 0) {
            za = z;
            fa = fz;
            if (side == -1) fb *= 0.5;
            side = -1;
        } else {
            zb = z;
            fb = fz;
            if (side == 1) fa *= 0.5;
            side = 1;
        }
    }
    return z;
}

/* Validity: the hydrodynamic description needs a mean free path short against the scale
 * height theta/g; y_fail is the lowest node height where Kn > 1 (ytop if none), and the bed
 * is valid when at least 90% of its mass lies below it. */
static void kin_validity(const kin_par *k, const haff_bvp *b, const double *yn, size_t nout,
                         double ytop, haff_result *res)
{
    const double *mesh = haff_bvp_mesh(b);
    res->y_fail = ytop;
    double zfail = 1;
    haff_result pt = {0};
    if (haff_result_alloc(&pt, 1) == GV_OK) {
        for (size_t j = 0; j < nout; j++) {
            fill_point(k, b, mesh[j], yn[j], &pt, 0);
            if (knudsen(&pt, 0, k->sigma, k->g, k->phi_c, k->dense) > 1) {
                res->y_fail = yn[j];
                zfail = mesh[j];
                break;
            }
        }
    }
    haff_result_free(&pt);
    res->valid = zfail >= 0.9;
    if (!res->valid)
        haff_result_warn(res,
                         "kinetic theory: the Knudsen number exceeds 1 above y = %.4g cm, below "
                         "which only %.0f%% of the mass lies",
                         res->y_fail, 100 * zfail);
}

static int kin_finish(const void *par, const haff_bvp *b, const haff_request *rq, haff_result *res)
{
    const kin_par *k = par;
    size_t nodes = haff_bvp_nodes(b);
    const double *mesh = haff_bvp_mesh(b);
    /* heights of the nodes: y(zeta) = y_wall + int_0^zeta theta P* /(g xi) */
    double *yn = malloc(nodes * sizeof *yn);
    if (!yn) return GV_FAIL(GV_ENOMEM, "out of memory");
    yn[0] = k->y_wall;
    for (size_t j = 0; j + 1 < nodes; j++)
        yn[j + 1] = yn[j] + interval_integral(k, b, mesh[j], mesh[j + 1], 1);
    size_t nout = 0;
    while (nout < nodes && mesh[nout] <= ZETA_OUT_TOP) nout++;
    double ytop = yn[nout - 1];
    int rc = GV_OK;
    if (!rq->out_points) {
        if ((rc = haff_result_alloc(res, nout))) goto done;
        for (size_t j = 0; j < nout; j++) fill_point(k, b, mesh[j], yn[j], res, j);
    } else {
        size_t n = rq->out_points;
        if ((rc = haff_result_alloc(res, n))) goto done;
        for (size_t i = 0; i < n; i++) {
            double y = k->y_wall + (ytop - k->y_wall) * (double)i / (double)(n - 1);
            double z = zeta_at(k, b, yn, nout, ytop, y);
            fill_point(k, b, i == 0 ? 0 : z, y, res, i);
        }
    }
    res->T0 = res->T[0];
    res->rho0 = res->phi[0];
    res->s0 = res->s[0];
    res->s0_over_d = res->s0 / k->d;
    res->B2 = res->T0 / (k->x * k->x);
    res->y0 = ytop;
    res->l = NAN;
    kin_validity(k, b, yn, nout, ytop, res);
    if (k->c_top >= 1)
        haff_result_warn(res,
                         "e_pp = %g < 0.695: the top's T rises like (1 - zeta)^-%.3g and its "
                         "expansion diverges; y_exp is cut at 1 - zeta = %g (T0 is not)",
                         k->e, k->c_top, XI_MIN);
done:
    free(yn);
    return rc;
}

/* ---- the method of lines (relax_mol.c): the same physics cell by cell ---- */

/* ln(rho_p phi theta P*) - ln p: the equation of state. */
static double mol_eos(const void *par, double zeta, double lnT, double phi)
{
    const kin_par *k = par;
    double xi = fmax(1 - zeta, XI_MIN), dZ;
    double Z = Z_of(k, phi, &dZ);
    if (!k->dense) Z = phi;
    return log(k->rho_p * Z) + lnT - log(k->g * k->M * xi);
}

static double mol_phi_of(const void *par, double zeta, double lnT)
{
    const kin_par *k = par;
    double xi = fmax(1 - zeta, XI_MIN), dZ;
    return solve_phi(k, k->g * k->M * xi / (k->rho_p * exp(lnT)), &dZ);
}

/* q = -(sqrt(pi)/2) rho_p sigma sqrt(theta) [kappa* dtheta/dy + mu* (theta/phi) dphi/dy] across
 * the face between two cell centres: the face state is the geometric mean of the two, and
 * dy = M dzeta/rho at the face. */
static double mol_flux(const void *par, double zl, double zr, double lnTl, double lnTr,
                       double phil, double phir)
{
    const kin_par *k = par;
    double thl = exp(lnTl), thr = exp(lnTr), th = exp(0.5 * (lnTl + lnTr));
    double phi = sqrt(phil * phir);
    coef_dual c;
    coef_eval_dual(dc(phi), gap_of(dc(phi), k->phi_c), k->e, k->phi_c, k->dense, &c);
    double dy = k->M * (zr - zl) / (k->rho_p * phi);
    double K = 0.5 * sqrt(M_PI) * k->rho_p * k->sigma * sqrt(th);
    return -K * (c.kappa.v * (thr - thl) + c.mu.v * th / phi * (phir - phil)) / dy;
}

static double mol_wall(const void *par, double lnT, double phi)
{
    double Q, dQ;
    wall_flux(par, exp(lnT), phi, 0, &Q, &dQ);
    return Q;
}

/* M Gamma/rho: the dissipation per unit of zeta. */
static double mol_sink(const void *par, double zeta, double lnT, double phi)
{
    const kin_par *k = par;
    (void)zeta;
    coef_dual c;
    coef_eval_dual(dc(phi), gap_of(dc(phi), k->phi_c), k->e, k->phi_c, k->dense, &c);
    return -k->c_diss * k->q_s * c.chi.v * phi * pow(exp(lnT), 1.5);
}

/* h = M (theta + p/rho) per unit of zeta. At fixed p, dh = M theta d ln theta - M p/(rho_p
 * phi^2) dphi, and along the equation of state dphi/d ln theta = -Z/Z' (Z = phi P*): the heat
 * capacity at constant pressure dh/d ln theta = M theta + M p Z/(rho_p phi^2 Z'). It is given
 * whole as dh/d ln T, so that no derivative of the algebraic phi enters the DAE (index 1,
 * semi-explicit). */
static void mol_enthalpy(const void *par, double zeta, double lnT, double phi, double *hT,
                         double *hp)
{
    const kin_par *k = par;
    double p = k->g * k->M * fmax(1 - zeta, XI_MIN), dZ = 1, Z = phi;
    if (k->dense) Z = Z_of(k, phi, &dZ);
    *hT = k->M * exp(lnT) + k->M * p * Z / (k->rho_p * phi * phi * dZ);
    *hp = 0;
}

static double mol_dydc(const void *par, double zeta, double lnT, double phi)
{
    const kin_par *k = par;
    (void)zeta;
    (void)lnT;
    return k->M / (k->rho_p * phi);
}

static void mol_to_Y(const void *par, double zeta, double lnT, double phi, double q, double *Y)
{
    const kin_par *k = par;
    (void)lnT;
    double xi = fmax(1 - zeta, XI_MIN);
    if (!(phi < k->phi_c)) phi = k->phi_c * (1 - 1e-12);
    Y[0] = log(k->phi_c / phi - 1) + (1 + k->c_top) * log(xi);
    Y[1] = q / k->q_s;
}

static double mol_y_wall(const void *par)
{
    return ((const kin_par *)par)->y_wall;
}

static double mol_rest_ycm(const void *par)
{
    const kin_par *k = par;
    return k->y_wall + 0.5 * k->H;
}

static const haff_mol kin_mol = {mol_eos,  mol_phi_of, mol_flux,   mol_wall,    mol_sink,
                                 mol_enthalpy, mol_dydc, mol_to_Y, mol_y_wall, mol_rest_ycm};

/* The --uncertainty variants: one scene key changed at a time. wall_rate = gas is not among
 * them: with it dense beds freeze (haff/README.md), a known failure, not a variant. */
static const char *const kinetic_variants[] = {"wall_rate=contact", "spring_loss=off",
                                               "wall=contact", "phi_rest=0.815",
                                               "phi_rest=0.852"};

const haff_closure haff_closure_kinetic = {
    .name = "kinetic",
    .description = "revised Enskog theory of inelastic disks",
    .needs = HAFF_NEEDS_GRAINS,
    .help = "revised Enskog theory of smooth inelastic disks (Garzo and\n"
            "Dufty 1999) on the mass coordinate, every coefficient from md's\n"
            "contact parameters (kn, gamma_n, ks, mu, radii, density, mass):\n"
            "nothing fitted; T and phi comparable with md's fields",
    .density = HAFF_DENSITY_PHI,
    .validity = HAFF_VALID_KNUDSEN,
    .wall_key = 1,
    .variants = kinetic_variants,
    .nvariants = (int)(sizeof kinetic_variants / sizeof kinetic_variants[0]),
    .colour = "#0072b2",
    .nvar = 2,
    .nbottom = 1,
    .rhs = kin_rhs,
    .bc = kin_bc,
    .guess = kin_guess,
    .par_size = sizeof(kin_par),
    .setup = kin_setup,
    .set_x = kin_set_x,
    .set_depth = kin_set_depth,
    .depth_start = kin_depth_start,
    .depth_transfer = kin_depth_transfer,
    .nodes0 = 9,
    .mesh = kin_mesh,
    .kinsol_tol = kin_kinsol_tol,
    .lnT = kin_lnT,
    .report_top = kin_report_top,
    .adapt = kin_adapt,
    /* how far solutions from different starts disagree (haff_solve.c, level_diff; measured:
     * README Notes 14.4) */
    .est_floor = 1e-12,
    .yexp = kin_yexp,
    .finish = kin_finish,
    .closed = NULL,
    .mol = &kin_mol,
};
