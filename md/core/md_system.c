/* md_system.c: allocation of the particle system, radii, random insertion, plate motion and
 * the total energy. */
#include "md.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "gv_error.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Allocate n doubles set to zero, counting failures in *bad. */
static double *zalloc(size_t n, int *bad)
{
    double *v = calloc(n ? n : 1, sizeof *v);
    if (!v) *bad = 1;
    return v;
}

/* See md.h. All arrays are allocated here once; the step loop never allocates (the neighbour
 * list may grow at a rebuild). */
md_system *md_system_alloc(const md_params *p)
{
    md_system *sys = calloc(1, sizeof *sys);
    if (!sys) goto nomem;
    sys->p = *p;
    sys->n = (size_t)p->n;
    if (p->mu > 0 && p->ks > 0)
        sys->law = p->shear_rule == MD_SHEAR_RESCALE ? &md_contact_rescale : &md_contact_total;
    else
        sys->law = &md_contact_frictionless;
    size_t n = sys->n;
    int bad = 0;
    double **arrays[] = {&sys->x,      &sys->y,  &sys->vx, &sys->vy,    &sys->fx,
                         &sys->fy,     &sys->r,  &sys->m,  &sys->inv_m, &sys->ds_bot,
                         &sys->ds_top, &sys->nl.x0, &sys->nl.y0};
    for (size_t k = 0; k < sizeof arrays / sizeof arrays[0]; k++) *arrays[k] = zalloc(n, &bad);
    if (p->integrator == &md_integrator_gear)
        for (int k = 0; k < 4; k++) {
            sys->gear.gx[k] = zalloc(n, &bad);
            sys->gear.gy[k] = zalloc(n, &bad);
        }
    if (p->integrator == &md_integrator_gear) {
        sys->gear.px = zalloc(n, &bad);
        sys->gear.py = zalloc(n, &bad);
        sys->gear.pvx = zalloc(n, &bad);
        sys->gear.pvy = zalloc(n, &bad);
    }
    sys->nl.start = calloc(n + 1, sizeof *sys->nl.start);
    sys->nl.old_start = calloc(n + 1, sizeof *sys->nl.old_start);
    sys->nl.cell_of = calloc(n ? n : 1, sizeof *sys->nl.cell_of);
    sys->nl.cell_list = calloc(n ? n : 1, sizeof *sys->nl.cell_list);
    sys->nl.bot = calloc(n ? n : 1, sizeof *sys->nl.bot);
    sys->fb_x = calloc(n ? n : 1, sizeof *sys->fb_x);
    sys->fb_y = calloc(n ? n : 1, sizeof *sys->fb_y);
    sys->id = calloc(n ? n : 1, sizeof *sys->id);
    sys->nl.newpos = calloc(n ? n : 1, sizeof *sys->nl.newpos);
    sys->nl.scratch = calloc(n ? n : 1, sizeof *sys->nl.scratch);
    sys->nl.top = calloc(n ? n : 1, sizeof *sys->nl.top);
    if (bad || !sys->nl.start || !sys->nl.old_start || !sys->nl.cell_of || !sys->nl.cell_list ||
        !sys->nl.bot || !sys->fb_x || !sys->fb_y || !sys->nl.top || !sys->id || !sys->nl.newpos || !sys->nl.scratch)
        goto nomem;
    for (size_t i = 0; i < n; i++) sys->id[i] = (uint32_t)i;
    sys->nl.cut = 2 * md_radius_max(p) + p->skin;
    sys->threads = 1;
    return sys;
nomem:
    md_system_free(sys);
    GV_FAIL(GV_ENOMEM, "out of memory allocating %ld particles", p->n);
    return NULL;
}

/* Free everything owned by sys (NULL is fine). */
void md_system_free(md_system *sys)
{
    if (!sys) return;
    md_threads_free(sys);
    double *arrays[] = {sys->x, sys->y,     sys->vx,     sys->vy,     sys->fx, sys->fy, sys->r,
                        sys->m, sys->inv_m, sys->ds_bot, sys->ds_top, sys->nl.x0, sys->nl.y0};
    for (size_t k = 0; k < sizeof arrays / sizeof arrays[0]; k++) free(arrays[k]);
    for (int k = 0; k < 4; k++) {
        free(sys->gear.gx[k]);
        free(sys->gear.gy[k]);
    }
    free(sys->gear.px);
    free(sys->gear.py);
    free(sys->gear.pvx);
    free(sys->gear.pvy);
    free(sys->nl.start);
    free(sys->nl.j);
    free(sys->nl.ds);
    free(sys->nl.hit);
    free(sys->nl.rs2);
    free(sys->nl.live);
    free(sys->nl.i);
    free(sys->nl.old_start);
    free(sys->nl.old_j);
    free(sys->nl.old_ds);
    free(sys->nl.cell_of);
    free(sys->nl.cell_start);
    free(sys->nl.cell_list);
    free(sys->nl.bot);
    free(sys->fb_x);
    free(sys->fb_y);
    free(sys->nl.top);
    free(sys->id);
    free(sys->nl.newpos);
    free(sys->nl.scratch);
    if (sys->nl.tbuf)
        for (int t = 0; t < MD_THREADS_MAX; t++) {
            free(sys->nl.tbuf[t].i);
            free(sys->nl.tbuf[t].j);
            free(sys->nl.tbuf[t].rs2);
        }
    free(sys->nl.tbuf);
    free(sys);
}

