/* bvp_collocation.c: Gauss-Legendre collocation on KINSOL with a band Jacobian (see bvp_collocation.h). */
#include "bvp_collocation.h"
#include "gv_error.h"
#include "gv_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_integration.h>
#include <gsl/gsl_linalg.h>

#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

struct haff_bvp {
    const haff_closure *cl;
    const void *par; /* closure parameters of the solve in progress */
    size_t nodes, n; /* mesh points, unknowns */
    int k, nv, nb;
    double c[HAFF_BVP_MAXSTAGES], w[HAFF_BVP_MAXSTAGES];
    double a[HAFF_BVP_MAXSTAGES * HAFF_BVP_MAXSTAGES];
    /* dense output: beta_m(tau) = sum_{q=1..k} bpoly[m*k + q-1] tau^q */
    double bpoly[HAFF_BVP_MAXSTAGES * HAFF_BVP_MAXSTAGES];
    double *mesh;   /* nodes */
    double *ujac;   /* the iterate at which jall was last evaluated: n */
    double *utmp;   /* scratch iterate: n */
    double *ynode;  /* node values copied out after a solve */
    double *fstage; /* f at the stages after a solve, for dense output */
    double *jall;   /* df/dY at all stages at the last setup: (nodes-1)*k*nv*nv */
    double *mlu;    /* LU factors of the stage matrices M_j: (nodes-1)*(k nv)^2 */
    int *piv;       /* their pivots: (nodes-1)*k*nv */
    double *pst;    /* M_j^-1 r_j during a solve: (nodes-1)*k*nv */
    double *pmat;   /* P_j = M_j^-1 E: (nodes-1)*k*nv*nv */
    SUNContext ctx;
    N_Vector u, scale;
    N_Vector fres; /* the residual at a near-floor stop (run_kinsol) */
    SUNLinearSolver LS; /* the condensing solver below */
    N_Vector xr, br;    /* reduced (node-only) system */
    SUNMatrix Jr;
    SUNLinearSolver LSr;
    void *kmem;
    int solved; /* u, ynode and fstage hold a converged solution */
};

/* Offsets in the unknown vector: node j, and stage s of interval j. */
static size_t off_node(const haff_bvp *b, size_t j)
{
    return j * (size_t)((b->k + 1) * b->nv);
}

static size_t off_stage(const haff_bvp *b, size_t j, int s)
{
    return off_node(b, j) + (size_t)((s + 1) * b->nv);
}

/* Solve M x = r for k right-hand sides r (the rows of R, k x k) with one LU of the k x k
 * matrix M (row-major, GSL); the solutions are the rows of X. */
static int solve_small(int k, const double *M, const double *R, double *X, const char *what)
{
    gsl_matrix *V = gsl_matrix_alloc((size_t)k, (size_t)k);
    gsl_vector *rhs = gsl_vector_alloc((size_t)k), *sol = gsl_vector_alloc((size_t)k);
    gsl_permutation *perm = gsl_permutation_alloc((size_t)k);
    int rc = GV_OK, sgn;
    if (!V || !rhs || !sol || !perm) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory for the %s", what);
        goto done;
    }
    for (int i = 0; i < k; i++)
        for (int j = 0; j < k; j++) gsl_matrix_set(V, (size_t)i, (size_t)j, M[i * k + j]);
    if (gsl_linalg_LU_decomp(V, perm, &sgn)) {
        rc = GV_FAIL(GV_ELIB, "LU of the Vandermonde matrix of the %s failed", what);
        goto done;
    }
    for (int r = 0; r < k; r++) {
        for (int i = 0; i < k; i++) gsl_vector_set(rhs, (size_t)i, R[r * k + i]);
        if (gsl_linalg_LU_solve(V, perm, rhs, sol)) {
            rc = GV_FAIL(GV_ELIB, "solve for the %s failed", what);
            goto done;
        }
        for (int i = 0; i < k; i++) X[r * k + i] = gsl_vector_get(sol, (size_t)i);
    }
done:
    gsl_matrix_free(V);
    gsl_vector_free(rhs);
    gsl_vector_free(sol);
    gsl_permutation_free(perm);
    return rc;
}

int haff_gauss_collocation(int k, double *c, double *w, double *a)
{
    if (k < 1 || k > HAFF_BVP_MAXSTAGES)
        return GV_FAIL(GV_EINVAL, "collocation stages = %d: expected 1..%d", k, HAFF_BVP_MAXSTAGES);
    gsl_integration_glfixed_table *t = gsl_integration_glfixed_table_alloc((size_t)k);
    if (!t) return GV_FAIL(GV_ENOMEM, "out of memory for Gauss-Legendre table");
    for (int i = 0; i < k; i++) {
        double xi, wi;
        gsl_integration_glfixed_point(0.0, 1.0, (size_t)i, &xi, &wi, t);
        c[i] = xi;
        w[i] = wi;
    }
    gsl_integration_glfixed_table_free(t);
    /* a_{sm} = integral_0^{c_s} L_m(tau) dtau with L_m the Lagrange basis on the c's.
     * Equivalently sum_m a_{sm} c_m^{q-1} = c_s^q / q for q = 1..k (exact for polynomials of
     * degree k-1): the transposed Vandermonde system, one right-hand side per row s. */
    double V[HAFF_BVP_MAXSTAGES * HAFF_BVP_MAXSTAGES], R[HAFF_BVP_MAXSTAGES * HAFF_BVP_MAXSTAGES];
    for (int q = 0; q < k; q++)
        for (int m = 0; m < k; m++) V[q * k + m] = pow(c[m], q);
    for (int s = 0; s < k; s++)
        for (int q = 0; q < k; q++) R[s * k + q] = pow(c[s], q + 1) / (q + 1);
    return solve_small(k, V, R, a, "collocation coefficients");
}

