/* periodic.c: one period of a banded ODE system on IDA (IDAS, with its quadratures), with
 * SUNDIALS' band LU or a block-tridiagonal one (blocktri.h) as IDA's linear solver, and the
 * periodic state by periods, by Anderson-accelerated periods or by Newton on the one-period
 * map (KINSOL); periodic.h. */
#include "periodic.h"
#include "blocktri.h"
#include "gv_error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <idas/idas.h>
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunmatrix/sunmatrix_band.h>

/* ---- the block-tridiagonal linear solver: IDA's band matrix, solved by blocks ---- */

typedef struct {
    hp_blocktri *bt;
    long mu, ml;
    sunindextype last;
} block_ls;

static SUNLinearSolver_Type bls_type(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_DIRECT;
}

static SUNLinearSolver_ID bls_id(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_CUSTOM;
}

static int bls_init(SUNLinearSolver S)
{
    ((block_ls *)S->content)->last = 0;
    return SUNLS_SUCCESS;
}

/* The blocks from the band (entries outside it are 0), then their factorisation; a singular
 * block is a recoverable failure (IDA retries with a shorter step). */
static int bls_setup(SUNLinearSolver S, SUNMatrix A)
{
    block_ls *b = S->content;
    hp_blocktri *t = b->bt;
    size_t bs = t->bs, b2 = bs * bs;
    for (size_t j = 0; j < t->nb; j++)
        for (size_t r = 0; r < bs; r++) {
            long i = (long)(j * bs + r);
            for (size_t c = 0; c < bs; c++) {
                long col[3] = {((long)j - 1) * (long)bs + (long)c, (long)(j * bs + c),
                               (long)((j + 1) * bs + c)};
                double *dst[3] = {t->L + j * b2, t->D + j * b2, t->U + j * b2};
                for (int k = 0; k < 3; k++) {
                    if ((k == 0 && j == 0) || (k == 2 && j + 1 == t->nb)) continue;
                    long d = col[k] - i;
                    dst[k][r * bs + c] =
                        d <= b->mu && -d <= b->ml ? SM_ELEMENT_B(A, i, col[k]) : 0;
                }
            }
        }
    b->last = hp_blocktri_factor(t) ? 1 : 0;
    return b->last ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
}

static int bls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector rhs, realtype tol)
{
    (void)A, (void)tol;
    block_ls *b = S->content;
    N_VScale(1, rhs, x);
    hp_blocktri_solve(b->bt, N_VGetArrayPointer(x));
    b->last = 0;
    return SUNLS_SUCCESS;
}

static sunindextype bls_last(SUNLinearSolver S) { return ((block_ls *)S->content)->last; }

static int bls_free(SUNLinearSolver S)
{
    if (!S) return SUNLS_SUCCESS;
    if (S->content) {
        hp_blocktri_free(((block_ls *)S->content)->bt);
        free(S->content);
    }
    SUNLinSolFreeEmpty(S);
    return SUNLS_SUCCESS;
}

static SUNLinearSolver block_solver(const hp_problem *pb, SUNContext ctx)
{
    if (pb->n % pb->block || pb->mu >= 2 * (long)pb->block || pb->ml >= 2 * (long)pb->block)
        return NULL;
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
    block_ls *b = S ? calloc(1, sizeof *b) : NULL;
    if (b) b->bt = hp_blocktri_new(pb->n / pb->block, pb->block);
    if (!b || !b->bt) {
        if (b) free(b);
        if (S) SUNLinSolFreeEmpty(S);
        return NULL;
    }
    b->mu = pb->mu;
    b->ml = pb->ml;
    S->content = b;
    S->ops->gettype = bls_type;
    S->ops->getid = bls_id;
    S->ops->initialize = bls_init;
    S->ops->setup = bls_setup;
    S->ops->solve = bls_solve;
    S->ops->lastflag = bls_last;
    S->ops->free = bls_free;
    return S;
}

