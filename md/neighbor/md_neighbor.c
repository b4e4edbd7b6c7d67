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

/* The cell grid of a rebuild: nx columns of width cwx >= cut (one column if fewer than 3
 * fit: the stencil would otherwise visit a column twice), ny rows of height cy >= cut from
 * ymin, at most ~4 n + 4096 cells. */
typedef struct {
    long nx, ny;
    size_t ncell;
    double cwx, cy, ymin;
} cell_grid;

/* Step 0: x wrapped back into [0, W) (the integrators do not wrap), the range of y; a
 * non-finite position or velocity is GV_EUNSTABLE. */
MD_INLINE int wrap_and_range(md_system *sys, double *ymin, double *ymax)
{
    const double W = sys->p.width;
    *ymin = INFINITY, *ymax = -INFINITY;
    for (size_t i = 0; i < sys->n; i++) {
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
        if (sys->y[i] < *ymin) *ymin = sys->y[i];
        if (sys->y[i] > *ymax) *ymax = sys->y[i];
    }
    if (sys->n == 0) *ymin = *ymax = 0;
    return GV_OK;
}

static void grid_of(const md_system *sys, double ymin, double ymax, cell_grid *g)
{
    const double W = sys->p.width, cut = sys->nl.cut;
    g->nx = (long)floor(W / cut);
    if (g->nx < 3) g->nx = 1;
    g->cwx = W / (double)g->nx;
    g->cy = cut;
    g->ymin = ymin;
    double span = ymax - ymin;
    g->ny = (long)floor(span / g->cy) + 1;
    long max_cells = 4 * (long)sys->n + 4096;
    if (g->ny * g->nx > max_cells) {
        g->ny = max_cells / g->nx;
        if (g->ny < 1) g->ny = 1;
        g->cy = span / (double)g->ny * (1 + 1e-12);
        if (g->cy < cut) g->cy = cut;
        g->ny = (long)floor(span / g->cy) + 1;
    }
    g->ncell = (size_t)(g->nx * g->ny);
}

/* Steps 1 and 2: bin the particles into cells (a counting sort, stable in the old index) and
 * renumber them in cell order (cell_start[c]: the first particle of cell c). */
