/* haff_model.c: a closure's view of the bed, derived from the shared scene (haff_model.h). */
#include "haff_model.h"
#include "haff_closure.h"
#include "gv_error.h"
#include "gv_grain.h"
#include "gv_keys.h"

#include <math.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* The grain parameters that the averages over the radius distribution need. */
typedef struct {
    int disk;
    double density, kn, gamma_n, ks, gamma_s, mu;
} grains;

static double mass_of(double r, void *ctx)
{
    const grains *g = ctx;
    return gv_grain_mass(g->disk, g->density, r);
}

static double r2_of(double r, void *ctx)
{
    (void)ctx;
    return r * r;
}

/* 1 - e^2 of a wall collision (m_e = m) and of a pair collision (m_e = m1 m2/(m1 + m2)). */
static double wall_loss(double r, void *ctx)
{
    const grains *g = ctx;
    double e = gv_restitution(g->kn, g->gamma_n, mass_of(r, ctx));
    return 1 - e * e;
}

static double pair_me(double r1, double r2, void *ctx)
{
    double m1 = mass_of(r1, ctx), m2 = mass_of(r2, ctx);
    return m1 * m2 / (m1 + m2);
}

static double pair_loss(double r1, double r2, void *ctx)
{
    const grains *g = ctx;
    double e = gv_restitution(g->kn, g->gamma_n, pair_me(r1, r2, ctx));
    return 1 - e * e;
}

/* (1 - beta^2)/2: the share of a collision's tangential relative energy lost in the shear
 * spring, weighted as the normal loss 1 - e^2 is (for a Maxwellian gas the collision-weighted
 * mean of g_t^2 is half that of g_n^2: haff/README.md, Notes 14.2). */
static double spring_loss_of(double me, const grains *g)
{
    double tc = gv_contact_time(g->kn, g->gamma_n, me);
    double b = gv_tangential_restitution(g->ks, g->gamma_s, g->mu, tc, me);
    return 0.5 * (1 - b * b);
}

static double wall_spring(double r, void *ctx)
{
    return spring_loss_of(mass_of(r, ctx), ctx);
}

static double pair_spring(double r1, double r2, void *ctx)
{
    return spring_loss_of(pair_me(r1, r2, ctx), ctx);
}

/* x from x, or from A and f; the command line resets A and f when it sets x (main.c).
 * x with f is the scene md runs as A = x / f (md_params.c), so it is accepted the same way
 * here; x with A is contradictory in both programs. */
static int read_drive(const gv_scene *sc, haff_model *m)
{
    int hx = gv_scene_has(sc, "x");
    if (hx && gv_scene_is_user_set(sc, "A"))
        return GV_FAIL(GV_EINVAL, "the scene gives both x and A: give one of them (x = A f)");
    if (hx) {
        m->x = gv_scene_real(sc, "x");
        m->f = gv_scene_is_user_set(sc, "f") ? gv_scene_real(sc, "f") : NAN;
        m->A = m->x / m->f;
    } else {
        m->A = gv_scene_real(sc, "A");
        m->f = gv_scene_real(sc, "f");
        m->x = m->A * m->f;
    }
    if (m->x > 0 && !isfinite(log(m->x))) return GV_FAIL(GV_EINVAL, "x = %g is too small", m->x);
    m->g = gv_scene_real(sc, "g");
    if (!(m->g > 0)) return GV_FAIL(GV_EINVAL, "g = %g: a bed needs gravity > 0", m->g);
    return GV_OK;
}