/* KINSOL error messages are recorded, not printed: the caller reports failures. */
static void kinsol_err(int code, const char *module, const char *function, char *msg, void *data)
{
    (void)data;
    GV_FAIL(GV_ECONV, "%s %s (%d): %s", module, function, code, msg);
}

/* Evaluate f and df/dY at the k stages of interval j from the unknown vector u, into the
 * interval's slots of fstage and jall. */
static int eval_stages(haff_bvp *b, const double *u, size_t j)
{
    double h = b->mesh[j + 1] - b->mesh[j];
    double *fj = b->fstage + j * (size_t)(b->k * b->nv);
    for (int s = 0; s < b->k; s++) {
        double y = b->mesh[j] + b->c[s] * h;
        int r = b->cl->rhs(b->par, y, u + off_stage(b, j, s), fj + s * b->nv,
                           b->jall + (j * (size_t)b->k + (size_t)s) * (size_t)(b->nv * b->nv));
        if (r) return r;
    }
    return 0;
}

/* The collocation rows of interval j of an iterate z (nodes and stages laid out as u) whose
 * stage slopes are fst (k nv values): stage rows U_s - Y_j - h sum_m a_sm fst_m and the
 * continuity rows Y_{j+1} - Y_j - h sum_s b_s fst_s, into R. The residual passes f at the
 * stages, the Jacobian-vector product J_m v_U (the rows are linear in the slopes). */
static void colloc_rows(const haff_bvp *b, size_t j, const double *z, const double *fst, double *R)
{
    const int k = b->k, nv = b->nv;
    double h = b->mesh[j + 1] - b->mesh[j];
    const double *Yj = z + off_node(b, j), *Yn = z + off_node(b, j + 1);
    for (int s = 0; s < k; s++) {
        const double *U = z + off_stage(b, j, s), *as = b->a + s * k;
        if (nv == 2) { /* both components in one pass (same sums, same order) */
            double a0 = 0, a1 = 0;
            for (int m = 0; m < k; m++) {
                a0 += as[m] * fst[2 * m];
                a1 += as[m] * fst[2 * m + 1];
            }
            R[2 * s] = U[0] - Yj[0] - h * a0;
            R[2 * s + 1] = U[1] - Yj[1] - h * a1;
            continue;
        }
        for (int i = 0; i < nv; i++) {
            double acc = 0;
            for (int m = 0; m < k; m++) acc += as[m] * fst[m * nv + i];
            R[s * nv + i] = U[i] - Yj[i] - h * acc;
        }
    }
    for (int i = 0; i < nv; i++) {
        double acc = 0;
        for (int s = 0; s < k; s++) acc += b->w[s] * fst[s * nv + i];
        R[k * nv + i] = Yn[i] - Yj[i] - h * acc;
    }
}

/* KINSOL system function: collocation and boundary residuals. */
static int residual(N_Vector uv, N_Vector fv, void *data)
{
    haff_bvp *b = data;
    const double *u = N_VGetArrayPointer(uv);
    double *F = N_VGetArrayPointer(fv);
    const int k = b->k, nv = b->nv, nb = b->nb;
    double jdummy[HAFF_BVP_MAXVAR * HAFF_BVP_MAXVAR];
    int r = b->cl->bc(b->par, 0, u, F, jdummy);
    if (r) return r;
    for (size_t j = 0; j + 1 < b->nodes; j++) {
        if ((r = eval_stages(b, u, j))) return r;
        colloc_rows(b, j, u, b->fstage + j * (size_t)(k * nv), F + (size_t)nb + off_node(b, j));
    }
    /* jall now holds the stage Jacobians at u: ls_setup reuses them when KINSOL sets up at
     * the iterate it last evaluated (it always has so far, but this is checked, not assumed) */
    memcpy(b->ujac, u, b->n * sizeof *u);
    return b->cl->bc(b->par, 1, u + off_node(b, b->nodes - 1),
                     F + (size_t)nb + off_node(b, b->nodes - 1), jdummy);
}

#if defined(__GNUC__)
#define HAFF_INLINE static inline __attribute__((always_inline))
#else
#define HAFF_INLINE static inline
#endif

/* Dense LU with partial pivoting of the n x n matrix A in place, stored column-major
 * (A[c*n + r] is row r, column c) so that every inner loop is a contiguous axpy that the
 * compiler can vectorise without reassociating sums. The diagonal of U is stored as its
 * reciprocal; piv gets the row interchanges (applied to whole rows, LAPACK style). Returns 0,
 * or 1 if A is singular to working precision. */
HAFF_INLINE int lu_factor(double *A, int n, int *piv)
{
    for (int c = 0; c < n; c++) {
        double *col = A + c * n;
        int p = c;
        double best = fabs(col[c]);
        for (int r = c + 1; r < n; r++)
            if (fabs(col[r]) > best) best = fabs(col[r]), p = r;
        piv[c] = p;
        if (best == 0) return 1;
        if (p != c)
            for (int q = 0; q < n; q++) {
                double t = A[q * n + c];
                A[q * n + c] = A[q * n + p];
                A[q * n + p] = t;
            }
        double inv = 1.0 / col[c];
        col[c] = inv;
        for (int r = c + 1; r < n; r++) col[r] *= inv;
        for (int q = c + 1; q < n; q++) {
            double *cq = A + q * n, f = cq[c];
            if (f != 0)
                for (int r = c + 1; r < n; r++) cq[r] -= col[r] * f;
        }
    }
    return 0;
}

