/* md_force.c: the contact laws of the paper's Eqs. (fn) and (fs), walls and gravity.
 *
 * One force loop, specialised at compile time for the shear mode (no history, the paper's
 * total displacement, or the rescaled LAMMPS-style history), so the hot loop has no indirect
 * calls. The laws are exposed as const tables (md.h).
 */
#include "md.h"

#include <math.h>
#include <string.h>

#include "gv_error.h"

enum { SHEAR_NONE = 0, SHEAR_TOTAL = 1, SHEAR_RESCALE = 2 };

/* An overlap larger than this fraction of the smaller radius means the integration has lost
 * the contact dynamics (the paper's scenes stay below a few percent). */
#define MD_MAX_OVERLAP_FRAC 0.5

/* Tangential force of Eq. (fs) (dyn) along s for relative tangential speed vs (cm/s), normal
 * force fn (dyn), effective mass m_eff (g). *ds is the shear displacement before this step; it
 * becomes ds + vs dt (the total displacement of the contact), and under SHEAR_RESCALE it is
 * clipped to mu |fn| / ks while sliding. */
MD_INLINE double shear_force(int mode, const md_params *p, double m_eff, double vs, double fn,
                                 double *ds)
{
    double ft = -p->gamma_s * m_eff * vs;
    if (mode == SHEAR_NONE) return ft;
    double d = *ds + vs * p->dt;
    double spring = p->ks * fabs(d), cap = p->mu * fabs(fn);
    if (spring > cap) {
        ft -= copysign(cap, d);
        if (mode == SHEAR_RESCALE) d = copysign(cap / p->ks, d);
    } else {
        ft -= p->ks * d; /* sign(d) k_s |d| */
    }
    *ds = d;
    return ft;
}

/* The force (*Fx, *Fy) on i from j of a pair in contact, its overlap *ov and the smaller radius
 * *rmin; updates the pair's shear displacement *ds. Frame of the paper:
 * n = (R_i - R_j)/|R_i - R_j|, s = n rotated clockwise by pi/2 = (n_y, -n_x); the force on i
 * is F_n n + F_s s, on j the opposite. The one expression of the serial and threaded loops. */
MD_INLINE void pair_force(int mode, const md_params *p, const double *restrict x,
                          const double *restrict y, const double *restrict vx,
                          const double *restrict vy, const double *restrict r,
                          const double *restrict m, size_t i, size_t j, double *ds, double *Fx,
                          double *Fy, double *ov_out, double *rmin)
{
    const double W = p->width, halfW = 0.5 * W, kn = p->kn, gn = p->gamma_n;
    double dx = x[i] - x[j];
    const double dy = y[i] - y[j];
    dx -= dx > halfW ? W : 0.0;
    dx += dx < -halfW ? W : 0.0;
    const double ri = r[i], rs = ri + r[j];
    const double dist = sqrt(dx * dx + dy * dy), inv = 1.0 / dist;
    const double nx = dx * inv, ny = dy * inv, ov = rs - dist;
    const double dvx = vx[i] - vx[j], dvy = vy[i] - vy[j];
    const double vn = dvx * nx + dvy * ny, vs = dvx * ny - dvy * nx;
    const double me = m[i] * m[j] / (m[i] + m[j]);          /* m_e */
    const double fn = kn * ov - gn * me * vn;               /* Eq. (fn) */
    const double ft = shear_force(mode, p, me, vs, fn, ds); /* Eq. (fs) */
    *Fx = fn * nx + ft * ny;
    *Fy = fn * ny - ft * nx;
    *ov_out = ov;
    *rmin = ri < r[j] ? ri : r[j];
}

/* Pass 1 of a force evaluation: the entries k in [e0, e1) in contact (|R_i - R_j|^2 <
 * (r_i + r_j)^2, minimum image in x), written in ascending order to hit[0 ..); returns their
 * count. One flat branch-free loop: every entry is written and the count advanced only for
 * those in contact (in the vibrated bed ~1.4 entries per particle and ~0.02 contacts). (A
 * variant in blocks of 512 entries, a byte flag per entry and then a scan of the flags eight
 * at a time, was 6-8% faster at N = 5000 and made the force loop 1.6 times slower at
 * N = 1e5 on one thread; not used.) */