struct hp_integrator {
    const hp_problem *pb;
    SUNContext ctx;
    N_Vector y, yp, atol, q;
    SUNMatrix A;
    SUNLinearSolver LS;
    void *mem;
    int inited, quad_on;
    long steps, res_evals, jac_evals; /* totals over every period */
    int periods;
};

double *hp_band_at(hp_band *J, size_t i, size_t j)
{
    if (!J->band) return J->dense + i * J->n + j;
    SUNMatrix A = J->band;
    return SM_COLUMN_B(A, (sunindextype)j) + ((sunindextype)i - (sunindextype)j);
}

/* IDA's weighted norms, its most frequent vector operation (about 12 a step), with four
 * partial sums instead of the serial vector's one: the same sum in another order (a few ulp),
 * without the chain of dependent additions. */
static realtype wsqrsum(N_Vector x, N_Vector w)
{
    sunindextype n = NV_LENGTH_S(x), i = 0;
    const realtype *a = NV_DATA_S(x), *b = NV_DATA_S(w);
    realtype s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    for (; i + 4 <= n; i += 4) {
        realtype p0 = a[i] * b[i], p1 = a[i + 1] * b[i + 1];
        realtype p2 = a[i + 2] * b[i + 2], p3 = a[i + 3] * b[i + 3];
        s0 += p0 * p0;
        s1 += p1 * p1;
        s2 += p2 * p2;
        s3 += p3 * p3;
    }
    for (; i < n; i++) s0 += (a[i] * b[i]) * (a[i] * b[i]);
    return (s0 + s1) + (s2 + s3);
}

static realtype wrmsnorm(N_Vector x, N_Vector w)
{
    return sqrt(wsqrsum(x, w) / (realtype)NV_LENGTH_S(x));
}

static int ida_res(realtype t, N_Vector y, N_Vector yp, N_Vector r, void *data)
{
    hp_integrator *it = data;
    return it->pb->res(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp), N_VGetArrayPointer(r),
                       it->pb->user);
}

/* dF/dy + c_j dF/dy' = c_j I - df/dy for F = y' - f */
static int ida_jac(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector r, SUNMatrix J,
                   void *data, N_Vector t1, N_Vector t2, N_Vector t3)
{
    (void)yp, (void)r, (void)t1, (void)t2, (void)t3;
    hp_integrator *it = data;
    const hp_problem *pb = it->pb;
    SUNMatZero(J);
    hp_band B = {J, NULL, pb->n};
    int rc = pb->jac(t, N_VGetArrayPointer(y), &B, pb->user);
    if (rc) return rc;
    sunindextype n = (sunindextype)pb->n;
    for (sunindextype j = 0; j < n; j++) {
        realtype *col = SM_COLUMN_B(J, j);
        sunindextype lo = j - pb->mu > 0 ? j - pb->mu : 0;
        sunindextype hi = j + pb->ml < n - 1 ? j + pb->ml : n - 1;
        for (sunindextype i = lo; i <= hi; i++) col[i - j] = -col[i - j];
        col[0] += cj;
    }
    return 0;
}

static int ida_quad(realtype t, N_Vector y, N_Vector yp, N_Vector qdot, void *data)
{
    (void)yp;
    hp_integrator *it = data;
    return it->pb->quad(t, N_VGetArrayPointer(y), N_VGetArrayPointer(qdot), it->pb->user);
}

/* Errors of SUNDIALS are recorded, not printed. */
static void sun_err(int code, const char *module, const char *function, char *msg, void *data)
{
    (void)data;
    GV_FAIL(GV_ECONV, "%s %s (%d): %s", module, function, code, msg);
}

void hp_free(hp_integrator *it)
{
    if (!it) return;
    if (it->mem) IDAFree(&it->mem);
    if (it->LS) SUNLinSolFree(it->LS);
    if (it->A) SUNMatDestroy(it->A);
    if (it->y) N_VDestroy(it->y);
    if (it->yp) N_VDestroy(it->yp);
    if (it->atol) N_VDestroy(it->atol);
    if (it->q) N_VDestroy(it->q);
    if (it->ctx) SUNContext_Free(&it->ctx);
    free(it);
}

