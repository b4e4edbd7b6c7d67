/* paper.h: `haff paper` (paper.c): the paper's tables and figure data from md runs. */
#ifndef HAFF_PAPER_H
#define HAFF_PAPER_H

#include <stddef.h>

/* The command; argv[1] is "paper". Returns a gv_status. */
int haff_paper_main(int argc, char **argv);

/* Does T(y) on md's cells (y_lo, rho, T, T_sem; n cells of height cell_h) have a local maximum
 * in the bed (definition at the top of paper.c)? 1 or 0; -1 when out of memory. */
int haff_paper_has_tmax(const double *y_lo, const double *rho, const double *T,
                        const double *T_sem, size_t n, double cell_h);

/* Fit y = C x^alpha N^-beta to n points (weights 1/(sem/y)^2, sem/y floored at 1%):
 * out = {alpha, alpha_se, beta, beta_se, chi2/dof}. GV_OK, GV_EINVAL (n < 4), GV_ELIB. */
int haff_paper_fit_scaling(const double *x, const double *N, const double *y, const double *sem,
                           size_t n, double out[5]);

#endif
