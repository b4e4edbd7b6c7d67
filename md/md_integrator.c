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

#include <math.h>

#include "gv_error.h"

static const double GEAR_C0 = 3.0 / 16.0, GEAR_C1 = 251.0 / 360.0, GEAR_C3 = 11.0 / 18.0,
                    GEAR_C4 = 1.0 / 6.0, GEAR_C5 = 1.0 / 60.0;

/* Out of contact the corrector makes q3..q5 decay geometrically towards zero; without this
 * they end in the subnormal range, where arithmetic is ~100 times slower on x86. Values below
 * 1e-200 are far below any resolved derivative (a contact gives |q5| ~ 1e-20 or more), so
 * setting them to zero changes nothing measurable. */
static inline double flush_tiny(double q)
{
    return fabs(q) < 1e-200 ? 0.0 : q;
}

/* Gear initialisation: q_2 from the force at the current state; q_3..q_5 = 0. This is exact
 * for the protocol's start (particles at rest, out of contact, in free fall: a = -g, all
 * higher derivatives zero) and for test collisions that start out of contact. */
static int gear_init(md_system *sys)
{
    int rc = md_neighbor_rebuild(sys);
    if (rc) return rc;
    md_wall_state(sys, sys->t, &sys->wall_y, &sys->wall_v);
    rc = sys->law->compute(sys);
    if (rc) return rc;
    double h2 = 0.5 * sys->p.dt * sys->p.dt;
    for (size_t i = 0; i < sys->n; i++) {
        sys->gx[0][i] = h2 * sys->fx[i] * sys->inv_m[i];
        sys->gy[0][i] = h2 * sys->fy[i] * sys->inv_m[i];
        for (int k = 1; k < 4; k++) sys->gx[k][i] = sys->gy[k][i] = 0;
    }
    return GV_OK;
}

/* Taylor predictor of one coordinate for n particles: q (position), v (velocity), q2..q5
 * scaled derivatives, all updated in place. */
static void gear_predict(size_t n, double *restrict q, double *restrict v, double *restrict q2,
                         double *restrict q3, double *restrict q4, double *restrict q5,
                         double dt, double inv_dt)
{
    for (size_t i = 0; i < n; i++) {
        const double a2 = q2[i], a3 = q3[i], a4 = q4[i], a5 = q5[i], q1 = v[i] * dt;
        q[i] += q1 + a2 + a3 + a4 + a5;
        v[i] = (q1 + 2 * a2 + 3 * a3 + 4 * a4 + 5 * a5) * inv_dt;
        q2[i] = a2 + 3 * a3 + 6 * a4 + 10 * a5;
        q3[i] = a3 + 4 * a4 + 10 * a5;
        q4[i] = a4 + 5 * a5;
    }
}

/* Corrector of one coordinate with Delta = dt^2/2 f/m - q2(predicted). */
static void gear_correct(size_t n, double *restrict q, double *restrict v, double *restrict q2,
                         double *restrict q3, double *restrict q4, double *restrict q5,
                         const double *restrict f, const double *restrict inv_m, double h2,
                         double inv_dt)
{
    for (size_t i = 0; i < n; i++) {
        const double delta = h2 * f[i] * inv_m[i] - q2[i];
        q[i] += GEAR_C0 * delta;
        v[i] += GEAR_C1 * delta * inv_dt;
        q2[i] += delta;
        q3[i] = flush_tiny(q3[i] + GEAR_C3 * delta);
        q4[i] = flush_tiny(q4[i] + GEAR_C4 * delta);
        q5[i] = flush_tiny(q5[i] + GEAR_C5 * delta);
    }
}

/* One Gear step of dt. */
static int gear_step(md_system *sys)
{
    const double dt = sys->p.dt, inv_dt = 1.0 / dt, h2 = 0.5 * dt * dt;
    const size_t n = sys->n;
    gear_predict(n, sys->x, sys->vx, sys->gx[0], sys->gx[1], sys->gx[2], sys->gx[3], dt, inv_dt);
    gear_predict(n, sys->y, sys->vy, sys->gy[0], sys->gy[1], sys->gy[2], sys->gy[3], dt, inv_dt);
    sys->steps++;
    sys->t = (double)sys->steps * dt;
    md_wall_state(sys, sys->t, &sys->wall_y, &sys->wall_v);
    int rc = md_neighbor_update(sys);
    if (rc) return rc;
    rc = sys->law->compute(sys);
    if (rc) return rc;
    gear_correct(n, sys->x, sys->vx, sys->gx[0], sys->gx[1], sys->gx[2], sys->gx[3], sys->fx,
                 sys->inv_m, h2, inv_dt);
    gear_correct(n, sys->y, sys->vy, sys->gy[0], sys->gy[1], sys->gy[2], sys->gy[3], sys->fy,
                 sys->inv_m, h2, inv_dt);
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

/* Half kick v += (dt/2) f/m, then drift q += dt v, for one coordinate of n particles. */
static void kick_drift(size_t n, double *restrict q, double *restrict v,
                       const double *restrict f, const double *restrict im, double hdt,
                       double dt)
{
    for (size_t i = 0; i < n; i++) {
        const double vn = v[i] + hdt * f[i] * im[i];
        v[i] = vn;
        q[i] += dt * vn;
    }
}

/* One velocity-Verlet step of dt. */
static int verlet_step(md_system *sys)
{
    const double dt = sys->p.dt, hdt = 0.5 * dt;
    const size_t n = sys->n;
    kick_drift(n, sys->x, sys->vx, sys->fx, sys->inv_m, hdt, dt);
    kick_drift(n, sys->y, sys->vy, sys->fy, sys->inv_m, hdt, dt);
    sys->steps++;
    sys->t = (double)sys->steps * dt;
    double yv;
    md_wall_state(sys, sys->t, &sys->wall_y, &yv);
    md_wall_state(sys, sys->t - hdt, &yv, &sys->wall_v);
    int rc = md_neighbor_update(sys);
    if (rc) return rc;
    rc = sys->law->compute(sys);
    if (rc) return rc;
    double *restrict vx = sys->vx, *restrict vy = sys->vy;
    const double *restrict fx = sys->fx, *restrict fy = sys->fy, *restrict im = sys->inv_m;
    for (size_t i = 0; i < n; i++) {
        vx[i] += hdt * fx[i] * im[i];
        vy[i] += hdt * fy[i] * im[i];
    }
    return GV_OK;
}

const md_integrator_type md_integrator_gear = {"gear", gear_init, gear_step};
const md_integrator_type md_integrator_verlet = {"verlet", verlet_init, verlet_step};