int hp_check_linear(const hp_problem *pb, double t, const double *y, double cj, double *diff)
{
    if (!pb->jac || !pb->block) return GV_FAIL(GV_EINVAL, "no Jacobian or no blocks to check");
    SUNContext ctx;
    if (SUNContext_Create(NULL, &ctx)) return GV_FAIL(GV_ENOMEM, "out of memory");
    sunindextype N = (sunindextype)pb->n;
    N_Vector yy = N_VNew_Serial(N, ctx), b = yy ? N_VClone(yy) : NULL;
    N_Vector x1 = b ? N_VClone(yy) : NULL, x2 = x1 ? N_VClone(yy) : NULL;
    SUNMatrix A = SUNBandMatrix(N, pb->mu, pb->ml, ctx);
    SUNMatrix A2 = A ? SUNBandMatrix(N, pb->mu, pb->ml, ctx) : NULL;
    SUNLinearSolver band = A && yy ? SUNLinSol_Band(yy, A, ctx) : NULL;
    SUNLinearSolver blk = block_solver(pb, ctx);
    int rc = GV_OK;
    if (!x2 || !A2 || !band || !blk) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory for the check");
        goto done;
    }
    memcpy(N_VGetArrayPointer(yy), y, pb->n * sizeof *y);
    hp_integrator it = {.pb = pb};
    if (ida_jac(t, cj, yy, yy, yy, A, &it, NULL, NULL, NULL)) {
        rc = GV_FAIL(GV_EINVAL, "the Jacobian cannot be evaluated at the state");
        goto done;
    }
    SUNMatCopy(A, A2);
    double *bb = N_VGetArrayPointer(b);
    for (size_t i = 0; i < pb->n; i++) bb[i] = sin(1.0 + (double)i);
    if (SUNLinSolSetup(band, A) || SUNLinSolSetup(blk, A2) || SUNLinSolSolve(band, A, x1, b, 0) ||
        SUNLinSolSolve(blk, A2, x2, b, 0)) {
        rc = GV_FAIL(GV_ECONV, "a factorisation of the check failed");
        goto done;
    }
    const double *p1 = N_VGetArrayPointer(x1), *p2 = N_VGetArrayPointer(x2);
    double d = 0, big = 0;
    for (size_t i = 0; i < pb->n; i++) {
        d = fmax(d, fabs(p1[i] - p2[i]));
        big = fmax(big, fabs(p1[i]));
    }
    *diff = d / big;
done:
    if (blk) SUNLinSolFree(blk);
    if (band) SUNLinSolFree(band);
    if (A) SUNMatDestroy(A);
    if (A2) SUNMatDestroy(A2);
    N_Vector v[4] = {yy, b, x1, x2};
    for (int i = 0; i < 4; i++)
        if (v[i]) N_VDestroy(v[i]);
    SUNContext_Free(&ctx);
    return rc;
}

hp_integrator *hp_new(const hp_problem *pb)
{
    hp_integrator *it = calloc(1, sizeof *it);
    if (!it || SUNContext_Create(NULL, &it->ctx)) {
        GV_FAIL(GV_ENOMEM, "out of memory for the time integration");
        hp_free(it);
        return NULL;
    }
    it->pb = pb;
    sunindextype N = (sunindextype)pb->n;
    it->y = N_VNew_Serial(N, it->ctx);
    if (it->y) { /* IDA's vectors are clones of y: they inherit these (18% of a solve) */
        it->y->ops->nvwsqrsumlocal = wsqrsum;
        it->y->ops->nvwrmsnorm = wrmsnorm;
    }
    it->yp = N_VNew_Serial(N, it->ctx);
    it->atol = N_VNew_Serial(N, it->ctx);
    if (pb->nq) it->q = N_VNew_Serial((sunindextype)pb->nq, it->ctx);
    it->A = SUNBandMatrix(N, pb->mu, pb->ml, it->ctx);
    it->LS = !it->A || !it->y ? NULL
             : pb->block        ? block_solver(pb, it->ctx)
                                : SUNLinSol_Band(it->y, it->A, it->ctx);
    it->mem = IDACreate(it->ctx);
    if (!it->y || !it->yp || !it->atol || (pb->nq && !it->q) || !it->LS || !it->mem) {
        GV_FAIL(GV_ELIB, "SUNDIALS allocation failed for %zu unknowns", pb->n);
        hp_free(it);
        return NULL;
    }
    memcpy(N_VGetArrayPointer(it->atol), pb->atol, pb->n * sizeof(double));
    return it;
}

