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

/* The per-particle arrays a rebuild reorders, into arr (at most 32); their number. */
static int particle_arrays(md_system *sys, double **arr[32])
{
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
    return na;
}

/* The reordering of a rebuild: array a is written into dst[a] (the scratch array, then each
 * array's old storage in turn) and the last old storage becomes the scratch. */
typedef struct {
    double **arr[32];
    double *dst[33];
    int na;
    const uint32_t *order;
} permutation;

static void permutation_of(md_system *sys, const uint32_t *order, permutation *pm)
{
    pm->na = particle_arrays(sys, pm->arr);
    pm->order = order;
    pm->dst[0] = sys->nl.scratch;
    for (int a = 0; a < pm->na; a++) pm->dst[a + 1] = *pm->arr[a];
}

/* Particles [lo, hi) of array a of the permutation. */
static void permute_range(const permutation *pm, int a, size_t lo, size_t hi)
{
    const double *restrict src = *pm->arr[a];
    double *restrict dst = pm->dst[a];
    const uint32_t *restrict order = pm->order;
    for (size_t k = lo; k < hi; k++) dst[k] = src[order[k]];
}

/* Particles [lo, hi) of the new ids, into the free cell_of array. */
static void permute_ids(md_system *sys, const uint32_t *order, size_t lo, size_t hi)
{
    for (size_t k = lo; k < hi; k++) sys->nl.cell_of[k] = sys->id[order[k]];
}

/* The arrays and ids take their new storage. */
static void permutation_done(md_system *sys, const permutation *pm)
{
    for (int a = 0; a < pm->na; a++) *pm->arr[a] = pm->dst[a];
    sys->nl.scratch = pm->dst[pm->na];
    uint32_t *tmp = sys->nl.cell_of;
    sys->nl.cell_of = sys->id;
    sys->id = tmp;
}

/* Reorder every per-particle array so that particle k of the new order is old particle
 * order[k]. Pointers are swapped with the scratch array, so no allocation happens. */
static void permute(md_system *sys, const uint32_t *order)
{
    permutation pm;
    permutation_of(sys, order, &pm);
    for (int a = 0; a < pm.na; a++) permute_range(&pm, a, 0, sys->n);
    permute_ids(sys, order, 0, sys->n);
    permutation_done(sys, &pm);
}

/* The cell grid of a rebuild: nx columns of width cwx >= cut (one column if fewer than 3
 * fit: the stencil would otherwise visit a column twice), ny rows of height cy >= cut from
 * ymin, at most ~4 n + 4096 cells. */
typedef struct {
    long nx, ny;
    size_t ncell;
    double cwx, cy, ymin;
} cell_grid;

/* Step 0 for particles [lo, hi): x wrapped back into [0, W) (the integrators do not wrap),
 * the range of y into *ymin, *ymax; returns the first particle with a non-finite position or
 * velocity (the later ones are left unwrapped), or hi. */
MD_INLINE size_t wrap_range(md_system *sys, size_t lo, size_t hi, double *ymin, double *ymax)
{
    const double W = sys->p.width;
    *ymin = INFINITY, *ymax = -INFINITY;
    for (size_t i = lo; i < hi; i++) {
        double xi = sys->x[i];
        xi -= xi >= W ? W : 0.0;
        xi += xi < 0 ? W : 0.0;
        sys->x[i] = xi;
        if (!isfinite(sys->x[i]) || !isfinite(sys->y[i]) || !isfinite(sys->vx[i]) ||
            !isfinite(sys->vy[i]))
            return i;
        if (sys->y[i] < *ymin) *ymin = sys->y[i];
        if (sys->y[i] > *ymax) *ymax = sys->y[i];
    }
    return hi;
}

/* GV_EUNSTABLE for particle i's non-finite state. */
static int blew_up(const md_system *sys, size_t i)
{
    return GV_FAIL(GV_EUNSTABLE,
                   "particle %u has a non-finite position or velocity at t = %g s "
                   "(step %ld): the integration blew up",
                   (unsigned)sys->id[i], sys->t, sys->steps);
}