MD_INLINE size_t select_hits(const md_system *sys, size_t e0, size_t e1, uint32_t *restrict hit)
{
    const double W = sys->p.width, halfW = 0.5 * W;
    const double *restrict x = sys->x, *restrict y = sys->y, *restrict nbrs2 = sys->nl.rs2;
    const uint32_t *restrict nbi = sys->nl.i, *restrict nbj = sys->nl.j;
    size_t nh = 0;
    for (size_t k = e0; k < e1; k++) {
        const size_t i = nbi[k], j = nbj[k];
        double dx = x[i] - x[j];
        const double dy = y[i] - y[j];
        dx -= dx > halfW ? W : 0.0;
        dx += dx < -halfW ? W : 0.0;
        const int in = dx * dx + dy * dy < nbrs2[k];
        hit[nh] = (uint32_t)k;
        nh += (size_t)in;
    }
    return nh;
}

/* The plate forces on the particles of the bottom-list entries [b0, b1) and the top-list
 * entries [t0, t1) (all of the bottom plate's, then the top plate's: a particle on both gets
 * them in that order), with the instability flag and the largest overlap folded into
 * *unstable_io, *maxov_io. A plate is a particle of infinite radius and mass below (bottom,
 * n = +y) or above (top, n = -y) the particle, moving with the plate velocity. */
MD_INLINE void plate_forces(md_system *sys, int mode, size_t b0, size_t b1, size_t t0,
                            size_t t1, int *unstable_io, double *maxov_io)
{
    const md_params *p = &sys->p;
    const double kn = p->kn, gn = p->gamma_n;
    double *restrict y = sys->y, *restrict vx = sys->vx, *restrict vy = sys->vy,
                     *restrict fx = sys->fx, *restrict fy = sys->fy, *restrict r = sys->r,
                     *restrict m = sys->m;
    /* bottom plate: n = (0, 1), s = (1, 0), v = particle velocity - plate velocity, m_e = m_i */
    const double yb = sys->wall_y, vb = sys->wall_v;
    int unstable = *unstable_io;
    double maxov = *maxov_io;
    for (size_t a = b0; a < b1; a++) {
        const size_t i = sys->nl.bot[a];
        const double ov = r[i] - (y[i] - yb);
        if (!(ov > 0)) {
            sys->ds_bot[i] = 0;
            sys->fb_x[a] = sys->fb_y[a] = 0;
            unstable |= !(ov <= 0);
            continue;
        }
        const double vn = vy[i] - vb, vs = vx[i];
        const double fn = kn * ov - gn * m[i] * vn;
        const double ft = shear_force(mode, p, m[i], vs, fn, &sys->ds_bot[i]);
        fx[i] += ft;
        fy[i] += fn;
        sys->fb_x[a] = ft; /* for md_plate_power */
        sys->fb_y[a] = fn;
        unstable |= !(ov <= MD_MAX_OVERLAP_FRAC * r[i]);
        if (ov > maxov) maxov = ov;
    }
    /* top plate: n = (0, -1), s = (-1, 0); the list is empty while no particle can reach it */
    const double yt = yb + p->top_gap;
    for (size_t a = t0; a < t1; a++) {
        const size_t i = sys->nl.top[a];
        const double ov = r[i] - (yt - y[i]);
        if (!(ov > 0)) {
            sys->ds_top[i] = 0;
            unstable |= !(ov <= 0);
            continue;
        }
        const double vn = -(vy[i] - vb), vs = -vx[i];
        const double fn = kn * ov - gn * m[i] * vn;
        const double ft = shear_force(mode, p, m[i], vs, fn, &sys->ds_top[i]);
        fx[i] -= ft;
        fy[i] -= fn;
        unstable |= !(ov <= MD_MAX_OVERLAP_FRAC * r[i]);
        if (ov > maxov) maxov = ov;
    }
    *unstable_io = unstable;
    *maxov_io = maxov;
}

/* The diagnostics and the status: the end of a force evaluation that found `contacts` pair
 * contacts, `unstable` and the largest overlap maxov (plates included). */