int haff_model_from_scene(const gv_scene *sc, haff_needs needs, haff_model *m)
{
    memset(m, 0, sizeof *m);
    int rc = read_drive(sc, m);
    if (rc) return rc;
    int kinetic = needs == HAFF_NEEDS_GRAINS;
    int need_grains = kinetic || !gv_scene_has(sc, "H") || !gv_scene_has(sc, "d") ||
                      !gv_scene_has(sc, "e_wall");
    /* the kinetic closure's bed is N grains: its rest height follows from phi_rest */
    double rmean = NAN, rsd = 0, r2 = NAN;
    grains gr = {0, 0, 0, 0, 0, 0, 0};
    if (need_grains) {
        m->N = (double)gv_scene_int(sc, "N");
        m->W = gv_scene_real(sc, "W");
        rmean = gv_scene_real(sc, "radius_mean");
        rsd = gv_scene_real(sc, "radius_sd");
        if (!(rsd < 0.5 * rmean))
            return GV_FAIL(GV_EINVAL,
                           "radius_sd = %g: must be below radius_mean/2 = %g (md's truncated "
                           "Gaussian must give positive radii)",
                           rsd, 0.5 * rmean);
        gr.disk = !strcmp(gv_scene_str(sc, "mass"), "disk");
        gr.density = gv_scene_real(sc, "density");
        gr.kn = gv_scene_real(sc, "kn");
        gr.gamma_n = gv_scene_real(sc, "gamma_n");
        double mmax = gv_grain_mass(gr.disk, gr.density, rmean + 2 * rsd);
        if (!isfinite(gv_contact_time(gr.kn, gr.gamma_n, mmax)))
            return GV_FAIL(GV_EINVAL,
                           "gamma_n = %g: contacts are overdamped (gamma_n^2/4 >= kn/m_e); "
                           "no bounce, no restitution",
                           gr.gamma_n);
        r2 = gv_radius_average(rmean, rsd, r2_of, NULL);
        m->m = gv_radius_average(rmean, rsd, mass_of, &gr);
        m->phi_rest = gv_scene_real(sc, "phi_rest");
    }
    m->H = !kinetic && gv_scene_has(sc, "H") ? gv_scene_real(sc, "H")
                                             : m->N * M_PI * r2 / (m->W * m->phi_rest);
    m->d = gv_scene_has(sc, "d") ? gv_scene_real(sc, "d") : 2 * rmean;
    if (gv_scene_has(sc, "e_wall")) {
        m->e_w = gv_scene_real(sc, "e_wall");
    } else {
        m->e_w = sqrt(1 - gv_radius_average(rmean, rsd, wall_loss, &gr));
    }
    if (!kinetic) {
        m->t = gv_scene_real(sc, "t");
        m->r = gv_scene_real(sc, "r");
        m->gamma = gv_scene_real(sc, "gamma");
        m->a = gv_scene_real(sc, "a");
        m->D = gv_scene_real(sc, "D");
        m->rho_rest = gv_scene_real(sc, "rho_rest");
        return GV_OK;
    }
    /* the kinetic closure: grains, contacts and the wall model */
    if (gv_scene_is_user_set(sc, "d")) { /* a given diameter: monodisperse grains of it */
        r2 = 0.25 * m->d * m->d;
        m->m = gv_grain_mass(gr.disk, gr.density, 0.5 * m->d);
    }
    m->sigma = 2 * sqrt(r2);
    m->rho_p = m->m / (M_PI * r2);
    m->M = m->N * m->m / m->W;
    m->H = m->M / (m->rho_p * m->phi_rest);
    m->e_pp = gv_scene_has(sc, "e_pp") ? gv_scene_real(sc, "e_pp")
                                       : sqrt(1 - gv_radius_pair_average(rmean, rsd, pair_loss, &gr));
    if (!strcmp(gv_scene_str(sc, "spring_loss"), "on")) {
        gr.ks = gv_scene_real(sc, "ks");
        gr.gamma_s = gv_scene_real(sc, "gamma_s");
        gr.mu = gv_scene_real(sc, "mu");
        m->spring_pp = gv_radius_pair_average(rmean, rsd, pair_spring, &gr);
        m->spring_w = gv_radius_average(rmean, rsd, wall_spring, &gr);
    }
    m->wall = !strcmp(gv_scene_str(sc, "wall"), "contact") ? HAFF_WALL_CONTACT : HAFF_WALL_PLATE;
    const char *wr = gv_scene_str(sc, "wall_rate");
    m->wall_rate = !strcmp(wr, "contact") ? HAFF_RATE_CONTACT
                   : !strcmp(wr, "gas")   ? HAFF_RATE_GAS
                                          : HAFF_RATE_MOMENTUM;
    m->enskog = !strcmp(gv_scene_str(sc, "enskog"), "on");
    m->wall_flux = gv_scene_has(sc, "wall_flux") ? gv_scene_real(sc, "wall_flux") : 0;
    return GV_OK;
}

int haff_model_default(haff_model *m, haff_needs needs)
{
    gv_scene *sc = haff_scene_alloc();
    if (!sc) return GV_ENOMEM;
    int rc = haff_model_from_scene(sc, needs, m);
    gv_scene_free(sc);
    return rc;
}
