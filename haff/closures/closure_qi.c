/* closure_qi.c: the quasi-incompressible closure's table (haff_closure.h): its
 * parameters from the model, mesh, tolerance, expansion, output fields and validity, and the
 * closed-form methods (exact, paper). The mathematics is in qi_exact.c. */
#include "gv_error.h"
#include "gv_util.h"
#include "bvp_collocation.h"
#include "haff_result.h"
#include "qi_exact.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_sf_bessel.h>

/* The parameter block: the BVP part first, so that the block is a haff_qi_bvp_par for the
 * system functions of qi_exact.c. */
typedef struct {
    haff_qi_bvp_par bp;
    haff_qi_params p;
} qi_par;

haff_qi_params haff_qi_params_of(const haff_model *m)
{
    haff_qi_params p = {m->x, m->H, m->t, m->r, m->gamma, m->a, m->e_w, m->d, m->D, m->g,
                        m->rho_rest};
    return p;
}

haff_model haff_model_of_qi(const haff_qi_params *p)
{
    haff_model m;
    memset(&m, 0, sizeof m);
    m.x = p->x;
    m.H = p->H;
    m.t = p->t;
    m.r = p->r;
    m.gamma = p->gamma;
    m.a = p->a;
    m.e_w = p->e_w;
    m.d = p->d;
    m.D = p->D;
    m.g = p->g;
    m.rho_rest = p->rho_rest;
    return m;
}

static int qi_setup(const haff_model *m, void *par)
{
    qi_par *q = par;
    q->p = haff_qi_params_of(m);
    int rc = haff_qi_check(&q->p);
    if (rc) return rc;
    if (q->p.e_w >= 1)
        return GV_FAIL(GV_EINVAL,
                       "e_wall = %g: must be < 1 (an elastic wall gives no dissipation at the "
                       "plate)",
                       q->p.e_w);
    double z0 = q->p.H / haff_qi_l(&q->p);
    if (!(z0 <= 1e7) || !(z0 >= 1e-7))
        return GV_FAIL(GV_EINVAL,
                       "H/l = %.3g (H = %g, l = d sqrt(r/gamma) = %g): d, r or gamma out of "
                       "range (H/l must lie in [1e-7, 1e7])",
                       z0, q->p.H, haff_qi_l(&q->p));
    if (q->p.x > 0) return haff_qi_bvp_setup(&q->p, &q->bp);
    return GV_OK;
}

static void qi_set_x(void *par, double x)
{
    qi_par *q = par;
    q->p.x = x;
    if (x > 0) haff_qi_bvp_setup(&q->p, &q->bp);
}

static void qi_mesh(const void *par, size_t nodes, double *mesh)
{
    haff_qi_mesh(&((const qi_par *)par)->p, nodes, mesh);
}

/* Residual tolerance handed to KINSOL. The ln T rows are differences of numbers of size up
 * to 2 z0 + |ln drive|, so their rounding floor is a few ulps of that; the tolerance sits a
 * factor ~50 above it. It must not be looser: the error of ln T at a node is the sum of the
 * continuity residuals below it, so a loose residual test costs accuracy on large meshes. */
static double qi_kinsol_tol(const void *par)
{
    const haff_qi_bvp_par *bp = par;
    return 50 * DBL_EPSILON * (1 + 2 * bp->z0 + fabs(bp->ln_drive));
}

int haff_qi_bvp_once(haff_bvp *b, const haff_qi_params *p, double *mesh, double *lnT, long *iters)
{
    qi_par q;
    q.p = *p;
    int rc = haff_qi_bvp_setup(p, &q.bp);
    if (rc) return rc;
    size_t n = haff_bvp_nodes(b);
    haff_qi_mesh(p, n, mesh);
    haff_bvp_stats st;
    rc = haff_bvp_solve(b, &q, mesh, NULL, qi_kinsol_tol(&q), &st);
    if (iters) *iters = st.newton_iters;
    if (rc) return rc;
    const double *Y = haff_bvp_node_values(b);
    for (size_t j = 0; j < n; j++) lnT[j] = Y[2 * j];
    return GV_OK;
}

/* y_exp = (D t/(g H)) int_0^H T dy on the dense output: T varies by up to e^(2h/l) across an
 * interval of the graded mesh, so each interval is split into pieces of at most l/4, each
 * integrated by 8-point Gauss-Legendre (nodes and weights: Abramowitz & Stegun Table 25.4). */