/* Solve with the factors of lu_factor(); x holds the right-hand side on entry. */
HAFF_INLINE void lu_solve(const double *LU, int n, const int *piv, double *x)
{
    for (int c = 0; c < n; c++)
        if (piv[c] != c) {
            double t = x[c];
            x[c] = x[piv[c]];
            x[piv[c]] = t;
        }
    for (int c = 0; c < n; c++) {
        const double *col = LU + c * n, xc = x[c];
        if (xc != 0)
            for (int r = c + 1; r < n; r++) x[r] -= col[r] * xc;
    }
    for (int c = n - 1; c >= 0; c--) {
        const double *col = LU + c * n, xc = x[c] *= col[c];
        for (int r = 0; r < c; r++) x[r] -= col[r] * xc;
    }
}

/* Calls with a compile-time n for the common stage-system sizes, so the compiler can unroll
 * the small loops (README Notes 14.4); any other n takes the generic path. */
static int lu_factor_n(double *A, int n, int *piv)
{
    switch (n) {
    case 8: return lu_factor(A, 8, piv);
    case 10: return lu_factor(A, 10, piv);
    case 12: return lu_factor(A, 12, piv);
    default: return lu_factor(A, n, piv);
    }
}

/* lu_solve() with a compile-time n for the common sizes (see lu_factor_n). */
static void lu_solve_n(const double *LU, int n, const int *piv, double *x)
{
    switch (n) {
    case 8: lu_solve(LU, 8, piv, x); break;
    case 10: lu_solve(LU, 10, piv, x); break;
    case 12: lu_solve(LU, 12, piv, x); break;
    default: lu_solve(LU, n, piv, x); break;
    }
}

/* The Newton matrix has, per interval j, stage rows  M_j dU_j - E dY_j = r_j  with
 * M_j[(s,i),(m,q)] = delta_sm delta_iq - h a_sm J_m[i][q] and E = (I, ..., I)^T, and continuity
 * rows  dY_{j+1} - dY_j - h sum_s b_s J_s dU_{j,s} = c_j. Eliminating the stages interval by
 * interval (condensation, as in COLSYS: Ascher, Christiansen & Russell, Math. Comp. 33 (1979))
 * leaves  dY_{j+1} - G_j dY_j = q_j  with  G_j = I + h sum_s b_s J_s P_{j,s},  P_j = M_j^-1 E,
 * q_j = c_j + h sum_s b_s J_s (M_j^-1 r_j)_s, plus the boundary rows: a band system of
 * nvar (N+1) unknowns with bandwidths below 2 nvar. setup() factors it at the current iterate,
 * solve() eliminates, solves and back-substitutes. KINSOL sees an exact linear solver. */
static int ls_setup(SUNLinearSolver LS, SUNMatrix A)
{
    (void)A;
    haff_bvp *b = LS->content;
    const double *u = N_VGetArrayPointer(b->u);
    const int k = b->k, nv = b->nv, nb = b->nb, ns = k * nv;
    double res[HAFF_BVP_MAXVAR], dres[HAFF_BVP_MAXVAR * HAFF_BVP_MAXVAR];
    int fresh = memcmp(b->ujac, u, b->n * sizeof *u) == 0;
    if (!fresh) b->ujac[0] = NAN; /* fstage and jall are being overwritten below */
    SUNMatZero(b->Jr);
    int r = b->cl->bc(b->par, 0, u, res, dres);
    if (r) return r;
    for (int i = 0; i < nb; i++)
        for (int q = 0; q < nv; q++) SM_ELEMENT_B(b->Jr, i, q) = dres[i * nv + q];
    for (size_t j = 0; j + 1 < b->nodes; j++) {
        double h = b->mesh[j + 1] - b->mesh[j];
        double *Jst = b->jall + j * (size_t)(k * nv * nv);
        double *M = b->mlu + j * (size_t)(ns * ns);
        int *piv = b->piv + j * (size_t)ns;
        if (!fresh && (r = eval_stages(b, u, j))) return r;
        /* M = I - h (A (x) I) diag(J_m), block (s, m) = -h a_sm J_m; nvar = 2 (every closure
         * so far) spelled out, which halves the cost of this loop nest */
        for (int s = 0; s < k; s++)
            for (int m = 0; m < k; m++) {
                const double ha = -h * b->a[s * k + m], *Jm = Jst + m * nv * nv;
                double *blk = M + m * nv * ns + s * nv; /* column-major: (row, col) at col*ns+row */
                if (nv == 2) {
                    blk[0] = ha * Jm[0];
                    blk[1] = ha * Jm[2];
                    blk[ns] = ha * Jm[1];
                    blk[ns + 1] = ha * Jm[3];
                } else {
                    for (int i = 0; i < nv; i++)
                        for (int q = 0; q < nv; q++) blk[q * ns + i] = ha * Jm[i * nv + q];
                }
            }
        for (int e = 0; e < ns; e++) M[e * ns + e] += 1.0;
        if (lu_factor_n(M, ns, piv)) return 1;
        /* P = M^-1 E, column by column; G = I + h sum_s b_s J_s P_s */
        double *P = b->pmat + j * (size_t)(ns * nv);
        for (int q = 0; q < nv; q++) {
            double col[HAFF_BVP_MAXSTAGES * HAFF_BVP_MAXVAR];
            for (int s = 0; s < k; s++)
                for (int i = 0; i < nv; i++) col[s * nv + i] = i == q ? 1.0 : 0.0;
            lu_solve_n(M, ns, piv, col);
            for (int e = 0; e < ns; e++) P[e * nv + q] = col[e];
        }
        sunindextype row0 = (sunindextype)((size_t)nb + j * (size_t)nv);
        sunindextype c0 = (sunindextype)(j * (size_t)nv);
        for (int i = 0; i < nv; i++) {
            for (int q = 0; q < nv; q++) {
                double g = i == q ? 1.0 : 0.0;
                for (int s = 0; s < k; s++) {
                    double acc = 0;
                    for (int e = 0; e < nv; e++)
                        acc += Jst[s * nv * nv + i * nv + e] * P[(s * nv + e) * nv + q];
                    g += h * b->w[s] * acc;
                }
                SM_ELEMENT_B(b->Jr, row0 + i, c0 + q) = -g;
            }
            SM_ELEMENT_B(b->Jr, row0 + i, c0 + nv + i) = 1.0;
        }
    }
    if (!fresh) memcpy(b->ujac, u, b->n * sizeof *u);
    size_t last = b->nodes - 1;
    r = b->cl->bc(b->par, 1, u + off_node(b, last), res, dres);
    if (r) return r;
    sunindextype row0 = (sunindextype)((size_t)nb + last * (size_t)nv);
    sunindextype c0 = (sunindextype)(last * (size_t)nv);
    for (int i = 0; i < nv - nb; i++)
        for (int q = 0; q < nv; q++) SM_ELEMENT_B(b->Jr, row0 + i, c0 + q) = dres[i * nv + q];
    return SUNLinSolSetup(b->LSr, b->Jr) ? 1 : 0;
}

