/* blocktri.h: block-tridiagonal linear systems, nb blocks of bs x bs (the time-dependent
 * model's Jacobian: a cell's three unknowns couple only to its two neighbours'). Block LU
 * without pivoting between blocks (the Jacobian c_j I - df/dy is block diagonally dominant
 * for the steps IDA takes; a singular pivot block is reported, and IDA then shortens its
 * step), with partial pivoting inside each diagonal block:
 *   F_0 = D_0,  F_j = D_j - L_j G_{j-1},  G_j = F_j^-1 U_j
 *   y_j = F_j^-1 (b_j - L_j y_{j-1}),  x_{nb-1} = y_{nb-1},  x_j = y_j - G_j x_{j+1}
 * with F_j^-1 formed once per factorisation: a solve is 3 bs^2 multiply-adds a block and no
 * branch (unrolled for bs = 3), against the band LU's row swaps and 2 (mu + ml) + ml
 * multiply-adds per unknown.
 */
#ifndef HAFF_BLOCKTRI_H
#define HAFF_BLOCKTRI_H

#include <stddef.h>

#define HP_BLOCK_MAX 8 /* largest bs */

typedef struct {
    size_t nb, bs;
    /* block j of each at offset j bs^2, row-major: the sub-diagonal L_j (j >= 1), the diagonal
     * D_j and the super-diagonal U_j (j < nb - 1); filled by the caller before factoring */
    double *L, *D, *U;
    /* the factorisation: F_j^-1 (from its LU with partial pivoting) and G_j */
    double *F, *G;
} hp_blocktri;

/* NULL on a bad size (bs 1..HP_BLOCK_MAX, nb >= 1) or out of memory. The blocks start at 0. */
hp_blocktri *hp_blocktri_new(size_t nb, size_t bs);
void hp_blocktri_free(hp_blocktri *t);
/* 0, or 1 when a diagonal block of the elimination is singular (a pivot below 1e-13 of its
 * block's largest entry, or not finite). */
int hp_blocktri_factor(hp_blocktri *t);
/* x holds b (nb bs values) and receives the solution; after hp_blocktri_factor. */
void hp_blocktri_solve(const hp_blocktri *t, double *x);

#endif
