/* md_observe.c: cell statistics of the measurement window (paper Eqs. defrho, defavg, defvel,
 * defgrt), centre of mass, y_center and contact counts. Cells are [k h, (k+1) h), of full
 * width W, in two frames (lab: y from the plate's mean position; plate: y and v relative to
 * the plate at each sample), each with three temperatures (pooled, snapshot, internal); their
 * definitions and the identity T_pooled - T_int >= 0 are derived in md/README.md, Notes N1.
 * The same sums are kept per phase bin of the cycle and, for polydisperse beds, per radius
 * class (md_observer_phase: the phase-resolved and per-species fields, Notes N2); they are
 * added only at samples, never in the time step.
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
    double *arr[] = {f->sm,      f->smvx,  f->smvy,   f->smvx2,  f->smvy2,  f->sarea,
                     f->tsnap_sum, f->pm,  f->pmvx,   f->pmvy,   f->pmv2,   f->parea,
                     f->pn,      f->sm_s,  f->smvx_s, f->smvy_s, f->smv2_s, f->sarea_s};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++) free(arr[k]);
    free(f->tsnap_n);
    memset(f, 0, sizeof *f);
}

static int cells_init(md_cells *f, size_t nc, size_t nph, size_t nsp)
{
    double **arr[] = {&f->sm, &f->smvx, &f->smvy, &f->smvx2, &f->smvy2, &f->sarea, &f->tsnap_sum};
    double **parr[] = {&f->pm, &f->pmvx, &f->pmvy, &f->pmv2, &f->parea, &f->pn};
    double **sarr[] = {&f->sm_s, &f->smvx_s, &f->smvy_s, &f->smv2_s, &f->sarea_s};
    int bad = 0;
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++)
        bad |= !(*arr[k] = calloc(nc, sizeof(double)));
    for (size_t k = 0; k < sizeof parr / sizeof parr[0]; k++)
        bad |= !(*parr[k] = calloc(nc * nph, sizeof(double)));
    for (size_t k = 0; nsp && k < sizeof sarr / sizeof sarr[0]; k++)
        bad |= !(*sarr[k] = calloc(nsp * nc * nph, sizeof(double)));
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
    size_t nsp = ob->nspecies = p->species_classes > 1 ? (size_t)p->species_classes : 0;
    double **arr[] = {&ob->cm, &ob->cmvx, &ob->cmvy, &ob->cmvx2, &ob->cmvy2};
    int bad = cells_init(&ob->lab, nc, nph, nsp) | cells_init(&ob->plate, nc, nph, nsp);
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++)
        bad |= !(*arr[k] = calloc(nc, sizeof(double)));
    double **barr[] = {&ob->bin_yb, &ob->bin_vb, &ob->bin_ycm, &ob->bin_ycma};
    for (size_t k = 0; k < sizeof barr / sizeof barr[0]; k++)
        bad |= !(*barr[k] = calloc(nph, sizeof(double)));
    bad |= !(ob->bin_n = calloc(nph, sizeof *ob->bin_n));
    if (nsp) {
        bad |= !(ob->cls = calloc((size_t)p->n, 1));
        bad |= !(ob->cls_count = calloc(nsp, sizeof *ob->cls_count));
        bad |= !(ob->cls_rmin = calloc(nsp, sizeof(double)));
        bad |= !(ob->cls_rmax = calloc(nsp, sizeof(double)));
    }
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
    double *arr[] = {ob->cm,     ob->cmvx,   ob->cmvy,    ob->cmvx2,    ob->cmvy2,   ob->bin_yb,
                     ob->bin_vb, ob->bin_ycm, ob->bin_ycma, ob->cls_rmin, ob->cls_rmax};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++) free(arr[k]);
    free(ob->bin_n);
    free(ob->cls);
    free(ob->cls_count);
    free(ob->touched);
    free(ob->yscratch);
    md_dump_delete(ob->dump);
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

/* Area-weighted mean height (cm): each disk weighted by its area pi r^2. */
double md_ycm_area(const md_system *sys)
{
    double sa = 0, say = 0;
    for (size_t i = 0; i < sys->n; i++) {
        double a = sys->r[i] * sys->r[i];
        sa += a;
        say += a * sys->y[i];
    }
    return say / sa;
}

/* The order of the radius ranking: by radius, ties by insertion id. */
typedef struct {
    double r;
    uint32_t id;
} rank_entry;

static int cmp_rank(const void *a, const void *b)
{
    const rank_entry *x = a, *y = b;
    if (x->r != y->r) return x->r < y->r ? -1 : 1;
    return (x->id > y->id) - (x->id < y->id);
}