static int finish(md_system *sys, long contacts, int unstable, double maxov)
{
    const md_params *p = &sys->p;
    sys->contacts = contacts;
    sys->max_overlap = maxov;
    if (unstable)
        return GV_FAIL(GV_EUNSTABLE,
                       "unstable integration at t = %g s (step %ld): an overlap exceeded %g of "
                       "a radius or became NaN (largest finite overlap %g cm); reduce dt "
                       "(now %g s) or check kn, gamma_n",
                       sys->t, sys->steps, MD_MAX_OVERLAP_FRAC, maxov, p->dt);
    return GV_OK;
}

/* The plates over their whole lists, then finish. */
MD_INLINE int finish_walls(md_system *sys, int mode, long contacts, int unstable, double maxov)
{
    plate_forces(sys, mode, 0, sys->nl.n_bot, 0, sys->nl.n_top, &unstable, &maxov);
    return finish(sys, contacts, unstable, maxov);
}

/* ---- the threaded force loop (sys->threads > 1, n >= MD_THREAD_MIN_N) ----
 *
 * It gives the serial loop's results bit for bit (fx, fy, nl.ds, ds_bot, ds_top, the live
 * list, contacts, max_overlap, the status), so a run's trajectory does not depend on the
 * number of threads. Floating-point addition is not associative: exactness means that every
 * fx[k], fy[k] receives the same terms in the same order as in the serial loop, and every
 * term is computed by the same expression (pair_force) from the same operands.
 *
 * The serial order. fx[k] starts at 0 and fy[k] at -m_k g. Pass 2 visits the contacts in
 * ascending entry order; entries are grouped by i with j > i. The contributions to particle
 * k are therefore, in order: fx[k] -= F_e for every contact e = (i, k) (all have i < k, so
 * they come before k's own entries), ascending in e; then k's own contacts summed in a local
 * that starts at 0 (fxi = 0 + F_1 + F_2 + ...), added once: fx[k] += fxi (particle 0 gets its
 * local added even when it has no contacts, which adds +0). Then the bottom plate's term,
 * then the top plate's (plate_forces over the whole plate lists).
 *
 * The split. Thread t owns the particles [lo_t, lo_{t+1}) (chosen so that every part has
 * about the same work: list entries plus particles plus 10 per contact of the last evaluation
 * and 3 per plate candidate, each part's share of that work learnt from the parts' measured
 * times, md_split_learn) and with them the list entries [start[lo_t], start[lo_{t+1}]) of
 * which they are the i. Phase A (no writes that another thread reads in the same phase): fx,
 * fy of its particles set to 0 and -m g (no other part touches them before the barrier);
 * pass 1 over its entries, its hits written in ascending order at the front of its own entry
 * range of nl.hit; the force of each of its hits into per-hit scratch (cfx, cfy at the hit's
 * slot), the shear update of that entry (an entry belongs to exactly one thread), the
 * overlap diagnostics; the slots of its hits whose j lies beyond its particles ("cross"
 * hits, listed in ascending order); the reset of the history of its live entries that are no
 * longer in contact. Barrier. Phase B: each thread writes only the fx, fy of its own
 * particles: it applies the cross hits of the threads before it that land in its range
 * (ascending: thread by thread, each list in ascending order; all these entries precede its
 * own), then walks its own hits in order exactly as the serial pass 2 does (fx[j] -= F for j
 * in its range, the local sum flushed into fx[i] when i changes). For each of its particles
 * this is the serial sequence of terms: the contributions from entries of earlier threads,
 * then those from its own entries with a smaller i, then its own local sum. Contributions to
 * a particle of a later thread are left to that thread. The first part receives no terms
 * from other parts (every entry has j > i), so it does its phase B before the barrier: the
 * barrier then waits for the phase A of the others, which the split balances against the
 * first part's A and B. The max of the overlaps and the OR of the instability flags do not
 * depend on the order. The hits are copied, in order, into one ascending live list after the
 * barrier (the serial loop's swap of nl.hit and nl.live leaves the same list in nl.live; the
 * old one is read in phase A). Each thread applies the plate forces to its own particles
 * (the plate lists are ascending, so its part of each is found by bisection): after their
 * pair sums, bottom then top, as in the serial loop.
 *
 * Why no transpose. A per-particle reduction needs, for each k, the contacts with j = k in
 * ascending order: in general a CSR transpose of the hits (per call: O(n + hits), an n-array
 * to clear and prefix-sum every step) or of the list (per rebuild: O(entries), plus a hit
 * flag per entry read at random). Splitting by blocks of consecutive particles makes it
 * unnecessary: a block's own hits already come in the serial order, and only the hits of
 * earlier blocks need to be found, and those are few because a rebuild numbers the particles
 * in cell order, so j - i is at most about one row of cells (plus the pairs across the
 * periodic seam, still within a row): the cross hits are those of the last row of each block.
 *
 * Cost over the serial loop: the forces of the hits pass through memory once more (16 bytes
 * per contact), the cross hits are scanned by the later threads, four clock reads per part,
 * and three barrier passes per evaluation (md_threads.c).
 */

