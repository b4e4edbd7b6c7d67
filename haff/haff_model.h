/* haff_model.h: the physical description of one vibrated bed, as every closure sees it.
 *
 * A scene (common/gv_keys.c) describes the bed the way md simulates it: N particles of
 * Gaussian radii in a box of width W, spring-dashpot contacts, a plate moving as
 * A sin(2 pi f t). haff_model_from_scene() derives from it what a continuum closure needs,
 * with the same formulas md uses (common/gv_grain.c):
 *   - d = 2 radius_mean (Haff's mean diameter), sigma = 2 sqrt(<r^2>) (the kinetic theory's
 *     diameter: with it the number density n and the area fraction phi = n pi <r^2> obey the
 *     monodisperse relation phi = n pi sigma^2 / 4), <m> over the truncated Gaussian;
 *   - e_pp: the pair restitution exp(-gamma_n t_c/2) with t_c = pi/sqrt(k_n/m_e - gamma_n^2/4)
 *     for m_e = m_i m_j/(m_i + m_j), and e_w for the wall (m_e = m_i). md's radii vary, so
 *     the dissipation factors 1 - e^2 are averaged over pairs (over particles for the wall),
 *     and e = sqrt(1 - <1 - e^2>);
 *   - the tangential-spring loss (1 - beta^2)/2 per collision (gv_tangential_restitution,
 *     averaged the same way; see haff/README.md, Notes 14.2, for how it enters);
 *   - the mass per unit width M = N <m> / W and the rest height H = N pi <r^2> / (W phi_rest);
 *   - x = A f.
 * Keys given explicitly (x, H, d, e_wall, e_pp) replace the derived values. Only the keys a
 * closure asks for are read (the rest are reported as unused).
 */
#ifndef HAFF_MODEL_H
#define HAFF_MODEL_H

#include "gv_scene.h"

typedef enum { HAFF_WALL_PLATE = 0, HAFF_WALL_CONTACT = 1 } haff_wall_pos;
typedef enum { HAFF_RATE_MOMENTUM = 0, HAFF_RATE_CONTACT = 1, HAFF_RATE_GAS = 2 } haff_wall_rate;

typedef struct {
    /* drive */
    double x;    /* wall velocity scale A f (cm/s) */
    double A, f; /* amplitude (cm) and frequency (Hz); A = NAN when only x is known */
    double g;    /* gravity (cm/s^2) */
    /* bed */
    double N, W;       /* particles and box width (cm) */
    double H;          /* rest height (cm) */
    double M;          /* mass per unit width (g/cm) */
    double d;          /* mean diameter (cm) */
    double sigma;      /* kinetic-theory diameter 2 sqrt(<r^2>) (cm) */
    double m;          /* mean particle mass (g) */
    double rho_p;      /* mass per particle area <m>/(pi <r^2>) (g/cm^2) */
    double phi_rest;   /* area fraction of the rest pile */
    /* contacts */
    double e_pp, e_w;   /* normal restitution, pair and wall */
    double spring_pp;   /* (1 - beta^2)/2, pair average (0 when spring_loss = off) */
    double spring_w;    /* the same for wall collisions */
    /* Haff's constants (paper Eqs. (intp), (K), (I), (bc)) and the density law */
    double t, r, gamma, a, D, rho_rest;
    /* options of the kinetic closure */
    haff_wall_pos wall;
    haff_wall_rate wall_rate;
    int enskog; /* dense-gas terms on */
    double wall_flux; /* > 0: the net energy flux into the bed at the plate, given (erg/(cm s)
                         per unit width; scene key wall_flux), replacing the moving wall's
                         input and losses in the steady kinetic closure; 0: the moving wall */
} haff_model;

/* What a closure reads from the scene: d, H, e_wall and Haff's constants t, r, gamma, a, with
 * the derived values as defaults (HAFF_NEEDS_CONSTANTS: qi, haff), or the particle and
 * contact keys (HAFF_NEEDS_GRAINS: the kinetic theory). */
typedef enum { HAFF_NEEDS_CONSTANTS = 0, HAFF_NEEDS_GRAINS = 1 } haff_needs;

/* Fill *m from the scene, reading only what a closure with the given needs uses. GV_EINVAL
 * with a message naming the key for a bad or missing value. */
int haff_model_from_scene(const gv_scene *sc, haff_needs needs, haff_model *m);

/* A model with the scene defaults (the paper's bed), for the tests and the benchmark. */
int haff_model_default(haff_model *m, haff_needs needs);

#endif