MD_INLINE int bin_and_order(md_system *sys, const cell_grid *g)
{
    const size_t n = sys->n, ncell = g->ncell;
    void *cs = sys->nl.cell_start;
    if (grow(&cs, &sys->nl.cell_cap, ncell + 1, sizeof *sys->nl.cell_start)) return GV_ENOMEM;
    sys->nl.cell_start = cs;
    uint32_t *cell_start = sys->nl.cell_start;
    memset(cell_start, 0, (ncell + 1) * sizeof *cell_start);
    for (size_t i = 0; i < n; i++) {
        long cx = (long)(sys->x[i] / g->cwx), cyi = (long)((sys->y[i] - g->ymin) / g->cy);
        if (cx < 0) cx = 0;
        if (cx >= g->nx) cx = g->nx - 1;
        if (cyi >= g->ny) cyi = g->ny - 1;
        sys->nl.cell_of[i] = (uint32_t)(cyi * g->nx + cx);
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
    return GV_OK;
}

/* The current list becomes the old one (old indices), for the history transfer; the old
 * arrays are reused for the new list. */
static void keep_old_list(md_nlist *nl)
{
    size_t *ts = nl->old_start;
    nl->old_start = nl->start;
    nl->start = ts;
    uint32_t *tj = nl->old_j;
    nl->old_j = nl->j;
    nl->j = tj;
    double *td = nl->old_ds;
    nl->old_ds = nl->ds;
    nl->ds = td;
    size_t tc = nl->old_cap;
    nl->old_cap = nl->cap;
    nl->cap = tc;
}

/* Room for `need` list entries (i and rs2 are not swapped; j and ds are). */
static int reserve_entries(md_nlist *nl, size_t need)
{
    if (need > nl->i_cap) {
        void *pi = nl->i, *pr = nl->rs2;
        size_t cap_r = nl->i_cap;
        if (grow(&pi, &nl->i_cap, need, sizeof *nl->i)) return GV_ENOMEM;
        nl->i = pi;
        if (grow(&pr, &cap_r, need, sizeof *nl->rs2)) return GV_ENOMEM;
        nl->rs2 = pr;
    }
    if (need > nl->cap) {
        size_t cap_j = nl->cap, cap_d = nl->cap;
        void *pj = nl->j, *pd = nl->ds;
        if (grow(&pj, &cap_j, need, sizeof *nl->j)) return GV_ENOMEM;
        nl->j = pj;
        if (grow(&pd, &cap_d, need, sizeof *nl->ds)) return GV_ENOMEM;
        nl->ds = pd;
        nl->cap = cap_j;
    }
    return GV_OK;
}

/* The candidate ranges of cell c (column cx, row cyi) after its own cell: the neighbour cells
 * with a larger index, in the order left across the seam, right, upper left, upper, upper
 * right; ranges that touch are merged (away from the seam: [own, right] and [upper left ..
 * upper right], two loops per particle). The right neighbour across the seam has a smaller
 * index: that pair is found from the other side. Returns the number of ranges. */
MD_INLINE int cell_ranges(const cell_grid *g, const uint32_t *cell_start, long c, long cx,
                          long cyi, uint32_t ra0[6], uint32_t ra1[6])
{
    const long nx = g->nx;
    long nb[4];
    int nnb = 0, nr = 0;
    if (nx > 1) nb[nnb++] = cx + 1 < nx ? c + 1 : c + 1 - nx; /* right (may wrap) */
    if (cyi + 1 < g->ny) {
        long up = c + nx;
        if (nx > 1) {
            nb[nnb++] = cx > 0 ? up - 1 : up - 1 + nx;
            nb[nnb++] = up;
            nb[nnb++] = cx + 1 < nx ? up + 1 : up + 1 - nx;
        } else {
            nb[nnb++] = up;
        }
    }
    long left_wrap = (nx > 1 && cx == 0) ? c + nx - 1 : -1;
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
    return nr;
}

/* Entries (i, j) for j in [a0, a1) within the pair cut-off r_i + r_j + skin (no pair outside
 * it can touch before one of the two has moved skin/2), appended at *len: every candidate is
 * written and the length advanced only for the kept ones, so the loop is branch-free. */
MD_INLINE int list_range(md_system *sys, uint32_t i, uint32_t a0, uint32_t a1, size_t *len)
{
    if (reserve_entries(&sys->nl, *len + (a1 - a0))) return GV_ENOMEM;
    const double W = sys->p.width, halfW = 0.5 * W;
    const double *restrict x = sys->x, *restrict y = sys->y, *restrict r = sys->r;
    const double xi = x[i], yi = y[i], rs_skin = r[i] + sys->p.skin;
    uint32_t *restrict nbj = sys->nl.j, *restrict nbi = sys->nl.i;
    double *restrict nbds = sys->nl.ds, *restrict nbrs2 = sys->nl.rs2;
    size_t l = *len;
    sys->nl.candidates += (long)(a1 - a0);
    for (uint32_t j = a0; j < a1; j++) {
        double dx = xi - x[j];
        const double dy = yi - y[j];
        dx -= dx > halfW ? W : 0.0;
        dx += dx < -halfW ? W : 0.0;
        const double rc = rs_skin + r[j];
        const double rs = r[i] + r[j];
        nbrs2[l] = rs * rs;
        nbi[l] = i;
        nbj[l] = j;
        nbds[l] = 0;
        l += (size_t)(dx * dx + dy * dy < rc * rc);
    }
    *len = l;
    return GV_OK;
}

/* Step 3: for each i, the later particles of its own cell and of the neighbouring cells with
 * a larger index (each pair found exactly once, with no index test per candidate). */
MD_INLINE int list_pairs(md_system *sys, const cell_grid *g)
{
    const uint32_t *cell_start = sys->nl.cell_start;
    size_t len = 0;
    for (long c = 0, cx = 0, cyi = 0; c < (long)g->ncell;
         c++, cx = cx + 1 < g->nx ? cx + 1 : 0, cyi += cx == 0) {
        if (cell_start[c + 1] == cell_start[c]) continue; /* empty: nothing to list */
        uint32_t ra0[6], ra1[6];
        const int nr = cell_ranges(g, cell_start, c, cx, cyi, ra0, ra1);
        const uint32_t own_end = cell_start[c + 1];
        for (uint32_t i = cell_start[c]; i < own_end; i++) {
            sys->nl.start[i] = len;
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
                if (a1 > a0 && list_range(sys, i, a0, a1, &len)) return GV_ENOMEM;
            }
        }
    }
    sys->nl.start[sys->n] = len;
    if (len > sys->nl.hit_cap) {
        void *ph = sys->nl.hit, *pl = sys->nl.live;
        size_t cap_h = sys->nl.hit_cap, cap_l = sys->nl.hit_cap;
        if (grow(&ph, &cap_h, len, sizeof *sys->nl.hit)) return GV_ENOMEM;
        sys->nl.hit = ph;
        if (grow(&pl, &cap_l, len, sizeof *sys->nl.live)) return GV_ENOMEM;
        sys->nl.live = pl;
        sys->nl.hit_cap = cap_h;
    }
    return GV_OK;
}

