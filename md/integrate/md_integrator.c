/* md_integrator.c: the fifth-order Gear predictor-corrector (the paper's integrator) and
 * velocity Verlet, as const tables {name, init, step}.
 *
 * Gear (Allen & Tildesley, Computer Simulation of Liquids, Sec. 3.2 and App. E): for each
 * coordinate keep the scaled derivatives q_k = dt^k/k! d^k q/dt^k, k = 0..5. The predictor is
 * the Taylor step (Pascal-triangle matrix); the force is evaluated at the predicted position
 * and velocity; the corrector adds c_k * Delta, Delta = dt^2/2 a(predicted) - q_2(predicted),
 * with c = (3/16, 251/360, 1, 11/18, 1/6, 1/60), the set for second-order equations whose force
 * depends on the velocity (3/20 replaces 3/16 for position-only forces). q_1 is stored as the
 * velocity v = q_1/dt so that the force code is shared with Verlet.
 *
 * Velocity Verlet: v(t+dt/2) = v + dt/2 a(t); x(t+dt) = x + dt v(t+dt/2); the force at t+dt is
 * evaluated with the half-step velocity (as LAMMPS fix nve does), then
 * v(t+dt) = v(t+dt/2) + dt/2 a(t+dt). The plate velocity in the force is taken at t+dt/2, the
 * time of the particle velocity it is compared with.
 *
 * Neither integrator wraps x: the neighbour-list rebuild brings x back into [0, W) (between
 * rebuilds a particle is at most skin/2 outside, which the minimum-image distance tolerates).
 */
#include "md.h"

#include <string.h>

#include <math.h>

#include "gv_error.h"

static const double GEAR_C0 = 3.0 / 16.0, GEAR_C1 = 251.0 / 360.0, GEAR_C3 = 11.0 / 18.0,
                    GEAR_C4 = 1.0 / 6.0, GEAR_C5 = 1.0 / 60.0;

/* Subnormal guard. Out of contact the corrector drives q2 (horizontal free flight) and
 * q3..q5 to zero within a few steps, through the subnormal range where x86 arithmetic is ~100
 * times slower (this cost half the run time before the guard). Values below 1e-200 are set to
 * zero as they are stored: far below any resolved derivative (a contact gives |q5| ~ 1e-20 or
 * more). Written as selects so the loop still vectorises. */
#define GEAR_TINY 1e-200

/* Taylor predictor of one coordinate from the corrected state (q, v, q2..q5 at t) to the
 * predicted state at t + dt: qp, vp returned, q2..q4 replaced by their predicted values (q5 is
 * unchanged by the predictor). */
static inline void gear_predict_one(double q, double v, double *q2, double *q3, double *q4,
                                    double q5, double dt, double inv_dt, double *qp, double *vp)
{
    const double a2 = *q2, a3 = *q3, a4 = *q4, q1 = v * dt;
    *qp = q + (q1 + a2 + a3 + a4 + q5);
    *vp = (q1 + 2 * a2 + 3 * a3 + 4 * a4 + 5 * q5) * inv_dt;
    *q2 = a2 + 3 * a3 + 6 * a4 + 10 * q5;
    *q3 = a3 + 4 * a4 + 10 * q5;
    *q4 = a4 + 5 * q5;
}

/* Predict every particle (both coordinates) from the corrected state into px, pvx, .... */
static void gear_predict_all(md_system *sys)
{
    const double dt = sys->p.dt, inv_dt = 1.0 / dt;
    for (size_t i = 0; i < sys->n; i++) {
        gear_predict_one(sys->x[i], sys->vx[i], &sys->gear.gx[0][i], &sys->gear.gx[1][i], &sys->gear.gx[2][i],
                         sys->gear.gx[3][i], dt, inv_dt, &sys->gear.px[i], &sys->gear.pvx[i]);
        gear_predict_one(sys->y[i], sys->vy[i], &sys->gear.gy[0][i], &sys->gear.gy[1][i], &sys->gear.gy[2][i],
                         sys->gear.gy[3][i], dt, inv_dt, &sys->gear.py[i], &sys->gear.pvy[i]);
    }
}