/* y' at (t, y) from the residual at y' = 0: F = -f. */
static int consistent_yp(hp_integrator *it, double t)
{
    double *yp = N_VGetArrayPointer(it->yp);
    memset(yp, 0, it->pb->n * sizeof *yp);
    double *F = malloc(it->pb->n * sizeof *F);
    if (!F) return GV_FAIL(GV_ENOMEM, "out of memory");
    int bad = it->pb->res(t, N_VGetArrayPointer(it->y), yp, F, it->pb->user);
    for (size_t i = 0; i < it->pb->n && !bad; i++) yp[i] = -F[i];
    free(F);
    return bad ? GV_FAIL(GV_ECONV, "the state at t = %g s is outside the model's domain", t)
               : GV_OK;
}

static int ida_start(hp_integrator *it, double t0)
{
    const hp_problem *pb = it->pb;
    int rc = consistent_yp(it, t0);
    if (rc) return rc;
    if (!it->inited) {
        if (IDAInit(it->mem, ida_res, t0, it->y, it->yp) ||
            IDASVtolerances(it->mem, pb->rtol, it->atol) || IDASetUserData(it->mem, it) ||
            IDASetErrHandlerFn(it->mem, sun_err, NULL) ||
            IDASetLinearSolver(it->mem, it->LS, it->A) || IDASetMaxNumSteps(it->mem, 200000) ||
            (pb->jac && IDASetJacFn(it->mem, ida_jac)))
            return GV_FAIL(GV_ELIB, "IDA setup failed");
        it->inited = 1;
    } else if (IDAReInit(it->mem, t0, it->y, it->yp)) {
        return GV_FAIL(GV_ELIB, "IDAReInit failed");
    }
    return GV_OK;
}

/* Quadratures on (from 0) or off for the next period. */
static int quad_switch(hp_integrator *it, int on)
{
    if (on) {
        N_VConst(0, it->q);
        int flag = it->quad_on ? IDAQuadReInit(it->mem, it->q)
                               : IDAQuadInit(it->mem, ida_quad, it->q);
        if (flag) return GV_FAIL(GV_ELIB, "IDA's quadratures could not be set up");
        it->quad_on = 1;
    } else if (it->quad_on) {
        IDAQuadFree(it->mem);
        it->quad_on = 0;
    }
    return GV_OK;
}

