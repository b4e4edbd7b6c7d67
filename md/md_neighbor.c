/* md_neighbor.c: cell lists and Verlet neighbour lists with a skin.
 *
 * The list holds every pair (i, j), i < j, closer than r_i + r_j + skin at the rebuild,
 * grouped by i; cells have sides >= cut = 2 r_max + skin, so a 3 x 3 block of cells holds
 * every candidate. While no particle has moved more than skin/2 since the rebuild, no pair
 * outside the list can touch (each moved at most skin/2 towards the other), so the list stays
 * complete. A rebuild renumbers the particles in cell order (memory locality, and a pair
 * search without index tests). Each entry carries the pair's shear displacement; a rebuild
 * moves it to the entry of the same pair in the new list (the history is keyed by the pair);
 * a pair that left the list was not in contact, and the force loop resets the history of a
 * listed pair as soon as it is out of contact. Cost O(N) per rebuild (counting sort into
 * cells), plus O(N) per step for the displacement test.
 */
#include "md.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"

/* Grow an array to at least `need` entries of size `sz` (doubling). */
static int grow(void **ptr, size_t *cap, size_t need, size_t sz)
{
    if (need <= *cap) return GV_OK;
    size_t nc = *cap ? *cap : 64;
    while (nc < need) nc *= 2;
    void *np = realloc(*ptr, nc * sz);
    if (!np) return GV_FAIL(GV_ENOMEM, "out of memory growing the neighbour list");
    *ptr = np;
    *cap = nc;
    return GV_OK;
}

/* qsort comparison of two uint32_t. */
static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

/* Reorder every per-particle array so that particle k of the new order is old particle
 * order[k]. Pointers are swapped with the scratch array, so no allocation happens. */
static void permute(md_system *sys, const uint32_t *order)
{
    size_t n = sys->n;
    double **arr[32];
    int na = 0;
    double **base[] = {&sys->x, &sys->y, &sys->vx,    &sys->vy,     &sys->fx,    &sys->fy,
                       &sys->r, &sys->m, &sys->inv_m, &sys->ds_bot, &sys->ds_top};
    for (size_t k = 0; k < sizeof base / sizeof base[0]; k++) arr[na++] = base[k];
    for (int k = 0; k < 4; k++)
        if (sys->gear.gx[k]) {
            arr[na++] = &sys->gear.gx[k];
            arr[na++] = &sys->gear.gy[k];
        }
    double **gear_pred[] = {&sys->gear.px, &sys->gear.py, &sys->gear.pvx, &sys->gear.pvy};
    for (int k = 0; k < 4; k++)
        if (*gear_pred[k]) arr[na++] = gear_pred[k];
    for (int a = 0; a < na; a++) {
        double *src = *arr[a], *dst = sys->nl.scratch;
        for (size_t k = 0; k < n; k++) dst[k] = src[order[k]];
        *arr[a] = dst;
        sys->nl.scratch = src;
    }
    uint32_t *tmp = sys->nl.cell_of; /* free at this point */
    for (size_t k = 0; k < n; k++) tmp[k] = sys->id[order[k]];
    sys->nl.cell_of = sys->id;
    sys->id = tmp;
}

/* See md.h. Steps: (1) bin particles into cells (counting sort, stable in the old index);
 * (2) renumber the particles in cell order, so a cell's particles are contiguous and pair
 * (i, j) with i < j means cell(i) <= cell(j); (3) list, for each i, the later particles of its
 * own cell and of the neighbouring cells with a larger index (each pair found exactly once,
 * with no index test per candidate); (4) carry the shear displacement of every old entry in
 * contact over to the same pair in the new list. */