/* Gear initialisation: q_2 from the force at the current state; q_3..q_5 = 0, then the
 * prediction for the first step. The start is exact for the protocol (particles at rest, out
 * of contact, in free fall: a = -g, all higher derivatives zero) and for test collisions that
 * start out of contact. Call again after changing x, y, vx or vy by hand. */
static int gear_init(md_system *sys)
{
    int rc = md_neighbor_rebuild(sys);
    if (rc) return rc;
    md_wall_state(sys, sys->t, &sys->wall_y, &sys->wall_v);
    rc = sys->law->compute(sys);
    if (rc) return rc;
    double h2 = 0.5 * sys->p.dt * sys->p.dt;
    for (size_t i = 0; i < sys->n; i++) {
        sys->gear.gx[0][i] = h2 * sys->fx[i] * sys->inv_m[i];
        sys->gear.gy[0][i] = h2 * sys->fy[i] * sys->inv_m[i];
        for (int k = 1; k < 4; k++) sys->gear.gx[k][i] = sys->gear.gy[k][i] = 0;
    }
    gear_predict_all(sys);
    return GV_OK;
}

/* Swap the corrected (x, y, vx, vy) and predicted (px, ...) arrays, so that the force code,
 * which reads x, y, vx, vy, sees the predicted state. */
static void gear_swap(md_system *sys)
{
    double *t;
    t = sys->x, sys->x = sys->gear.px, sys->gear.px = t;
    t = sys->y, sys->y = sys->gear.py, sys->gear.py = t;
    t = sys->vx, sys->vx = sys->gear.pvx, sys->gear.pvx = t;
    t = sys->vy, sys->vy = sys->gear.pvy, sys->gear.pvy = t;
}

/* The displacement test of md_neighbor_update (md_neighbor.c, moved_any), done by the
 * integrator's last pass over the positions (so that the test needs no pass of its own):
 * 1 if the particle at (x, y) moved more than skin/2 from (x0, y0), the same expression. */
typedef struct {
    const double *x, *x0, *y0; /* the other coordinate (already updated), the rebuild's */
    double W, lim2;
} moved_ref;

MD_INLINE int moved_one(const moved_ref *mr, size_t i, double y)
{
    const double W = mr->W, halfW = 0.5 * W;
    double dx = mr->x[i] - mr->x0[i];
    const double dy = y - mr->y0[i];
    dx -= dx > halfW ? W : 0.0;
    dx += dx < -halfW ? W : 0.0;
    return !(dx * dx + dy * dy <= mr->lim2);
}

static moved_ref moved_ref_of(const md_system *sys, const double *x, size_t lo)
{
    return (moved_ref){x + lo, sys->nl.x0 + lo, sys->nl.y0 + lo, sys->p.width,
                       0.25 * sys->p.skin * sys->p.skin};
}

/* Corrector of one coordinate for the step just evaluated, fused with the predictor of the
 * next step (one pass over memory instead of two). In: qp, vp predicted, q2..q5 (q2..q4
 * predicted), f the force at the predicted state. Out: q, v corrected (the state at t),
 * qp, vp and q2..q5 predicted for t + dt. With mr (the y pass): returns the displacement
 * test of the predicted positions (mr->x: the predicted x), else 0. */
