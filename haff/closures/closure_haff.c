/* closure_haff.c: the "haff" closure: Haff's equations with the density law rho(s) kept
 * exact, i.e. without the quasi-incompressible (QI) limit of qi_exact.h; CGS units. The
 * unknowns w (the gap with its top behaviour removed) and v (the scaled heat flux) live on
 * c = -ln(1 - zeta), a mass coordinate that keeps full precision near the free top, whose
 * saddle sets the top condition (the derivation: haff/README.md, Notes 14.1).
 */
#include "gv_error.h"
#include "gv_util.h"
#include "bvp_collocation.h"
#include "dual.h"
#include "quadrature.h"
#include "haff_result.h"
#include "qi_exact.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_sf_bessel.h>

/* ---- forward-mode derivatives (dual.h; one direction: d/dw) ---- */

/* ln(1 + e^x) without overflow, and its derivative 1/(1 + e^-x). */
static double softplus(double x) { return x > 30 ? x + log1p(exp(-x)) : log1p(exp(x)); }
static dual dsoftplus(dual a)
{
    double s = 1 / (1 + exp(-a.v));
    return (dual){softplus(a.v), s * a.d};
}

/* ---- parameters ---- */
#define XI_OUT 1e-6     /* the profile ends where this fraction of the mass is left above */
#define C_MARGIN 40.0   /* the mesh extends 40/mu_+ beyond the estimated fixed-point entry */
#define C_MAX_CAP 600.0 /* xi = e^-600: far above DBL_MIN */
#define C_SADDLE_MAX 150.0 /* beyond: the frozen-top condition (haff/README.md, Notes 14.1) */
#define C_QI_TOP 14.0   /* frozen top at xi = e^-14 l/H */
#define THRESHOLD_DEFAULT 0.1

typedef struct {
    haff_qi_params qp;          /* the model's Haff parameters (x is the current drive) */
    double D, beta, Tp, lnTp;   /* exponent, 1 - 1/(2D), g H/t */
    double l;                   /* d sqrt(r/gamma) */
    double lncA, lncB;          /* ln c_A, ln c_B (haff/README.md, Notes 14.1) */
    double w_star, v_star;      /* the top's fixed point */
    double mu_p, mu_m, ell;     /* growing/decaying eigenvalues; top condition w + ell v */
    double c_max;               /* top of the mesh */
    double mesh_eb, mesh_lw;    /* 1 - e^-c_max, ln(1 + c_max/C_WALL): mesh_U's normalisation */
    int top_qi;                 /* 1: the top condition of a frozen (QI) top at c_max */
    double lnC;                 /* ln(t T_top/(g H)), T_top of the QI solution */
    double qi_K;                /* the guess's QI ln T constant (guess_point) */
    double ln_wall;             /* ln[a/(2 H g x)] */
    double drive, one_m_e2;     /* (1 + e_w)^2 x^2, 1 - e_w^2 */
    double q_s;                 /* M g x */
} hc_par;

/* ln sigma at (c, w) and ln(1 + sigma), as duals in w. */
static void gap_at(const hc_par *p, double c, dual w, dual *lnsig, dual *L)
{
    *lnsig = daddc(w, c / p->D);
    *L = dsoftplus(*lnsig);
}

/* ln T at (c, w): ln T_p - c + ln sigma + D ln(1 + sigma). */
static dual lnT_dual(const hc_par *p, double c, dual w)
{
    dual lnsig, L;
    gap_at(p, c, w, &lnsig, &L);
    return daddc(dadd(lnsig, dscale(L, p->D)), p->lnTp - c);
}

/* The system dY/dc (haff/README.md, Notes 14.1) with its Jacobian. */
static int hc_rhs(const void *par, double c, const double *Y, double *f, double *J)
{
    const hc_par *p = par;
    dual w = {Y[0], 1}, lnsig, L;
    double v = Y[1];
    gap_at(p, c, w, &lnsig, &L);
    /* ln a = ln c_A + v - (beta - 1/2) c - ln(sigma)/2 + (D/2) ln(1 + sigma) */
    dual lna = daddc(dadd(dscale(lnsig, -0.5), dscale(L, 0.5 * p->D)),
                     p->lncA + v - (p->beta - 0.5) * c);
    /* ln b = ln c_B - v - (5/2 - beta) c + ln(sigma)/2 + (3D/2) ln(1 + sigma) */
    dual lnb = daddc(dadd(dscale(lnsig, 0.5), dscale(L, 1.5 * p->D)),
                     p->lncB - v - (2.5 - p->beta) * c);
    if (!(lna.v < 700 && lnb.v < 700)) return 1; /* far outside: KINSOL shortens the step */
    dual a = dexp(lna), b = dexp(lnb);
    f[0] = (1 - 1 / p->D) - a.v;
    f[1] = p->beta - b.v;
    J[0] = -a.d;
    J[1] = -a.v;
    J[2] = -b.d;
    J[3] = b.v;
    return isfinite(f[0]) && isfinite(f[1]) ? 0 : 1;
}