/* Step 0: wrap_range over every particle; a non-finite state is GV_EUNSTABLE. */
MD_INLINE int wrap_and_range(md_system *sys, double *ymin, double *ymax)
{
    const size_t bad = wrap_range(sys, 0, sys->n, ymin, ymax);
    if (bad < sys->n) return blew_up(sys, bad);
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

/* The cell of each particle of [lo, hi) into cell_of. */
MD_INLINE void cells_of(md_system *sys, const cell_grid *g, size_t lo, size_t hi)
{
    for (size_t i = lo; i < hi; i++) {
        long cx = (long)(sys->x[i] / g->cwx), cyi = (long)((sys->y[i] - g->ymin) / g->cy);
        if (cx < 0) cx = 0;
        if (cx >= g->nx) cx = g->nx - 1;
        if (cyi >= g->ny) cyi = g->ny - 1;
        sys->nl.cell_of[i] = (uint32_t)(cyi * g->nx + cx);
    }
}

/* Room for the grid's cell_start. */
static int cells_reserve(md_system *sys, const cell_grid *g)
{
    void *cs = sys->nl.cell_start;
    if (grow(&cs, &sys->nl.cell_cap, g->ncell + 1, sizeof *sys->nl.cell_start)) return GV_ENOMEM;
    sys->nl.cell_start = cs;
    return GV_OK;
}

/* From cell_of: cell_start (the first particle of each cell in the new order) and the new
 * order (a counting sort, stable in the old index): order[k] (in cell_list) the old index of
 * new particle k, newpos[i] the new index of old particle i. */
static void order_by_cell(md_system *sys, const cell_grid *g)
{
    const size_t n = sys->n, ncell = g->ncell;
    uint32_t *cell_start = sys->nl.cell_start;
    memset(cell_start, 0, (ncell + 1) * sizeof *cell_start);
    for (size_t i = 0; i < n; i++) cell_start[sys->nl.cell_of[i] + 1]++;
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
}

/* Steps 1 and 2: bin the particles into cells (a counting sort, stable in the old index) and
 * renumber them in cell order (cell_start[c]: the first particle of cell c). */
MD_INLINE int bin_and_order(md_system *sys, const cell_grid *g)
{
    if (cells_reserve(sys, g)) return GV_ENOMEM;
    cells_of(sys, g, 0, sys->n);
    order_by_cell(sys, g);
    permute(sys, sys->nl.cell_list);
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

/* Room for `need` entries in buffer b (doubling). */
static int reserve_buf(md_entry_buf *b, size_t need)
{
    if (need <= b->cap) return GV_OK;
    size_t nc = b->cap ? b->cap : 1024;
    while (nc < need) nc *= 2;
    void *pi = realloc(b->i, nc * sizeof *b->i);
    if (pi) b->i = pi;
    void *pj = realloc(b->j, nc * sizeof *b->j);
    if (pj) b->j = pj;
    void *pr = realloc(b->rs2, nc * sizeof *b->rs2);
    if (pr) b->rs2 = pr;
    if (!pi || !pj || !pr) return GV_FAIL(GV_ENOMEM, "out of memory growing the neighbour list");
    b->cap = nc;
    return GV_OK;
}

/* Where the entries of a pair search go: the list's arrays, or a thread's buffer. */
typedef struct {
    uint32_t *i, *j;
    double *rs2;
} entry_out;

/* Room for `need` entries in the list (t = 0) or thread t's buffer, and where they go. */
static int entry_target(md_system *sys, int t, size_t need, entry_out *o)
{
    if (t == 0) {
        if (reserve_entries(&sys->nl, need)) return GV_ENOMEM;
        *o = (entry_out){sys->nl.i, sys->nl.j, sys->nl.rs2};
    } else {
        md_entry_buf *b = &sys->nl.tbuf[t];
        if (reserve_buf(b, need)) return GV_ENOMEM;
        *o = (entry_out){b->i, b->j, b->rs2};
    }
    return GV_OK;
}

/* Entries (i, j) for j in [a0, a1) within the pair cut-off r_i + r_j + skin (no pair outside
 * it can touch before one of the two has moved skin/2), written to o from position l on;
 * returns the new length. Every candidate is written and the length advanced only for the
 * kept ones, so the loop is branch-free (room for a1 - a0 entries reserved by the caller;
 * the shear histories are zeroed afterwards, once for the whole list). */
MD_INLINE size_t list_range(const md_system *sys, const entry_out *o, uint32_t i, uint32_t a0,
                            uint32_t a1, size_t l)
{
    const double W = sys->p.width, halfW = 0.5 * W;
    const double *restrict x = sys->x, *restrict y = sys->y, *restrict r = sys->r;
    const double xi = x[i], yi = y[i], ri = r[i], rs_skin = ri + sys->p.skin;
    uint32_t *restrict nbj = o->j, *restrict nbi = o->i;
    double *restrict nbrs2 = o->rs2;
    for (uint32_t j = a0; j < a1; j++) {
        double dx = xi - x[j];
        const double dy = yi - y[j];
        dx -= dx > halfW ? W : 0.0;
        dx += dx < -halfW ? W : 0.0;
        const double rc = rs_skin + r[j];
        const double rs = ri + r[j];
        nbrs2[l] = rs * rs;
        nbi[l] = i;
        nbj[l] = j;
        l += (size_t)(dx * dx + dy * dy < rc * rc);
    }
    return l;
}

/* Step 3 for the cells [c0, c1): for each i, the later particles of its own cell and of the
 * neighbouring cells with a larger index (each pair found exactly once, with no index test per
 * candidate), into the list (t = 0) or thread t's buffer, from *len on; start[i] is set to
 * the position in that target. *cand counts the candidates examined. */
MD_INLINE int list_cells(md_system *sys, const cell_grid *g, int t, long c0, long c1,
                         size_t *len_io, long *cand)
{
    const uint32_t *cell_start = sys->nl.cell_start;
    size_t len = *len_io;
    for (long c = c0, cx = c0 % g->nx, cyi = c0 / g->nx; c < c1;
         c++, cx = cx + 1 < g->nx ? cx + 1 : 0, cyi += cx == 0) {
        if (cell_start[c + 1] == cell_start[c]) continue; /* empty: nothing to list */
        uint32_t ra0[6], ra1[6];
        const int nr = cell_ranges(g, cell_start, c, cx, cyi, ra0, ra1);
        const uint32_t own_end = cell_start[c + 1];
        /* room for every candidate of the cell's particles, reserved once */
        size_t span = own_end - cell_start[c];
        for (int s = 0; s < nr; s++) span += ra1[s] - ra0[s];
        entry_out o;
        if (entry_target(sys, t, len + (own_end - cell_start[c]) * span, &o)) return GV_ENOMEM;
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
                if (a1 > a0) {
                    *cand += (long)(a1 - a0);
                    len = list_range(sys, &o, i, a0, a1, len);
                }
            }
        }
    }
    *len_io = len;
    return GV_OK;
}

