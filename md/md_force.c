/* md_force.c: the contact laws of the paper's Eqs. (fn) and (fs), walls and gravity.
 *
 * One force loop, specialised at compile time for the shear mode (no history, the paper's
 * total displacement, or the rescaled LAMMPS-style history), so the hot loop has no indirect
 * calls. The laws are exposed as const tables (md.h).
 */
#include "md.h"

#include <math.h>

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

/* The force loop for one shear mode. Frame of the paper: n = (R_i - R_j)/|R_i - R_j|,
 * s = n rotated clockwise by pi/2 = (n_y, -n_x); the force on i is F_n n + F_s s, on j the
 * opposite. A plate is a particle of infinite radius and mass below (bottom, n = +y) or above
 * (top, n = -y) the particle, moving with the plate velocity. */
MD_INLINE int compute_impl(md_system *sys, int mode)
{
    const md_params *p = &sys->p;
    const size_t n = sys->n;
    const double W = p->width, halfW = 0.5 * W, kn = p->kn, gn = p->gamma_n, g = p->gravity;
    double *restrict x = sys->x, *restrict y = sys->y, *restrict vx = sys->vx,
                     *restrict vy = sys->vy, *restrict fx = sys->fx, *restrict fy = sys->fy,
                     *restrict r = sys->r, *restrict m = sys->m;
    const size_t *restrict start = sys->nb_start;
    const uint32_t *restrict nbj = sys->nb_j;
    double *restrict nbds = sys->nb_ds;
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
    const uint32_t *restrict nbi = sys->nb_i;
    const double *restrict nbrs2 = sys->nb_rs2;
    uint32_t *restrict hit = sys->nb_hit;
    const size_t len = start[n];
    size_t nhit = 0;
    for (size_t k = 0; k < len; k++) {
        const size_t i = nbi[k], j = nbj[k];
        double dx = x[i] - x[j];
        const double dy = y[i] - y[j];
        dx -= dx > halfW ? W : 0.0;
        dx += dx < -halfW ? W : 0.0;
        const int in = dx * dx + dy * dy < nbrs2[k];
        hit[nhit] = (uint32_t)k;
        nhit += (size_t)in;
    }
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
        double dx = x[i] - x[j];
        const double dy = y[i] - y[j];
        dx -= dx > halfW ? W : 0.0;
        dx += dx < -halfW ? W : 0.0;
        const double ri = r[i], rs = ri + r[j];
        const double dist = sqrt(dx * dx + dy * dy), inv = 1.0 / dist;
        const double nx = dx * inv, ny = dy * inv, ov = rs - dist;
        const double dvx = vx[i] - vx[j], dvy = vy[i] - vy[j];
        const double vn = dvx * nx + dvy * ny, vs = dvx * ny - dvy * nx;
        const double me = m[i] * m[j] / (m[i] + m[j]); /* m_e */
        const double fn = kn * ov - gn * me * vn;                     /* Eq. (fn) */
        const double ft = shear_force(mode, p, me, vs, fn, &nbds[k]); /* Eq. (fs) */
        const double Fx = fn * nx + ft * ny, Fy = fn * ny - ft * nx;
        fxi += Fx;
        fyi += Fy;
        fx[j] -= Fx;
        fy[j] -= Fy;
        const double rmin = ri < r[j] ? ri : r[j];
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
        const uint32_t *restrict live = sys->nb_live;
        for (size_t a = 0, h = 0; a < sys->n_live; a++) {
            while (h < nhit && hit[h] < live[a]) h++;
            if (h == nhit || hit[h] != live[a]) nbds[live[a]] = 0;
        }
        sys->nb_live = sys->nb_hit;
        sys->nb_hit = (uint32_t *)live;
        sys->n_live = nhit;
    }
    /* bottom plate: n = (0, 1), s = (1, 0), v = particle velocity - plate velocity, m_e = m_i */
    const double yb = sys->wall_y, vb = sys->wall_v;
    for (size_t a = 0; a < sys->n_bot; a++) {
        const size_t i = sys->bot_list[a];
        const double ov = r[i] - (y[i] - yb);
        if (!(ov > 0)) {
            sys->ds_bot[i] = 0;
            unstable |= !(ov <= 0);
            continue;
        }
        const double vn = vy[i] - vb, vs = vx[i];
        const double fn = kn * ov - gn * m[i] * vn;
        const double ft = shear_force(mode, p, m[i], vs, fn, &sys->ds_bot[i]);
        fx[i] += ft;
        fy[i] += fn;
        unstable |= !(ov <= MD_MAX_OVERLAP_FRAC * r[i]);
        if (ov > maxov) maxov = ov;
    }
    /* top plate: n = (0, -1), s = (-1, 0); the list is empty while no particle can reach it */
    const double yt = yb + p->top_gap;
    for (size_t a = 0; a < sys->n_top; a++) {
        const size_t i = sys->top_list[a];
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