/* Plate: v0 equals the collisional transfer; top: no growing mode (haff/README.md, Notes 14.1). */
static int hc_bc(const void *par, int top, const double *Y, double *res, double *J)
{
    const hc_par *p = par;
    if (top && p->top_qi) { /* b = 2 at c_max: q ~ xi^2 (frozen top) */
        dual w = {Y[0], 1}, lnsig, L;
        gap_at(p, p->c_max, w, &lnsig, &L);
        dual lnb = daddc(dadd(dscale(lnsig, 0.5), dscale(L, 1.5 * p->D)),
                         p->lncB - Y[1] - (2.5 - p->beta) * p->c_max);
        res[0] = lnb.v - log(2.0);
        J[0] = lnb.d;
        J[1] = -1;
        return 0;
    }
    if (top) {
        res[0] = (Y[0] - p->w_star) + p->ell * (Y[1] - p->v_star);
        J[0] = 1;
        J[1] = p->ell;
        return 0;
    }
    dual w = {Y[0], 1}, lnsig, L;
    gap_at(p, 0, w, &lnsig, &L);
    dual lnT = lnT_dual(p, 0, w);
    dual T = dexp(lnT);
    dual W = daddc(dscale(T, -p->one_m_e2), p->drive); /* (1+e)^2 x^2 - (1-e^2) T0 */
    if (!(W.v > 0)) return 1; /* the plate cannot heat a bed hotter than this */
    dual rhs = dadd(dadd(dscale(L, -p->D), dscale(lnT, 0.5)), dadd(dscale(w, -1), dlog(W)));
    rhs = daddc(rhs, p->ln_wall);
    res[0] = Y[1] - rhs.v;
    J[0] = -rhs.d;
    J[1] = 1;
    return isfinite(res[0]) ? 0 : 1;
}

/* ln sigma with T_p xi sigma (1 + sigma)^D = T_QI, i.e. u + D softplus(u) = ls (ls = ln of the
 * QI gap t T_QI/(g H xi)): Newton on the increasing function (slope 1 + D/(1 + e^-u) >= 1). */
static double lnsig_T(double ls, double D)
{
    double u = ls > 0 ? ls / (1 + D) : ls;
    for (int it = 0; it < 60; it++) {
        double F = u + D * softplus(u) - ls, dF = 1 + D / (1 + exp(-u));
        double du = F / dF;
        u -= du;
        if (fabs(du) < 1e-15 * (1 + fabs(u))) break;
    }
    return u;
}

/* The guess at c: w with its derivative dw/dc (for the saddle top's v), and what the v guess
 * needs. The QI temperature ln T = K + 2 ln I0s(z) - 2 y/l with z = (H - y)/l = xi H/l (the
 * closed form of haff_qi_lnT with its drive-dependent constant K tabulated, qi_K), so that one
 * pair of scaled Bessel functions per point gives ln T, I1/I0 and d ln T/dc = -2 z I1/I0. */
typedef struct {
    double w, dwdc; /* Y0 of the guess and its derivative */
    double wq;      /* w before the fixed point's cap */
    double lnT, lnsig, ratio;
} hc_gpt;