/* Room in hit and live for a list of len entries. */
static int reserve_hits(md_system *sys, size_t len)
{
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

/* Step 3: the pair search over every cell. */
MD_INLINE int list_pairs(md_system *sys, const cell_grid *g)
{
    size_t len = 0;
    if (list_cells(sys, g, 0, 0, (long)g->ncell, &len, &sys->nl.candidates)) return GV_ENOMEM;
    sys->nl.start[sys->n] = len;
    memset(sys->nl.ds, 0, len * sizeof *sys->nl.ds);
    return reserve_hits(sys, len);
}

/* Step 4: the shear history of pairs in contact (ds != 0) in the old list carried over to the
 * same pair in the new one; those entries are the new list's live ones (md_system.h). Only
 * the old live entries can hold a nonzero ds, so only they are visited (in place: the new
 * live list is written behind the old one's read position); the owner o of an old entry is
 * found by bisection in old_start. (A loop over every old particle, ~1.3 entries each, paid
 * a mispredicted exit for nearly every particle: 0.68 ms of a rebuild at N = 1e5.) */
static void carry_history(md_system *sys)
{
    md_nlist *nl = &sys->nl;
    const size_t n = sys->n;
    const size_t *restrict old_start = nl->old_start, *restrict start = nl->start;
    const uint32_t *restrict old_j = nl->old_j, *restrict newpos = nl->newpos,
                             *restrict nj = nl->j;
    const double *restrict old_ds = nl->old_ds;
    double *restrict ds = nl->ds;
    uint32_t *live = nl->live;
    const size_t n_old = nl->n_live;
    size_t n_live = 0;
    for (size_t a = 0; a < n_old; a++) {
        const size_t e = live[a];
        if (old_ds[e] == 0) continue;
        size_t lo = 0, hi = n; /* o: the last particle with old_start[o] <= e */
        while (hi - lo > 1) {
            const size_t c = lo + (hi - lo) / 2;
            if (old_start[c] <= e)
                lo = c;
            else
                hi = c;
        }
        uint32_t u = newpos[lo], v = newpos[old_j[e]];
        if (u > v) {
            uint32_t t = u;
            u = v;
            v = t;
        }
        for (size_t k = start[u]; k < start[u + 1]; k++)
            if (nj[k] == v) {
                ds[k] = old_ds[e];
                live[n_live++] = (uint32_t)k;
                break;
            }
    }
    nl->n_live = n_live;
    if (n_live > 1) qsort(live, n_live, sizeof *live, cmp_u32);
}

/* Step 5: the particles that can reach a plate before the next rebuild (the others' wall
 * shear history is cleared), and the positions of this rebuild. */
/* Particles [lo, hi): written to bot and top from *nb, *nt on (advanced), or only counted
 * with write = 0; with write = 1 the wall histories of the others are cleared and x0, y0
 * set. */
MD_INLINE void plate_range(md_system *sys, size_t lo, size_t hi, int write, size_t *nb,
                           size_t *nt)
{
    const md_params *p = &sys->p;
    const double half = 0.5 * p->skin, bot_max = p->amp, top_min = p->top_gap - p->amp;
    const double *restrict y = sys->y, *restrict r = sys->r;
    size_t b = *nb, t = *nt;
    for (size_t i = lo; i < hi; i++) {
        const int near_bot = y[i] - r[i] - half <= bot_max, near_top = y[i] + r[i] + half >= top_min;
        if (write) {
            if (near_bot)
                sys->nl.bot[b] = (uint32_t)i;
            else
                sys->ds_bot[i] = 0;
            if (near_top)
                sys->nl.top[t] = (uint32_t)i;
            else
                sys->ds_top[i] = 0;
            sys->nl.x0[i] = sys->x[i];
            sys->nl.y0[i] = y[i];
        }
        b += (size_t)near_bot;
        t += (size_t)near_top;
    }
    *nb = b, *nt = t;
}

static void plate_lists(md_system *sys)
{
    sys->nl.n_bot = sys->nl.n_top = 0;
    plate_range(sys, 0, sys->n, 1, &sys->nl.n_bot, &sys->nl.n_top);
}

/* ---- the threaded rebuild (md.h, "threads") ----
 *
 * The serial rebuild's steps on sys->threads parts, with its results bit for bit (the same
 * order, list entries, shear histories and plate lists): particles are split into ranges of
 * consecutive indices. Wrapping, the cell of each particle, the reordering of every array
 * (array by array, a barrier between two: the storage array a is written into is array
 * a - 1's old storage) and the plate lists (counted per part, then written at the part's
 * offset) are per particle. The pair search splits the cells at the cells of the particles
 * of its learnt split (MD_SPLIT_LIST, from the parts' times; n t / T until learnt); part t lists its cells' entries in the serial order into its own buffer (part 0
 * straight into the list), and after a barrier every part copies its entries to its offset,
 * the sum of the lengths of the parts before it, and adds that offset to its start[]. The
 * counting sort and the history carried over stay serial (O(n) with a few operations per
 * particle; the carry visits only pairs in contact). */
typedef struct {
    md_system *sys;
    cell_grid g;
    permutation pm;
    int nt;
    size_t lo[MD_THREADS_MAX + 1]; /* particle parts */
    long c[MD_THREADS_MAX + 1];    /* cell parts of the pair search */
    double ymin[MD_THREADS_MAX], ymax[MD_THREADS_MAX];
    size_t bad[MD_THREADS_MAX];
    size_t len[MD_THREADS_MAX], nb[MD_THREADS_MAX], ntop[MD_THREADS_MAX];
    long cand[MD_THREADS_MAX];
    int rc[MD_THREADS_MAX];
    double sec[MD_THREADS_MAX]; /* each part's time of the pair search (md_split_learn) */
} rebuild_job;

MD_HOT static void wrap_task(void *ctx, int t, int nt)
{
    rebuild_job *jb = ctx;
    (void)nt;
    jb->bad[t] = wrap_range(jb->sys, jb->lo[t], jb->lo[t + 1], &jb->ymin[t], &jb->ymax[t]);
}

MD_HOT static void cells_task(void *ctx, int t, int nt)
{
    rebuild_job *jb = ctx;
    (void)nt;
    cells_of(jb->sys, &jb->g, jb->lo[t], jb->lo[t + 1]);
}

static void permute_task(void *ctx, int t, int nt)
{
    rebuild_job *jb = ctx;
    (void)nt;
    for (int a = 0; a < jb->pm.na; a++) {
        if (a > 0) md_threads_barrier(jb->sys);
        permute_range(&jb->pm, a, jb->lo[t], jb->lo[t + 1]);
    }
    permute_ids(jb->sys, jb->pm.order, jb->lo[t], jb->lo[t + 1]);
}

MD_HOT static void list_task(void *ctx, int t, int nt)
{
    rebuild_job *jb = ctx;
    md_system *sys = jb->sys;
    md_nlist *nl = &sys->nl;
    jb->len[t] = 0;
    jb->cand[t] = 0;
    const double t0 = gv_now();
    jb->rc[t] = list_cells(sys, &jb->g, t, jb->c[t], jb->c[t + 1], &jb->len[t], &jb->cand[t]);
    jb->sec[t] = gv_now() - t0;
    md_threads_barrier(sys);
    if (t == 0) {
        size_t total = 0;
        int rc = GV_OK;
        for (int s = 0; s < nt; s++) total += jb->len[s], rc |= jb->rc[s];
        jb->rc[0] = rc ? rc : reserve_entries(nl, total);
    }
    md_threads_barrier(sys);
    if (jb->rc[0]) return;
    size_t off = 0;
    for (int s = 0; s < t; s++) off += jb->len[s];
    const size_t m = jb->len[t];
    memset(nl->ds + off, 0, m * sizeof *nl->ds);
    if (t == 0) return;
    const md_entry_buf *b = &nl->tbuf[t];
    memcpy(nl->i + off, b->i, m * sizeof *b->i);
    memcpy(nl->j + off, b->j, m * sizeof *b->j);
    memcpy(nl->rs2 + off, b->rs2, m * sizeof *b->rs2);
    const size_t p0 = nl->cell_start[jb->c[t]], p1 = nl->cell_start[jb->c[t + 1]];
    for (size_t i = p0; i < p1; i++) nl->start[i] += off;
}

MD_HOT static void plates_task(void *ctx, int t, int nt)
{
    rebuild_job *jb = ctx;
    size_t nb = 0, ntop = 0;
    jb->nb[t] = jb->ntop[t] = 0;
    plate_range(jb->sys, jb->lo[t], jb->lo[t + 1], 0, &jb->nb[t], &jb->ntop[t]);
    md_threads_barrier(jb->sys);
    for (int s = 0; s < t; s++) nb += jb->nb[s], ntop += jb->ntop[s];
    plate_range(jb->sys, jb->lo[t], jb->lo[t + 1], 1, &nb, &ntop);
    (void)nt;
}

/* The rebuild on threads: 1 with *rc its status, or 0 if the pool could not be had (nothing
 * was changed; the caller runs the serial rebuild). */
static int rebuild_threaded(md_system *sys, int *rc)
{
    md_nlist *nl = &sys->nl;
    if (!nl->tbuf && !(nl->tbuf = calloc(MD_THREADS_MAX, sizeof *nl->tbuf))) return 0;
    rebuild_job jb;
    jb.sys = sys;
    jb.nt = sys->threads > MD_THREADS_MAX ? MD_THREADS_MAX : sys->threads;
    const size_t n = sys->n;
    for (int t = 0; t <= jb.nt; t++) jb.lo[t] = n * (size_t)t / (size_t)jb.nt;
    const double t_bin = md_prof_start(sys);
    if (md_threads_run(sys, wrap_task, &jb)) return 0;
    double ymin = INFINITY, ymax = -INFINITY;
    for (int t = 0; t < jb.nt; t++) {
        if (jb.bad[t] < jb.lo[t + 1]) return *rc = blew_up(sys, jb.bad[t]), 1;
        if (jb.ymin[t] < ymin) ymin = jb.ymin[t];
        if (jb.ymax[t] > ymax) ymax = jb.ymax[t];
    }
    if (n == 0) ymin = ymax = 0;
    grid_of(sys, ymin, ymax, &jb.g);
    if ((*rc = cells_reserve(sys, &jb.g)) != GV_OK) return 1;
    if (md_threads_run(sys, cells_task, &jb)) cells_of(sys, &jb.g, 0, n);
    order_by_cell(sys, &jb.g);
    permutation_of(sys, nl->cell_list, &jb.pm);
    if (md_threads_run(sys, permute_task, &jb)) {
        for (int a = 0; a < jb.pm.na; a++) permute_range(&jb.pm, a, 0, n);
        permute_ids(sys, jb.pm.order, 0, n);
    }
    permutation_done(sys, &jb.pm);
    md_prof_stop(sys, MD_PH_BIN, t_bin);
    keep_old_list(nl);
    const int had_list = nl->rebuilds > 0;
    const double t_list = md_prof_start(sys);
    /* the cells of the pair search split at the particles of the learnt split */
    size_t lo_list[MD_THREADS_MAX + 1];
    md_split_parts(&sys->split[MD_SPLIT_LIST], n, jb.nt, lo_list);
    jb.c[0] = 0;
    for (int t = 1; t < jb.nt; t++) jb.c[t] = (long)md_lower_bound_u32(nl->cell_start, jb.g.ncell, lo_list[t]);
    jb.c[jb.nt] = (long)jb.g.ncell;
    size_t len = 0;
    if (md_threads_run(sys, list_task, &jb)) {
        if ((*rc = list_cells(sys, &jb.g, 0, 0, (long)jb.g.ncell, &len, &nl->candidates))) return 1;
        memset(nl->ds, 0, len * sizeof *nl->ds);
    } else {
        if ((*rc = jb.rc[0]) != GV_OK) return 1;
        double amount[MD_THREADS_MAX];
        for (int t = 0; t < jb.nt; t++) {
            len += jb.len[t], nl->candidates += jb.cand[t];
            amount[t] = (double)(nl->cell_start[jb.c[t + 1]] - nl->cell_start[jb.c[t]]);
        }
        md_split_learn(&sys->split[MD_SPLIT_LIST], jb.nt, amount, jb.sec);
    }
    nl->start[n] = len;
    if ((*rc = reserve_hits(sys, len)) != GV_OK) return 1;
    md_prof_stop(sys, MD_PH_LIST, t_list);
    const double t_carry = md_prof_start(sys);
    if (had_list && sys->law != &md_contact_frictionless)
        carry_history(sys); /* from the old live list */
    else
        nl->n_live = 0;
    if (md_threads_run(sys, plates_task, &jb)) {
        plate_lists(sys);
    } else {
        nl->n_bot = nl->n_top = 0;
        for (int t = 0; t < jb.nt; t++) nl->n_bot += jb.nb[t], nl->n_top += jb.ntop[t];
    }
    nl->rebuilds++;
    md_prof_stop(sys, MD_PH_CARRY, t_carry);
    *rc = GV_OK;
    return 1;
}

/* See md_system.h. Steps 0-5 above: wrap and check, bin, renumber in cell order (so a cell's
 * particles are contiguous and pair (i, j) with i < j means cell(i) <= cell(j)), list the
 * pairs, carry the shear history over, and list the particles near the plates. */
MD_HOT int md_neighbor_rebuild(md_system *sys)
{
    sys->nl.moved_pending = 0;
    int trc;
    if (md_threaded(sys) && rebuild_threaded(sys, &trc)) return trc;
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
    if (had_list && sys->law != &md_contact_frictionless)
        carry_history(sys); /* from the old live list */
    else
        sys->nl.n_live = 0;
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
    if (sys->nl.moved_pending) {
        moved = sys->nl.moved_pending == 2; /* done by the integrator */
        sys->nl.moved_pending = 0;
    } else { /* a test of its own (timed as such; the integrator's is timed with it) */
        const double t_moved = md_prof_start(sys);
        if (md_threaded(sys) && !md_threads_run(sys, moved_task, &jb)) {
            const int nt = sys->threads < MD_THREADS_MAX ? sys->threads : MD_THREADS_MAX;
            for (int t = 0; t < nt; t++) moved |= jb.moved[t];
        } else {
            moved = moved_any(sys, 0, sys->n);
        }
        md_prof_stop(sys, MD_PH_MOVED, t_moved);
    }
    return moved ? md_neighbor_rebuild(sys) : GV_OK;
}
