/* bed.c: the observables of an md bed that compare, fit and paper share (bed.h): md's runs
 * read from their directories, whether a run is fluidised, and the theory averaged over md's
 * cells (the bottom-cell means and the profile distance over the bulk cells). */
#include "bed.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"
#include "gv_keys.h"

/* See bed.h: trapezoid means over [lo, hi) of phi and of phi T on the profile (y, phi, T; n points);
 * 0 if the profile does not cover the interval. */
int haff_cell_mean(const double *y, const double *phi, const double *T, size_t n, double lo,
                   double hi, double *phi_mean, double *T_mean)
{
    if (n < 2 || y[0] > lo + 1e-12 * (1 + fabs(lo)) || y[n - 1] < hi) return 0;
    double m = 0, mt = 0;
    for (size_t i = 0; i + 1 < n; i++) {
        double a = y[i] > lo ? y[i] : lo, b = y[i + 1] < hi ? y[i + 1] : hi;
        if (!(b > a)) continue;
        /* linear interpolation of phi and phi T inside [y_i, y_i+1] at a and b */
        double h = y[i + 1] - y[i];
        double wa = (a - y[i]) / h, wb = (b - y[i]) / h;
        double pa = phi[i] + wa * (phi[i + 1] - phi[i]), pb = phi[i] + wb * (phi[i + 1] - phi[i]);
        double qa = phi[i] * T[i] + wa * (phi[i + 1] * T[i + 1] - phi[i] * T[i]);
        double qb = phi[i] * T[i] + wb * (phi[i + 1] * T[i + 1] - phi[i] * T[i]);
        m += 0.5 * (pa + pb) * (b - a);
        mt += 0.5 * (qa + qb) * (b - a);
    }
    if (!(m > 0)) return 0;
    *phi_mean = m / (hi - lo);
    *T_mean = mt / m;
    return 1;
}

/* See bed.h. */
double haff_cells_distance(const gv_mdrun *run, const double *Tth, int *ncells)
{
    double rmax = 0;
    for (size_t c = 0; c < run->ncell; c++)
        if (run->rho[c] > rmax) rmax = run->rho[c];
    double s2 = 0;
    int k = 0;
    for (size_t c = 0; c < run->ncell; c++) {
        if (run->y_lo[c] < run->bottom_hi - 1e-12 || !(run->rho[c] >= 0.1 * rmax) ||
            !(run->T[c] > 0) || !isfinite(Tth[c]))
            continue;
        double d = Tth[c] / run->T[c] - 1;
        s2 += d * d;
        k++;
    }
    *ncells = k;
    return k ? sqrt(s2 / k) : NAN;
}

double haff_profile_distance(const gv_mdrun *run, const double *y, const double *phi,
                             const double *T, size_t n, int *ncells)
{
    double *Tth = malloc((run->ncell ? run->ncell : 1) * sizeof *Tth);
    if (!Tth) {
        *ncells = 0;
        return NAN;
    }
    for (size_t c = 0; c < run->ncell; c++) {
        double lo = run->y_lo[c], pm, tm;
        Tth[c] = haff_cell_mean(y, phi, T, n, lo, lo + run->cell_h, &pm, &tm) ? tm : NAN;
    }
    double d = haff_cells_distance(run, Tth, ncells);
    free(Tth);
    return d;
}

/* See compare.h. */
int haff_read_mdruns(char **paths, int npaths, gv_mdrun **runs, size_t *n)
{
    return haff_read_mdruns_view(paths, npaths, "lab", "pooled", runs, n);
}

/* See compare.h. */
int haff_read_mdruns_view(char **paths, int npaths, const char *frame, const char *temperature,
                          gv_mdrun **runs, size_t *n)
{
    size_t cap = 0;
    int rc = GV_OK;
    for (int m = 0; m < npaths && !rc; m++) {
        char **dirs;
        size_t nd;
        rc = gv_mdrun_find(paths[m], &dirs, &nd);
        for (size_t k = 0; !rc && k < nd; k++) {
            if (*n == cap) {
                cap = cap ? 2 * cap : 64;
                gv_mdrun *nr = realloc(*runs, cap * sizeof *nr);
                if (!nr) {
                    rc = GV_FAIL(GV_ENOMEM, "out of memory");
                    break;
                }
                *runs = nr;
            }
            rc = gv_mdrun_read_view(dirs[k], frame, temperature, &(*runs)[*n]);
            if (!rc) (*n)++;
        }
        gv_mdrun_free_list(dirs, nd);
    }
    return rc;
}

/* See compare.h. */
int haff_mdrun_fluidised(const gv_mdrun *R)
{
    return R->y_exp.mean > 2 * (isfinite(R->y_exp.sem) ? R->y_exp.sem : 0) && R->y_exp.mean > 0;
}

/* See bed.h. */
double haff_mdrun_key(const gv_mdrun *R, const char *k)
{
    for (size_t i = 0; i < R->nparam; i++)
        if (!strcmp(R->key[i], k)) return strtod(R->value[i], NULL);
    size_t n;
    const gv_key *keys = gv_scene_keys(&n);
    for (size_t i = 0; i < n; i++)
        if (!strcmp(keys[i].name, k) && keys[i].def) return strtod(keys[i].def, NULL);
    return NAN;
}