static void guess_point(const hc_par *p, double c, hc_gpt *g)
{
    const haff_qi_params *q = &p->qp;
    double xi = exp(-c), z = xi * q->H / p->l, y = q->H * (-expm1(-c));
    double I0s = gsl_sf_bessel_I0_scaled(z);
    g->ratio = z < 1e-8 ? 0.5 * z : gsl_sf_bessel_I1_scaled(z) / I0s;
    g->lnT = p->qi_K + 2 * log(I0s) - 2 * y / p->l;
    /* the matched gap: u + D softplus(u) = ls, ls = ln(t/(g H xi)) + ln T */
    double ls = log(q->t / (q->g * q->H)) + c + g->lnT, dls = 1 - 2 * z * g->ratio;
    double u = lnsig_T(ls, p->D), du = dls / (1 + p->D / (1 + exp(-u)));
    g->lnsig = u;
    /* w = ln sigma - c/D, but not below the QI top's line ln C + (1 - 1/D) c (sigma = C/xi, T
     * flat at the QI top temperature; README Notes 14.1), which the matched gap falls under where
     * sigma >~ 1 (there it grows only like xi^(-1/(D + 1))); joined smoothly by a softplus,
     * whose weight 1 - xi leaves the plate's state (matched to the QI T0, which the plate can
     * heat) as it was: shallow beds (H ~ l) have ln C near the plate's gap */
    double w = u - c / p->D, dw = du - 1 / p->D;
    double wl = p->lnC + (1 - 1 / p->D) * c, dwl = 1 - 1 / p->D;
    double sp = softplus(wl - w), sg = 1 / (1 + exp(w - wl)), om = -expm1(-c);
    double wq = w + om * sp, dwq = dw + xi * sp + om * sg * (dwl - dw);
    g->wq = wq;
    /* min(wq, w*) softened over one unit of w (two forms of wq - softplus(wq - w*) that do not
     * overflow), whose slope is dwq times 1 - sigmoid(wq - w*) */
    double e = wq - p->w_star;
    g->w = e > 0 ? p->w_star - softplus(-e) : wq - softplus(e);
    g->dwdc = dwq / (1 + exp(e));
}

/* Guess: the exact QI solution at this drive (qi_exact.h), bent smoothly onto the top's fixed
 * point. w_QI = ln sigma - c/D with sigma the gap at which this closure's temperature
 * T_p xi sigma (1 + sigma)^D equals T_QI (lnsig_T; the QI gap sigma_QI = t T_QI/(g (H - y)),
 * H - y = H xi, itself would start the plate hotter than it can heat the bed when r d/a is
 * small, and the solve would fail from the start), and
 * v_QI from the QI flux q = -(1/2) K rho_r dT/dy = -(r d rho_r/2) T^(3/2) (d ln T/dy)/sigma,
 * d ln T/dy = -(2/l) I1/I0((H - y)/l); w_QI is kept above the QI top's line (guess_point;
 * until a sign error fixed here, the guess used ln sigma + c/D, whose slope 1 + 1/D in the top
 * reached w* by accident and cost 2-5x the Newton steps); then w = min(w_QI, w*) softened over
 * one unit of w, and
 * v moves from v_QI to v* with the same logistic weight. */
static void hc_guess(const void *par, double c, double *Y)
{
    const hc_par *p = par;
    const haff_qi_params *q = &p->qp;
    hc_gpt g;
    guess_point(p, c, &g);
    double lnq = log(q->r * q->d * q->rho_rest / p->l * g.ratio) + 1.5 * g.lnT - g.lnsig;
    double vq = lnq - log(p->q_s) + p->beta * c;
    double dw = g.wq - p->w_star, wgt = 1 / (1 + exp(-dw));
    Y[0] = g.w;
    Y[1] = (1 - wgt) * vq + wgt * p->v_star;
    if (p->top_qi) return;
    /* saddle top: the larger of that v and the v implied by the w equation,
     * a = (1 - 1/D) - dw/dc (the flux this w implies; it vanishes where w has the QI-top slope
     * 1 - 1/D, where v_QI takes over); measured to need fewer Newton steps than v_QI alone */
    double a = (1 - 1 / p->D) - g.dwdc;
    double L = softplus(Y[0] + c / p->D);
    if (a > 0)
        Y[1] = fmax(Y[1], log(a) - (p->lncA - (p->beta - 0.5) * c - 0.5 * (Y[0] + c / p->D) +
                                    0.5 * p->D * L));
}

