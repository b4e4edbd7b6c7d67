/* bvp_collocation.h: steady 1D boundary-value problems of the Haff family, solved by Gauss-Legendre
 * collocation on SUNDIALS KINSOL with a banded Jacobian.
 *
 * A closure (haff_closure.h) describes a first-order system dY/dy = f(y, Y) of `nvar`
 * unknowns on a mesh y_0 < y_1 < ... < y_N, with `nbottom` conditions at y_0 and
 * nvar - nbottom at y_N. The BVP code only uses the rhs, bc and guess entries of the table.
 *
 * Discretisation: k-stage Gauss-Legendre collocation (implicit Runge-Kutta) on each interval.
 * Unknowns are the node values Y_j and the stage values U_{j,s}:
 *     U_{j,s} = Y_j + h_j sum_m a_{sm} f(y_j + c_m h_j, U_{j,m})      (s = 1..k)
 *     Y_{j+1} = Y_j + h_j sum_s b_s  f(y_j + c_s h_j, U_{j,s})
 * which is of order 2k at the nodes for smooth solutions (Ascher, Mattheij & Russell, "Numerical
 * Solution of BVPs for ODEs", SIAM 1995, Sec. 5.4). Ordering the unknowns interval by interval
 * makes the Jacobian banded with bandwidths O(k nvar), so a solve costs O(N).
 */
#ifndef HAFF_BVP_H
#define HAFF_BVP_H

#include <stddef.h>

#include "haff_closure.h"

#define HAFF_BVP_MAXSTAGES 6

typedef struct {
    long newton_iters; /* nonlinear iterations of the last solve */
    long fevals;       /* residual evaluations */
    double fnorm;      /* final scaled residual norm (max norm) */
    int kinsol_flag;   /* KINSol's return value */
} haff_bvp_stats;

typedef struct haff_bvp haff_bvp;

/* Workspace for `nodes` mesh points (nodes >= 2) and `stages` Gauss points per interval
 * (1..HAFF_BVP_MAXSTAGES). Everything KINSOL needs is allocated here once, so repeated solves
 * allocate nothing. NULL on failure (error recorded). */
haff_bvp *haff_bvp_alloc(const haff_closure *c, size_t nodes, int stages);
void haff_bvp_free(haff_bvp *b);

/* Solve on `mesh` (nodes increasing values) with closure parameters `par`. The initial guess
 * at the nodes is `Yguess` (nvar values per node) or, when NULL, the closure's guess function;
 * stage values are interpolated linearly between the nodes. Returns GV_OK, GV_ECONV when
 * KINSOL fails, GV_EINVAL for a bad mesh. `tol` is the max-norm tolerance on the residuals. */
int haff_bvp_solve(haff_bvp *b, const void *par, const double *mesh, const double *Yguess,
                   double tol, haff_bvp_stats *st);

/* Solve again, starting from the converged solution of `from` (its dense output at the nodes
 * and stages of this mesh; from == b: the last solution of b itself, e.g. after a change of
 * the parameters `par`, continuation). Same returns as haff_bvp_solve. */
int haff_bvp_resolve(haff_bvp *b, const void *par, const double *mesh, const haff_bvp *from,
                     double tol, haff_bvp_stats *st);

/* Solve from an initial iterate given by a function: init(ctx, n, c, Y) fills Y[i*nvar ..] at
 * the n points c[i], every node and collocation point of the mesh, in one call. Same returns
 * as haff_bvp_solve. */
int haff_bvp_solve_from(haff_bvp *b, const void *par, const double *mesh,
                        void (*init)(void *ctx, size_t n, const double *c, double *Y), void *ctx,
                        double tol, haff_bvp_stats *st);

/* After a successful solve: node values (nodes*nvar, node-major) and the number of nodes. */
const double *haff_bvp_node_values(const haff_bvp *b);
size_t haff_bvp_nodes(const haff_bvp *b);
/* For the tests: max |J v - FD(v)| / max |FD(v)| of the exact Jacobian-vector product that
 * KINSOL uses, against a forward difference of the residual (step 1e-7), at the iterate with
 * node values Y (stages linearly interpolated). */
double haff_bvp_jtimes_error(haff_bvp *b, const void *par, const double *mesh, const double *Y);

/* 1 if the last solve of b converged (its solution is available). */
int haff_bvp_solved(const haff_bvp *b);
/* The mesh of the last solve (nodes values). */
const double *haff_bvp_mesh(const haff_bvp *b);

/* Dense output: the collocation solution at any y in [mesh[0], mesh[N-1]] (nvar values into
 * Y). On each interval it is the polynomial Y_j + h sum_m beta_m(tau) f(U_{j,m}) with
 * beta_m(tau) = int_0^tau L_m, of the same order as the node values. After a successful solve
 * only. */
void haff_bvp_eval(const haff_bvp *b, double y, double *Y);

/* Gauss-Legendre collocation coefficients on [0,1]: c (k), b (k), a (k*k, row-major).
 * GV_OK or an error. Exposed for tests. */
int haff_gauss_collocation(int k, double *c, double *b, double *a);

#endif