/* Each period starts afresh (IDAReInit): the map is a function of the state alone. */
int hp_period(hp_integrator *it, double t0, double *y, double *q, int observe)
{
    const hp_problem *pb = it->pb;
    double *yy = N_VGetArrayPointer(it->y), P = pb->period;
    memcpy(yy, y, pb->n * sizeof *yy);
    int rc = ida_start(it, t0);
    if (!rc && (q || it->quad_on)) rc = quad_switch(it, q != NULL && pb->nq > 0);
    if (rc) return rc;
    if (IDASetStopTime(it->mem, t0 + P)) return GV_FAIL(GV_ELIB, "IDASetStopTime failed");
    int ns = observe && pb->sample ? pb->nsample : 0;
    double t = t0;
    for (int k = 0; k <= ns; k++) {
        double tout = k < ns ? t0 + P * (k + 0.5) / ns : t0 + P;
        int flag = IDASolve(it->mem, tout, &t, it->y, it->yp, IDA_NORMAL);
        if (flag < 0)
            return GV_FAIL(GV_ECONV, "IDA failed at phase %.4f of the period (%s)", (t - t0) / P,
                           gv_errmsg());
        if (k < ns) pb->sample(k, t, yy, pb->user);
    }
    long nst = 0, nre = 0, nje = 0;
    IDAGetNumSteps(it->mem, &nst);
    IDAGetNumResEvals(it->mem, &nre);
    IDAGetNumJacEvals(it->mem, &nje);
    it->steps += nst;
    it->res_evals += nre + (pb->jac ? 0 : nje * (pb->mu + pb->ml + 1));
    it->jac_evals += nje;
    it->periods++;
    memcpy(y, yy, pb->n * sizeof *yy);
    if (q && pb->nq) {
        if (IDAGetQuad(it->mem, &t, it->q) < 0)
            return GV_FAIL(GV_ELIB, "IDA's quadratures could not be read");
        memcpy(q, N_VGetArrayPointer(it->q), pb->nq * sizeof *q);
    }
    return GV_OK;
}

double hp_change(const hp_problem *pb, const double *y0, const double *y1)
{
    double d = 0;
    for (size_t i = 0; i < pb->n; i++) d = fmax(d, fabs(y1[i] - y0[i]) / pb->scale[i]);
    return d;
}

static void fill_stats(const hp_integrator *it, hp_stats *st)
{
    st->periods = it->periods;
    st->steps = it->steps;
    st->res_evals = it->res_evals;
    st->jac_evals = it->jac_evals;
}

int hp_solve_cycles(hp_integrator *it, double *y, double tol, int max_periods, hp_stats *st)
{
    const hp_problem *pb = it->pb;
    double *y1 = malloc(pb->n * sizeof *y1);
    if (!y1) return GV_FAIL(GV_ENOMEM, "out of memory");
    int rc = GV_ECONV;
    st->change = INFINITY;
    while (it->periods < max_periods) {
        memcpy(y1, y, pb->n * sizeof *y1);
        if ((rc = hp_period(it, 0, y1, NULL, 0))) break;
        st->change = hp_change(pb, y, y1);
        if (st->change <= tol) {
            rc = GV_OK;
            break;
        }
        memcpy(y, y1, pb->n * sizeof *y1);
        rc = GV_ECONV;
    }
    fill_stats(it, st);
    free(y1);
    if (rc == GV_ECONV && st->change > tol)
        return GV_FAIL(GV_ECONV, "no periodic state after %d periods (last change %.3g > %g)",
                       max_periods, st->change, tol);
    return rc;
}

/* ---- KINSOL on the map ---- */

/* Previous iterates Anderson's acceleration combines (at most the unknowns). The one-period map
 * of a vibrated bed has many eigenvalues near 1 where the period is short against the bed's
 * relaxation (f = 100 Hz, x = 15 cm/s: a dozen above 0.86, the largest 0.989, most of them
 * modes of the dilute top), and the acceleration needs a history as long as those modes are
 * many: on the 18 beds of data/md/runs/figs1-4 at x >= 1.5, depth 5 took 24-353 periods,
 * depth 40 20-74 (60 no fewer); haff/README.md, 5.7. */
#define ANDERSON_DEPTH 40
#define NEWTON_WARM 1e-2 /* plain periods before Newton, until the change is below this */
#define ANDERSON_WARM 1  /* and before Anderson's acceleration */
/* KINSOL's own test, tighter than tol (Newton: the scaled L2 norm of Phi(z) - z; the fixed
 * point: the step between iterates). The map usually stops KINSOL first (newton_ctx); when
 * KINSOL stops on its own, the change over one period more from its answer is measured, and
 * the best evaluated state kept if that did better. */
#define KINSOL_TOL_FACTOR 0.25