/* Mesh on c in [0, c_max]: node j at U(c_j) = j/(n - 1) with the increasing
 *   U(c) = F_BULK (1 - e^-c)/(1 - e^-c_max)            uniform in zeta: the bed
 *        + F_WALL ln(1 + c/C_WALL)/ln(1 + c_max/C_WALL)  geometric at the plate
 *        + (1 - F_BULK - F_WALL) c/c_max               uniform in c = -ln xi: the top
 * The plate share resolves the hot dilute layer of strongly driven beds (s0/d > 1 from x ~ 100
 * for the default bed), whose width in c shrinks with x; the top share the transition to the
 * fixed point, where the solution varies on scales of c. U does not depend on n, so meshes of
 * 2n - 1 nodes contain those of n. Fractions and C_WALL chosen by measurement: with them 1e-10
 * takes at most 513 nodes for the default bed at x from 0.01 to 1e4 (C_WALL = 1e-4: 4097
 * nodes at x = 1e4). */
#define F_BULK 0.3
#define F_WALL 0.2
#define C_WALL 1e-6

/* Everything that depends on the drive x (haff/README.md, Notes 14.1). */
static void hc_set_x(void *par, double x)
{
    hc_par *p = par;
    const haff_qi_params *q = &p->qp;
    p->qp.x = x;
    double D = p->D, H = q->H, g = q->g;
    p->q_s = q->rho_rest * H * g * x;
    p->lncA = log(2 * H * H * g * x / (q->r * q->d)) - 1.5 * p->lnTp;
    p->lncB = log(q->gamma / (q->d * g * x)) + 1.5 * p->lnTp;
    p->w_star = (log((1 - 1 / D) * p->beta) - p->lncA - p->lncB) / (2 * D);
    p->v_star = log(1 - 1 / D) - p->lncA - 0.5 * (D - 1) * p->w_star;
    p->drive = (1 + q->e_w) * (1 + q->e_w) * x * x;
    p->ln_wall = log(q->a / (2 * H * g * x));
    /* where the bed meets the fixed point, from the QI estimate of its top temperature */
    double lnC = log(q->t / (g * H)) + haff_qi_lnT(q, H);
    double c_fp = D / (D - 1) * (D * p->w_star - lnC);
    double c0 = fmax(fmax(c_fp, -lnC), 0) + C_MARGIN / p->mu_p;
    double c_q = log(H / p->l) + C_QI_TOP;
    p->lnC = lnC;
    /* the guess's QI temperature: ln T(y) = qi_K + 2 ln I0s((H - y)/l) - 2 y/l (guess_point) */
    p->qi_K = haff_qi_lnT(q, 0) - 2 * log(gsl_sf_bessel_I0_scaled(H / p->l));
    p->top_qi = c0 > C_SADDLE_MAX && c_q > 0 && -lnC - log(1e3) >= c_q;
    p->c_max = p->top_qi ? c_q : fmin(c0, C_MAX_CAP);
    p->mesh_eb = -expm1(-p->c_max);
    p->mesh_lw = log1p(p->c_max / C_WALL);
}

/* Check the model and derive the block. */
static int hc_setup(const haff_model *m, void *par)
{
    hc_par *p = par;
    memset(p, 0, sizeof *p);
    p->qp = haff_qi_params_of(m);
    int rc = haff_qi_check(&p->qp);
    if (rc) return rc;
    if (p->qp.e_w >= 1)
        return GV_FAIL(GV_EINVAL,
                       "e_wall = %g: must be < 1 (an elastic wall gives no dissipation at the "
                       "plate)",
                       p->qp.e_w);
    if (!(p->qp.D > 1 && p->qp.D <= 100))
        return GV_FAIL(GV_EINVAL,
                       "D = %g: the haff closure needs 1 < D <= 100 (its free top, "
                       "s ~ (1 - zeta)^(-1/D), exists only for D > 1)",
                       p->qp.D);
    p->l = haff_qi_l(&p->qp);
    double z0 = p->qp.H / p->l;
    if (!(z0 <= 1e7) || !(z0 >= 1e-7))
        return GV_FAIL(GV_EINVAL,
                       "H/l = %.3g (H = %g, l = d sqrt(r/gamma) = %g): d, r or gamma out of "
                       "range (H/l must lie in [1e-7, 1e7])",
                       z0, p->qp.H, p->l);
    double D = p->qp.D;
    p->D = D;
    p->beta = 1 - 0.5 / D;
    p->Tp = p->qp.g * p->qp.H / p->qp.t;
    p->lnTp = log(p->Tp);
    p->one_m_e2 = 1 - p->qp.e_w * p->qp.e_w;
    /* the saddle's eigenvalues and the left eigenvector of the growing one */
    double J11 = -(1 - 1 / D) * (D - 1) / 2, J12 = -(1 - 1 / D);
    double J22 = p->beta, tr = J11 + J22, det = -2 * (D - 1) * p->beta;
    double disc = sqrt(tr * tr - 4 * det);
    p->mu_p = 0.5 * (tr + disc);
    p->mu_m = 0.5 * (tr - disc);
    p->ell = J12 / (p->mu_p - J22); /* l_+ = (1, ell): l_+ J = mu_+ l_+ */
    if (p->qp.x > 0) hc_set_x(p, p->qp.x);
    return GV_OK;
}


