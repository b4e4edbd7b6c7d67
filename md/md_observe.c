/* md_observe.c: cell statistics of the measurement window (paper Eqs. defrho, defavg, defvel,
 * defgrt), centre of mass, y_center and contact counts.
 *
 * Cells are [k h, (k+1) h) in the lab frame, of full width W (the paper's w = W). Two
 * temperatures are kept:
 *  - pooled: sums of m, m v, m v^2 over every particle of every sample in the cell, combined at
 *    the end: T = (1/2) sum_c (S_mvc2/S_m - (S_mvc/S_m)^2). A sample holding one particle
 *    still contributes its velocity's deviation from the window's mean;
 *  - snapshot: Eq. (defgrt) for the particles in the cell at one sample, averaged over the
 *    samples in which the cell holds at least one particle (a cell of n particles is biased
 *    low by about 1 - 1/n; a single particle gives 0).
 */
#include "md.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Cells from floor(-A/h) (the plate's lowest position: no particle centre is below it) to
 * ceil(profile_top/h). */
size_t md_observer_ncell(const md_params *p, long *k_first)
{
    long k0 = (long)floor(-p->amp / p->cell_h);
    long k1 = (long)ceil(p->profile_top / p->cell_h);
    *k_first = k0;
    return (size_t)(k1 - k0);
}

/* Allocate the accumulators (zeroed). GV_OK or GV_ENOMEM; free with md_observer_free. */
int md_observer_init(md_observer *ob, const md_params *p)
{
    memset(ob, 0, sizeof *ob);
    ob->h = p->cell_h;
    ob->ncell = md_observer_ncell(p, &ob->k_first);
    size_t nc = ob->ncell;
    double **arr[] = {&ob->sm,        &ob->smvx, &ob->smvy, &ob->smvx2, &ob->smvy2, &ob->sarea,
                      &ob->tsnap_sum, &ob->cm,   &ob->cmvx, &ob->cmvy,  &ob->cmvx2, &ob->cmvy2};
    int bad = 0;
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++) {
        *arr[k] = calloc(nc, sizeof(double));
        if (!*arr[k]) bad = 1;
    }
    ob->tsnap_n = calloc(nc, sizeof *ob->tsnap_n);
    ob->touched = calloc(nc, sizeof *ob->touched);
    ob->yscratch = calloc((size_t)p->n, sizeof *ob->yscratch);
    if (bad || !ob->tsnap_n || !ob->touched || !ob->yscratch) {
        md_observer_free(ob);
        return GV_FAIL(GV_ENOMEM, "out of memory allocating %zu observation cells", nc);
    }
    return GV_OK;
}

/* Free the accumulators (safe on a zeroed or partly initialised observer). */
void md_observer_free(md_observer *ob)
{
    double *arr[] = {ob->sm,        ob->smvx, ob->smvy, ob->smvx2, ob->smvy2, ob->sarea,
                     ob->tsnap_sum, ob->cm,   ob->cmvx, ob->cmvy,  ob->cmvx2, ob->cmvy2};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++) free(arr[k]);
    free(ob->tsnap_n);
    free(ob->touched);
    free(ob->yscratch);
    memset(ob, 0, sizeof *ob);
}

/* Mass-weighted mean height (cm). */
double md_ycm(const md_system *sys)
{
    double sm = 0, smy = 0;
    for (size_t i = 0; i < sys->n; i++) {
        sm += sys->m[i];
        smy += sys->m[i] * sys->y[i];
    }
    return smy / sm;
}

/* k-th smallest of v[0..n-1] (0-based), partially reordering v: quickselect with a middle
 * pivot and a three-way partition (deterministic, O(n) on average). */