/* Per-thread results of the pair part. */
typedef struct {
    size_t nh, nc; /* hits; cross hits (j beyond the part's particles) */
    double maxov;
    int unstable;
} force_part_out;

typedef struct {
    md_system *sys;
    double *cfx, *cfy; /* force on i of each hit, at the hit's slot in nl.hit */
    uint32_t *cross;   /* slots of the cross hits, in the part's own entry range */
    size_t lo[MD_THREADS_MAX + 1];
    force_part_out out[MD_THREADS_MAX];
    double sec[MD_THREADS_MAX]; /* each part's time up to the barrier (md_split_learn) */
} force_job;

/* The sums of the particles [p0, p1) of a part from its own hits [e0, h1) in the serial
 * order (after the contributions of earlier parts), then the plate forces on them. */
MD_INLINE void part_sums(force_job *jb, int t, int mode, size_t e0, size_t h1)
{
    md_system *sys = jb->sys;
    double *restrict fx = sys->fx, *restrict fy = sys->fy;
    const uint32_t *restrict nbi = sys->nl.i, *restrict nbj = sys->nl.j, *restrict hit = sys->nl.hit;
    const double *restrict cfx = jb->cfx, *restrict cfy = jb->cfy;
    const size_t p0 = jb->lo[t], p1 = jb->lo[t + 1];
    const size_t none = (size_t)-1;
    size_t icur = t == 0 ? 0 : none; /* the serial loop starts with icur = 0 */
    double fxi = 0, fyi = 0;
    for (size_t h = e0; h < h1; h++) {
        const size_t k = hit[h], i = nbi[k], j = nbj[k];
        if (i != icur) {
            if (icur != none) {
                fx[icur] += fxi;
                fy[icur] += fyi;
            }
            icur = i;
            fxi = fyi = 0;
        }
        fxi += cfx[h];
        fyi += cfy[h];
        if (j < p1) {
            fx[j] -= cfx[h];
            fy[j] -= cfy[h];
        }
    }
    if (icur != none) {
        fx[icur] += fxi;
        fy[icur] += fyi;
    }
    /* the plate forces on the part's particles, after their pair sums (as the serial loop) */
    const md_nlist *nl = &sys->nl;
    const size_t b0 = md_lower_bound_u32(nl->bot, nl->n_bot, p0),
                 b1 = md_lower_bound_u32(nl->bot, nl->n_bot, p1),
                 t0 = md_lower_bound_u32(nl->top, nl->n_top, p0),
                 t1 = md_lower_bound_u32(nl->top, nl->n_top, p1);
    plate_forces(sys, mode, b0, b1, t0, t1, &jb->out[t].unstable, &jb->out[t].maxov);
}

/* Part t of nt of the pair forces (phases A and B above), its time up to the barrier into
 * jb->sec[t]. Kept whole although over 80 lines:
 * it is the hot loop nest, whose two phases share the restrict-qualified array pointers and
 * the per-part scratch, and each MD_HOT clone must compile it into one vectorised loop. */
