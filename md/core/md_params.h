/* md_params.h: a run's parameters (md_params.c), with the contact laws and integrators they name, the
 * derived contact quantities and the seeds. Units: CGS. */
#ifndef MD_PARAMS_H
#define MD_PARAMS_H

#include <stddef.h>
#include <stdint.h>

#include "gv_scene.h"

typedef struct md_system md_system;

/* A contact law: the whole force evaluation (pairs + walls + gravity), like a LAMMPS pair
 * style's compute(), plus `single` that evaluates one contact in isolation for tests. */
typedef struct {
    const char *name;
    /* Compute fx, fy of every particle from the current x, y, vx, vy and the wall state;
     * updates the shear history. Returns GV_OK or GV_EUNSTABLE (NaN or overlap blow-up). */
    int (*compute)(md_system *sys);
} md_contact_law;

/* The laws: frictionless (no shear history, only the gamma_s damping), the paper's total
 * shear displacement, and the LAMMPS-style rule that rescales ds to the Coulomb cap. */
extern const md_contact_law md_contact_frictionless;
extern const md_contact_law md_contact_total;
extern const md_contact_law md_contact_rescale;

/* An integrator: `init` makes the auxiliary state consistent with the current positions and
 * velocities (computes the force); `step` advances by dt. Both return GV_OK or GV_EUNSTABLE. */
typedef struct {
    const char *name;
    int (*init)(md_system *sys);
    int (*step)(md_system *sys);
    /* Stability limits checked by md_params_validate, measured and derived in
     * tests/md/test_md_collision.c (the numbers: md/README.md, "Stability bounds"):
     * min_contact_steps: least t_c/dt for the smallest pair (radius_mean - 2 radius_sd); with
     * fewer steps its head-on contacts gain energy on average over the phase at which they
     * start within a step;
     * max_damping_dt: largest gamma dt (gamma_n and gamma_s) for which the explicit damping
     * of a relative velocity decays by a factor in (0, 1) per step (Verlet: 1 - gamma dt;
     * Gear: the dominant root of the corrector's amplification matrix). */
    double min_contact_steps;
    double max_damping_dt;
} md_integrator_type;

extern const md_integrator_type md_integrator_gear;   /* 5th-order Gear predictor-corrector */
extern const md_integrator_type md_integrator_verlet; /* velocity Verlet, half-step v in F */
/* Every integrator, NULL-terminated (the scene key `integrator` and md bench --integrator
 * name one of them), and the one of a name (NULL: none). */
extern const md_integrator_type *const md_integrators[];
const md_integrator_type *md_integrator_find(const char *name);

typedef enum { MD_MASS_SPHERE = 0, MD_MASS_DISK = 1 } md_mass_kind;
typedef enum { MD_SHEAR_TOTAL = 0, MD_SHEAR_RESCALE = 1 } md_shear_rule;

/* Most runs of one scene (the `runs` key's range; the statistics over runs use arrays of it). */
#define MD_RUNS_MAX 1000

/* All parameters of a run (CGS). Filled from a scene by md_params_from_scene(), which also
 * validates them; tests may fill one by hand starting from md_params_default(). */
typedef struct {
    long n;                  /* number of particles */
    double width;            /* W, periodic box width (cm) */
    double amp, freq;        /* plate amplitude A (cm) and frequency f (Hz) */
    uint64_t seed;           /* scene seed; run k uses md_run_seed(seed, k) */
    long runs;               /* independent runs */
    double kn, ks;           /* normal and tangential spring constants (dyn/cm) */
    double gamma_n, gamma_s; /* damping rates (1/s), multiplied by m_e */
    double mu;               /* Coulomb friction coefficient */
    md_shear_rule shear_rule;
    double dt;                     /* time step (s) */
    double gravity;                /* g (cm/s^2) */
    double radius_mean, radius_sd; /* Gaussian radii, redrawn outside mean +- 2 sd (cm) */
    double density;                /* particle material density (g/cm^3, or g/cm^2 for disk mass) */
    md_mass_kind mass;             /* sphere: m = density 4/3 pi r^3; disk: m = density pi r^2 */
    const md_integrator_type *integrator;
    long relax_steps;                        /* steps with fixed plates after insertion */
    double relax_tol;     /* then relax on until y_cm moves less than this over each of two
                             consecutive chunks of max(relax_steps/10, 1000) steps (cm); 0: off */
    long relax_max_steps; /* cap on the whole relaxation (steps) */
    double transient_cycles, measure_cycles; /* vibration cycles, unmeasured and measured */
    long sample_interval;                    /* steps between samples during the measurement */
    double cell_h;                           /* height of the observation cells (cm) */
    long phase_bins;      /* phase bins of the cycle for the internal temperature */
    long species_classes; /* radius classes of the per-species fields (1: none) */
    double profile_top;   /* observation cells cover [floor(-A/h) h, profile_top) (cm) */
    double top_gap;       /* distance of the top plate above the bottom plate (cm) */
    double skin;          /* Verlet-list skin (cm) */
    double fill_fraction; /* area fraction of the random insertion region */
    double checkpoint_seconds; /* wall-clock seconds between checkpoints of a run (0: none
                                  except when stopped by a signal); does not change results */
    long dump_every;  /* particle frames of run 0 in every dump_every-th cycle of the window
                         (md_dump.h; 0: none); does not change results */
    long dump_phases; /* frames per dumped cycle, at phases b / dump_phases */
} md_params;