static double mesh_U(const hc_par *p, double c, double *dU)
{
    double eb = p->mesh_eb, lw = p->mesh_lw; /* set with c_max */
    double ft = 1 - F_BULK - F_WALL;
    *dU = F_BULK * exp(-c) / eb + F_WALL / ((C_WALL + c) * lw) + ft / p->c_max;
    return F_BULK * (-expm1(-c)) / eb + F_WALL * log1p(c / C_WALL) / lw + ft * c / p->c_max;
}

static void hc_mesh(const void *par, size_t n, double *mesh)
{
    const hc_par *p = par;
    double c = 0;
    mesh[0] = 0;
    for (size_t j = 1; j + 1 < n; j++) {
        double u = (double)j / (double)(n - 1), lo = c, hi = p->c_max, dU;
        /* Newton on the increasing U, safeguarded by bisection */
        for (int it = 0; it < 100; it++) {
            double F = mesh_U(p, c, &dU) - u;
            if (fabs(F) <= 2 * DBL_EPSILON) break; /* U(c) = u to its rounding */
            if (F > 0)
                hi = c;
            else
                lo = c;
            double next = c - F / dU;
            if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
            int done = fabs(next - c) < 1e-15 * (1 + c);
            c = next;
            if (done) break;
        }
        mesh[j] = c;
    }
    mesh[n - 1] = p->c_max;
}

/* Residual tolerance: the rows are differences of w, v whose size is at most about
 * c_max + 2 H/l (the logarithms grow linearly in c at the top, and ln T falls by 2 H/l across
 * a QI bed), so the rounding floor is a few ulps of that. */
static double hc_kinsol_tol(const void *par)
{
    const hc_par *p = par;
    return 50 * DBL_EPSILON * (1 + p->c_max + 2 * p->qp.H / p->l);
}

/* ln T at a node, for the error estimate. */
static double hc_lnT(const void *par, double c, const double *Y)
{
    dual w = {Y[0], 0};
    return lnT_dual(par, c, w).v;
}

/* ---- integrals over c on the dense output (8-point Gauss-Legendre per mesh interval,
 * quadrature.h) ---- */

/* The integrand at c: which = 0, xi^2 [(1 + sigma)^D - 1] (y_exp/H); which = 1,
 * xi (1 + sigma)^D (dy/dc / H). */
static double integrand(const hc_par *p, const haff_bvp *b, double c, int which)
{
    double Y[2];
    haff_bvp_eval(b, c, Y);
    double L = softplus(Y[0] + c / p->D);
    return which ? exp(p->D * L - c) : exp(-2 * c) * expm1(p->D * L);
}

/* int over [ca, cb] of the integrand. */
static double interval_integral(const hc_par *p, const haff_bvp *b, double ca, double cb,
                                int which)
{
    double mid = 0.5 * (ca + cb), half = 0.5 * (cb - ca), acc = 0;
    for (int g = 0; g < 4; g++)
        acc += haff_gl8_w[g] * (integrand(p, b, mid - half * haff_gl8_x[g], which) +
                                integrand(p, b, mid + half * haff_gl8_x[g], which));
    return half * acc;
}

/* The y_exp integrand's integral over [ca, cb]. */
static double yexp_interval(const void *par, const haff_bvp *b, double ca, double cb)
{
    return interval_integral(par, b, ca, cb, 0);
}