MD_INLINE void force_part(force_job *jb, int t, int nt, int mode)
{
    const double t_start = gv_now();
    md_system *sys = jb->sys;
    const md_params *p = &sys->p;
    const double g = p->gravity;
    const double *restrict x = sys->x, *restrict y = sys->y, *restrict vx = sys->vx,
                           *restrict vy = sys->vy, *restrict r = sys->r, *restrict m = sys->m;
    double *restrict fx = sys->fx, *restrict fy = sys->fy, *restrict nbds = sys->nl.ds;
    const size_t *restrict start = sys->nl.start;
    const uint32_t *restrict nbi = sys->nl.i, *restrict nbj = sys->nl.j;
    uint32_t *restrict hit = sys->nl.hit, *restrict cross = jb->cross;
    double *restrict cfx = jb->cfx, *restrict cfy = jb->cfy;
    const size_t p0 = jb->lo[t], p1 = jb->lo[t + 1], e0 = start[p0], e1 = start[p1];

    /* phase A: the part's sums start (no other part touches them in this phase), pass 1 over
     * its entries (as the serial pass 1) */
    for (size_t i = p0; i < p1; i++) {
        fx[i] = 0;
        fy[i] = -m[i] * g;
    }
    const size_t nh = select_hits(sys, e0, e1, hit + e0);
    const size_t h1 = e0 + nh;
    /* the forces of the hits, the shear updates, the cross hits */
    double maxov = 0;
    int unstable = 0;
    size_t nc = 0;
    for (size_t h = e0; h < h1; h++) {
        const size_t k = hit[h], i = nbi[k], j = nbj[k];
        double Fx, Fy, ov, rmin;
        pair_force(mode, p, x, y, vx, vy, r, m, i, j, &nbds[k], &Fx, &Fy, &ov, &rmin);
        cfx[h] = Fx;
        cfy[h] = Fy;
        unstable |= !(ov <= MD_MAX_OVERLAP_FRAC * rmin);
        if (ov > maxov) maxov = ov;
        cross[e0 + nc] = (uint32_t)h;
        nc += (size_t)(j >= p1);
    }
    /* the history reset of the part's live entries out of contact (as the serial merge) */
    if (mode != SHEAR_NONE) {
        const uint32_t *restrict live = sys->nl.live;
        const size_t a0 = md_lower_bound_u32(live, sys->nl.n_live, e0),
                     a1 = md_lower_bound_u32(live, sys->nl.n_live, e1);
        for (size_t a = a0, h = e0; a < a1; a++) {
            while (h < h1 && hit[h] < live[a]) h++;
            if (h == h1 || hit[h] != live[a]) nbds[live[a]] = 0;
        }
    }
    jb->out[t] = (force_part_out){nh, nc, maxov, unstable};
    /* the first part's particles get no terms from later parts' entries (j > i): its sums
     * and plate forces are done before the barrier */
    if (t == 0) part_sums(jb, t, mode, e0, h1);
    jb->sec[t] = gv_now() - t_start;
    md_threads_barrier(sys);

    /* phase B: the sums of the part's particles, in the serial order */
    if (t > 0) {
        for (int s = 0; s < t; s++) {
            const size_t c0 = start[jb->lo[s]], c1 = c0 + jb->out[s].nc;
            for (size_t c = c0; c < c1; c++) {
                const size_t h = cross[c], j = nbj[hit[h]];
                if (j >= p0 && j < p1) {
                    fx[j] -= cfx[h];
                    fy[j] -= cfy[h];
                }
            }
        }
        part_sums(jb, t, mode, e0, h1);
    }
    /* the part's hits into the new live list (the old one was read in phase A only) */
    if (mode != SHEAR_NONE && nh > 0) {
        size_t off = 0;
        for (int s = 0; s < t; s++) off += jb->out[s].nh;
        memcpy(sys->nl.live + off, hit + e0, nh * sizeof *hit);
    }
    (void)nt;
}

MD_HOT static void force_task_none(void *ctx, int t, int nt)
{
    force_part(ctx, t, nt, SHEAR_NONE);
}

MD_HOT static void force_task_total(void *ctx, int t, int nt)
{
    force_part(ctx, t, nt, SHEAR_TOTAL);
}

MD_HOT static void force_task_rescale(void *ctx, int t, int nt)
{
    force_part(ctx, t, nt, SHEAR_RESCALE);
}

/* The threaded force evaluation: 1 with *rc its status, or 0 if the pool or its scratch could
 * not be had (nothing was changed; the caller runs the serial loop). */