/* Step 4: the shear history of pairs in contact (ds != 0) in the old list carried over to the
 * same pair in the new one; those entries are the new list's live ones (md_system.h). */
static void carry_history(md_system *sys)
{
    md_nlist *nl = &sys->nl;
    nl->n_live = 0;
    for (size_t o = 0; o < sys->n; o++) {
        for (size_t e = nl->old_start[o]; e < nl->old_start[o + 1]; e++) {
            if (nl->old_ds[e] == 0) continue;
            uint32_t a = nl->newpos[o], b = nl->newpos[nl->old_j[e]];
            if (a > b) {
                uint32_t t = a;
                a = b;
                b = t;
            }
            for (size_t k = nl->start[a]; k < nl->start[a + 1]; k++)
                if (nl->j[k] == b) {
                    nl->ds[k] = nl->old_ds[e];
                    nl->live[nl->n_live++] = (uint32_t)k;
                    break;
                }
        }
    }
    if (nl->n_live > 1) qsort(nl->live, nl->n_live, sizeof *nl->live, cmp_u32);
}

/* Step 5: the particles that can reach a plate before the next rebuild (the others' wall
 * shear history is cleared), and the positions of this rebuild. */
static void plate_lists(md_system *sys)
{
    const md_params *p = &sys->p;
    double half = 0.5 * p->skin;
    double bot_max = p->amp, top_min = p->top_gap - p->amp;
    sys->nl.n_bot = sys->nl.n_top = 0;
    for (size_t i = 0; i < sys->n; i++) {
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
}

/* See md_system.h. Steps 0-5 above: wrap and check, bin, renumber in cell order (so a cell's
 * particles are contiguous and pair (i, j) with i < j means cell(i) <= cell(j)), list the
 * pairs, carry the shear history over, and list the particles near the plates. */
MD_HOT int md_neighbor_rebuild(md_system *sys)
{
    double ymin, ymax;
    cell_grid g;
    const double t_bin = md_prof_start(sys);
    int rc = wrap_and_range(sys, &ymin, &ymax);
    if (rc) return rc;
    grid_of(sys, ymin, ymax, &g);
    if ((rc = bin_and_order(sys, &g)) != GV_OK) return rc;
    md_prof_stop(sys, MD_PH_BIN, t_bin);
    keep_old_list(&sys->nl);
    int had_list = sys->nl.rebuilds > 0;
    {
        const double t_list = md_prof_start(sys);
        if ((rc = list_pairs(sys, &g)) != GV_OK) return rc;
        md_prof_stop(sys, MD_PH_LIST, t_list);
    }
    const double t_carry = md_prof_start(sys);
    sys->nl.n_live = 0;
    if (had_list && sys->law != &md_contact_frictionless) carry_history(sys);
    plate_lists(sys);
    sys->nl.rebuilds++;
    md_prof_stop(sys, MD_PH_CARRY, t_carry);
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
    const double t_moved = md_prof_start(sys);
    if (md_threaded(sys) && !md_threads_run(sys, moved_task, &jb)) {
        const int nt = sys->threads < MD_THREADS_MAX ? sys->threads : MD_THREADS_MAX;
        for (int t = 0; t < nt; t++) moved |= jb.moved[t];
    } else {
        moved = moved_any(sys, 0, sys->n);
    }
    md_prof_stop(sys, MD_PH_MOVED, t_moved);
    return moved ? md_neighbor_rebuild(sys) : GV_OK;
}