/* Solve J x = b with the factors of ls_setup(): eliminate the stages of every interval,
 * solve the node system, back-substitute the stages. Exact, so tol is not used. */
static int ls_solve(SUNLinearSolver LS, SUNMatrix A, N_Vector xv, N_Vector bv, realtype tol)
{
    (void)A;
    (void)tol;
    haff_bvp *b = LS->content;
    const int k = b->k, nv = b->nv, nb = b->nb, ns = k * nv;
    const double *rhs = N_VGetArrayPointer(bv);
    double *x = N_VGetArrayPointer(xv), *br = N_VGetArrayPointer(b->br);
    for (int i = 0; i < nb; i++) br[i] = rhs[i];
    for (size_t j = 0; j + 1 < b->nodes; j++) {
        double h = b->mesh[j + 1] - b->mesh[j];
        const double *R = rhs + (size_t)nb + off_node(b, j);
        double *p = b->pst + j * (size_t)ns;
        const double *Jst = b->jall + j * (size_t)(k * nv * nv);
        for (int e = 0; e < ns; e++) p[e] = R[e];
        lu_solve_n(b->mlu + j * (size_t)(ns * ns), ns, b->piv + j * (size_t)ns, p);
        for (int i = 0; i < nv; i++) {
            double acc = R[ns + i];
            for (int s = 0; s < k; s++) {
                double t = 0;
                for (int e = 0; e < nv; e++) t += Jst[s * nv * nv + i * nv + e] * p[s * nv + e];
                acc += h * b->w[s] * t;
            }
            br[(size_t)nb + j * (size_t)nv + (size_t)i] = acc;
        }
    }
    size_t last = b->nodes - 1;
    for (int i = 0; i < nv - nb; i++)
        br[(size_t)nb + last * (size_t)nv + (size_t)i] =
            rhs[(size_t)nb + off_node(b, last) + (size_t)i];
    if (SUNLinSolSolve(b->LSr, b->Jr, b->xr, b->br, 0.0)) return 1;
    const double *yr = N_VGetArrayPointer(b->xr);
    /* back-substitution: dU_j = p_j + P_j dY_j */
    for (size_t j = 0; j < b->nodes; j++)
        for (int i = 0; i < nv; i++) x[off_node(b, j) + (size_t)i] = yr[j * (size_t)nv + (size_t)i];
    for (size_t j = 0; j + 1 < b->nodes; j++) {
        const double *p = b->pst + j * (size_t)ns, *P = b->pmat + j * (size_t)(ns * nv);
        const double *dY = yr + j * (size_t)nv;
        for (int s = 0; s < k; s++)
            for (int i = 0; i < nv; i++) {
                int e = s * nv + i;
                double acc = p[e];
                for (int q = 0; q < nv; q++) acc += P[e * nv + q] * dY[q];
                x[off_stage(b, j, s) + (size_t)i] = acc;
            }
    }
    return 0;
}

/* J v, exactly, for KINSOL's global strategy (it needs |J p| after each linear solve; without
 * this it differences the residual, one extra residual evaluation per Newton iteration):
 *   bottom rows   dres_0 v_Y0
 *   stage rows    v_U(j,s) - v_Y(j) - h sum_m a_sm J_m v_U(j,m)
 *   continuity    v_Y(j+1) - v_Y(j) - h sum_s b_s J_s v_U(j,s)
 *   top rows      dres_N v_YN
 * with the stage Jacobians J_m at u (those of the last residual evaluation when it was at u,
 * which it is after every KINSOL step; re-evaluated otherwise). */
