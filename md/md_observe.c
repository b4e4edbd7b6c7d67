/* md_observe.c: cell statistics of the measurement window (paper Eqs. defrho, defavg, defvel,
 * defgrt), centre of mass, y_center and contact counts. Cells are [k h, (k+1) h), of full
 * width W, in two frames (lab: y from the plate's mean position; plate: y and v relative to
 * the plate at each sample), each with three temperatures (pooled, snapshot, internal); their
 * definitions and the identity T_pooled - T_int >= 0 are derived in md/README.md, Notes N1.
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

static void cells_free(md_cells *f)
{
    double *arr[] = {f->sm,        f->smvx, f->smvy, f->smvx2, f->smvy2, f->sarea,
                     f->tsnap_sum, f->pm,   f->pmvx, f->pmvy};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++) free(arr[k]);
    free(f->tsnap_n);
    memset(f, 0, sizeof *f);
}

static int cells_init(md_cells *f, size_t nc, size_t nph)
{
    double **arr[] = {&f->sm, &f->smvx, &f->smvy, &f->smvx2, &f->smvy2, &f->sarea, &f->tsnap_sum};
    int bad = 0;
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++)
        bad |= !(*arr[k] = calloc(nc, sizeof(double)));
    bad |= !(f->pm = calloc(nc * nph, sizeof(double)));
    bad |= !(f->pmvx = calloc(nc * nph, sizeof(double)));
    bad |= !(f->pmvy = calloc(nc * nph, sizeof(double)));
    bad |= !(f->tsnap_n = calloc(nc, sizeof *f->tsnap_n));
    return bad;
}

/* Allocate the accumulators (zeroed). GV_OK or GV_ENOMEM; free with md_observer_free. */
int md_observer_init(md_observer *ob, const md_params *p)
{
    memset(ob, 0, sizeof *ob);
    ob->h = p->cell_h;
    ob->ncell = md_observer_ncell(p, &ob->k_first);
    ob->nphase = (int)p->phase_bins;
    ob->freq = p->freq;
    size_t nc = ob->ncell, nph = (size_t)ob->nphase;
    double **arr[] = {&ob->cm, &ob->cmvx, &ob->cmvy, &ob->cmvx2, &ob->cmvy2};
    int bad = cells_init(&ob->lab, nc, nph) | cells_init(&ob->plate, nc, nph);
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++)
        bad |= !(*arr[k] = calloc(nc, sizeof(double)));
    ob->touched = calloc(nc, sizeof *ob->touched);
    ob->yscratch = calloc((size_t)p->n, sizeof *ob->yscratch);
    if (bad || !ob->touched || !ob->yscratch) {
        md_observer_free(ob);
        return GV_FAIL(GV_ENOMEM, "out of memory allocating %zu observation cells", nc);
    }
    return GV_OK;
}

/* Free the accumulators (safe on a zeroed or partly initialised observer). */
void md_observer_free(md_observer *ob)
{
    cells_free(&ob->lab);
    cells_free(&ob->plate);
    double *arr[] = {ob->cm, ob->cmvx, ob->cmvy, ob->cmvx2, ob->cmvy2};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++) free(arr[k]);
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

/* Add one snapshot of sys to frame f: particle i at height y_i - yshift with velocity
 * (vx_i, vy_i - vshift), in phase bin `bin`. */
static void sample_frame(md_observer *ob, md_cells *f, const md_system *sys, double yshift,
                         double vshift, size_t bin)
{
    const double inv_h = 1.0 / ob->h;
    const size_t nph = (size_t)ob->nphase;
    ob->ntouched = 0;
    for (size_t i = 0; i < sys->n; i++) {
        double kk = floor((sys->y[i] - yshift) * inv_h) - (double)ob->k_first;
        if (!(kk >= 0 && kk < (double)ob->ncell)) {
            f->outside++;
            continue;
        }
        size_t c = (size_t)kk, cb = c * nph + bin;
        double m = sys->m[i], vx = sys->vx[i], vy = sys->vy[i] - vshift;
        f->sm[c] += m;
        f->smvx[c] += m * vx;
        f->smvy[c] += m * vy;
        f->smvx2[c] += m * vx * vx;
        f->smvy2[c] += m * vy * vy;
        f->sarea[c] += M_PI * sys->r[i] * sys->r[i];
        f->pm[cb] += m;
        f->pmvx[cb] += m * vx;
        f->pmvy[cb] += m * vy;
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
        f->tsnap_sum[c] += t > 0 ? t : 0; /* rounding can give -1e-17 for one particle */
        f->tsnap_n[c]++;
        ob->cm[c] = ob->cmvx[c] = ob->cmvy[c] = ob->cmvx2[c] = ob->cmvy2[c] = 0;
    }
}

/* See md.h. */
void md_observer_sample(md_observer *ob, const md_system *sys)
{
    double yb, vb;
    md_wall_state(sys, sys->t, &yb, &vb); /* (0, 0) before the vibration starts */
    size_t bin = 0;
    if (sys->vibrating) {
        double ph = ob->freq * (sys->t - sys->t_vib0);
        ph -= floor(ph);
        bin = (size_t)(ph * ob->nphase);
        if (bin >= (size_t)ob->nphase) bin = (size_t)ob->nphase - 1; /* ph rounded to 1 */
    }
    sample_frame(ob, &ob->lab, sys, 0, 0, bin);
    sample_frame(ob, &ob->plate, sys, yb, vb, bin);
    ob->sum_ycm += md_ycm(sys);
    ob->sum_ycenter += md_ycenter(sys, ob->yscratch);
    ob->sum_contacts += (double)sys->contacts;
    ob->samples++;
}

/* See md.h. */
void md_observer_fields(const md_observer *ob, const md_params *p, md_frame frame, double *rho,
                        double *vx, double *vy, double *T, double *T_snap, double *T_int)
{
    const md_cells *f = frame == MD_FRAME_PLATE ? &ob->plate : &ob->lab;
    const size_t nph = (size_t)ob->nphase;
    double ns = (double)ob->samples;
    for (size_t c = 0; c < ob->ncell; c++) {
        rho[c] = f->sarea[c] / (p->width * p->cell_h * ns);
        if (f->sm[c] > 0) {
            double im = 1.0 / f->sm[c], ux = f->smvx[c] * im, uy = f->smvy[c] * im;
            vx[c] = ux;
            vy[c] = uy;
            T[c] = 0.5 * (f->smvx2[c] * im - ux * ux + f->smvy2[c] * im - uy * uy);
            T_snap[c] = f->tsnap_sum[c] / (double)f->tsnap_n[c];
            /* T_int = (1/2)(S_mv2 - sum_b |S_mv,b|^2 / S_m,b) / S_m (see the top) */
            double coh = 0;
            for (size_t b = 0; b < nph; b++) {
                size_t cb = c * nph + b;
                if (f->pm[cb] > 0)
                    coh += (f->pmvx[cb] * f->pmvx[cb] + f->pmvy[cb] * f->pmvy[cb]) / f->pm[cb];
            }
            double ti = 0.5 * (f->smvx2[c] + f->smvy2[c] - coh) * im;
            T_int[c] = ti > 0 ? ti : 0; /* one particle per bin: rounding below 0 */
        } else {
            vx[c] = vy[c] = T[c] = T_snap[c] = T_int[c] = NAN;
        }
    }
}