MD_HOT int md_neighbor_rebuild(md_system *sys)
{
    const md_params *p = &sys->p;
    size_t n = sys->n;
    double W = p->width, cut = sys->nl.cut;
    double ymin = INFINITY, ymax = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        /* periodic x: back into [0, W) (the integrators do not wrap) */
        double xi = sys->x[i];
        xi -= xi >= W ? W : 0.0;
        xi += xi < 0 ? W : 0.0;
        sys->x[i] = xi;
        if (!isfinite(sys->x[i]) || !isfinite(sys->y[i]) || !isfinite(sys->vx[i]) ||
            !isfinite(sys->vy[i]))
            return GV_FAIL(GV_EUNSTABLE,
                           "particle %u has a non-finite position or velocity at t = %g s "
                           "(step %ld): the integration blew up",
                           (unsigned)sys->id[i], sys->t, sys->steps);
        if (sys->y[i] < ymin) ymin = sys->y[i];
        if (sys->y[i] > ymax) ymax = sys->y[i];
    }
    if (n == 0) ymin = ymax = 0;

    /* cell grid: columns of width >= cut (one column if fewer than 3 fit: the stencil would
     * otherwise visit a column twice), rows of height >= cut, at most ~4 n + 4096 cells */
    long nx = (long)floor(W / cut);
    if (nx < 3) nx = 1;
    double cwx = W / (double)nx;
    double cy = cut;
    double span = ymax - ymin;
    long ny = (long)floor(span / cy) + 1;
    long max_cells = 4 * (long)n + 4096;
    if (ny * nx > max_cells) {
        ny = max_cells / nx;
        if (ny < 1) ny = 1;
        cy = span / (double)ny * (1 + 1e-12);
        if (cy < cut) cy = cut;
        ny = (long)floor(span / cy) + 1;
    }
    size_t ncell = (size_t)(nx * ny);
    void *cs = sys->nl.cell_start;
    if (grow(&cs, &sys->nl.cell_cap, ncell + 1, sizeof *sys->nl.cell_start)) return GV_ENOMEM;
    sys->nl.cell_start = cs;
    uint32_t *cell_start = sys->nl.cell_start;
    memset(cell_start, 0, (ncell + 1) * sizeof *cell_start);
    for (size_t i = 0; i < n; i++) {
        long cx = (long)(sys->x[i] / cwx), cyi = (long)((sys->y[i] - ymin) / cy);
        if (cx < 0) cx = 0;
        if (cx >= nx) cx = nx - 1;
        if (cyi >= ny) cyi = ny - 1;
        sys->nl.cell_of[i] = (uint32_t)(cyi * nx + cx);
        cell_start[sys->nl.cell_of[i] + 1]++;
    }
    for (size_t c = 0; c < ncell; c++) cell_start[c + 1] += cell_start[c];
    /* order[k] = old index of new particle k; cell_start[c] advances, then is restored */
    uint32_t *order = sys->nl.cell_list;
    for (size_t i = 0; i < n; i++) {
        uint32_t k = cell_start[sys->nl.cell_of[i]]++;
        order[k] = (uint32_t)i;
        sys->nl.newpos[i] = k;
    }
    for (size_t c = ncell; c > 0; c--) cell_start[c] = cell_start[c - 1];
    cell_start[0] = 0;
    permute(sys, order);

    /* keep the previous list (old indices) for the history transfer */
    size_t *ts = sys->nl.old_start;
    sys->nl.old_start = sys->nl.start;
    sys->nl.start = ts;
    uint32_t *tj = sys->nl.old_j;
    sys->nl.old_j = sys->nl.j;
    sys->nl.j = tj;
    double *td = sys->nl.old_ds;
    sys->nl.old_ds = sys->nl.ds;
    sys->nl.ds = td;
    size_t tc = sys->nl.old_cap;
    sys->nl.old_cap = sys->nl.cap;
    sys->nl.cap = tc;
    int had_list = sys->nl.rebuilds > 0;

    const double *restrict x = sys->x, *restrict y = sys->y, *restrict r = sys->r;
    const double skin = p->skin, halfW = 0.5 * W;
    size_t len = 0;
    for (long c = 0, cx = 0, cyi = 0; c < (long)ncell; c++, cx = cx + 1 < nx ? cx + 1 : 0,
              cyi += cx == 0) {
        if (cell_start[c + 1] == cell_start[c]) continue; /* empty: nothing to list */
        /* neighbour cells with a larger index, in increasing order */
        long nb[4];
        int nnb = 0;
        if (nx > 1) nb[nnb++] = cx + 1 < nx ? c + 1 : c + 1 - nx; /* right (may wrap) */
        if (cyi + 1 < ny) {
            long up = c + nx;
            if (nx > 1) {
                nb[nnb++] = cx > 0 ? up - 1 : up - 1 + nx;
                nb[nnb++] = up;
                nb[nnb++] = cx + 1 < nx ? up + 1 : up + 1 - nx;
            } else {
                nb[nnb++] = up;
            }
        }
        /* the right neighbour across the seam has a smaller index: that pair is found from
         * the other side (its left neighbour is this cell, with a larger index) */
        long left_wrap = (nx > 1 && cx == 0) ? c + nx - 1 : -1;
        /* candidate ranges after the own cell, in the order own, left across the seam,
         * right, upper left, upper, upper right; ranges that touch are merged (away from
         * the seam: [own, right] and [upper left .. upper right], two loops per particle) */
        uint32_t ra0[6], ra1[6];
        int nr = 0;
        for (int s = -1; s < nnb; s++) {
            long cc = s < 0 ? left_wrap : nb[s];
            if (cc <= c) continue; /* also skips left_wrap = -1 */
            const uint32_t a0 = cell_start[cc], a1 = cell_start[cc + 1];
            if (a1 <= a0) continue;
            if (nr > 0 && ra1[nr - 1] == a0) {
                ra1[nr - 1] = a1;
            } else {
                ra0[nr] = a0;
                ra1[nr] = a1;
                nr++;
            }
        }
        const uint32_t own_end = cell_start[c + 1];
        for (uint32_t i = cell_start[c]; i < own_end; i++) {
            sys->nl.start[i] = len;
            const double xi = x[i], yi = y[i], rs_skin = r[i] + skin;
            for (int s = -1; s < nr; s++) {
                uint32_t a0, a1;
                if (s < 0) { /* own cell after i, merged with the first range if it follows */
                    a0 = i + 1;
                    a1 = own_end;
                    if (nr > 0 && ra0[0] == own_end) {
                        a1 = ra1[0];
                        s = 0;
                    }
                } else {
                    a0 = ra0[s];
                    a1 = ra1[s];
                }
                if (a1 <= a0) continue;
                /* room for every candidate of this range, so the loop below is branch-free */
                if (len + (a1 - a0) > sys->nl.i_cap) { /* nb_i, nb_rs2 are not swapped */
                    void *pi = sys->nl.i, *pr = sys->nl.rs2;
                    size_t cap_r = sys->nl.i_cap;
                    if (grow(&pi, &sys->nl.i_cap, len + (a1 - a0), sizeof *sys->nl.i))
                        return GV_ENOMEM;
                    sys->nl.i = pi;
                    if (grow(&pr, &cap_r, len + (a1 - a0), sizeof *sys->nl.rs2))
                        return GV_ENOMEM;
                    sys->nl.rs2 = pr;
                }
                if (len + (a1 - a0) > sys->nl.cap) {
                    size_t cap_j = sys->nl.cap, cap_d = sys->nl.cap, need = len + (a1 - a0);
                    void *pj = sys->nl.j, *pd = sys->nl.ds;
                    if (grow(&pj, &cap_j, need, sizeof *sys->nl.j)) return GV_ENOMEM;
                    sys->nl.j = pj;
                    if (grow(&pd, &cap_d, need, sizeof *sys->nl.ds)) return GV_ENOMEM;
                    sys->nl.ds = pd;
                    sys->nl.cap = cap_j;
                }
                uint32_t *restrict nbj = sys->nl.j, *restrict nbi = sys->nl.i;
                double *restrict nbds = sys->nl.ds, *restrict nbrs2 = sys->nl.rs2;
                for (uint32_t j = a0; j < a1; j++) {
                    double dx = xi - x[j];
                    const double dy = yi - y[j];
                    dx -= dx > halfW ? W : 0.0;
                    dx += dx < -halfW ? W : 0.0;
                    /* pair cut-off r_i + r_j + skin: no pair outside it can touch before
                     * one of the two has moved skin/2 */
                    const double rc = rs_skin + r[j];
                    const double rs = r[i] + r[j];
                    nbrs2[len] = rs * rs;
                    nbi[len] = i;
                    nbj[len] = j;
                    nbds[len] = 0;
                    len += (size_t)(dx * dx + dy * dy < rc * rc);
                }
            }
        }
    }
    sys->nl.start[n] = len;
    if (len > sys->nl.hit_cap) {
        void *ph = sys->nl.hit, *pl = sys->nl.live;
        size_t cap_h = sys->nl.hit_cap, cap_l = sys->nl.hit_cap;
        if (grow(&ph, &cap_h, len, sizeof *sys->nl.hit)) return GV_ENOMEM;
        sys->nl.hit = ph;
        if (grow(&pl, &cap_l, len, sizeof *sys->nl.live)) return GV_ENOMEM;
        sys->nl.live = pl;
        sys->nl.hit_cap = cap_h;
    }

    /* carry over the shear history of pairs in contact (ds != 0), keyed by the pair; those
     * entries are the new list's live ones (md.h) */
    sys->nl.n_live = 0;
    if (had_list && sys->law != &md_contact_frictionless) {
        for (size_t o = 0; o < n; o++) {
            for (size_t e = sys->nl.old_start[o]; e < sys->nl.old_start[o + 1]; e++) {
                if (sys->nl.old_ds[e] == 0) continue;
                uint32_t a = sys->nl.newpos[o], b = sys->nl.newpos[sys->nl.old_j[e]];
                if (a > b) {
                    uint32_t t = a;
                    a = b;
                    b = t;
                }
                for (size_t k = sys->nl.start[a]; k < sys->nl.start[a + 1]; k++)
                    if (sys->nl.j[k] == b) {
                        sys->nl.ds[k] = sys->nl.old_ds[e];
                        sys->nl.live[sys->nl.n_live++] = (uint32_t)k;
                        break;
                    }
            }
        }
        if (sys->nl.n_live > 1) qsort(sys->nl.live, sys->nl.n_live, sizeof *sys->nl.live, cmp_u32);
    }

    /* particles that can reach a plate before the next rebuild */
    double half = 0.5 * p->skin;
    double bot_max = p->amp, top_min = p->top_gap - p->amp;
    sys->nl.n_bot = sys->nl.n_top = 0;
    for (size_t i = 0; i < n; i++) {
        if (sys->y[i] - sys->r[i] - half <= bot_max)
            sys->nl.bot[sys->nl.n_bot++] = (uint32_t)i;
        else
            sys->ds_bot[i] = 0;
        if (sys->y[i] + sys->r[i] + half >= top_min)
            sys->nl.top[sys->nl.n_top++] = (uint32_t)i;
        else
            sys->ds_top[i] = 0;
        sys->nl.x0[i] = sys->x[i];
        sys->nl.y0[i] = sys->y[i];
    }
    sys->nl.rebuilds++;
    return GV_OK;
}