static int kinsol_jtimes(N_Vector vv, N_Vector Jvv, N_Vector uv, booleantype *new_u, void *data)
{
    haff_bvp *b = data;
    (void)new_u;
    const double *u = N_VGetArrayPointer(uv), *v = N_VGetArrayPointer(vv);
    double *Jv = N_VGetArrayPointer(Jvv);
    const int k = b->k, nv = b->nv, nb = b->nb;
    double res[HAFF_BVP_MAXVAR], dres[HAFF_BVP_MAXVAR * HAFF_BVP_MAXVAR];
    if (memcmp(b->ujac, u, b->n * sizeof *u) != 0) {
        for (size_t j = 0; j + 1 < b->nodes; j++)
            if (eval_stages(b, u, j)) return 1;
        memcpy(b->ujac, u, b->n * sizeof *u);
    }
    if (b->cl->bc(b->par, 0, u, res, dres)) return 1;
    for (int i = 0; i < nb; i++) {
        double acc = 0;
        for (int q = 0; q < nv; q++) acc += dres[i * nv + q] * v[q];
        Jv[i] = acc;
    }
    for (size_t j = 0; j + 1 < b->nodes; j++) {
        const double *Jst = b->jall + j * (size_t)(k * nv * nv);
        double Jvs[HAFF_BVP_MAXSTAGES * HAFF_BVP_MAXVAR]; /* J_m v_U(j,m) */
        for (int m = 0; m < k; m++) {
            const double *vU = v + off_stage(b, j, m), *Jm = Jst + m * nv * nv;
            for (int i = 0; i < nv; i++) {
                double acc = 0;
                for (int q = 0; q < nv; q++) acc += Jm[i * nv + q] * vU[q];
                Jvs[m * nv + i] = acc;
            }
        }
        colloc_rows(b, j, v, Jvs, Jv + (size_t)nb + off_node(b, j));
    }
    size_t last = b->nodes - 1;
    if (b->cl->bc(b->par, 1, u + off_node(b, last), res, dres)) return 1;
    for (int i = 0; i < nv - nb; i++) {
        double acc = 0;
        for (int q = 0; q < nv; q++) acc += dres[i * nv + q] * v[off_node(b, last) + (size_t)q];
        Jv[(size_t)nb + off_node(b, last) + (size_t)i] = acc;
    }
    return 0;
}

/* The remaining SUNLinearSolver operations: KINSOL asks for them; there is nothing to set. */
static SUNLinearSolver_Type ls_gettype(SUNLinearSolver LS)
{
    (void)LS;
    return SUNLINEARSOLVER_ITERATIVE; /* no matrix for KINSOL to build: we own the Jacobian */
}

static SUNLinearSolver_ID ls_getid(SUNLinearSolver LS)
{
    (void)LS;
    return SUNLINEARSOLVER_CUSTOM;
}

static int ls_numiters(SUNLinearSolver LS)
{
    (void)LS;
    return 1;
}

static realtype ls_resnorm(SUNLinearSolver LS)
{
    (void)LS;
    return 0.0;
}

static int ls_set_atimes(SUNLinearSolver LS, void *data, SUNATimesFn f)
{
    (void)LS;
    (void)data;
    (void)f;
    return 0;
}

static int ls_set_prec(SUNLinearSolver LS, void *data, SUNPSetupFn s, SUNPSolveFn f)
{
    (void)LS;
    (void)data;
    (void)s;
    (void)f;
    return 0;
}

static int ls_set_scaling(SUNLinearSolver LS, N_Vector s1, N_Vector s2)
{
    (void)LS;
    (void)s1;
    (void)s2;
    return 0;
}

static int ls_free(SUNLinearSolver LS)
{
    SUNLinSolFreeEmpty(LS);
    return 0;
}

/* KINSOL calls the linear solver's setup only when a preconditioner setup exists: these
 * no-ops switch that on (the real work is ls_setup above). */
static int kinsol_psetup(N_Vector u, N_Vector us, N_Vector f, N_Vector fs, void *data)
{
    (void)u, (void)us, (void)f, (void)fs, (void)data;
    return 0;
}

/* The matching no-op preconditioner solve (never called: the solver is exact). */
static int kinsol_psolve(N_Vector u, N_Vector us, N_Vector f, N_Vector fs, N_Vector v, void *data)
{
    (void)u, (void)us, (void)f, (void)fs, (void)v, (void)data;
    return 0;
}

/* The dense-output polynomials beta_m(tau) = int_0^tau L_m (degree k, beta_m(0) = 0) in
 * monomial form: beta_m(c_s) = a_sm, so the coefficients solve the Vandermonde system
 * sum_q B_mq c_s^q = a_sm (q, s = 1..k). */
static int dense_coefficients(haff_bvp *b)
{
    const int k = b->k;
    double V[HAFF_BVP_MAXSTAGES * HAFF_BVP_MAXSTAGES], R[HAFF_BVP_MAXSTAGES * HAFF_BVP_MAXSTAGES];
    for (int st = 0; st < k; st++)
        for (int q = 0; q < k; q++) V[st * k + q] = pow(b->c[st], q + 1);
    for (int m = 0; m < k; m++)
        for (int st = 0; st < k; st++) R[m * k + st] = b->a[st * k + m];
    return solve_small(k, V, R, b->bpoly, "dense-output coefficients");
}

