/* relax_mol.c: the method of lines of relax_mol.h on IDA, and its steady state on KINSOL.
 *
 * Unknowns, interleaved cell by cell: z = (ln T_0, ln phi_0, ln T_1, ln phi_1, ...) (logs: the
 * top cells hold phi ~ 1e-13, where a difference quotient in phi itself would be useless).
 * Residuals of
 * cell i (faces f_i < f_{i+1}, centre c_i, width dc_i):
 *   energy:  [h_T (ln T)' + h_phi phi' - (q_lo - q_hi)/dc_i + sink] * w_i
 *   state:   eos(c_i, ln T_i, phi_i)
 * with q_lo = wall(state_0) for i = 0, else flux(c_{i-1}, c_i, ...); q_hi = 0 at the top face.
 * w_i = dc_i / q_ref scales the energy rows to O(1). A cell couples to its neighbours only:
 * the Jacobian is banded (3 sub- and super-diagonals), built by IDA's and KINSOL's
 * difference-quotient band routines.
 */
#include "relax_mol.h"
#include "gv_error.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <idas/idas.h>
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

typedef struct {
    const haff_closure *cl;
    const void *par;
    const haff_relax_state *st;
    double q_ref;
    double *q; /* face fluxes of the last residual (ncell + 1) */
} relax_ctx;

void haff_relax_free(haff_relax_state *st)
{
    free(st->c);
    free(st->lnT);
    free(st->phi);
    free(st->face);
    free(st->q);
    memset(st, 0, sizeof *st);
}

/* The residual with time derivatives zp (NULL: steady). */
static int mol_residual(relax_ctx *x, const double *z, const double *zp, double *R)
{
    const haff_mol *m = x->cl->mol;
    const haff_relax_state *st = x->st;
    size_t n = st->ncell;
    for (size_t i = 0; i < n; i++)
        if (!(isfinite(z[2 * i]) && z[2 * i + 1] < 700 && z[2 * i + 1] > -700)) return 1;
    x->q[0] = m->wall(x->par, z[0], exp(z[1]));
    for (size_t i = 1; i < n; i++)
        x->q[i] = m->flux(x->par, st->c[i - 1], st->c[i], z[2 * i - 2], z[2 * i],
                          exp(z[2 * i - 1]), exp(z[2 * i + 1]));
    x->q[n] = 0;
    for (size_t i = 0; i < n; i++) {
        double lnT = z[2 * i], phi = exp(z[2 * i + 1]), dc = st->face[i + 1] - st->face[i];
        double hT, hp, acc = 0;
        if (zp) {
            m->enthalpy(x->par, st->c[i], lnT, phi, &hT, &hp);
            acc = hT * zp[2 * i] + hp * phi * zp[2 * i + 1];
        }
        double src = m->sink(x->par, st->c[i], lnT, phi);
        R[2 * i] = (acc - (x->q[i] - x->q[i + 1]) / dc + src) * dc / x->q_ref;
        R[2 * i + 1] = m->eos(x->par, st->c[i], lnT, phi);
        if (!isfinite(R[2 * i]) || !isfinite(R[2 * i + 1])) return 1;
    }
    return 0;
}

static int ida_res(realtype t, N_Vector z, N_Vector zp, N_Vector r, void *data)
{
    (void)t;
    return mol_residual(data, N_VGetArrayPointer(z), N_VGetArrayPointer(zp),
                        N_VGetArrayPointer(r));
}

static int kinsol_res(N_Vector z, N_Vector r, void *data)
{
    return mol_residual(data, N_VGetArrayPointer(z), NULL, N_VGetArrayPointer(r));
}

/* Errors of SUNDIALS are recorded, not printed. */
static void ida_err(int code, const char *module, const char *function, char *msg, void *data)
{
    (void)data;
    GV_FAIL(GV_ECONV, "%s %s (%d): %s", module, function, code, msg);
}

static void kinsol_err(int code, const char *module, const char *function, char *msg, void *data)
{
    (void)data;
    GV_FAIL(GV_ECONV, "%s %s (%d): %s", module, function, code, msg);
}