static int qi_yexp(const void *par, const haff_bvp *b, double *yexp)
{
    const qi_par *q = par;
    const haff_qi_params *p = &q->p;
    static const double gx[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                 0.9602898564975363};
    static const double gw[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                 0.1012285362903763};
    size_t n = haff_bvp_nodes(b);
    const double *mesh = haff_bvp_mesh(b), *Y = haff_bvp_node_values(b);
    double lnTmax = -INFINITY, integral = 0;
    for (size_t j = 0; j < n; j++) lnTmax = fmax(lnTmax, Y[2 * j]);
    for (size_t j = 0; j + 1 < n; j++) {
        double h = mesh[j + 1] - mesh[j];
        /* an interval below e^-90 of the maximum at both ends adds nothing at 1e-16 */
        if (Y[2 * j] < lnTmax - 90 && Y[2 * j + 2] < lnTmax - 90) continue;
        int pieces = (int)fmin(ceil(h / (0.25 * q->bp.l)), 4096);
        double hp = h / pieces;
        for (int k = 0; k < pieces; k++) {
            double mid = mesh[j] + (k + 0.5) * hp, acc = 0;
            for (int g = 0; g < 4; g++) {
                double Ya[2], Yb[2];
                haff_bvp_eval(b, mid - 0.5 * hp * gx[g], Ya);
                haff_bvp_eval(b, mid + 0.5 * hp * gx[g], Yb);
                acc += gw[g] * (exp(Ya[0]) + exp(Yb[0]));
            }
            integral += 0.5 * hp * acc;
        }
    }
    *yexp = p->D * p->t / (p->g * p->H) * integral;
    return GV_OK;
}

/* ln T(y) evaluators for the y_fail search: closed forms, or the BVP's dense output. */
typedef struct {
    const haff_qi_params *p;
    haff_method m;
    const haff_bvp *b;
} lnT_eval;

static double eval_lnT(const lnT_eval *e, double y)
{
    if (e->m == HAFF_EXACT) return haff_qi_lnT(e->p, y);
    if (e->m == HAFF_PAPER) return haff_qi_paper_lnT(e->p, y);
    double Y[2];
    haff_bvp_eval(e->b, y, Y);
    return Y[0];
}

/* ln(s/d) - ln(threshold) at y: positive where QI is broken. */
static double fail_fn(const lnT_eval *e, double y, double thr)
{
    const haff_qi_params *p = e->p;
    return haff_qi_ln_s(p, eval_lnT(e, y), y) - log(p->d) - log(thr);
}

/* Lowest height where s/d exceeds thr: a scan of 400 steps then bisection to 1e-12 H. */
static double find_y_fail(const lnT_eval *e, double thr)
{
    double H = e->p->H;
    if (fail_fn(e, 0, thr) > 0) return 0;
    const int nscan = 400;
    double prev = 0;
    for (int i = 1; i <= nscan; i++) {
        double y = H * i / nscan;
        if (i == nscan) y = H * (1 - 1e-15);
        if (fail_fn(e, y, thr) > 0) {
            double a = prev, b = y;
            while (b - a > 1e-12 * H) {
                double m = 0.5 * (a + b);
                if (fail_fn(e, m, thr) > 0)
                    b = m;
                else
                    a = m;
            }
            return 0.5 * (a + b);
        }
        prev = y;
    }
    return H;
}

/* T, s, rho, phi, p, q from y and ln T; q = -(1/2) K rho dT/dy (paper Eq. (thrm)) needs
 * d ln T/dy, given in dlnT (NULL: not known, q left 0). */
static void derive_fields(const haff_qi_params *p, haff_result *r, const double *dlnT)
{
    double l = haff_qi_l(p);
    for (size_t i = 0; i < r->n; i++) {
        r->T[i] = exp(r->lnT[i]);
        double lns = p->x == 0 ? -INFINITY : haff_qi_ln_s(p, r->lnT[i], r->y[i]);
        r->s[i] = exp(lns);
        r->rho[i] = haff_qi_rho(p, r->s[i]);
        r->phi[i] = NAN; /* Haff's closure has no area fraction */
        r->p[i] = p->g * p->rho_rest * (p->H - r->y[i]);
        /* K = r d^2 sqrt(T)/s (Eq. (K)) with s from Eq. (solts): K rho/2 dT/dy */
        if (dlnT && r->s[i] > 0 && isfinite(r->s[i]))
            r->q[i] = -0.5 * p->r * p->d * p->d * sqrt(r->T[i]) / r->s[i] * p->rho_rest *
                      r->T[i] * dlnT[i];
        (void)l;
    }
}