/* y_exp = H int_0^c_max xi^2 [(1 + sigma)^D - 1] dc + H e^(D w*) xi_max (the mass above). */
static int hc_yexp(const void *par, const haff_bvp *b, double *yexp)
{
    const hc_par *p = par;
    size_t n = haff_bvp_nodes(b);
    const double *mesh = haff_bvp_mesh(b);
    double acc = haff_mesh_integral(p, b, yexp_interval);
    /* the mass above the mesh: at the fixed point xi^2 sigma^D = e^(D w*) xi; in a frozen top
     * sigma = C/xi << 1, int_0^xi_max xi D sigma dxi = D C xi_max */
    acc += p->top_qi ? p->D * exp(p->lnC - mesh[n - 1]) : exp(p->D * p->w_star - mesh[n - 1]);
    *yexp = p->qp.H * acc;
    if (!isfinite(*yexp)) return GV_FAIL(GV_ECONV, "y_exp is not finite");
    return GV_OK;
}

/* Fill profile point i at coordinate c (height y given). */
static void fill_point(const hc_par *p, const haff_bvp *b, double c, double y, haff_result *r,
                       size_t i)
{
    double Y[2];
    haff_bvp_eval(b, c, Y);
    double xi = exp(-c), lnsig = Y[0] + c / p->D, L = softplus(lnsig);
    r->y[i] = y;
    r->lnT[i] = p->lnTp - c + lnsig + p->D * L;
    r->T[i] = exp(r->lnT[i]);
    r->s[i] = p->qp.d * exp(lnsig);
    r->rho[i] = p->qp.rho_rest * exp(-p->D * L);
    r->phi[i] = NAN; /* Haff's closure has no area fraction */
    r->p[i] = p->qp.g * p->qp.rho_rest * p->qp.H * xi;
    r->q[i] = p->q_s * exp(Y[1] - p->beta * c);
}

/* ln(s/d) at c on the dense output. */
static double ln_gap(const hc_par *p, const haff_bvp *b, double c)
{
    double Y[2];
    haff_bvp_eval(b, c, Y);
    return Y[0] + c / p->D;
}

/* Height at c: from the node heights yn below it. */
static double height_at(const hc_par *p, const haff_bvp *b, const double *yn, double c)
{
    const double *mesh = haff_bvp_mesh(b);
    size_t lo = gv_bracket(mesh, haff_bvp_nodes(b), c);
    return yn[lo] + p->qp.H * interval_integral(p, b, mesh[lo], c, 1);
}

/* The profile ends at c_out (hc_finish): the nodes above it, in the top 1e-6 of the mass, are
 * neither reported nor in the error estimate (at x = 1 on 65 nodes their T differs from the
 * 129-node solution by up to 1.4e-9 near c = 30, the reported nodes by 8e-14). */
static double hc_report_top(const void *par)
{
    const hc_par *p = par;
    return fmin(-log(XI_OUT), p->c_max);
}

/* The profile, the wall values and the validity in one pass over the nodes (a little over
 * 80 lines: the pieces share the node heights). */