/* Cell layout from the closure's mesh: faces = its nodes, centres = face midpoints. */
static int layout(const haff_closure *cl, const void *par, size_t ncell, haff_relax_state *st)
{
    memset(st, 0, sizeof *st);
    st->ncell = ncell;
    st->c = malloc(ncell * sizeof *st->c);
    st->lnT = malloc(ncell * sizeof *st->lnT);
    st->phi = malloc(ncell * sizeof *st->phi);
    st->face = malloc((ncell + 1) * sizeof *st->face);
    st->q = malloc((ncell + 1) * sizeof *st->q);
    if (!st->c || !st->lnT || !st->phi || !st->face || !st->q)
        return GV_FAIL(GV_ENOMEM, "out of memory for %zu cells", ncell);
    cl->mesh(par, ncell + 1, st->face);
    for (size_t i = 0; i < ncell; i++) st->c[i] = 0.5 * (st->face[i] + st->face[i + 1]);
    return GV_OK;
}

/* KINSOL on the steady residual from z (in place). */
static int steady_solve(relax_ctx *x, SUNContext ctx, N_Vector z, long *iters, double tol)
{
    sunindextype N = N_VGetLength(z);
    N_Vector sc = N_VClone(z);
    SUNMatrix J = SUNBandMatrix(N, 3, 3, ctx);
    SUNLinearSolver LS = J ? SUNLinSol_Band(z, J, ctx) : NULL;
    void *kmem = KINCreate(ctx);
    int rc = GV_OK;
    if (!sc || !J || !LS || !kmem) {
        rc = GV_FAIL(GV_ELIB, "SUNDIALS allocation failed for the steady cell problem");
        goto done;
    }
    N_VConst(1.0, sc);
    if (KINInit(kmem, kinsol_res, z) || KINSetUserData(kmem, x) ||
        KINSetErrHandlerFn(kmem, kinsol_err, NULL) || KINSetLinearSolver(kmem, LS, J) ||
        KINSetMaxSetupCalls(kmem, 1) || KINSetNumMaxIters(kmem, 200) ||
        KINSetFuncNormTol(kmem, tol) || KINSetScaledStepTol(kmem, 1e-14) ||
        KINSetMaxNewtonStep(kmem, 1e8)) {
        rc = GV_FAIL(GV_ELIB, "KINSOL setup failed for the steady cell problem");
        goto done;
    }
    int flag = KINSol(kmem, z, KIN_LINESEARCH, sc, sc);
    double fnorm = 0;
    KINGetFuncNorm(kmem, &fnorm);
    KINGetNumNonlinSolvIters(kmem, iters);
    if (!(flag == KIN_SUCCESS || flag == KIN_INITIAL_GUESS_OK ||
          ((flag == KIN_STEP_LT_STPTOL || flag == KIN_LINESEARCH_NONCONV) && fnorm <= 10 * tol)))
        rc = GV_FAIL(GV_ECONV, "KINSOL on the steady cell problem: flag %d, residual %.3g", flag,
                     fnorm);
done:
    if (kmem) KINFree(&kmem);
    if (LS) SUNLinSolFree(LS);
    if (J) SUNMatDestroy(J);
    if (sc) N_VDestroy(sc);
    return rc;
}

/* Copy the solution vector into the state and record the face fluxes. */
static void store(relax_ctx *x, const double *z, haff_relax_state *st)
{
    double *R = malloc(2 * st->ncell * sizeof *R);
    if (R) {
        mol_residual(x, z, NULL, R); /* fills x->q */
        free(R);
    }
    for (size_t i = 0; i < st->ncell; i++) {
        st->lnT[i] = z[2 * i];
        st->phi[i] = exp(z[2 * i + 1]);
    }
    memcpy(st->q, x->q, (st->ncell + 1) * sizeof *st->q);
}

/* Longer than 80 lines on purpose: the SUNDIALS objects of the set-up, the integration to the
 * steady state and the KINSOL polish share one cleanup path. */