/* Paper defaults (kn 5e6, ks 1e4, gamma_n 1e3, gamma_s 0, mu 0.2, dt 5e-6, radii
 * Gaussian(0.1, 0.02), density 0.5) with N = 50, W = 1, A = 0.05, f = 50. */
md_params md_params_default(void);

/* The scene schema (keys with defaults, ranges and help) and the embedded default scene. */
const gv_key *md_scene_keys(size_t *nkeys);
extern const char md_default_scene[];

/* Fill *p from a loaded scene and validate the combination of values (dt against the contact
 * time, radii truncation, plate gap ...). GV_OK or GV_EINVAL with a message naming the key. */
int md_params_from_scene(const gv_scene *sc, md_params *p);
/* Validate a parameter set (also used by md_params_from_scene). */
int md_params_validate(const md_params *p);

/* Contact time t_c = pi / sqrt(k_n/m_e - gamma_n^2/4) (s) and restitution
 * e = exp(-gamma_n t_c / 2) of the linear spring-dashpot for effective mass m_e (g). NaN when
 * the contact is overdamped. Derivation: the overlap obeys m_e x'' + gamma_n m_e x' + k_n x = 0,
 * a damped oscillator whose half period is t_c; the velocity ratio over it is exp(-gamma_n t_c/2).
 */
double md_contact_time(double kn, double gamma_n, double m_eff);
double md_restitution(double kn, double gamma_n, double m_eff);
/* Mass of a particle of radius r (g). */
double md_particle_mass(const md_params *p, double r);
/* Largest radius the truncated Gaussian can give: radius_mean + 2 radius_sd. */
double md_radius_max(const md_params *p);
/* Seed of run k, derived deterministically (splitmix64) from the scene seed. */
uint64_t md_run_seed(uint64_t seed, long k);
/* Scene seed of point i of a sweep, derived from the sweep's seed (a splitmix64 stream
 * distinct from md_run_seed's, so no point repeats another point's runs). */
uint64_t md_point_seed(uint64_t seed, long i);
/* Steps in `cycles` vibration periods, rounded to the nearest step (the protocol's transient
 * and measurement windows). */
long md_cycle_steps(const md_params *p, double cycles);
/* Steps of one settling chunk of the relaxation: max(relax_steps/10, 1000). */
long md_relax_chunk(const md_params *p);

/* One contact in isolation (like LAMMPS Pair::single): given the overlap (cm), the normal and
 * tangential relative velocities (cm/s), m_e (g), and the shear displacement *ds (updated by
 * vs dt, and rescaled under MD_SHEAR_RESCALE), returns F_n and F_s (dyn) of Eqs. (fn), (fs). */
void md_contact_single(const md_params *p, double overlap, double vn, double vs, double m_eff,
                       double *ds, double *fn, double *fs);

/* Hash of every parameter that changes a run's trajectory (not runs, checkpoint_seconds). */
uint64_t md_params_hash(const md_params *p);
/* The identity of an output set: md_params_hash and the number of runs, that is every
 * parameter as run (after x -> A and every derivation) that changes the outputs' numbers.
 * Written as "fnv1a64:" and 16 hex digits in every output file (md_output.c). */
uint64_t md_run_identity(const md_params *p);

#endif