/* QI validity at the plate and over the lower half of the pile. */
static void qi_validity(const haff_qi_params *p, const haff_request *rq, haff_result *res)
{
    res->l = haff_qi_l(p);
    res->y0 = p->H;
    res->T0 = res->T[0];
    res->s0 = res->s[0];
    res->rho0 = res->rho[0];
    res->s0_over_d = res->s0 / p->d;
    int bottom_ok = res->s0_over_d <= rq->threshold;
    int half_ok = res->y_fail >= 0.5 * p->H;
    res->valid = bottom_ok && half_ok;
    if (!bottom_ok)
        haff_result_warn(res, "QI assumption fails at the plate: s(0)/d = %.3g exceeds threshold %.3g",
                         res->s0_over_d, rq->threshold);
    if (!half_ok)
        haff_result_warn(res, "QI assumption fails above y = %.4g (below half the pile height H = %.4g)",
                         res->y_fail, p->H);
}

static int qi_finish(const void *par, const haff_bvp *b, const haff_request *rq, haff_result *res)
{
    const qi_par *q = par;
    const haff_qi_params *p = &q->p;
    size_t nodes = haff_bvp_nodes(b), n = rq->out_points ? rq->out_points : nodes;
    int rc = haff_result_alloc(res, n);
    if (rc) return rc;
    double *dlnT = malloc(n * sizeof *dlnT);
    if (!dlnT) return GV_FAIL(GV_ENOMEM, "out of memory");
    const double *mesh = haff_bvp_mesh(b), *Y = haff_bvp_node_values(b);
    for (size_t j = 0; j < n; j++) {
        double Yj[2];
        if (rq->out_points) {
            res->y[j] = j + 1 == n ? p->H : p->H * (double)j / (double)(n - 1);
            haff_bvp_eval(b, res->y[j], Yj);
        } else {
            res->y[j] = mesh[j];
            Yj[0] = Y[2 * j];
            Yj[1] = Y[2 * j + 1];
        }
        res->lnT[j] = Yj[0];
        dlnT[j] = -2.0 * q->bp.inv_l * Yj[1];
    }
    res->B2 = exp(Y[0] - 2 * log(p->x)); /* T0/x^2 without underflow of either */
    derive_fields(p, res, dlnT);
    free(dlnT);
    lnT_eval e = {p, HAFF_BVP, b};
    res->y_fail = find_y_fail(&e, rq->threshold);
    qi_validity(p, rq, res);
    return GV_OK;
}

/* Tolerance of the paper's "holds below" height in its warning: the paper's T is an
 * approximation (errors of order l/H at the plate), so a percent is what it can be asked. */
#define PAPER_HOLD_TOL 1e-2

/* --method paper: its error_estimate is its measured error against the exact QI solution,
 * the largest |T_paper/T_exact - 1| over the reported heights (so a paper solve misses any
 * tol it is given: exit 3), and two warnings say where it holds (the height below which its
 * T is within PAPER_HOLD_TOL of the exact T, haff_qi_paper_holds_below on the exact
 * method's grid of n points) and that the top point is left out. */
static void paper_estimate(const haff_qi_params *p, size_t n, haff_result *r)
{
    r->y_exp = haff_qi_paper_yexp(p);
    r->B2 = haff_qi_paper_B2(p);
    r->error_estimate = 0; /* x = 0, the rest state: T = 0 in both, no error */
    double ymax = 0, l = haff_qi_l(p);
    for (size_t i = 0; i < r->n && p->x > 0; i++) {
        double e = fabs(haff_qi_paper_relerr(p, r->y[i]));
        if (e > r->error_estimate) {
            r->error_estimate = e;
            ymax = r->y[i];
        }
    }
    double yh = p->x > 0 ? haff_qi_paper_holds_below(p, n, PAPER_HOLD_TOL) : p->H;
    if (p->x > 0 && yh >= 0)
        haff_result_warn(r,
                         "method paper (asymptotic I0, Eq. asymi): T within %g of the exact T "
                         "below y = %.4g cm (%.3g l); max relative error %.3g at y = %.4g cm",
                         PAPER_HOLD_TOL, yh, yh / l, r->error_estimate, ymax);
    else if (p->x > 0)
        haff_result_warn(r,
                         "method paper (asymptotic I0, Eq. asymi): T not within %g of the exact "
                         "T even at the plate (%.3g); max relative error %.3g at y = %.4g cm",
                         PAPER_HOLD_TOL, haff_qi_paper_relerr(p, 0), r->error_estimate, ymax);
    haff_result_warn(r,
                     "method paper: the top y = H = %.4g cm, where Eq. (tsol) diverges, "
                     "is left out: %zu heights, the exact method's %zu less the top",
                     p->H, r->n, n);
}

/* The exact closed form's y_exp, B^2 and error estimate (GSL's own error estimates of the
 * Bessel values and of the quadrature bound the closed form's error). */