int haff_relax(const haff_closure *cl, const void *par, size_t ncell, haff_relax_state *st)
{
    if (!cl->mol) return GV_FAIL(GV_EINVAL, "the %s closure has no time relaxation", cl->name);
    if (ncell < 4) return GV_FAIL(GV_EINVAL, "relax needs at least 4 cells (got %zu)", ncell);
    int rc = layout(cl, par, ncell, st);
    if (rc) return rc;
    const haff_mol *m = cl->mol;
    relax_ctx x = {cl, par, st, 1, malloc((ncell + 1) * sizeof(double))};
    SUNContext ctx = NULL;
    N_Vector z = NULL, zp = NULL, id = NULL;
    SUNMatrix A = NULL;
    SUNLinearSolver LS = NULL;
    void *mem = NULL;
    if (!x.q || SUNContext_Create(NULL, &ctx)) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory for the relaxation");
        goto done;
    }
    sunindextype N = (sunindextype)(2 * ncell);
    z = N_VNew_Serial(N, ctx);
    zp = N_VNew_Serial(N, ctx);
    id = N_VNew_Serial(N, ctx);
    A = SUNBandMatrix(N, 3, 3, ctx);
    LS = A && z ? SUNLinSol_Band(z, A, ctx) : NULL;
    mem = IDACreate(ctx);
    if (!z || !zp || !id || !A || !LS || !mem) {
        rc = GV_FAIL(GV_ELIB, "SUNDIALS allocation failed for the relaxation");
        goto done;
    }
    /* initial state: the closure's guess for T, phi from the equation of state */
    double *zz = N_VGetArrayPointer(z), *ii = N_VGetArrayPointer(id);
    for (size_t i = 0; i < ncell; i++) {
        double Y[HAFF_BVP_MAXVAR];
        cl->guess(par, st->c[i], Y);
        double lnT = cl->lnT ? cl->lnT(par, st->c[i], Y) : Y[0];
        zz[2 * i] = lnT;
        zz[2 * i + 1] = log(m->phi_of(par, st->c[i], lnT));
        ii[2 * i] = 1;
        ii[2 * i + 1] = 0;
    }
    x.q_ref = fabs(m->wall(par, zz[0], exp(zz[1])));
    if (!(x.q_ref > 0)) x.q_ref = 1;
    /* consistent initial values directly: phi satisfies its equation of state, and with the
     * heat capacity taken along it (haff_mol.enthalpy) each energy row is explicit in
     * (ln T)' = [(q_lo - q_hi)/dc - sink]/h_T (the derivative of ln phi does not enter) */
    N_VConst(0.0, zp);
    {
        double *R = malloc(2 * ncell * sizeof *R), *pp = N_VGetArrayPointer(zp);
        if (!R || mol_residual(&x, zz, pp, R)) {
            free(R);
            rc = GV_FAIL(GV_ECONV, "the closure's guess is outside its domain");
            goto done;
        }
        for (size_t i = 0; i < ncell; i++) {
            double hT, hp, dc = st->face[i + 1] - st->face[i];
            m->enthalpy(par, st->c[i], zz[2 * i], exp(zz[2 * i + 1]), &hT, &hp);
            pp[2 * i] = -R[2 * i] * x.q_ref / dc / hT; /* R = (hT T' - rhs) dc/q_ref at T' = 0 */
        }
        free(R);
    }
    if (IDAInit(mem, ida_res, 0.0, z, zp) || IDASStolerances(mem, 1e-9, 1e-10) ||
        IDASetUserData(mem, &x) || IDASetErrHandlerFn(mem, ida_err, NULL) ||
        IDASetLinearSolver(mem, LS, A) || IDASetId(mem, id) || IDASetMaxNumSteps(mem, 20000)) {
        rc = GV_FAIL(GV_ELIB, "IDA setup failed");
        goto done;
    }
    double t = 0, tout = 1e-4;
    /* integrate in doubling output times until ln T no longer moves: |d ln T/dt| t < 1e-9 */
    int steady = 0;
    for (int k = 0; k < 80 && !steady; k++, tout *= 2) {
        int flag = IDASolve(mem, tout, &t, z, zp, IDA_NORMAL);
        if (flag < 0) {
            rc = GV_FAIL(GV_ECONV, "IDA failed at t = %g s (%s)", t, gv_errmsg());
            goto done;
        }
        double rate = 0;
        const double *dz = N_VGetArrayPointer(zp);
        for (size_t i = 0; i < ncell; i++) rate = fmax(rate, fabs(dz[2 * i]));
        steady = rate * t < 1e-9;
    }
    if (!steady) {
        rc = GV_FAIL(GV_ECONV, "the relaxation reached no steady state by t = %g s", t);
        goto done;
    }
    IDAGetNumSteps(mem, &st->ida_steps);
    st->t_steady = t;
    /* the same discrete problem, steady, on KINSOL from IDA's end state */
    N_Vector zk = N_VClone(z);
    if (!zk) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto done;
    }
    N_VScale(1.0, z, zk);
    rc = steady_solve(&x, ctx, zk, &st->kinsol_iters, 1e-11);
    if (!rc) {
        const double *a = N_VGetArrayPointer(z), *b = N_VGetArrayPointer(zk);
        double d = 0;
        for (size_t i = 0; i < ncell; i++) d = fmax(d, fabs(a[2 * i] - b[2 * i]));
        st->ida_vs_kinsol = d;
        store(&x, b, st);
    }
    N_VDestroy(zk);
