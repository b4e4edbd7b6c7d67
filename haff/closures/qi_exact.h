/* qi_exact.h: Haff's steady equations of a vibrated bed in the quasi-incompressible (QI) limit
 * (J. Lee, Sec. 3), in closed form, as the paper's approximations, and as a BVP closure.
 *
 * Units are CGS. With u = sqrt(T) the steady energy balance (paper Eq. (nenergy)) and
 * hydrostatics with p = t d rho T / s (Eqs. (nmom), (intp)) give (Eq. (st1))
 *     u'' - u'/(H - y) - u/l^2 = 0,     l = d sqrt(r/gamma),
 * whose solution regular at the free surface is u = A I0((H - y)/l). Here y0 = H, the rest
 * height: with the mass coordinate m(y) = int_0^y rho, hydrostatics gives p = g (M - m) exactly
 * and QI (rho = rho0) turns p(y0) = 0 into y0 = M/rho0 = H.
 *
 * Boundary condition at the plate (paper Eq. (bc), derived there from the energy balance
 * across the wall): (1 - e_w^2) T - (1 + e_w)^2 v_w^2 = (r d / a) dT/dy at y = 0. Inserting
 * the exact solution (dT/dy = -(2/l) A^2 I0 I1 at y = 0) gives
 *     A^2 = (1+e_w)^2 v_w^2 / [ (1 - e_w^2) I0(z0)^2 + (2 r d/(a l)) I0(z0) I1(z0) ],  z0 = H/l,
 * with a PLUS sign before the 2rd/(al) term (the paper prints a minus: see README and
 * tests/haff/test_qi.c). T(0) = B^2 v_w^2 with B^2 = (1+e_w)^2 / [(1-e_w^2) + (2rd/(al)) I1/I0].
 *
 * The gap s follows from hydrostatics, s = t d T / (g (H - y)) (Eq. (solts) with y0 = H), the
 * density from rho = m/(d + s)^D (Eq. (sandr), D = 3 in the paper), and the expansion of the
 * centre of mass, to first order in s/d in the mass coordinate:
 *     y_exp = (1/M) int_0^M [y(m) - m/rho0] dm,  dy/dm = (1 + s/d)^D / rho0 ~ (1 + D s/d)/rho0
 *           = (D/(d H)) int_0^H s (H - y) dy = (D t / (g H)) int_0^H T dy,
 * finite although s itself diverges like 1/(H - y) at the surface.
 */
#ifndef HAFF_QI_H
#define HAFF_QI_H

#include "haff_closure.h"
#include "haff_model.h"

typedef struct {
    double x;              /* wall velocity scale v_w = A f (cm/s), the paper's scaling variable */
    double H;              /* rest height of the pile = y0 (cm) */
    double t, r, gamma, a; /* Haff's undetermined constants (dimensionless) */
    double e_w;            /* particle-wall restitution coefficient */
    double d;              /* mean particle diameter (cm) */
    double D;              /* exponent in rho = m/(d + s)^D */
    double g;              /* gravity (cm/s^2) */
    double rho_rest;       /* density of the rest pile rho0 = m/d^D (units of the output rho) */
} haff_qi_params;

/* l = d sqrt(r/gamma) (cm). */
double haff_qi_l(const haff_qi_params *p);

/* Check every parameter; GV_EINVAL with a message naming the first bad one. */
int haff_qi_check(const haff_qi_params *p);

/* Exact solution. */
double haff_qi_B2(const haff_qi_params *p);            /* T(0)/v_w^2 */
double haff_qi_lnT(const haff_qi_params *p, double y); /* ln T(y), y in [0, H]; -inf if x=0 */
/* d ln T / dy at y (exact). */
double haff_qi_dlnT(const haff_qi_params *p, double y);
/* y_exp by adaptive quadrature of the scaled integrand; *relerr gets GSL's estimate. */
int haff_qi_yexp(const haff_qi_params *p, double *yexp, double *relerr);

/* ln s(y) = ln(t d T / (g (H - y))) and rho(s) = rho_rest (d/(d+s))^D. */
double haff_qi_ln_s(const haff_qi_params *p, double lnT, double y);
double haff_qi_rho(const haff_qi_params *p, double s);

/* The paper's approximate forms, built on I0(z) ~ e^z / sqrt(2 pi z) (Eq. (asymi)).
 * B^2 uses I1/I0 ~ 1 - 1/(2 z0) and the corrected sign; T(y) is Eq. (tsol) with the corrected
 * factor sqrt(y0/(y0 - y)); s from Eq. (solts); y_exp is Eq. (ts) evaluated as the paper does
 * (s ~ t d B^2 v^2 exp(-2y/l) / (g H) near the plate), i.e. t B^2 l v_w^2 / (2 g H), with the
 * prefactor made dimensionally consistent (see README). */