static double select_kth(double *v, size_t n, size_t k)
{
    long l = 0, r = (long)n - 1, kk = (long)k;
    while (r > l) {
        double pivot = v[l + (r - l) / 2];
        long lt = l, i = l, gt = r;
        while (i <= gt) {
            if (v[i] < pivot) {
                double t = v[lt];
                v[lt++] = v[i];
                v[i++] = t;
            } else if (v[i] > pivot) {
                double t = v[gt];
                v[gt--] = v[i];
                v[i] = t;
            } else {
                i++;
            }
        }
        if (kk < lt)
            r = lt - 1;
        else if (kk > gt)
            l = gt + 1;
        else
            return pivot;
    }
    return v[kk];
}

/* Height of the (N/2)-th particle (1-based) in the list sorted by height (paper Sec. 2.3). */
double md_ycenter(const md_system *sys, double *scratch)
{
    size_t n = sys->n;
    memcpy(scratch, sys->y, n * sizeof *scratch);
    size_t k = n / 2 > 0 ? n / 2 - 1 : 0;
    return select_kth(scratch, n, k);
}

/* See md.h. */
void md_observer_sample(md_observer *ob, const md_system *sys)
{
    const double inv_h = 1.0 / ob->h;
    ob->ntouched = 0;
    for (size_t i = 0; i < sys->n; i++) {
        double kk = floor(sys->y[i] * inv_h) - (double)ob->k_first;
        if (!(kk >= 0 && kk < (double)ob->ncell)) {
            ob->outside++;
            continue;
        }
        size_t c = (size_t)kk;
        double m = sys->m[i], vx = sys->vx[i], vy = sys->vy[i];
        ob->sm[c] += m;
        ob->smvx[c] += m * vx;
        ob->smvy[c] += m * vy;
        ob->smvx2[c] += m * vx * vx;
        ob->smvy2[c] += m * vy * vy;
        ob->sarea[c] += M_PI * sys->r[i] * sys->r[i];
        if (ob->cm[c] == 0) ob->touched[ob->ntouched++] = (uint32_t)c;
        ob->cm[c] += m;
        ob->cmvx[c] += m * vx;
        ob->cmvy[c] += m * vy;
        ob->cmvx2[c] += m * vx * vx;
        ob->cmvy2[c] += m * vy * vy;
    }
    for (size_t a = 0; a < ob->ntouched; a++) {
        size_t c = ob->touched[a];
        double im = 1.0 / ob->cm[c], ux = ob->cmvx[c] * im, uy = ob->cmvy[c] * im;
        double t = 0.5 * (ob->cmvx2[c] * im - ux * ux + ob->cmvy2[c] * im - uy * uy);
        ob->tsnap_sum[c] += t > 0 ? t : 0; /* rounding can give -1e-17 for one particle */
        ob->tsnap_n[c]++;
        ob->cm[c] = ob->cmvx[c] = ob->cmvy[c] = ob->cmvx2[c] = ob->cmvy2[c] = 0;
    }
    ob->sum_ycm += md_ycm(sys);
    ob->sum_ycenter += md_ycenter(sys, ob->yscratch);
    ob->sum_contacts += (double)sys->contacts;
    ob->samples++;
}

/* See md.h. */
void md_observer_fields(const md_observer *ob, const md_params *p, double *rho, double *vx,
                        double *vy, double *T, double *T_snap)
{
    double ns = (double)ob->samples;
    for (size_t c = 0; c < ob->ncell; c++) {
        rho[c] = ob->sarea[c] / (p->width * p->cell_h * ns);
        if (ob->sm[c] > 0) {
            double im = 1.0 / ob->sm[c], ux = ob->smvx[c] * im, uy = ob->smvy[c] * im;
            vx[c] = ux;
            vy[c] = uy;
            T[c] = 0.5 * (ob->smvx2[c] * im - ux * ux + ob->smvy2[c] * im - uy * uy);
            T_snap[c] = ob->tsnap_sum[c] / (double)ob->tsnap_n[c];
        } else {
            vx[c] = vy[c] = T[c] = T_snap[c] = NAN;
        }
    }
}