done:
    if (mem) IDAFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (z) N_VDestroy(z);
    if (zp) N_VDestroy(zp);
    if (id) N_VDestroy(id);
    if (ctx) SUNContext_Free(&ctx);
    free(x.q);
    if (rc) haff_relax_free(st);
    return rc;
}

int haff_relax_steady(const haff_closure *cl, const void *par, haff_relax_state *st)
{
    relax_ctx x = {cl, par, st, 1, malloc((st->ncell + 1) * sizeof(double))};
    SUNContext ctx = NULL;
    int rc = GV_OK;
    if (!x.q || SUNContext_Create(NULL, &ctx)) {
        free(x.q);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    N_Vector z = N_VNew_Serial((sunindextype)(2 * st->ncell), ctx);
    if (!z) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
        goto done;
    }
    double *zz = N_VGetArrayPointer(z);
    for (size_t i = 0; i < st->ncell; i++) {
        zz[2 * i] = st->lnT[i];
        zz[2 * i + 1] = log(st->phi[i]);
    }
    x.q_ref = fabs(cl->mol->wall(par, zz[0], exp(zz[1])));
    if (!(x.q_ref > 0)) x.q_ref = 1;
    long it = 0;
    rc = steady_solve(&x, ctx, z, &it, 1e-11);
    st->kinsol_iters = it;
    if (!rc) store(&x, zz, st);
    N_VDestroy(z);
done:
    if (ctx) SUNContext_Free(&ctx);
    free(x.q);
    return rc;
}

void haff_relax_to_bvp(const haff_closure *cl, const void *par, const haff_relax_state *st,
                       const double *mesh, size_t n, double *Y)
{
    const size_t nc = st->ncell;
    for (size_t j = 0; j < n; j++) {
        double c = mesh[j], lnT, phi, q;
        /* the state: linear in c between centres (constant beyond them) */
        size_t i = 0;
        while (i + 1 < nc && st->c[i + 1] < c) i++;
        if (c <= st->c[0]) {
            lnT = st->lnT[0];
            phi = st->phi[0];
        } else if (i + 1 >= nc) {
            lnT = st->lnT[nc - 1];
            phi = st->phi[nc - 1];
        } else {
            double w = (c - st->c[i]) / (st->c[i + 1] - st->c[i]);
            lnT = (1 - w) * st->lnT[i] + w * st->lnT[i + 1];
            phi = exp((1 - w) * log(st->phi[i]) + w * log(st->phi[i + 1]));
        }
        /* the flux: linear between faces */
        size_t f = 0;
        while (f + 1 < nc && st->face[f + 1] < c) f++;
        double w = (c - st->face[f]) / (st->face[f + 1] - st->face[f]);
        if (w < 0) w = 0;
        if (w > 1) w = 1;
        q = (1 - w) * st->q[f] + w * st->q[f + 1];
        cl->mol->to_Y(par, c, lnT, phi, q, Y + j * (size_t)cl->nvar);
    }
}
