/* bed.h: the observables of an md bed shared by haff compare, fit and paper: md's runs, and
 * a theory's profile averaged over md's own cells (the bottom cell, cell0, and the bulk). fit
 * averages over the bottom cell the same way but on its own representation of the profile
 * (analysis/fit.h: the QI closed form by Simpson's rule, the haff closure's nodes by Hermite
 * interpolation), so that its residuals are smooth in the constants. */
#ifndef HAFF_BED_H
#define HAFF_BED_H

#include <stddef.h>

#include "gv_mdrun.h"

/* Read every md run under the given paths (gv_mdrun_find, then gv_mdrun_read) into a malloc'd
 * array. On failure the runs read so far stay in *runs (count *n) for the caller to free. */
int haff_read_mdruns(char **paths, int npaths, gv_mdrun **runs, size_t *n);
/* The same in a chosen view of each run (gv_mdrun_read_view: frame lab|plate, temperature
 * pooled|snapshot|internal). */
int haff_read_mdruns_view(char **paths, int npaths, const char *frame, const char *temperature,
                          gv_mdrun **runs, size_t *n);

/* The value of scene key k that the run used (its own, else the schema default), or NAN. */
double haff_mdrun_key(const gv_mdrun *R, const char *k);

/* md measured an expansion: y_exp above twice its sem (a solid pile has none). */
int haff_mdrun_fluidised(const gv_mdrun *R);

/* The theory's mean area fraction over [lo, hi) and its mass-weighted temperature
 * int phi T dy / int phi dy there, by the trapezoid rule on the profile (y, phi, T; n points,
 * linear between them). 1, or 0 if the profile does not cover the interval or holds no mass
 * there. */
int haff_cell_mean(const double *y, const double *phi, const double *T, size_t n, double lo,
                   double hi, double *phi_mean, double *T_mean);

/* The profile distance: the rms of T_theory / T_md - 1 over md's bulk cells (area fraction at
 * least a tenth of the largest, above the bottom cell, T > 0, inside the profile), T_theory
 * mass-weighted over each cell (haff_cell_mean); NAN with no such cell. *ncells gets their
 * number. */
double haff_profile_distance(const gv_mdrun *run, const double *y, const double *phi,
                             const double *T, size_t n, int *ncells);
/* The same from the theory's T on each of md's cells (run->ncell values, NAN where it has
 * none), for a theory that lives on md's cells itself (haff cycle). */
double haff_cells_distance(const gv_mdrun *run, const double *Tth, int *ncells);

#endif