/* One allocation sequence with one cleanup path (a little over 80 lines). */
haff_bvp *haff_bvp_alloc(const haff_closure *c, size_t nodes, int stages)
{
    if (!c || c->nvar < 1 || c->nvar > HAFF_BVP_MAXVAR || c->nbottom < 0 || c->nbottom > c->nvar) {
        GV_FAIL(GV_EINTERNAL, "bad closure table");
        return NULL;
    }
    if (nodes < 2) {
        GV_FAIL(GV_EINVAL, "points = %zu: the mesh needs at least 2 points", nodes);
        return NULL;
    }
    haff_bvp *b = calloc(1, sizeof *b);
    if (!b) goto nomem;
    b->cl = c;
    b->nodes = nodes;
    b->k = stages;
    b->nv = c->nvar;
    b->nb = c->nbottom;
    if (haff_gauss_collocation(stages, b->c, b->w, b->a)) goto fail;
    if (dense_coefficients(b)) goto fail;
    b->n = off_node(b, nodes - 1) + (size_t)b->nv;
    size_t nint = nodes - 1, ns = (size_t)(stages * b->nv), nv = (size_t)b->nv;
    b->mesh = malloc(nodes * sizeof *b->mesh);
    b->ujac = malloc(b->n * sizeof *b->ujac);
    if (b->ujac) memset(b->ujac, 0xff, b->n * sizeof *b->ujac); /* NaNs: matches no iterate */
    b->utmp = malloc(b->n * sizeof *b->utmp);
    b->ynode = malloc(nodes * nv * sizeof *b->ynode);
    b->fstage = malloc(nint * ns * sizeof *b->fstage);
    b->jall = malloc(nint * ns * nv * sizeof *b->jall);
    b->mlu = malloc(nint * ns * ns * sizeof *b->mlu);
    b->piv = malloc(nint * ns * sizeof *b->piv);
    b->pst = malloc(nint * ns * sizeof *b->pst);
    b->pmat = malloc(nint * ns * nv * sizeof *b->pmat);
    if (!b->pmat || !b->utmp || !b->fstage || !b->mesh || !b->ujac || !b->ynode || !b->jall || !b->mlu ||
        !b->piv || !b->pst)
        goto nomem;
    if (SUNContext_Create(NULL, &b->ctx)) goto libfail;
    b->u = N_VNew_Serial((sunindextype)b->n, b->ctx);
    b->fres = N_VNew_Serial((sunindextype)b->n, b->ctx);
    b->scale = N_VNew_Serial((sunindextype)b->n, b->ctx);
    sunindextype nr = (sunindextype)(nodes * nv);
    b->xr = N_VNew_Serial(nr, b->ctx);
    b->br = N_VNew_Serial(nr, b->ctx);
    if (!b->u || !b->fres || !b->scale || !b->xr || !b->br) goto libfail;
    N_VConst(1.0, b->scale);
    sunindextype ml = b->nb + b->nv - 1, mu = 2 * b->nv - 1 - b->nb;
    if (mu < b->nv - 1) mu = b->nv - 1;
    b->Jr = SUNBandMatrix(nr, mu, ml, b->ctx);
    if (!b->Jr) goto libfail;
    b->LSr = SUNLinSol_Band(b->xr, b->Jr, b->ctx);
    if (!b->LSr || SUNLinSolInitialize(b->LSr)) goto libfail;
    b->LS = SUNLinSolNewEmpty(b->ctx);
    if (!b->LS) goto libfail;
    b->LS->content = b;
    b->LS->ops->gettype = ls_gettype;
    b->LS->ops->getid = ls_getid;
    b->LS->ops->setatimes = ls_set_atimes;
    b->LS->ops->setpreconditioner = ls_set_prec;
    b->LS->ops->setscalingvectors = ls_set_scaling;
    b->LS->ops->setup = ls_setup;
    b->LS->ops->solve = ls_solve;
    b->LS->ops->numiters = ls_numiters;
    b->LS->ops->resnorm = ls_resnorm;
    b->LS->ops->free = ls_free;
    b->kmem = KINCreate(b->ctx);
    if (!b->kmem) goto libfail;
    if (KINInit(b->kmem, residual, b->u) || KINSetUserData(b->kmem, b) ||
        KINSetErrHandlerFn(b->kmem, kinsol_err, NULL) || KINSetLinearSolver(b->kmem, b->LS, NULL) ||
        KINSetPreconditioner(b->kmem, kinsol_psetup, kinsol_psolve) ||
        KINSetJacTimesVecFn(b->kmem, kinsol_jtimes) || KINSetMaxSetupCalls(b->kmem, 1) ||
        KINSetNumMaxIters(b->kmem, 200) || KINSetScaledStepTol(b->kmem, 1e-14))
        goto libfail;
    return b;
nomem:
    GV_FAIL(GV_ENOMEM, "out of memory for a BVP workspace of %zu points", nodes);
    goto fail;
libfail:
    GV_FAIL(GV_ELIB, "SUNDIALS allocation/setup failed for a BVP of %zu points", nodes);
fail:
    haff_bvp_free(b);
    return NULL;
}

void haff_bvp_free(haff_bvp *b)
{
    if (!b) return;
    if (b->kmem) KINFree(&b->kmem);
    if (b->LS) SUNLinSolFree(b->LS);
    if (b->LSr) SUNLinSolFree(b->LSr);
    if (b->Jr) SUNMatDestroy(b->Jr);
    if (b->u) N_VDestroy(b->u);
    if (b->fres) N_VDestroy(b->fres);
    if (b->scale) N_VDestroy(b->scale);
    if (b->xr) N_VDestroy(b->xr);
    if (b->br) N_VDestroy(b->br);
    if (b->ctx) SUNContext_Free(&b->ctx);
    free(b->mesh);
    free(b->ujac);
    free(b->utmp);
    free(b->ynode);
    free(b->fstage);
    free(b->jall);
    free(b->mlu);
    free(b->piv);
    free(b->pst);
    free(b->pmat);
    free(b);
}