static int hc_finish(const void *par, const haff_bvp *b, const haff_request *rq, haff_result *res)
{
    const hc_par *p = par;
    size_t nodes = haff_bvp_nodes(b);
    const double *mesh = haff_bvp_mesh(b);
    /* the command line reads `threshold` for qi only: 0 then means the scene default 0.1 */
    double thr = rq->threshold > 0 ? rq->threshold : THRESHOLD_DEFAULT;
    double *yn = malloc(nodes * sizeof *yn);
    if (!yn) return GV_FAIL(GV_ENOMEM, "out of memory");
    yn[0] = 0;
    for (size_t j = 0; j + 1 < nodes; j++)
        yn[j + 1] = yn[j] + p->qp.H * interval_integral(p, b, mesh[j], mesh[j + 1], 1);
    /* the profile: the nodes below c_out = -ln XI_OUT, then c_out itself */
    double c_out = fmin(-log(XI_OUT), p->c_max), ytop = height_at(p, b, yn, c_out);
    size_t nbelow = 0;
    while (nbelow < nodes && mesh[nbelow] < c_out) nbelow++;
    int rc = GV_OK;
    if (!rq->out_points) {
        if ((rc = haff_result_alloc(res, nbelow + 1))) goto done;
        for (size_t j = 0; j < nbelow; j++) fill_point(p, b, mesh[j], yn[j], res, j);
        fill_point(p, b, c_out, ytop, res, nbelow);
    } else {
        size_t n = rq->out_points;
        if ((rc = haff_result_alloc(res, n))) goto done;
        for (size_t i = 0; i < n; i++) {
            double y = n > 1 ? ytop * (double)i / (double)(n - 1) : 0;
            /* c(y): bisection on the increasing y(c) in [0, c_out] */
            double ca = 0, cb = c_out;
            if (i + 1 == n) ca = c_out;
            for (int it = 0; i > 0 && it < 200 && cb - ca > 1e-14 * (1 + cb); it++) {
                double cm = 0.5 * (ca + cb);
                if (height_at(p, b, yn, cm) < y)
                    ca = cm;
                else
                    cb = cm;
            }
            fill_point(p, b, i == 0 ? 0 : 0.5 * (ca + cb), y, res, i);
        }
    }
    res->T0 = res->T[0];
    res->s0 = res->s[0];
    res->rho0 = res->rho[0];
    res->s0_over_d = res->s0 / p->qp.d;
    res->B2 = res->T0 / (p->qp.x * p->qp.x);
    res->y0 = res->y[res->n - 1];
    res->l = p->l;
    /* y_fail: the lowest height where s/d > thr (first crossing on the nodes, then bisection
     * on the dense output); s/d -> infinity at the top, so there is one */
    double lthr = log(thr);
    res->y_fail = ytop;
    if (ln_gap(p, b, 0) > lthr) {
        res->y_fail = 0;
    } else {
        for (size_t j = 1; j < nodes; j++)
            if (ln_gap(p, b, mesh[j]) > lthr) {
                double ca = mesh[j - 1], cb = mesh[j];
                for (int it = 0; it < 200 && cb - ca > 1e-14 * (1 + cb); it++) {
                    double cm = 0.5 * (ca + cb);
                    if (ln_gap(p, b, cm) > lthr)
                        cb = cm;
                    else
                        ca = cm;
                }
                res->y_fail = height_at(p, b, yn, 0.5 * (ca + cb));
                break;
            }
    }
    if (res->y_fail > ytop) res->y_fail = ytop; /* above the profile's end: report its top */
    int bottom_ok = res->s0_over_d <= thr, half_ok = res->y_fail >= 0.5 * p->qp.H;
    res->valid = bottom_ok && half_ok;
    if (!bottom_ok)
        haff_result_warn(res, "haff: the bed is far from QI at the plate: s(0)/d = %.3g exceeds "
                              "threshold %.3g",
                         res->s0_over_d, thr);
    if (!half_ok)
        haff_result_warn(res, "haff: s/d exceeds threshold %.3g above y = %.4g (below half the "
                              "rest height H = %.4g)",
                         thr, res->y_fail, p->qp.H);
done:
    free(yn);
    return rc;
}

/* The --uncertainty variants of Haff's closures: phi_rest over md's settled piles, and the
 * disk value of the density law's exponent. */
static const char *const haff_variants[] = {"phi_rest=0.815", "phi_rest=0.852", "D=2"};
extern const char haff_calibration_haff[]; /* data/haff/calibration_haff.scene (haff/CMakeLists.txt) */

const haff_closure haff_closure_haff = {
    .name = "haff",
    .description = "Haff's equations with the exact density law (no QI limit)",
    .needs = HAFF_NEEDS_CONSTANTS,
    .help = "Haff's equations with the density law rho(s) exact (no QI\n"
            "limit) on the mass coordinate; tends to qi as x -> 0",
    .density = HAFF_DENSITY_REST,
    .validity = HAFF_VALID_GAP,
    .variants = haff_variants,
    .nvariants = (int)(sizeof haff_variants / sizeof haff_variants[0]),
    .calibration = haff_calibration_haff,
    .calibration_origin = "data/haff/calibration_haff.scene (embedded)",
    .colour = "#009e73",
    .nvar = 2,
    .nbottom = 1,
    .rhs = hc_rhs,
    .bc = hc_bc,
    .guess = hc_guess,
    .par_size = sizeof(hc_par),
    .setup = hc_setup,
    .set_x = hc_set_x,
    .nodes0 = 17,
    .mesh = hc_mesh,
    .kinsol_tol = hc_kinsol_tol,
    .lnT = hc_lnT,
    .report_top = hc_report_top,
    .yexp = hc_yexp,
    .finish = hc_finish,
    .closed = NULL,
};