MD_INLINE int gear_cp(size_t n, double *restrict q, double *restrict v, double *restrict qp,
                      double *restrict vp, double *restrict q2, double *restrict q3,
                      double *restrict q4, double *restrict q5, const double *restrict f,
                      const double *restrict inv_m, double dt, const moved_ref *mr)
{
    const double inv_dt = 1.0 / dt, h2 = 0.5 * dt * dt;
    int moved = 0;
    for (size_t i = 0; i < n; i++) {
        const double delta = h2 * f[i] * inv_m[i] - q2[i];
        const double qc = qp[i] + GEAR_C0 * delta, vc = vp[i] + GEAR_C1 * delta * inv_dt;
        double c2 = q2[i] + delta, c3 = q3[i] + GEAR_C3 * delta, c4 = q4[i] + GEAR_C4 * delta;
        const double c5 = q5[i] + GEAR_C5 * delta;
        q[i] = qc;
        v[i] = vc;
        q5[i] = fabs(c5) < GEAR_TINY ? 0.0 : c5;
        double pq, pv;
        gear_predict_one(qc, vc, &c2, &c3, &c4, c5, dt, inv_dt, &pq, &pv);
        qp[i] = pq;
        vp[i] = pv;
        q2[i] = fabs(c2) < GEAR_TINY ? 0.0 : c2;
        q3[i] = fabs(c3) < GEAR_TINY ? 0.0 : c3;
        q4[i] = fabs(c4) < GEAR_TINY ? 0.0 : c4;
        if (mr) moved |= moved_one(mr, i, pq);
    }
    return moved;
}

MD_HOT static void gear_correct_predict(size_t n, double *restrict q, double *restrict v,
                                        double *restrict qp, double *restrict vp,
                                        double *restrict q2, double *restrict q3,
                                        double *restrict q4, double *restrict q5,
                                        const double *restrict f, const double *restrict inv_m,
                                        double dt)
{
    (void)gear_cp(n, q, v, qp, vp, q2, q3, q4, q5, f, inv_m, dt, NULL);
}

MD_HOT static int gear_correct_predict_test(size_t n, double *restrict q, double *restrict v,
                                            double *restrict qp, double *restrict vp,
                                            double *restrict q2, double *restrict q3,
                                            double *restrict q4, double *restrict q5,
                                            const double *restrict f,
                                            const double *restrict inv_m, double dt,
                                            moved_ref mr)
{
    return gear_cp(n, q, v, qp, vp, q2, q3, q4, q5, f, inv_m, dt, &mr);
}

/* The threaded updates (md.h, "threads"): part t of nt runs the serial loop on its own range
 * of particles. Each particle's update reads and writes only that particle's entries, so the
 * results are the serial loop's, bit for bit, however the particles are split. The ranges
 * come from the loop's learnt split (md_split_parts: bounds at multiples of 8 particles, so
 * that two parts never write the same cache line of an array, whose start is 64-byte aligned
 * by malloc on the usual systems; if not, only speed suffers), and each part's time is fed
 * back to it (md_split_learn): equal parts of the Gear corrector took 204 and 164 us on the
 * two threads at N = 1e5 (the first part's particles were the force loop's second part's, so
 * their forces came from the other core's cache). */

/* A per-particle update of [lo, hi) that returns its particles' displacement test. */
typedef int (*update_fn)(md_system *sys, size_t lo, size_t hi);

/* A threaded update and the displacement test and time of each part. */
typedef struct {
    md_system *sys;
    update_fn fn;
    size_t lo[MD_THREADS_MAX + 1];
    int moved[MD_THREADS_MAX];
    double sec[MD_THREADS_MAX];
} update_job;

/* The displacement test's answer for the next md_neighbor_update (md_system.h). */
static void set_moved(md_system *sys, int moved)
{
    sys->nl.moved_pending = moved ? 2 : 1;
}

/* Part t of an update. */
static void update_task(void *ctx, int t, int nt)
{
    update_job *jb = ctx;
    const double t0 = gv_now();
    jb->moved[t] = jb->fn(jb->sys, jb->lo[t], jb->lo[t + 1]);
    jb->sec[t] = gv_now() - t0;
    (void)nt;
}

/* The update fn of every particle on the threads with split `site`, the OR of the parts'
 * displacement tests into *moved: 1, or 0 if sys is not threaded or the pool could not be
 * had (nothing ran). */
