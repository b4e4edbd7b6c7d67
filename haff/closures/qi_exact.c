/* qi_exact.c: the quasi-incompressible Haff solution (see qi_exact.h for the derivation). */
#include "qi_exact.h"
#include "gv_error.h"

#include <math.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_sf_bessel.h>

double haff_qi_l(const haff_qi_params *p)
{
    return p->d * sqrt(p->r / p->gamma);
}

int haff_qi_check(const haff_qi_params *p)
{
#define POS(name)                                                                                  \
    if (!(isfinite(p->name) && p->name > 0))                                                       \
        return GV_FAIL(GV_EINVAL, #name " = %g: must be a finite number > 0", p->name);
    POS(H)
    POS(t)
    POS(r) POS(gamma) POS(a) POS(d) POS(D) POS(g) POS(rho_rest)
#undef POS
        if (!(isfinite(p->x) && p->x >= 0)) return GV_FAIL(
            GV_EINVAL, "x = %g: must be a finite number >= 0", p->x);
    if (!(p->e_w >= 0 && p->e_w <= 1))
        return GV_FAIL(GV_EINVAL, "e_wall = %g: must be in [0, 1]", p->e_w);
    return GV_OK;
}

/* Scaled Bessel functions e^-z I0(z), e^-z I1(z): no overflow for any z (GSL). */
static double i0s(double z)
{
    return gsl_sf_bessel_I0_scaled(z);
}

static double i1s(double z)
{
    return gsl_sf_bessel_I1_scaled(z);
}

/* 2 r d / (a l): the wall conduction length over l, from Eq. (bc). */
static double c_wall(const haff_qi_params *p)
{
    return 2.0 * p->r * p->d / (p->a * haff_qi_l(p));
}

double haff_qi_B2(const haff_qi_params *p)
{
    double z0 = p->H / haff_qi_l(p);
    double ratio = i1s(z0) / i0s(z0); /* I1/I0, in (0, 1) */
    return (1 + p->e_w) * (1 + p->e_w) / ((1 - p->e_w * p->e_w) + c_wall(p) * ratio);
}

double haff_qi_lnT(const haff_qi_params *p, double y)
{
    if (p->x == 0) return -INFINITY;
    double l = haff_qi_l(p), z0 = p->H / l, xi = (p->H - y) / l;
    if (xi < 0) xi = 0; /* y = H up to rounding */
    double I0z = i0s(z0);
    /* ln T = ln[(1+e)^2 v^2] + 2 ln I0(xi) - ln[(1-e^2) I0(z0)^2 + c I0(z0) I1(z0)], with
     * I0(z) = e^z I0s(z): the exponentials combine to -2y/l exactly. */
    double den = (1 - p->e_w * p->e_w) * I0z * I0z + c_wall(p) * I0z * i1s(z0);
    /* ln[(1+e)^2 x^2] as 2 ln(1+e) + 2 ln x: finite for any x > 0 (x^2 underflows below 1e-154) */
    return 2 * log1p(p->e_w) + 2 * log(p->x) + 2 * log(i0s(xi)) - 2 * y / l - log(den);
}

double haff_qi_dlnT(const haff_qi_params *p, double y)
{
    double l = haff_qi_l(p), xi = (p->H - y) / l;
    if (xi <= 0) return 0;
    return -2.0 / l * i1s(xi) / i0s(xi);
}

/* Integrand of int_0^{z0} [I0(z0 - u)/I0(z0)]^2 du in scaled form: T(y = u l)/T(0). */
struct yexp_ctx {
    double z0, i0z0;
};

static double yexp_integrand(double u, void *data)
{
    const struct yexp_ctx *c = data;
    double r = i0s(c->z0 - u) / c->i0z0;
    return r * r * exp(-2 * u);
}

int haff_qi_yexp(const haff_qi_params *p, double *yexp, double *relerr)
{
    if (p->x == 0) {
        *yexp = 0;
        if (relerr) *relerr = 0;
        return GV_OK;
    }
    double l = haff_qi_l(p), z0 = p->H / l;
    struct yexp_ctx c = {z0, i0s(z0)};
    /* Beyond u = 80 the integrand is below (2 pi z0) e^-160: negligible at any z0 <= 1e30. */
    double upper = z0 < 80 ? z0 : 80;
    gsl_function F = {yexp_integrand, &c};
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(200);
    if (!w) return GV_FAIL(GV_ENOMEM, "out of memory for quadrature");
    double val, err;
    /* the status is checked: the programs turn GSL's aborting handler off (gv_init) */
    int st = gsl_integration_qag(&F, 0, upper, 0, 1e-13, 200, GSL_INTEG_GAUSS61, w, &val, &err);
    gsl_integration_workspace_free(w);
    if (st && st != GSL_EROUND)
        return GV_FAIL(GV_ELIB, "quadrature of T(y) failed: %s", gsl_strerror(st));
    double T0 = haff_qi_B2(p) * p->x * p->x;
    /* int_0^H T dy = l T0 int_0^{z0} (T/T0) du */
    *yexp = p->D * p->t / (p->g * p->H) * l * T0 * val;
    if (relerr) *relerr = val > 0 ? err / val : 0;
    return GV_OK;
}

double haff_qi_ln_s(const haff_qi_params *p, double lnT, double y)
{
    double gap = p->H - y;
    if (gap <= 0) return INFINITY;
    return log(p->t * p->d / p->g) + lnT - log(gap);
}

double haff_qi_rho(const haff_qi_params *p, double s)
{
    if (isinf(s)) return 0;
    return p->rho_rest * pow(1 + s / p->d, -p->D);
}

double haff_qi_paper_B2(const haff_qi_params *p)
{
    double l = haff_qi_l(p);
    return (1 + p->e_w) * (1 + p->e_w) / ((1 - p->e_w * p->e_w) + c_wall(p) * (1 - l / (2 * p->H)));
}

double haff_qi_paper_B2_printed(const haff_qi_params *p)
{
    double l = haff_qi_l(p);
    return (1 + p->e_w) * (1 + p->e_w) / ((1 - p->e_w * p->e_w) - c_wall(p) * (1 - l / (2 * p->H)));
}

double haff_qi_paper_lnT(const haff_qi_params *p, double y)
{
    if (p->x == 0) return -INFINITY;
    double l = haff_qi_l(p);
    if (y >= p->H) return INFINITY;
    return log(haff_qi_paper_B2(p)) + 2 * log(p->x) + log(p->H / (p->H - y)) - 2 * y / l;
}

double haff_qi_paper_yexp(const haff_qi_params *p)
{
    return p->t * haff_qi_paper_B2(p) * haff_qi_l(p) * p->x * p->x / (2 * p->g * p->H);
}

double haff_i0_asym_scaled(double z, int nterms)
{
    double sum = 0, term = 1;
    for (int k = 0; k < nterms; k++) {
        sum += term;
        /* a_{k+1}/a_k = (2k+1)^2 / (8 (k+1)) */
        term *= (2.0 * k + 1) * (2.0 * k + 1) / (8.0 * (k + 1) * z);
    }
    return sum / sqrt(2 * M_PI * z);
}

/* A&S 9.6.10 (nu = 0): t_k = (z^2/4)^k / (k!)^2, summed relative to the largest kept term
 * (log-sum-exp), so that neither the terms (z^(2k) at large z) nor e^-z overflow. */
double haff_i0_series_scaled(double z, int nterms)
{
    double lq = 2 * log(0.5 * z), lt = 0, lmax = 0, sum = 0;
    for (int k = 1; k < nterms; k++) {
        lt += lq - 2 * log((double)k); /* ln t_k */
        if (lt > lmax) lmax = lt;
    }
    lt = 0;
    for (int k = 0; k < nterms; k++) {
        if (k) lt += lq - 2 * log((double)k);
        sum += exp(lt - lmax);
    }
    return exp(lmax + log(sum) - z);
}

double haff_qi_paper_relerr(const haff_qi_params *p, double y)
{
    if (y >= p->H) return INFINITY;
    haff_qi_params q = *p;
    if (!(q.x > 0)) q.x = 1; /* both T are B^2 x^2 f(y): the ratio is the same for any x */
    return expm1(haff_qi_paper_lnT(&q, y) - haff_qi_lnT(&q, y));
}

double haff_qi_paper_holds_below(const haff_qi_params *p, size_t n, double tol)
{
    double H = p->H;
    if (!(fabs(haff_qi_paper_relerr(p, 0)) <= tol)) return -1;
    for (size_t i = 1; i < n; i++) {
        /* the grid of qi_closed (closure_qi.c), with the top at H itself */
        double y = i + 1 == n ? H : H * (double)i / (double)(n - 1);
        if (fabs(haff_qi_paper_relerr(p, y)) <= tol) continue;
        double a = H * (double)(i - 1) / (double)(n - 1), b = y;
        while (b - a > 1e-12 * H) {
            double m = 0.5 * (a + b);
            if (fabs(haff_qi_paper_relerr(p, m)) <= tol)
                a = m;
            else
                b = m;
        }
        return a;
    }
    return -1; /* not reached: the error is infinite at the top */
}

int haff_qi_bvp_setup(const haff_qi_params *p, haff_qi_bvp_par *bp)
{
    if (!(p->x > 0)) return GV_FAIL(GV_EINVAL, "the QI BVP needs x > 0 (x = %g)", p->x);
    bp->H = p->H;
    bp->l = haff_qi_l(p);
    bp->inv_l = 1.0 / bp->l;
    bp->c_wall = c_wall(p);
    bp->one_m_e2 = 1 - p->e_w * p->e_w;
    bp->ln_drive = 2 * log1p(p->e_w) + 2 * log(p->x); /* finite for any x > 0 */
    bp->z0 = p->H / bp->l;
    return GV_OK;
}

/* QI right-hand side (qi_exact.h): Y = (ln T, chi). */
int haff_qi_bvp_rhs(const void *par, double y, const double *Y, double *f, double *J)
{
    const haff_qi_bvp_par *p = par;
    double chi = Y[1], inv_gap = 1.0 / (p->H - y);
    f[0] = -2.0 * p->inv_l * chi;
    f[1] = -(1 - chi * chi) * p->inv_l + chi * inv_gap;
    J[0] = 0;
    J[1] = -2.0 * p->inv_l;
    J[2] = 0;
    J[3] = 2.0 * chi * p->inv_l + inv_gap;
    return 0;
}

/* QI boundary conditions: Eq. (bc) at the plate, regularity at the surface. */
int haff_qi_bvp_bc(const void *par, int top, const double *Y, double *res, double *J)
{
    const haff_qi_bvp_par *p = par;
    if (top) {
        res[0] = Y[1];
        J[0] = 0;
        J[1] = 1;
        return 0;
    }
    double arg = p->one_m_e2 + p->c_wall * Y[1];
    if (!(arg > 0)) return 1; /* outside the domain: KINSOL shortens the step */
    res[0] = Y[0] + log(arg) - p->ln_drive;
    J[0] = 1;
    J[1] = p->c_wall / arg;
    return 0;
}

/* Initial guess: chi from Amos' lower bound xi / (1/2 + sqrt(xi^2 + 9/4)) of I1/I0, which has
 * the right limits xi/2 and 1 - 1/(2 xi); ln T from the wall condition with d lnT/dxi ~ 2. */
void haff_qi_bvp_guess(const void *par, double y, double *Y)
{
    const haff_qi_bvp_par *p = par;
    double xi = (p->H - y) * p->inv_l, z0 = p->z0;
    double chi0 = z0 / (0.5 + sqrt(z0 * z0 + 2.25));
    Y[1] = xi / (0.5 + sqrt(xi * xi + 2.25));
    Y[0] = p->ln_drive - log(p->one_m_e2 + p->c_wall * chi0) - 2 * y * p->inv_l;
}

void haff_qi_mesh(const haff_qi_params *p, size_t nodes, double *mesh)
{
    const double c = 1.5; /* grading scale in units of l, tuned with `haff bench` */
    double l = haff_qi_l(p), z0 = p->H / l, lg = log1p(z0 / c);
    for (size_t j = 0; j < nodes; j++) {
        double frac = 1.0 - (double)j / (double)(nodes - 1);
        double xi = c * expm1(frac * lg);
        mesh[j] = p->H - l * xi;
    }
    mesh[0] = 0;
    mesh[nodes - 1] = p->H;
}