/* 1 if a particle of [lo, hi) moved more than skin/2 since the last rebuild (NaN positions
 * count as moved). One branch-free pass (it vectorises; a rebuild is needed only every tens
 * of steps, so an early exit would rarely save anything). */
MD_INLINE int moved_any(const md_system *sys, size_t lo, size_t hi)
{
    const double W = sys->p.width, halfW = 0.5 * W, lim2 = 0.25 * sys->p.skin * sys->p.skin;
    const double *restrict x = sys->x, *restrict y = sys->y, *restrict x0 = sys->nl.x0,
                           *restrict y0 = sys->nl.y0;
    int moved = 0;
    for (size_t i = lo; i < hi; i++) {
        double dx = x[i] - x0[i];
        const double dy = y[i] - y0[i];
        dx -= dx > halfW ? W : 0.0;
        dx += dx < -halfW ? W : 0.0;
        moved |= !(dx * dx + dy * dy <= lim2);
    }
    return moved;
}

/* The threaded test (md.h, "threads"): part t tests its range of particles; the OR of the
 * parts is the serial answer. */
typedef struct {
    const md_system *sys;
    int moved[MD_THREADS_MAX];
} moved_job;

MD_HOT static void moved_task(void *ctx, int t, int nt)
{
    moved_job *jb = ctx;
    const size_t n = jb->sys->n;
    jb->moved[t] = moved_any(jb->sys, n * (size_t)t / (size_t)nt, n * (size_t)(t + 1) / (size_t)nt);
}

/* See md.h. */
MD_HOT int md_neighbor_update(md_system *sys)
{
    int moved = 0;
    moved_job jb;
    jb.sys = sys;
    if (md_threaded(sys) && !md_threads_run(sys, moved_task, &jb)) {
        const int nt = sys->threads < MD_THREADS_MAX ? sys->threads : MD_THREADS_MAX;
        for (int t = 0; t < nt; t++) moved |= jb.moved[t];
    } else {
        moved = moved_any(sys, 0, sys->n);
    }
    return moved ? md_neighbor_rebuild(sys) : GV_OK;
}
