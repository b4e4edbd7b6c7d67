/* paper.h: the paper's tables and figure data from md runs (paper.c), for `haff paper`
 * (cli/cmd_paper.c: the command line). */
#ifndef HAFF_PAPER_H
#define HAFF_PAPER_H

#include <stddef.h>

/* What haff paper computes from. */
typedef struct {
    const char *mddir;       /* the md sweeps, laid out as data/md/runs */
    const char *frag;        /* the QI constants as scene text (checked) */
    const char *frag_origin; /* where they are from, for the outputs */
    const char *outdir;      /* made if missing */
    int argc;                /* the command line, for the provenance of every file */
    char **argv;
} haff_paper_input;

/* Read the runs of the four sweeps (at least one; before any work, with OUTDIR made and every
 * output path in it checked), solve QI and kinetic on them, and write every output file as
 * one set (all or nothing; the list at the top of paper.c). nruns: the runs read of figs1-4,
 * fig5, gaseous and gamma. A gv_status, its message recorded. */
int haff_paper_write(const haff_paper_input *in, size_t nruns[4]);

/* Does T(y) on md's cells (y_lo, rho, T, T_sem; n cells of height cell_h) have a local maximum
 * in the bed (definition at the top of paper.c)? 1 or 0; -1 when out of memory. */
int haff_paper_has_tmax(const double *y_lo, const double *rho, const double *T,
                        const double *T_sem, size_t n, double cell_h);

/* Fit y = C x^alpha N^-beta to n points (weights 1/(sem/y)^2, sem/y floored at 1%):
 * out = {alpha, alpha_se, beta, beta_se, chi2/dof}. GV_OK, GV_EINVAL (n < 4), GV_ELIB. */
int haff_paper_fit_scaling(const double *x, const double *N, const double *y, const double *sem,
                           size_t n, double out[5]);

#endif