typedef struct {
    hp_integrator *it;
    double *full;    /* the state in its own units */
    int failed;      /* a period of the map failed (IDA): said in the message */
    int fixed_point; /* KIN_FP: the function is Phi itself */
    /* of every state the map was evaluated at, the one that changed least over its period
     * (hp_change), and that change. KINSOL's own test of a fixed point is on the step between
     * its iterates, which Anderson's combinations can make small while the state still
     * changes; so the map stops KINSOL itself (an unrecoverable failure, stop = 1) as soon as
     * an evaluated state passes the periodicity test, and that state is the answer */
    double *best, best_change, tol;
    int stop;
} newton_ctx;

/* G(z) = Phi(z) - z (Newton) or Phi(z) (fixed point) on the state z, each unknown in units of
 * its pb->scale. */
static int map_res(N_Vector z, N_Vector G, void *data)
{
    newton_ctx *c = data;
    const hp_problem *pb = c->it->pb;
    const double *zz = N_VGetArrayPointer(z);
    double *gg = N_VGetArrayPointer(G);
    for (size_t i = 0; i < pb->n; i++) c->full[i] = zz[i] * pb->scale[i];
    if (hp_period(c->it, 0, c->full, NULL, 0)) {
        c->failed = 1;
        return 1; /* recoverable: KINSOL shortens its step */
    }
    double d = 0;
    for (size_t i = 0; i < pb->n; i++) {
        double g = c->full[i] / pb->scale[i];
        d = fmax(d, fabs(g - zz[i]));
        gg[i] = g - (c->fixed_point ? 0 : zz[i]);
    }
    if (d < c->best_change) {
        c->best_change = d;
        for (size_t i = 0; i < pb->n; i++) c->best[i] = zz[i] * pb->scale[i];
    }
    if (d <= c->tol) {
        c->stop = 1;
        return -1;
    }
    return 0;
}

/* Longer than 80 lines on purpose: KINSOL's objects and the one cleanup path. Newton
 * (GMRES, Jacobian-free) or Anderson-accelerated periods (KINSOL's fixed point). */