static int run_split(md_system *sys, update_fn fn, int site, int *moved)
{
    if (!md_threaded(sys)) return 0;
    update_job jb;
    jb.sys = sys;
    jb.fn = fn;
    const int nt = sys->threads < MD_THREADS_MAX ? sys->threads : MD_THREADS_MAX;
    md_split_parts(&sys->split[site], sys->n, nt, jb.lo);
    if (md_threads_run(sys, update_task, &jb)) return 0;
    double amount[MD_THREADS_MAX];
    *moved = 0;
    for (int t = 0; t < nt; t++) {
        *moved |= jb.moved[t];
        amount[t] = (double)(jb.lo[t + 1] - jb.lo[t]);
    }
    md_split_learn(&sys->split[site], nt, amount, jb.sec);
    return 1;
}

/* The update fn of every particle (on the threads when sys is threaded); its displacement
 * test is kept for the next md_neighbor_update. */
static void update_all(md_system *sys, update_fn fn, int site)
{
    int moved;
    if (!run_split(sys, fn, site, &moved)) moved = fn(sys, 0, sys->n);
    set_moved(sys, moved);
}

/* Particles [lo, hi) of the Gear corrector-predictor of both coordinates; the displacement
 * test of their predicted positions. */
static int gear_correct_range(md_system *sys, size_t lo, size_t hi)
{
    const double dt = sys->p.dt;
    gear_correct_predict(hi - lo, sys->x + lo, sys->vx + lo, sys->gear.px + lo,
                         sys->gear.pvx + lo, sys->gear.gx[0] + lo, sys->gear.gx[1] + lo,
                         sys->gear.gx[2] + lo, sys->gear.gx[3] + lo, sys->fx + lo,
                         sys->inv_m + lo, dt);
    return gear_correct_predict_test(hi - lo, sys->y + lo, sys->vy + lo, sys->gear.py + lo,
                                     sys->gear.pvy + lo, sys->gear.gy[0] + lo,
                                     sys->gear.gy[1] + lo, sys->gear.gy[2] + lo,
                                     sys->gear.gy[3] + lo, sys->fy + lo, sys->inv_m + lo, dt,
                                     moved_ref_of(sys, sys->gear.px, lo));
}


/* One Gear step of dt: force at the predicted state, then correct and predict again. */
static int gear_step(md_system *sys)
{
    const double dt = sys->p.dt;
    sys->steps++;
    sys->t = (double)sys->steps * dt;
    md_wall_state(sys, sys->t, &sys->wall_y, &sys->wall_v);
    gear_swap(sys);
    int rc = md_neighbor_update(sys);
    if (!rc) {
        const double t_force = md_prof_start(sys);
        rc = sys->law->compute(sys);
        md_prof_stop(sys, MD_PH_FORCE, t_force);
    }
    gear_swap(sys);
    if (rc) return rc;
    const double t_corr = md_prof_start(sys);
    update_all(sys, gear_correct_range, MD_SPLIT_GEAR);
    md_prof_stop(sys, MD_PH_INTEGRATE, t_corr);
    return GV_OK;
}

/* Verlet initialisation: the force at the current state (kept in fx, fy for the first kick). */
static int verlet_init(md_system *sys)
{
    int rc = md_neighbor_rebuild(sys);
    if (rc) return rc;
    md_wall_state(sys, sys->t, &sys->wall_y, &sys->wall_v);
    return sys->law->compute(sys);
}

/* Half kick v += (dt/2) f/m, then drift q += dt v, for one coordinate of n particles; with mr
 * (the y pass) returns the displacement test of the drifted positions, else 0. */
MD_INLINE int kick_drift_body(size_t n, double *restrict q, double *restrict v,
                              const double *restrict f, const double *restrict im, double hdt,
                              double dt, const moved_ref *mr)
{
    int moved = 0;
    for (size_t i = 0; i < n; i++) {
        const double vn = v[i] + hdt * f[i] * im[i];
        const double qn = q[i] + dt * vn;
        v[i] = vn;
        q[i] = qn;
        if (mr) moved |= moved_one(mr, i, qn);
    }
    return moved;
}