static int exact_estimate(const haff_qi_params *p, haff_result *r)
{
    double qerr = 0;
    int rc = haff_qi_yexp(p, &r->y_exp, &qerr);
    if (rc) return rc;
    r->B2 = haff_qi_B2(p);
    double l = haff_qi_l(p), emax = qerr;
    gsl_sf_result b0, b1;
    if (!gsl_sf_bessel_I0_scaled_e(p->H / l, &b0) && b0.val > 0)
        emax = fmax(emax, 4 * b0.err / b0.val);
    if (!gsl_sf_bessel_I1_scaled_e(p->H / l, &b1) && b1.val > 0)
        emax = fmax(emax, 2 * b1.err / b1.val);
    r->error_estimate = p->x == 0 ? 0 : fmax(emax, 4 * 2.2e-16 * (1 + 2 * p->H / l));
    return GV_OK;
}

/* Closed forms (exact, paper) on the uniform grid y_i = H i/(n-1) of n points in [0, H]
 * (n: out_points, else points, else 101), and the rest state x = 0 of any method. The
 * paper's T and s diverge at the top y0 = H (Eq. (tsol)), where the exact T is finite: its
 * profile is the same grid less that point (the n - 1 heights below the surface, the same
 * values of y as the exact method's), so no infinite T is reported, and a warning says so. */
static int qi_closed(const void *par, const haff_request *rq, haff_result *r)
{
    const qi_par *q = par;
    const haff_qi_params *p = &q->p;
    haff_method m = rq->method == HAFF_PAPER ? HAFF_PAPER : HAFF_EXACT;
    size_t n = rq->out_points ? rq->out_points : rq->points ? rq->points : 101;
    size_t nrep = m == HAFF_PAPER ? n - 1 : n;
    int rc = haff_result_alloc(r, nrep);
    if (rc) return rc;
    double t0 = gv_now();
    double *dlnT = malloc(nrep * sizeof *dlnT);
    if (!dlnT) return GV_FAIL(GV_ENOMEM, "out of memory");
    for (size_t i = 0; i < nrep; i++) {
        r->y[i] = p->H * (double)i / (double)(n - 1);
        r->lnT[i] = m == HAFF_EXACT ? haff_qi_lnT(p, r->y[i]) : haff_qi_paper_lnT(p, r->y[i]);
        dlnT[i] = m == HAFF_EXACT ? haff_qi_dlnT(p, r->y[i]) : NAN;
    }
    if (m == HAFF_EXACT) {
        if ((rc = exact_estimate(p, r))) {
            free(dlnT);
            return rc;
        }
    } else {
        paper_estimate(p, n, r);
    }
    r->solve_seconds = gv_now() - t0;
    derive_fields(p, r, m == HAFF_EXACT ? dlnT : NULL);
    free(dlnT);
    if (p->x == 0) {
        r->y_fail = p->H;
    } else {
        lnT_eval e = {p, m, NULL};
        r->y_fail = find_y_fail(&e, rq->threshold);
    }
    qi_validity(p, rq, r);
    return GV_OK;
}

/* The --uncertainty variants of Haff's closures: phi_rest over md's settled piles, and the
 * disk value of the density law's exponent. */
static const char *const qi_variants[] = {"phi_rest=0.815", "phi_rest=0.852", "D=2"};
extern const char haff_calibration_qi[]; /* data/haff/calibration_qi.scene (haff/CMakeLists.txt) */

const haff_closure haff_closure_qi = {
    .name = "qi",
    .description = "Haff, quasi-incompressible (paper Sec. 3)",
    .needs = HAFF_NEEDS_CONSTANTS,
    .help = "Haff's equations in the quasi-incompressible limit (J. Lee,\n"
            "Sec. 3): T(y) = A^2 I0^2((H-y)/l), l = d sqrt(r/gamma), wall\n"
            "condition Eq. (bc), y0 = H; Haff's constants t, r, gamma, a",
    .density = HAFF_DENSITY_REST,
    .validity = HAFF_VALID_GAP,
    .variants = qi_variants,
    .nvariants = (int)(sizeof qi_variants / sizeof qi_variants[0]),
    .calibration = haff_calibration_qi,
    .calibration_origin = "data/haff/calibration_qi.scene (embedded)",
    .colour = "#d55e00",
    .nvar = 2,
    .nbottom = 1,
    .rhs = haff_qi_bvp_rhs,
    .bc = haff_qi_bvp_bc,
    .guess = haff_qi_bvp_guess,
    .par_size = sizeof(qi_par),
    .setup = qi_setup,
    .set_x = qi_set_x,
    .nodes0 = 9,
    /* the error 9 nodes reach on typical beds (haff bench; README Notes 14.4) */
    .tol0 = 1e-9,
    .mesh = qi_mesh,
    .kinsol_tol = qi_kinsol_tol,
    .yexp = qi_yexp,
    .finish = qi_finish,
    .closed = qi_closed,
};