/* Check and store the mesh and the parameters of a solve. */
static int set_problem(haff_bvp *b, const void *par, const double *mesh)
{
    for (size_t j = 0; j + 1 < b->nodes; j++)
        if (!(mesh[j + 1] > mesh[j]))
            return GV_FAIL(GV_EINVAL, "BVP mesh is not increasing at point %zu", j);
    if (mesh != b->mesh) memcpy(b->mesh, mesh, b->nodes * sizeof *mesh);
    b->par = par;
    return GV_OK;
}

/* KINSOL from the initial iterate in b->u; node values and stage f kept for dense output. */
static int run_kinsol(haff_bvp *b, double tol, haff_bvp_stats *st)
{
    const int nv = b->nv;
    double *u = N_VGetArrayPointer(b->u);
    /* A Newton step may be as long as the problem needs: the default cap (1000 |u0|) stops
     * cold starts far from the solution. */
    double unorm = N_VMaxNorm(b->u);
    int set = KINSetMaxNewtonStep(b->kmem, 1e8 * (1.0 + unorm));
    if (set == KIN_SUCCESS) set = KINSetFuncNormTol(b->kmem, tol);
    if (set != KIN_SUCCESS)
        return GV_FAIL(GV_ELIB, "KINSOL refused its step cap or tolerance (tol %.3g): flag %d",
                       tol, set);
    b->solved = 0;
    int flag = KINSol(b->kmem, b->u, KIN_LINESEARCH, b->scale, b->scale);
    if (st) {
        memset(st, 0, sizeof *st);
        KINGetNumNonlinSolvIters(b->kmem, &st->newton_iters);
        KINGetNumFuncEvals(b->kmem, &st->fevals);
        KINGetFuncNorm(b->kmem, &st->fnorm);
        st->kinsol_flag = flag;
    }
    /* Success is a residual that meets tol. Near the rounding floor KINSOL may instead stop
     * because the Newton step no longer moves the iterate (KIN_STEP_LT_STPTOL, step below
     * 1e-14), because the line search finds no decrease (KIN_LINESEARCH_NONCONV) or at the
     * iteration cap: those are accepted only with a residual within 10 tol in the max norm
     * of KINSOL's own test (KINGetFuncNorm is the l2 norm, sqrt(rows) times larger for a
     * residual at rounding in every row), every other outcome is a failure. */
    double fnorm = 0;
    KINGetFuncNorm(b->kmem, &fnorm);
    int near_floor = flag == KIN_STEP_LT_STPTOL || flag == KIN_LINESEARCH_NONCONV ||
                     flag == KIN_MAXITER_REACHED;
    if (near_floor) {
        near_floor = !residual(b->u, b->fres, b) && N_VMaxNorm(b->fres) <= 10 * tol;
        if (near_floor) fnorm = N_VMaxNorm(b->fres);
    }
    if (!(flag == KIN_SUCCESS || flag == KIN_INITIAL_GUESS_OK || near_floor)) {
        char *name = KINGetReturnFlagName(flag);
        /* SUNDIALS 6 names some flags "NONE" */
        const char *what = flag == KIN_REPTD_SYSFUNC_ERR ? "KIN_REPTD_SYSFUNC_ERR (the closure "
                                                           "refused every shortened step)"
                           : flag == KIN_FIRST_SYSFUNC_ERR ? "KIN_FIRST_SYSFUNC_ERR (the closure "
                                                             "refused the initial iterate)"
                           : flag == KIN_SYSFUNC_FAIL      ? "KIN_SYSFUNC_FAIL"
                           : name                          ? name
                                                           : "?";
        int rc = GV_FAIL(GV_ECONV, "KINSOL failed on %zu points: %s (residual %.3g, tol %.3g)",
                         b->nodes, what, fnorm, tol);
        free(name);
        return rc;
    }
    for (size_t j = 0; j < b->nodes; j++)
        memcpy(b->ynode + j * (size_t)nv, u + off_node(b, j), (size_t)nv * sizeof *u);
    /* fstage (for dense output) holds f at the last residual evaluation: KINSOL's last one
     * is at the solution it returns, which is checked */
    if (memcmp(b->ujac, u, b->n * sizeof *u) != 0)
        for (size_t j = 0; j + 1 < b->nodes; j++)
            if (eval_stages(b, u, j))
                return GV_FAIL(GV_EINTERNAL, "closure failed at the converged solution");
    b->solved = 1;
    return GV_OK;
}

int haff_bvp_solve(haff_bvp *b, const void *par, const double *mesh, const double *Yguess,
                   double tol, haff_bvp_stats *st)
{
    const int nv = b->nv, k = b->k;
    int rc = set_problem(b, par, mesh);
    if (rc) return rc;
    double *u = N_VGetArrayPointer(b->u);
    for (size_t j = 0; j < b->nodes; j++) {
        if (Yguess)
            memcpy(u + off_node(b, j), Yguess + j * (size_t)nv, (size_t)nv * sizeof *u);
        else
            b->cl->guess(par, mesh[j], u + off_node(b, j));
    }
    /* stages: linear between the nodes, for the closure's guess too (evaluating the guess at
     * every stage costs time for no fewer Newton steps: README Notes 14.4) */
    for (size_t j = 0; j + 1 < b->nodes; j++)
        for (int s = 0; s < k; s++) {
            double *U = u + off_stage(b, j, s);
            const double *Y0 = u + off_node(b, j), *Y1 = u + off_node(b, j + 1);
            for (int i = 0; i < nv; i++) U[i] = Y0[i] + b->c[s] * (Y1[i] - Y0[i]);
        }
    return run_kinsol(b, tol, st);
}