MD_HOT static void kick_drift(size_t n, double *restrict q, double *restrict v,
                              const double *restrict f, const double *restrict im, double hdt,
                              double dt)
{
    (void)kick_drift_body(n, q, v, f, im, hdt, dt, NULL);
}

MD_HOT static int kick_drift_test(size_t n, double *restrict q, double *restrict v,
                                  const double *restrict f, const double *restrict im,
                                  double hdt, double dt, moved_ref mr)
{
    return kick_drift_body(n, q, v, f, im, hdt, dt, &mr);
}

/* Particles [lo, hi) of the opening half kick and drift of both coordinates; the displacement
 * test of their new positions. */
static int kick_drift_range(md_system *sys, size_t lo, size_t hi)
{
    const double dt = sys->p.dt, hdt = 0.5 * dt;
    kick_drift(hi - lo, sys->x + lo, sys->vx + lo, sys->fx + lo, sys->inv_m + lo, hdt, dt);
    return kick_drift_test(hi - lo, sys->y + lo, sys->vy + lo, sys->fy + lo, sys->inv_m + lo,
                           hdt, dt, moved_ref_of(sys, sys->x, lo));
}

/* The closing half kick v += (dt/2) f/m of both coordinates. */
MD_HOT static void kick(size_t n, double *restrict vx, double *restrict vy,
                        const double *restrict fx, const double *restrict fy,
                        const double *restrict im, double hdt)
{
    for (size_t i = 0; i < n; i++) {
        vx[i] += hdt * fx[i] * im[i];
        vy[i] += hdt * fy[i] * im[i];
    }
}


/* Particles [lo, hi) of the closing half kick (no displacement test: returns 0). */
static int kick_range(md_system *sys, size_t lo, size_t hi)
{
    kick(hi - lo, sys->vx + lo, sys->vy + lo, sys->fx + lo, sys->fy + lo, sys->inv_m + lo,
         0.5 * sys->p.dt);
    return 0;
}

/* One velocity-Verlet step of dt. */
MD_HOT static int verlet_step(md_system *sys)
{
    const double dt = sys->p.dt, hdt = 0.5 * dt;
    const size_t n = sys->n;
    const double t_drift = md_prof_start(sys);
    update_all(sys, kick_drift_range, MD_SPLIT_DRIFT);
    md_prof_stop(sys, MD_PH_INTEGRATE, t_drift);
    sys->steps++;
    sys->t = (double)sys->steps * dt;
    double yv;
    md_wall_state(sys, sys->t, &sys->wall_y, &yv);
    md_wall_state(sys, sys->t - hdt, &yv, &sys->wall_v);
    int rc = md_neighbor_update(sys);
    if (rc) return rc;
    {
        const double t_force = md_prof_start(sys);
        rc = sys->law->compute(sys);
        md_prof_stop(sys, MD_PH_FORCE, t_force);
    }
    if (rc) return rc;
    const double t_kick = md_prof_start(sys);
    int unused;
    if (!run_split(sys, kick_range, MD_SPLIT_KICK, &unused))
        kick(n, sys->vx, sys->vy, sys->fx, sys->fy, sys->inv_m, hdt);
    md_prof_stop(sys, MD_PH_INTEGRATE, t_kick);
    return GV_OK;
}

/* The stability limits (last two fields) are explained in md.h. */
const md_integrator_type md_integrator_gear = {"gear", gear_init, gear_step, 4.1, 0.12};
const md_integrator_type md_integrator_verlet = {"verlet", verlet_init, verlet_step, 3.0, 1.0};

/* See md.h. */
const md_integrator_type *const md_integrators[] = {&md_integrator_gear, &md_integrator_verlet,
                                                     NULL};

const md_integrator_type *md_integrator_find(const char *name)
{
    for (size_t k = 0; name && md_integrators[k]; k++)
        if (!strcmp(md_integrators[k]->name, name)) return md_integrators[k];
    return NULL;
}