static int compute_threaded(md_system *sys, int mode, int *rc)
{
    const size_t n = sys->n, len = sys->nl.start[n];
    const size_t bytes = len * (2 * sizeof(double) + sizeof(uint32_t)) + 1;
    char *scr = md_threads_scratch(sys, bytes);
    if (!scr) return 0;
    const int nt = sys->threads > MD_THREADS_MAX ? MD_THREADS_MAX : sys->threads;
    force_job jb;
    jb.sys = sys;
    jb.cfx = (double *)(void *)scr;
    jb.cfy = jb.cfx + len;
    jb.cross = (uint32_t *)(void *)(jb.cfy + len);
    /* parts of about equal work: lo_t = first p with work(p) >= t work(n) / nt, work(p) the
     * entries and particles before p, plus the contacts of the last evaluation (the live
     * list) and the plate candidates before p weighted by their cost relative to an entry
     * (the bottom rows, with the plate and most pair contacts, are the first part's) */
    const size_t *start = sys->nl.start;
    const md_nlist *nl = &sys->nl;
    const uint32_t *live = mode != SHEAR_NONE ? nl->live : NULL;
    const size_t n_live = live ? nl->n_live : 0;
    const double hit_w = 10, plate_w = 3;
    const double work = (double)(len + n) + hit_w * (double)n_live + plate_w * (double)nl->n_bot;
    double work_at[MD_THREADS_MAX + 1]; /* work(lo_t) */
    md_split *sp = &sys->split[MD_SPLIT_FORCE];
    jb.lo[0] = 0;
    work_at[0] = 0;
    for (int t = 1; t < nt; t++) {
        const double want = work * md_split_before(sp, nt, t);
        size_t a = jb.lo[t - 1], b = n;
        double wa = work_at[t - 1];
        while (a < b) {
            const size_t c = a + (b - a) / 2;
            const double wc = (double)(start[c] + c) +
                              hit_w * (double)md_lower_bound_u32(live, n_live, start[c]) +
                              plate_w * (double)md_lower_bound_u32(nl->bot, nl->n_bot, c);
            if (wc < want)
                a = c + 1;
            else
                b = c, wa = wc;
        }
        jb.lo[t] = a;
        work_at[t] = a == n ? work : wa;
    }
    jb.lo[nt] = n;
    work_at[nt] = work;
    static const md_task_fn task[3] = {force_task_none, force_task_total, force_task_rescale};
    if (md_threads_run(sys, task[mode], &jb)) return 0;
    {
        double amount[MD_THREADS_MAX];
        for (int t = 0; t < nt; t++) amount[t] = work_at[t + 1] - work_at[t];
        md_split_learn(sp, nt, amount, jb.sec);
    }
    size_t nhit = 0;
    int unstable = 0;
    double maxov = 0;
    for (int t = 0; t < nt; t++) {
        nhit += jb.out[t].nh;
        unstable |= jb.out[t].unstable;
        if (jb.out[t].maxov > maxov) maxov = jb.out[t].maxov;
    }
    if (mode != SHEAR_NONE) sys->nl.n_live = nhit;
    *rc = finish(sys, (long)nhit, unstable, maxov);
    return 1;
}

/* The force loop for one shear mode (serial; the threaded loop above when sys is threaded).
 * Kept whole although over 80 lines: the serial hot loop, the reference the threaded one is
 * bit-identical to, reads best beside its own comments in one piece. */