int haff_bvp_resolve(haff_bvp *b, const void *par, const double *mesh, const haff_bvp *from,
                     double tol, haff_bvp_stats *st)
{
    if (!from->solved) return GV_FAIL(GV_EINTERNAL, "haff_bvp_resolve from an unsolved BVP");
    for (size_t j = 0; j + 1 < b->nodes; j++)
        if (!(mesh[j + 1] > mesh[j]))
            return GV_FAIL(GV_EINVAL, "BVP mesh is not increasing at point %zu", j);
    /* the dense output of `from` at the nodes and stages of the new mesh (into a scratch
     * vector first: from may be b itself, whose mesh and solution it reads) */
    int same = from == b && !memcmp(mesh, b->mesh, b->nodes * sizeof *mesh);
    if (!same) {
        double *u = b->utmp;
        for (size_t j = 0; j < b->nodes; j++) {
            haff_bvp_eval(from, mesh[j], u + off_node(b, j));
            if (j + 1 < b->nodes)
                for (int s = 0; s < b->k; s++)
                    haff_bvp_eval(from, mesh[j] + b->c[s] * (mesh[j + 1] - mesh[j]),
                                  u + off_stage(b, j, s));
        }
        memcpy(N_VGetArrayPointer(b->u), u, b->n * sizeof *u);
    }
    int rc = set_problem(b, par, mesh);
    if (rc) return rc;
    return run_kinsol(b, tol, st);
}

int haff_bvp_solve_from(haff_bvp *b, const void *par, const double *mesh,
                        void (*init)(void *ctx, size_t n, const double *c, double *Y), void *ctx,
                        double tol, haff_bvp_stats *st)
{
    int rc = set_problem(b, par, mesh);
    if (rc) return rc;
    /* the points in the order of the unknown vector (node j, then the stages of interval j),
     * whose nvar values per point are exactly that vector */
    size_t n = b->n / (size_t)b->nv, i = 0;
    double *c = malloc(n * sizeof *c);
    if (!c) return GV_FAIL(GV_ENOMEM, "out of memory");
    for (size_t j = 0; j < b->nodes; j++) {
        c[i++] = mesh[j];
        if (j + 1 < b->nodes)
            for (int s = 0; s < b->k; s++) c[i++] = mesh[j] + b->c[s] * (mesh[j + 1] - mesh[j]);
    }
    init(ctx, n, c, N_VGetArrayPointer(b->u));
    free(c);
    return run_kinsol(b, tol, st);
}

void haff_bvp_eval(const haff_bvp *b, double y, double *Y)
{
    const int k = b->k, nv = b->nv;
    size_t lo = gv_bracket(b->mesh, b->nodes, y);
    double h = b->mesh[lo + 1] - b->mesh[lo], tau = (y - b->mesh[lo]) / h;
    /* beta_m(tau) = int_0^tau L_m from its monomial coefficients (dense_coefficients) */
    double tp[HAFF_BVP_MAXSTAGES], beta[HAFF_BVP_MAXSTAGES];
    tp[0] = tau;
    for (int q = 1; q < k; q++) tp[q] = tp[q - 1] * tau;
    for (int m = 0; m < k; m++) {
        double acc = 0;
        for (int q = 0; q < k; q++) acc += b->bpoly[m * k + q] * tp[q];
        beta[m] = acc;
    }
    const double *Yj = b->ynode + lo * (size_t)nv, *F = b->fstage + lo * (size_t)(k * nv);
    for (int i = 0; i < nv; i++) {
        double acc = 0;
        for (int m = 0; m < k; m++) acc += beta[m] * F[m * nv + i];
        Y[i] = Yj[i] + h * acc;
    }
}

const double *haff_bvp_node_values(const haff_bvp *b)
{
    return b->ynode;
}

double haff_bvp_jtimes_error(haff_bvp *b, const void *par, const double *mesh, const double *Y)
{
    /* the iterate: Y at the nodes, stages interpolated linearly (any point of the domain) */
    if (haff_bvp_solve(b, par, mesh, Y, 1e300, NULL) != GV_OK) return NAN;
    N_Vector d = N_VClone(b->u), Jd = N_VClone(b->u), f0 = N_VClone(b->u), f1 = N_VClone(b->u);
    N_Vector u1 = N_VClone(b->u);
    double worst = NAN;
    if (d && Jd && f0 && f1 && u1) {
        double *dv = N_VGetArrayPointer(d);
        for (size_t i = 0; i < b->n; i++) dv[i] = sin(1.0 + 3.7 * (double)i); /* any direction */
        const double eps = 1e-7;
        N_VLinearSum(1.0, b->u, eps, d, u1);
        booleantype nu = SUNTRUE;
        if (!residual(b->u, f0, b) && !kinsol_jtimes(d, Jd, b->u, &nu, b) && !residual(u1, f1, b)) {
            const double *a = N_VGetArrayPointer(Jd), *p0 = N_VGetArrayPointer(f0),
                         *p1 = N_VGetArrayPointer(f1);
            double num = 0, den = 0;
            for (size_t i = 0; i < b->n; i++) {
                double fd = (p1[i] - p0[i]) / eps;
                num = fmax(num, fabs(a[i] - fd));
                den = fmax(den, fabs(fd));
            }
            worst = num / den;
        }
    }
    N_VDestroy(d);
    N_VDestroy(Jd);
    N_VDestroy(f0);
    N_VDestroy(f1);
    N_VDestroy(u1);
    return worst;
}

int haff_bvp_solved(const haff_bvp *b)
{
    return b && b->solved;
}

const double *haff_bvp_mesh(const haff_bvp *b)
{
    return b->mesh;
}

size_t haff_bvp_nodes(const haff_bvp *b)
{
    return b->nodes;
}