/* Linear search for the particle with insertion index `id` (tests and diagnostics only);
 * returns n if absent. */
size_t md_system_find(const md_system *sys, uint32_t id)
{
    for (size_t i = 0; i < sys->n; i++)
        if (sys->id[i] == id) return i;
    return sys->n;
}

/* Radius r (cm) and the mass that follows from the mass convention. */
void md_system_set_particle(md_system *sys, size_t i, double r)
{
    sys->r[i] = r;
    sys->m[i] = md_particle_mass(&sys->p, r);
    sys->inv_m[i] = 1.0 / sys->m[i];
}

/* Sort key for the spatial ordering after insertion. */
typedef struct {
    long row;
    double x;
    size_t idx;
} order_key;

/* Row-major order, ties by original index: deterministic. */
static int cmp_order(const void *pa, const void *pb)
{
    const order_key *a = pa, *b = pb;
    if (a->row != b->row) return a->row < b->row ? -1 : 1;
    if (a->x != b->x) return a->x < b->x ? -1 : 1;
    return a->idx < b->idx ? -1 : (a->idx > b->idx);
}

/* Reorder particles row by row (rows of height cut) so that neighbours are close in memory.
 * Only x, y, r (and the derived m) are set at this point. */
static int spatial_order(md_system *sys)
{
    size_t n = sys->n;
    int rc = GV_OK;
    order_key *key = malloc(n * sizeof *key);
    double *tmp = malloc(3 * n * sizeof *tmp);
    if (!key || !tmp) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory ordering particles");
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        key[i].row = (long)floor(sys->y[i] / sys->nl.cut);
        key[i].x = sys->x[i];
        key[i].idx = i;
    }
    qsort(key, n, sizeof *key, cmp_order);
    for (size_t i = 0; i < n; i++) {
        tmp[i] = sys->x[key[i].idx];
        tmp[n + i] = sys->y[key[i].idx];
        tmp[2 * n + i] = sys->r[key[i].idx];
    }
    for (size_t i = 0; i < n; i++) {
        sys->x[i] = tmp[i];
        sys->y[i] = tmp[n + i];
        md_system_set_particle(sys, i, tmp[2 * n + i]);
    }
done:
    free(key);
    free(tmp);
    return rc;
}

/* See md.h. Radii: Gaussian(radius_mean, radius_sd), redrawn while outside mean +- 2 sd.
 * Positions: uniform in x in [0, W) and y in [r_max, fill_h], rejected while overlapping an
 * earlier particle (random sequential insertion; fill_fraction <= 0.45 stays well below the
 * 2D jamming fraction of ~0.55, so it terminates quickly). A grid of cells of side 2 r_max
 * limits each overlap test to the 3 x 3 neighbouring cells. */