MD_INLINE int compute_impl(md_system *sys, int mode)
{
    if (md_threaded(sys)) {
        int rc;
        if (compute_threaded(sys, mode, &rc)) return rc;
    }
    const md_params *p = &sys->p;
    const size_t n = sys->n;
    const double g = p->gravity;
    double *restrict x = sys->x, *restrict y = sys->y, *restrict vx = sys->vx,
                     *restrict vy = sys->vy, *restrict fx = sys->fx, *restrict fy = sys->fy,
                     *restrict r = sys->r, *restrict m = sys->m;
    const size_t *restrict start = sys->nl.start;
    const uint32_t *restrict nbj = sys->nl.j;
    double *restrict nbds = sys->nl.ds;
    long contacts = 0;
    int unstable = 0;
    double maxov = 0; /* largest overlap (cm) */

    for (size_t i = 0; i < n; i++) {
        fx[i] = 0;
        fy[i] = -m[i] * g;
    }
    /* pass 1, one flat branch-free loop over every list entry (in the vibrated bed a
     * particle has ~1.5 entries and ~0.02 contacts: a loop per particle would pay a
     * mispredicted exit for nearly every particle): collect the entries in contact (most
     * listed pairs are not) */
    const uint32_t *restrict nbi = sys->nl.i;
    uint32_t *restrict hit = sys->nl.hit;
    const size_t len = start[n];
    const size_t nhit = select_hits(sys, 0, len, hit);
    /* pass 2: the contact forces. Entries are grouped by i and every j > i, so all the
     * contributions to i as a j come before its own contacts: summing its own contacts in a
     * local (fxi, fyi) that is flushed when i changes gives the summation order of a loop
     * over particles. */
    size_t icur = 0;
    double fxi = 0, fyi = 0;
    for (size_t h = 0; h < nhit; h++) {
        const size_t k = hit[h], i = nbi[k], j = nbj[k];
        if (i != icur) {
            fx[icur] += fxi;
            fy[icur] += fyi;
            icur = i;
            fxi = fyi = 0;
        }
        double Fx, Fy, ov, rmin;
        pair_force(mode, p, x, y, vx, vy, r, m, i, j, &nbds[k], &Fx, &Fy, &ov, &rmin);
        fxi += Fx;
        fyi += Fy;
        fx[j] -= Fx;
        fy[j] -= Fy;
        unstable |= !(ov <= MD_MAX_OVERLAP_FRAC * rmin);
        if (ov > maxov) maxov = ov;
    }
    if (n > 0) {
        fx[icur] += fxi;
        fy[icur] += fyi;
    }
    contacts = (long)nhit;
    if (mode != SHEAR_NONE) {
        /* reset the history of pairs out of contact (the contact broke): only entries of the
         * live list can hold a nonzero ds, so merge it with the (ascending) hits; the hits
         * become the live list */
        const uint32_t *restrict live = sys->nl.live;
        for (size_t a = 0, h = 0; a < sys->nl.n_live; a++) {
            while (h < nhit && hit[h] < live[a]) h++;
            if (h == nhit || hit[h] != live[a]) nbds[live[a]] = 0;
        }
        sys->nl.live = sys->nl.hit;
        sys->nl.hit = (uint32_t *)live;
        sys->nl.n_live = nhit;
    }
    return finish_walls(sys, mode, contacts, unstable, maxov);
}

/* The three specialisations of compute_impl, one per shear mode (GV_OK or GV_EUNSTABLE). */
MD_HOT static int compute_none(md_system *sys)
{
    return compute_impl(sys, SHEAR_NONE);
}

MD_HOT static int compute_total(md_system *sys)
{
    return compute_impl(sys, SHEAR_TOTAL);
}

MD_HOT static int compute_rescale(md_system *sys)
{
    return compute_impl(sys, SHEAR_RESCALE);
}

const md_contact_law md_contact_frictionless = {"frictionless", compute_none};
const md_contact_law md_contact_total = {"total-shear", compute_total};
const md_contact_law md_contact_rescale = {"rescaled-shear", compute_rescale};

/* See md_system.h. F . v_i over the bottom plate's contacts: the plate's work F . v_b less
 * what the contacts dissipate, less the rate of change of their elastic energy (which
 * averages to zero over a window). */
double md_plate_power(const md_system *sys)
{
    double P = 0;
    for (size_t a = 0; a < sys->nl.n_bot; a++) {
        const size_t i = sys->nl.bot[a];
        P += sys->fb_x[a] * sys->vx[i] + sys->fb_y[a] * sys->vy[i];
    }
    return P;
}

/* See md.h: the same shear_force() the loop uses, for tests. */
void md_contact_single(const md_params *p, double overlap, double vn, double vs, double m_eff,
                       double *ds, double *fn, double *fs)
{
    int mode = (p->mu > 0 && p->ks > 0)
                   ? (p->shear_rule == MD_SHEAR_RESCALE ? SHEAR_RESCALE : SHEAR_TOTAL)
                   : SHEAR_NONE;
    *fn = p->kn * overlap - p->gamma_n * m_eff * vn;
    *fs = shear_force(mode, p, m_eff, vs, *fn, ds);
}