/* See md_observe.h. */
int md_observer_classes(md_observer *ob, const md_system *sys)
{
    size_t n = sys->n, K = ob->nspecies;
    if (!K) return GV_OK;
    rank_entry *e = malloc((n ? n : 1) * sizeof *e);
    if (!e) return GV_FAIL(GV_ENOMEM, "out of memory ranking %zu radii", n);
    for (size_t s = 0; s < K; s++) {
        ob->cls_count[s] = 0;
        ob->cls_rmin[s] = INFINITY;
        ob->cls_rmax[s] = -INFINITY;
    }
    for (size_t i = 0; i < n; i++) e[i] = (rank_entry){sys->r[i], sys->id[i]};
    qsort(e, n, sizeof *e, cmp_rank);
    for (size_t q = 0; q < n; q++) {
        size_t s = q * K / n;
        ob->cls[e[q].id] = (unsigned char)s;
        ob->cls_count[s]++;
        if (e[q].r < ob->cls_rmin[s]) ob->cls_rmin[s] = e[q].r;
        if (e[q].r > ob->cls_rmax[s]) ob->cls_rmax[s] = e[q].r;
    }
    free(e);
    return GV_OK;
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
        double area = M_PI * sys->r[i] * sys->r[i], mv2 = m * vx * vx + m * vy * vy;
        f->pm[cb] += m;
        f->pmvx[cb] += m * vx;
        f->pmvy[cb] += m * vy;
        f->pmv2[cb] += mv2;
        f->parea[cb] += area;
        f->pn[cb] += 1;
        if (ob->nspecies) {
            size_t sb = ((size_t)ob->cls[sys->id[i]] * ob->ncell + c) * nph + bin;
            f->sm_s[sb] += m;
            f->smvx_s[sb] += m * vx;
            f->smvy_s[sb] += m * vy;
            f->smv2_s[sb] += mv2;
            f->sarea_s[sb] += area;
        }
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
    double ycm = md_ycm(sys), ycma = md_ycm_area(sys);
    ob->bin_n[bin]++;
    ob->bin_yb[bin] += yb;
    ob->bin_vb[bin] += vb;
    ob->bin_ycm[bin] += ycm;
    ob->bin_ycma[bin] += ycma;
    ob->sum_ycma += ycma;
    ob->sum_ycm += ycm;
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

/* ---- the phase-resolved and per-species values of a run (md/README.md, Notes N2) ---- */

md_obs_dims md_obs_dims_of(const md_params *p, size_t ncell)
{
    md_obs_dims d = {ncell, (size_t)p->phase_bins,
                     p->species_classes > 1 ? (size_t)p->species_classes : 0};
    return d;
}

/* Offsets of the blocks of obs, in this order: per cell and bin (both frames), per bin, per
 * class and cell (both frames), per class, cell and bin (both frames), per class. */
static size_t off_bin(md_obs_dims d) { return 2 * MD_CB_COUNT * d.nc * d.nb; }
static size_t off_sp(md_obs_dims d) { return off_bin(d) + MD_BIN_COUNT * d.nb; }
static size_t off_spb(md_obs_dims d) { return off_sp(d) + 2 * MD_SP_COUNT * d.ns * d.nc; }
static size_t off_cls(md_obs_dims d) { return off_spb(d) + 2 * MD_SP_COUNT * d.ns * d.nc * d.nb; }

size_t md_obs_len(md_obs_dims d) { return off_cls(d) + MD_CLS_NQ * d.ns; }

double *md_obs_cb(double *obs, md_obs_dims d, int frame, int q)
{
    return obs + (size_t)(frame * MD_CB_COUNT + q) * d.nc * d.nb;
}

double *md_obs_bin(double *obs, md_obs_dims d, int q) { return obs + off_bin(d) + (size_t)q * d.nb; }

double *md_obs_sp(double *obs, md_obs_dims d, int frame, int q)
{
    return obs + off_sp(d) + (size_t)(frame * MD_SP_COUNT + q) * d.ns * d.nc;
}

double *md_obs_spb(double *obs, md_obs_dims d, int frame, int q)
{
    return obs + off_spb(d) + (size_t)(frame * MD_SP_COUNT + q) * d.ns * d.nc * d.nb;
}

double *md_obs_cls(double *obs, md_obs_dims d, int q) { return obs + off_cls(d) + (size_t)q * d.ns; }

/* The pooled T of a subset (sums m, m vx, m vy, m |v|^2) about the mean velocity (ux, uy) of
 * the whole it belongs to: (1/2)(S_mv2/S_m - |u_b|^2 + |u_b - u|^2), so that the subsets'
 * mass-weighted mean is the whole's pooled T. Also its own (internal) T in *ti. */
static double share_T(double m, double mvx, double mvy, double mv2, double ux, double uy,
                      double *ti)
{
    double bx = mvx / m, by = mvy / m, own = 0.5 * (mv2 / m - bx * bx - by * by);
    double t = own + 0.5 * ((bx - ux) * (bx - ux) + (by - uy) * (by - uy));
    *ti = own > 0 ? own : 0; /* one particle in the bin: rounding below 0 */
    return t > 0 ? t : 0;
}

/* Per cell and phase bin of frame `fr` into r->obs. */
static void phase_cells(const md_observer *ob, const md_params *p, int fr, md_run_result *r)
{
    const md_cells *f = fr ? &ob->plate : &ob->lab;
    const md_obs_dims d = r->dims;
    double *o[MD_CB_COUNT];
    for (int q = 0; q < MD_CB_COUNT; q++) o[q] = md_obs_cb(r->obs, d, fr, q);
    for (size_t c = 0; c < d.nc; c++) {
        double ux = f->sm[c] > 0 ? f->smvx[c] / f->sm[c] : 0;
        double uy = f->sm[c] > 0 ? f->smvy[c] / f->sm[c] : 0;
        for (size_t b = 0; b < d.nb; b++) {
            size_t cb = c * d.nb + b;
            double nb = (double)ob->bin_n[b];
            o[MD_CB_RHO][cb] = nb > 0 ? f->parea[cb] / (p->width * p->cell_h * nb) : NAN;
            o[MD_CB_N][cb] = f->pn[cb];
            o[MD_CB_MSHARE][cb] = f->sm[c] > 0 ? f->pm[cb] / f->sm[c] : NAN;
            if (f->pm[cb] > 0) {
                o[MD_CB_VX][cb] = f->pmvx[cb] / f->pm[cb];
                o[MD_CB_VY][cb] = f->pmvy[cb] / f->pm[cb];
                o[MD_CB_T][cb] = share_T(f->pm[cb], f->pmvx[cb], f->pmvy[cb], f->pmv2[cb], ux,
                                         uy, &o[MD_CB_TI][cb]);
            } else {
                o[MD_CB_VX][cb] = o[MD_CB_VY][cb] = o[MD_CB_T][cb] = o[MD_CB_TI][cb] = NAN;
            }
        }
    }
}

/* Per species class and cell of frame `fr`, time-averaged and per bin, into r->obs. */
static void phase_species(const md_observer *ob, const md_params *p, int fr, md_run_result *r)
{
    const md_cells *f = fr ? &ob->plate : &ob->lab;
    const md_obs_dims d = r->dims;
    double *rho = md_obs_sp(r->obs, d, fr, MD_SP_RHO), *T = md_obs_sp(r->obs, d, fr, MD_SP_T);
    double *rhob = md_obs_spb(r->obs, d, fr, MD_SP_RHO);
    double *Tb = md_obs_spb(r->obs, d, fr, MD_SP_T);
    const double wh = p->width * p->cell_h;
    for (size_t sc = 0; sc < d.ns * d.nc; sc++) { /* sc = s * nc + c */
        double m = 0, mvx = 0, mvy = 0, mv2 = 0, area = 0, ti;
        for (size_t b = 0; b < d.nb; b++) {
            size_t k = sc * d.nb + b;
            m += f->sm_s[k];
            mvx += f->smvx_s[k];
            mvy += f->smvy_s[k];
            mv2 += f->smv2_s[k];
            area += f->sarea_s[k];
        }
        rho[sc] = area / (wh * (double)ob->samples);
        double ux = m > 0 ? mvx / m : 0, uy = m > 0 ? mvy / m : 0;
        T[sc] = m > 0 ? share_T(m, mvx, mvy, mv2, ux, uy, &ti) : NAN;
        for (size_t b = 0; b < d.nb; b++) {
            size_t k = sc * d.nb + b;
            double nb = (double)ob->bin_n[b];
            rhob[k] = nb > 0 ? f->sarea_s[k] / (wh * nb) : NAN;
            Tb[k] = f->sm_s[k] > 0 ? share_T(f->sm_s[k], f->smvx_s[k], f->smvy_s[k],
                                             f->smv2_s[k], ux, uy, &ti)
                                   : NAN;
        }
    }
}

/* See md_observe.h. */
void md_observer_phase(const md_observer *ob, const md_params *p, md_run_result *r)
{
    const md_obs_dims d = r->dims;
    for (int fr = 0; fr < 2; fr++) phase_cells(ob, p, fr, r);
    double *bq[MD_BIN_COUNT];
    for (int q = 0; q < MD_BIN_COUNT; q++) bq[q] = md_obs_bin(r->obs, d, q);
    for (size_t b = 0; b < d.nb; b++) {
        double nb = (double)ob->bin_n[b], inv = nb > 0 ? 1 / nb : NAN;
        bq[MD_BIN_SAMPLES][b] = nb;
        bq[MD_BIN_YB][b] = ob->bin_yb[b] * inv;
        bq[MD_BIN_VB][b] = ob->bin_vb[b] * inv;
        bq[MD_BIN_YCM][b] = ob->bin_ycm[b] * inv;
        bq[MD_BIN_YCMA][b] = ob->bin_ycma[b] * inv;
    }
    if (!d.ns) return;
    for (int fr = 0; fr < 2; fr++) phase_species(ob, p, fr, r);
    for (size_t s = 0; s < d.ns; s++) {
        md_obs_cls(r->obs, d, MD_CLS_COUNT)[s] = (double)ob->cls_count[s];
        md_obs_cls(r->obs, d, MD_CLS_RMIN)[s] = ob->cls_count[s] ? ob->cls_rmin[s] : NAN;
        md_obs_cls(r->obs, d, MD_CLS_RMAX)[s] = ob->cls_count[s] ? ob->cls_rmax[s] : NAN;
    }
}