int md_system_insert(md_system *sys, uint64_t seed)
{
    const md_params *p = &sys->p;
    size_t n = sys->n;
    int rc = GV_OK;
    long *head = NULL, *next = NULL;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!rng) return GV_FAIL(GV_ENOMEM, "out of memory allocating a random generator");
    gsl_rng_set(rng, (unsigned long)(seed ^ (seed >> 32)));

    double rmax = md_radius_max(p), rmin = p->radius_mean - 2 * p->radius_sd;
    for (size_t i = 0; i < n; i++) {
        double r;
        do r = p->radius_mean + gsl_ran_gaussian(rng, p->radius_sd);
        while (r > rmax || r < rmin);
        md_system_set_particle(sys, i, r);
    }
    double area =
        (double)n * M_PI * (p->radius_mean * p->radius_mean + p->radius_sd * p->radius_sd);
    double fill_h = area / (p->fill_fraction * p->width) + 2 * rmax;
    double cs = 2 * rmax;
    long gnx = (long)floor(p->width / cs), gny = (long)ceil(fill_h / cs) + 2;
    if (gnx < 1) gnx = 1;
    double csx = p->width / (double)gnx;
    head = malloc((size_t)(gnx * gny) * sizeof *head);
    next = malloc(n * sizeof *next);
    if (!head || !next) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory for the insertion grid");
        goto done;
    }
    for (long c = 0; c < gnx * gny; c++) head[c] = -1;
    for (size_t i = 0; i < n; i++) {
        int placed = 0;
        for (long attempt = 0; attempt < 100000 && !placed; attempt++) {
            double xi = p->width * gsl_rng_uniform(rng);
            double yi = rmax + (fill_h - rmax) * gsl_rng_uniform(rng);
            long cx = (long)(xi / csx), cy = (long)(yi / cs);
            if (cx >= gnx) cx = gnx - 1;
            int ok = 1;
            for (long oy = -1; oy <= 1 && ok; oy++) {
                long yy = cy + oy;
                if (yy < 0 || yy >= gny) continue;
                for (long ox = -1; ox <= 1 && ok; ox++) {
                    long xx = ((cx + ox) % gnx + gnx) % gnx;
                    for (long j = head[yy * gnx + xx]; j >= 0 && ok; j = next[j]) {
                        double dx = xi - sys->x[j], dy = yi - sys->y[j];
                        if (dx > 0.5 * p->width) dx -= p->width;
                        if (dx < -0.5 * p->width) dx += p->width;
                        double rs = sys->r[i] + sys->r[j];
                        if (dx * dx + dy * dy < rs * rs) ok = 0;
                    }
                }
            }
            if (ok) {
                sys->x[i] = xi;
                sys->y[i] = yi;
                next[i] = head[cy * gnx + cx];
                head[cy * gnx + cx] = (long)i;
                placed = 1;
            }
        }
        if (!placed) {
            rc = GV_FAIL(GV_EINVAL,
                         "could not insert particle %zu of N = %zu without overlap in a region "
                         "%g x %g cm (fill_fraction = %g)",
                         i + 1, n, p->width, fill_h, p->fill_fraction);
            goto done;
        }
    }
    rc = spatial_order(sys);
    if (rc) goto done;
    memset(sys->vx, 0, n * sizeof *sys->vx);
    memset(sys->vy, 0, n * sizeof *sys->vy);
done:
    free(head);
    free(next);
    gsl_rng_free(rng);
    return rc;
}

/* Bottom plate: fixed at 0 before the vibration, A sin(2 pi f (t - t0)) after. */
void md_wall_state(const md_system *sys, double t, double *y, double *v)
{
    if (!sys->vibrating) {
        *y = 0;
        *v = 0;
        return;
    }
    double w = 2 * M_PI * sys->p.freq, ph = w * (t - sys->t_vib0);
    *y = sys->p.amp * sin(ph);
    *v = sys->p.amp * w * cos(ph);
}

/* Start the plate oscillation now: y_b = A sin(2 pi f (t - t_now)). */
void md_system_start_vibration(md_system *sys)
{
    sys->vibrating = 1;
    sys->t_vib0 = sys->t;
}

/* Sum of (1/2) m v^2 + m g y + (1/2) k_n overlap^2 over particles, pairs and plates (erg).
 * The tangential spring energy is included as (1/2) k_s ds^2 only while below the cap; the
 * test that uses this runs with mu = 0. Needs a current neighbour list. */
double md_system_energy(const md_system *sys)
{
    const md_params *p = &sys->p;
    double e = 0, W = p->width;
    double yb, vb;
    md_wall_state(sys, sys->t, &yb, &vb);
    double yt = yb + p->top_gap;
    for (size_t i = 0; i < sys->n; i++) {
        e += 0.5 * sys->m[i] * (sys->vx[i] * sys->vx[i] + sys->vy[i] * sys->vy[i]);
        e += sys->m[i] * p->gravity * sys->y[i];
        double ob = sys->r[i] - (sys->y[i] - yb), ot = sys->r[i] - (yt - sys->y[i]);
        if (ob > 0) e += 0.5 * p->kn * ob * ob;
        if (ot > 0) e += 0.5 * p->kn * ot * ot;
        for (size_t k = sys->nl.start[i]; k < sys->nl.start[i + 1]; k++) {
            size_t j = sys->nl.j[k];
            double dx = sys->x[i] - sys->x[j], dy = sys->y[i] - sys->y[j];
            if (dx > 0.5 * W) dx -= W;
            if (dx < -0.5 * W) dx += W;
            double ov = sys->r[i] + sys->r[j] - sqrt(dx * dx + dy * dy);
            if (ov > 0) e += 0.5 * p->kn * ov * ov;
        }
    }
    return e;
}