double haff_qi_paper_B2(const haff_qi_params *p);
double haff_qi_paper_lnT(const haff_qi_params *p, double y);
double haff_qi_paper_yexp(const haff_qi_params *p);
/* B^2 exactly as printed in the paper (minus sign before 2rd/(al)); for the tests that show
 * why it is rejected. May be negative or infinite. */
double haff_qi_paper_B2_printed(const haff_qi_params *p);

/* Asymptotic expansion I0(z) ~ e^z / sqrt(2 pi z) * sum_{k<n} a_k z^-k, a_k = ((2k-1)!!)^2 /
 * (k! 8^k) (Abramowitz & Stegun 9.7.1), n >= 1 terms. Returns the value divided by e^z
 * (compare with gsl_sf_bessel_I0_scaled). */
double haff_i0_asym_scaled(double z, int nterms);

/* Ascending series I0(z) = sum_{k>=0} (z^2/4)^k / (k!)^2 (Abramowitz & Stegun 9.6.10 with
 * nu = 0, i.e. 9.6.12) truncated to its first n >= 1 terms, divided by e^z like the above
 * (summed in logarithms: finite for every z > 0, 0 where e^-z underflows the sum). */
double haff_i0_series_scaled(double z, int nterms);

/* The paper's T(y) (haff_qi_paper_lnT) against the exact T(y) (haff_qi_lnT): relative error
 * T_paper/T_exact - 1 at height y. It does not depend on x (both are B^2 x^2 times a
 * function of y): x = 0 gives the error of any x > 0. +INFINITY at y >= H, where the
 * paper's form diverges (Eq. (tsol)); the exact T is finite there. */
double haff_qi_paper_relerr(const haff_qi_params *p, double y);

/* Where the paper's T holds: on the uniform grid y_i = H i/(n-1), i = 0..n-1 (n >= 2; the
 * grid of `haff solve --method exact`), the first height y_j at which |relative error| >
 * tol (the top y = H always qualifies: the paper's T diverges there); the boundary is refined
 * by bisection between y_{j-1} and y_j to 1e-12 H, so every grid height below the returned y
 * is within tol. Returns that height in [0, H), or -1 if the error at the plate already
 * exceeds tol. */
double haff_qi_paper_holds_below(const haff_qi_params *p, size_t n, double tol);

/* The QI system for haff_bvp (the rhs, bc and guess of haff_closure_qi, whose parameter
 * block starts with a haff_qi_bvp_par): unknowns Y = (ln T, chi) with chi = d ln u / d xi = I1/I0,
 * xi = (H - y)/l, on y in [0, H]:
 *     d lnT/dy = -(2/l) chi,      d chi/dy = -(1 - chi^2)/l + chi/(H - y),
 * bottom: lnT + ln[(1 - e_w^2) + (2 r d/(a l)) chi] - ln[(1 + e_w)^2 v_w^2] = 0 (Eq. (bc)),
 * top: chi = 0 (regularity at the free surface: the K0 solution has chi -> infinity there,
 * and the conductive flux -K rho T'/2 ~ (H - y) sqrt(T) chi vanishes). */

/* Parameters of the QI closure, derived once from haff_qi_params (x > 0 required). */
typedef struct {
    double H, l, inv_l, c_wall; /* c_wall = 2 r d / (a l) */
    double one_m_e2;            /* 1 - e_w^2 */
    double ln_drive;            /* ln[(1 + e_w)^2 v_w^2] */
    double z0;
} haff_qi_bvp_par;

int haff_qi_bvp_setup(const haff_qi_params *p, haff_qi_bvp_par *bp);
int haff_qi_bvp_rhs(const void *bp, double y, const double *Y, double *f, double *dfdY);
int haff_qi_bvp_bc(const void *bp, int top, const double *Y, double *res, double *dres);
void haff_qi_bvp_guess(const void *bp, double y, double *Y);

/* A mesh of `nodes` points on [0, H], graded geometrically towards the free surface where the
 * solution varies on the scale l: xi_j = c ((1 + z0/c)^(1 - j/(nodes-1)) - 1), y_j = H - l xi_j,
 * c = 1.5 (chosen by measurement: c = 1 to 2 are within a factor 3 in error). Meshes with
 * 2n - 1 nodes contain those with n. */
void haff_qi_mesh(const haff_qi_params *p, size_t nodes, double *mesh);

/* ---- the QI closure's own entry points (closure_qi.c) ---- */

/* One BVP solve of the QI problem at `nodes` mesh points with a reusable workspace; fills
 * lnT at the nodes (mesh given back in `mesh`). For the benchmark and the tests. */
int haff_qi_bvp_once(haff_bvp *b, const haff_qi_params *p, double *mesh, double *lnT, long *iters);

/* The request's QI parameters (the fields of the model that the QI closure reads), and a
 * model holding exactly the parameters p (the other fields zero). */
haff_qi_params haff_qi_params_of(const haff_model *m);
haff_model haff_model_of_qi(const haff_qi_params *p);

#endif