static int kinsol_map(hp_integrator *it, double *y, double tol, int max_periods, int anderson,
                      hp_stats *st)
{
    const hp_problem *pb = it->pb;
    size_t ns = pb->n;
    newton_ctx c = {it, malloc(ns * sizeof(double)), 0, anderson, malloc(ns * sizeof(double)),
                    INFINITY, tol, 0};
    N_Vector z = N_VNew_Serial((sunindextype)ns, it->ctx), one = z ? N_VClone(z) : NULL;
    SUNLinearSolver LS = z && !anderson ? SUNLinSol_SPGMR(z, SUN_PREC_NONE, 40, it->ctx) : NULL;
    void *kmem = KINCreate(it->ctx);
    int rc = GV_OK;
    if (!c.full || !c.best || !z || !one || (!anderson && !LS) || !kmem) {
        rc = GV_FAIL(GV_ELIB, "SUNDIALS allocation failed for the period map");
        goto done;
    }
    memcpy(c.full, y, pb->n * sizeof(double));
    double *zz = N_VGetArrayPointer(z);
    for (size_t i = 0; i < ns; i++) zz[i] = y[i] / pb->scale[i];
    N_VConst(1.0, one);
    long iters = max_periods - it->periods;
    /* Anderson's depth (KINSetMAA) must precede KINInit; Newton's difference quotients need
     * increments well above the map's own accuracy (KINSOL takes sqrt(relfunc)) */
    long depth = ns < ANDERSON_DEPTH ? (long)ns : ANDERSON_DEPTH;
    if ((anderson && KINSetMAA(kmem, depth)) || KINInit(kmem, map_res, z) ||
        KINSetUserData(kmem, &c) || KINSetErrHandlerFn(kmem, sun_err, NULL) ||
        (!anderson && KINSetLinearSolver(kmem, LS, NULL)) ||
        KINSetFuncNormTol(kmem, KINSOL_TOL_FACTOR * tol) || KINSetScaledStepTol(kmem, 1e-3 * tol) ||
        KINSetRelErrFunc(kmem, fmax(100 * pb->rtol, 1e-12)) || KINSetMaxSetupCalls(kmem, 1) ||
        KINSetNumMaxIters(kmem, iters > 1 ? iters : 1)) {
        rc = GV_FAIL(GV_ELIB, "KINSOL setup failed for the period map");
        goto done;
    }
    int flag = KINSol(kmem, z, anderson ? KIN_FP : KIN_LINESEARCH, one, one);
    long nni = 0;
    KINGetNumNonlinSolvIters(kmem, &nni);
    st->newton_iters = (int)nni;
    if (c.stop) { /* an evaluated state passed the test: no period more to measure it */
        memcpy(y, c.best, ns * sizeof(double));
        st->change = c.best_change;
        goto done;
    }
    for (size_t i = 0; i < ns; i++) y[i] = zz[i] * pb->scale[i];
    if (flag < 0 && !(anderson && flag == KIN_MAXITER_REACHED)) {
        rc = GV_FAIL(GV_ECONV, "%s on the period map failed (KINSOL %d: %s)%s",
                     anderson ? "Anderson acceleration" : "Newton", flag, gv_errmsg(),
                     c.failed ? "; IDA failed on a period of the map" : "");
        goto done;
    }
    /* the change over one more period, measured as the periods method measures it */
    memcpy(c.full, y, pb->n * sizeof(double));
    if ((rc = hp_period(it, 0, c.full, NULL, 0))) goto done;
    st->change = hp_change(pb, y, c.full);
    if (st->change > tol && c.best_change < st->change) { /* an evaluated iterate did better */
        memcpy(y, c.best, ns * sizeof(double));
        st->change = c.best_change;
    }
    /* KINSOL stopped short of tol (its combinations stagnate near the map's own noise):
     * plain periods from there with what remains of max_periods */
    if (st->change > tol && it->periods < max_periods)
        rc = hp_solve_cycles(it, y, tol, max_periods, st);
    else if (st->change > tol)
        rc = GV_FAIL(GV_ECONV, "%s on the period map stopped at a change of %.3g > %g",
                     anderson ? "Anderson acceleration" : "Newton", st->change, tol);
done:
    fill_stats(it, st);
    if (kmem) KINFree(&kmem);
    if (LS) SUNLinSolFree(LS);
    if (z) N_VDestroy(z);
    if (one) N_VDestroy(one);
    free(c.full);
    free(c.best);
    return rc;
}

/* Plain periods until the change is below warm (the fast transients gone), then KINSOL. */
static int warm_then(hp_integrator *it, double *y, double tol, int max_periods, int anderson,
                     double warm, hp_stats *st)
{
    const hp_problem *pb = it->pb;
    double *y1 = malloc(pb->n * sizeof *y1);
    if (!y1) return GV_FAIL(GV_ENOMEM, "out of memory");
    int rc = GV_OK;
    st->change = INFINITY;
    while (it->periods < max_periods) {
        memcpy(y1, y, pb->n * sizeof *y1);
        if ((rc = hp_period(it, 0, y1, NULL, 0))) break;
        st->change = hp_change(pb, y, y1);
        memcpy(y, y1, pb->n * sizeof *y1);
        if (st->change <= warm) break;
    }
    free(y1);
    if (rc) return rc;
    if (st->change <= tol) {
        fill_stats(it, st);
        return GV_OK;
    }
    return kinsol_map(it, y, tol, max_periods, anderson, st);
}

int hp_solve_newton(hp_integrator *it, double *y, double tol, int max_periods, hp_stats *st)
{
    return warm_then(it, y, tol, max_periods, 0, NEWTON_WARM, st);
}

int hp_solve_anderson(hp_integrator *it, double *y, double tol, int max_periods, hp_stats *st)
{
    return warm_then(it, y, tol, max_periods, 1, ANDERSON_WARM, st);
}
