/* md_params.c: the scene schema of `md run`, parameter validation and the closed-form
 * contact quantities (contact time, restitution, masses). */
#include "md.h"

#include <math.h>
#include <string.h>

#include "gv_error.h"
#include "gv_grain.h"
#include "gv_keys.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

const char md_default_scene[] = "# md default scene: the paper's parameters, one (A, f) point\n"
                                "N = 50\n"
                                "W = 1\n"
                                "A = 0.05\n"
                                "f = 50\n"
                                "seed = 1\n"
                                "runs = 3\n";

/* The schema: the project's shared scene keys (common/gv_keys.c); md reads those marked
 * GV_USE_MD. */
const gv_key *md_scene_keys(size_t *nkeys)
{
    return gv_scene_keys(nkeys);
}

/* Paper defaults; see md.h. */
md_params md_params_default(void)
{
    md_params p;
    memset(&p, 0, sizeof p);
    p.n = 50;
    p.width = 1;
    p.amp = 0.05;
    p.freq = 50;
    p.seed = 1;
    p.runs = 3;
    p.kn = 5e6;
    p.ks = 1e4;
    p.gamma_n = 1e3;
    p.gamma_s = 0;
    p.mu = 0.2;
    p.shear_rule = MD_SHEAR_TOTAL;
    p.dt = 5e-6;
    p.gravity = 981;
    p.radius_mean = 0.1;
    p.radius_sd = 0.02;
    p.density = 0.5;
    p.mass = MD_MASS_SPHERE;
    p.integrator = &md_integrator_gear;
    p.relax_steps = 100000;
    p.relax_tol = 1e-4;
    p.relax_max_steps = 2000000;
    p.transient_cycles = 50;
    p.measure_cycles = 200;
    p.sample_interval = 20;
    p.phase_bins = 20;
    p.species_classes = 2;
    p.cell_h = 0.2;
    p.profile_top = 50;
    p.top_gap = 1e4;
    p.skin = 0.05;
    p.fill_fraction = 0.35;
    p.checkpoint_seconds = 60;
    p.dump_every = 0;
    p.dump_phases = 20;
    return p;
}

/* The contact laws shared with haff (common/gv_grain.c). */
double md_contact_time(double kn, double gamma_n, double m_eff)
{
    return gv_contact_time(kn, gamma_n, m_eff);
}

double md_restitution(double kn, double gamma_n, double m_eff)
{
    return gv_restitution(kn, gamma_n, m_eff);
}

double md_particle_mass(const md_params *p, double r)
{
    return gv_grain_mass(p->mass == MD_MASS_DISK, p->density, r);
}

/* Upper truncation of the radius distribution (cm). */
double md_radius_max(const md_params *p)
{
    return p->radius_mean + 2 * p->radius_sd;
}

/* splitmix64 finaliser applied to seed + (k+1) * golden ratio: independent streams per run. */
uint64_t md_run_seed(uint64_t seed, long k)
{
    uint64_t z = seed + (uint64_t)(k + 1) * 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* See md.h: splitmix64 of the seed advanced by i + 1 steps of its increment, after a
 * different first multiplier than md_run_seed (a point's seed is a scene seed, whose runs
 * then take md_run_seed of it). */
uint64_t md_point_seed(uint64_t seed, long i)
{
    uint64_t z = (seed ^ 0xD1B54A32D192ED03ull) + (uint64_t)(i + 1) * 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (z ^ (z >> 31)) & 0x1FFFFFFFFFFFFFull; /* < 2^53: a valid `seed` value */
}

/* See md.h. */
long md_cycle_steps(const md_params *p, double cycles)
{
    return (long)llround(cycles / (p->freq * p->dt));
}

/* See md.h. */
long md_relax_chunk(const md_params *p)
{
    return p->relax_steps / 10 > 1000 ? p->relax_steps / 10 : 1000;
}

/* The keys one at a time: signs, ranges and the integrator set. Single-key ranges are
 * enforced by the schema, but tests build md_params by hand, so they are checked again. */
static int check_ranges(const md_params *p)
{
    if (p->n < 1) return GV_FAIL(GV_EINVAL, "N = %ld: must be >= 1", p->n);
    if (!(p->width > 0)) return GV_FAIL(GV_EINVAL, "W = %g: must be > 0", p->width);
    if (!(p->amp >= 0)) return GV_FAIL(GV_EINVAL, "A = %g: must be >= 0", p->amp);
    if (!(p->freq > 0)) return GV_FAIL(GV_EINVAL, "f = %g: must be > 0", p->freq);
    if (!(p->dt > 0)) return GV_FAIL(GV_EINVAL, "dt = %g: must be > 0", p->dt);
    if (!(p->kn > 0)) return GV_FAIL(GV_EINVAL, "kn = %g: must be > 0", p->kn);
    if (!(p->ks >= 0 && p->gamma_n >= 0 && p->gamma_s >= 0 && p->mu >= 0))
        return GV_FAIL(GV_EINVAL, "ks, gamma_n, gamma_s and mu must be >= 0");
    if (!(p->radius_mean > 0))
        return GV_FAIL(GV_EINVAL, "radius_mean = %g: must be > 0", p->radius_mean);
    if (!(p->radius_sd >= 0 && p->radius_sd < 0.5 * p->radius_mean))
        return GV_FAIL(GV_EINVAL,
                       "radius_sd = %g: must be in [0, radius_mean/2) = [0, %g) so that the "
                       "truncated Gaussian (mean +- 2 sd) gives positive radii",
                       p->radius_sd, 0.5 * p->radius_mean);
    if (!(p->density > 0)) return GV_FAIL(GV_EINVAL, "density = %g: must be > 0", p->density);
    if (!p->integrator) return GV_FAIL(GV_EINVAL, "integrator not set");
    if (p->runs < 1 || p->runs > MD_RUNS_MAX)
        return GV_FAIL(GV_EINVAL, "runs = %ld: must be in [1, %d]", p->runs, MD_RUNS_MAX);
    if (p->sample_interval < 1)
        return GV_FAIL(GV_EINVAL, "sample_interval = %ld: must be >= 1", p->sample_interval);
    if (!(p->cell_h > 0)) return GV_FAIL(GV_EINVAL, "cell_h = %g: must be > 0", p->cell_h);
    if (p->phase_bins < 1 || p->phase_bins > 1000)
        return GV_FAIL(GV_EINVAL, "phase_bins = %ld: must be in [1, 1000]", p->phase_bins);
    if (p->species_classes < 1 || p->species_classes > 100)
        return GV_FAIL(GV_EINVAL, "species_classes = %ld: must be in [1, 100]",
                       p->species_classes);
    if (!(p->skin > 0)) return GV_FAIL(GV_EINVAL, "skin = %g: must be > 0", p->skin);
    if (!(p->fill_fraction > 0 && p->fill_fraction <= 0.45))
        return GV_FAIL(GV_EINVAL, "fill_fraction = %g: must be in (0, 0.45]", p->fill_fraction);
    return GV_OK;
}

/* The relaxation: a settling test needs a first relaxation and room for its two chunks. */
static int check_relaxation(const md_params *p)
{
    if (!(p->relax_tol >= 0))
        return GV_FAIL(GV_EINVAL, "relax_tol = %g: must be >= 0", p->relax_tol);
    if (p->relax_steps < 0)
        return GV_FAIL(GV_EINVAL, "relax_steps = %ld: must be >= 0", p->relax_steps);
    /* relax_steps = 0 with the settling test would mean chunks of 1000 steps (5 ms) from the
     * random insertion on, and a creep below relax_tol per chunk passes the test before the
     * pile has settled (measured: md/README.md, "Protocol"). So it is refused, not run. */
    if (p->relax_tol > 0 && p->relax_steps == 0)
        return GV_FAIL(GV_EINVAL,
                       "relax_steps = 0 with relax_tol = %g: the settling test needs a first "
                       "relaxation (its chunks are max(relax_steps/10, 1000) steps, too short "
                       "to tell a settled pile from the insertion's fall); expected "
                       "relax_steps > 0 (paper: 1e5), or relax_tol = 0 for exactly "
                       "relax_steps steps",
                       p->relax_tol);
    if (p->relax_tol > 0 && p->relax_max_steps < p->relax_steps + 2 * md_relax_chunk(p))
        return GV_FAIL(GV_EINVAL,
                       "relax_max_steps = %ld leaves no room for the two quiet chunks of %ld "
                       "steps the settling test needs after relax_steps = %ld (the pile could "
                       "never be reported settled); expected relax_max_steps >= %ld (or "
                       "relax_tol = 0)",
                       p->relax_max_steps, md_relax_chunk(p), p->relax_steps,
                       p->relax_steps + 2 * md_relax_chunk(p));
    if (!(p->measure_cycles > 0 && p->transient_cycles >= 0))
        return GV_FAIL(GV_EINVAL, "measure_cycles must be > 0 and transient_cycles >= 0");

    return GV_OK;
}

/* The time step against the contacts: resolved, not gaining energy, damping stable. */
static int check_time_step(const md_params *p)
{
    /* Time step: the mean-radius pair must be resolved by >= 5 steps per contact. */
    double m_mean = md_particle_mass(p, p->radius_mean);
    double tc = md_contact_time(p->kn, p->gamma_n, 0.5 * m_mean);
    if (!isfinite(tc))
        return GV_FAIL(GV_EINVAL,
                       "gamma_n = %g: contacts are overdamped (gamma_n^2/4 >= kn/m_e = %g); "
                       "no bounce",
                       p->gamma_n, p->kn / (0.5 * m_mean));
    if (p->dt > tc / 5)
        return GV_FAIL(GV_EINVAL,
                       "dt = %g is larger than t_c/5 = %g (t_c = %g s for a mean-radius pair): "
                       "expected dt in (0, %g]",
                       p->dt, tc / 5, tc, tc / 5);
    /* The smallest pair (radius_mean - 2 radius_sd) has the shortest contact. Below the
     * integrator's min_contact_steps its contacts gain energy on average (measured by
     * test_md_collision; md/README.md, "Stability bounds"). Its contact is not overdamped
     * when the mean pair's is not (smaller m_e). */
    const md_integrator_type *ig = p->integrator;
    double rmin = p->radius_mean - 2 * p->radius_sd;
    double tc_min = md_contact_time(p->kn, p->gamma_n, 0.5 * md_particle_mass(p, rmin));
    if (tc_min / p->dt < ig->min_contact_steps)
        return GV_FAIL(GV_EINVAL,
                       "dt = %g: the smallest pair (radius_mean - 2 radius_sd = %g cm) has "
                       "t_c = %g s = %.3g steps, fewer than %g (integrator %s: contacts resolved "
                       "by fewer steps gain energy); expected dt <= %g",
                       p->dt, rmin, tc_min, tc_min / p->dt, ig->min_contact_steps, ig->name,
                       tc_min / ig->min_contact_steps);
    /* Explicit damping: the relative velocity of a contact decays at the rate gamma (m_e
     * (1/m_i + 1/m_j) = 1, walls alike); per step by 1 - gamma dt with Verlet, which must stay
     * in (0, 1), and by Gear's dominant root (md_integrator_type.max_damping_dt). */
    const char *gname[2] = {"gamma_n", "gamma_s"};
    const double gval[2] = {p->gamma_n, p->gamma_s};
    for (int k = 0; k < 2; k++)
        if (gval[k] * p->dt > ig->max_damping_dt)
            return GV_FAIL(GV_EINVAL,
                           "%s = %g: %s dt = %g exceeds %g, the bound of explicit damping with "
                           "integrator %s (the per-step decay factor of a contact's relative "
                           "velocity leaves (0, 1)); expected %s <= %g at dt = %g",
                           gname[k], gval[k], gname[k], gval[k] * p->dt, ig->max_damping_dt,
                           ig->name, gname[k], ig->max_damping_dt / p->dt, p->dt);
    return GV_OK;
}

/* The box: one periodic image per pair, the observation cells, room to insert the pile. */
static int check_geometry(const md_params *p)
{
    double rmax = md_radius_max(p);
    double cut = 2 * rmax + p->skin;
    if (p->width < 2 * cut)
        return GV_FAIL(GV_EINVAL,
                       "W = %g: must be >= 2 (2 r_max + skin) = %g so that a pair has one "
                       "periodic image",
                       p->width, 2 * cut);
    if (p->profile_top <= p->cell_h)
        return GV_FAIL(GV_EINVAL, "profile_top = %g: must exceed cell_h = %g", p->profile_top,
                       p->cell_h);
    /* the cells start at floor(-A/h): the amplitude adds cells below the plate's rest height */
    if ((p->profile_top + p->amp) / p->cell_h > 1e6)
        return GV_FAIL(GV_EINVAL, "cell_h = %g: (profile_top + A)/cell_h = %g cells, more than 1e6",
                       p->cell_h, (p->profile_top + p->amp) / p->cell_h);
    /* the internal temperature keeps 3 sums per cell and phase bin in each of two frames */
    if ((p->profile_top + p->amp) / p->cell_h * (double)p->phase_bins > 2e7)
        return GV_FAIL(GV_EINVAL,
                       "phase_bins = %ld with %g cells: %g cell-bins, more than 2e7 (fewer bins "
                       "or larger cell_h)",
                       p->phase_bins, (p->profile_top + p->amp) / p->cell_h,
                       (p->profile_top + p->amp) / p->cell_h * (double)p->phase_bins);
    /* the per-species fields keep 5 sums per class, cell and phase bin in each frame */
    if (p->species_classes > 1 &&
        (p->profile_top + p->amp) / p->cell_h * (double)p->phase_bins *
                (double)p->species_classes > 2e7)
        return GV_FAIL(GV_EINVAL,
                       "species_classes = %ld with %g cell-bins: more than 2e7 class-cell-bins "
                       "(fewer classes or bins, or larger cell_h)",
                       p->species_classes,
                       (p->profile_top + p->amp) / p->cell_h * (double)p->phase_bins);
    /* Insertion needs the fill region below the top plate, clear of the plate's excursion. */
    double area =
        (double)p->n * M_PI * (p->radius_mean * p->radius_mean + p->radius_sd * p->radius_sd);
    double fill_h = area / (p->fill_fraction * p->width) + 2 * rmax;
    if (fill_h + 2 * rmax + 2 * p->amp >= p->top_gap)
        return GV_FAIL(GV_EINVAL,
                       "top_gap = %g: too small for the insertion region (%g cm high) and the "
                       "amplitude; expected top_gap > %g",
                       p->top_gap, fill_h, fill_h + 2 * rmax + 2 * p->amp);
    if (p->amp >= 0.5 * p->top_gap)
        return GV_FAIL(GV_EINVAL, "A = %g: must be < top_gap/2 = %g", p->amp, 0.5 * p->top_gap);
    return GV_OK;
}

/* The run's length: within a budget, the plate motion resolved, the window sampled. */
static int check_budget(const md_params *p)
{
    double steps =
        (p->transient_cycles + p->measure_cycles) / (p->freq * p->dt) +
        (double)(p->relax_tol > 0 ? p->relax_max_steps : p->relax_steps);
    if (steps > 4e12)
        return GV_FAIL(GV_EINVAL, "f = %g, dt = %g: %g steps per run is beyond any budget", p->freq,
                       p->dt, steps);
    if (1.0 / (p->freq * p->dt) < 20)
        return GV_FAIL(GV_EINVAL,
                       "f = %g: a vibration period of %g steps does not resolve the plate "
                       "motion; expected f <= %g",
                       p->freq, 1.0 / (p->freq * p->dt), 1.0 / (20 * p->dt));
    /* The measurement window must take a sample (otherwise the run failed at its end, after
     * the whole relaxation and transient). */
    long n_me = md_cycle_steps(p, p->measure_cycles);
    if (n_me < p->sample_interval)
        return GV_FAIL(GV_EINVAL,
                       "measure_cycles = %g: the window of %ld steps (f = %g, dt = %g) is "
                       "shorter than sample_interval = %ld steps and takes no sample; expected "
                       "measure_cycles >= %g or sample_interval <= %ld",
                       p->measure_cycles, n_me, p->freq, p->dt, p->sample_interval,
                       (double)p->sample_interval * p->freq * p->dt, n_me > 1 ? n_me : 1);
    return GV_OK;
}

/* The particle frames (md_dump.h): distinct steps for the K phases of a cycle, at least one
 * whole cycle in the window, and a size that fits in memory. */
static int check_dump(const md_params *p)
{
    if (p->dump_every < 0 || p->dump_phases < 1)
        return GV_FAIL(GV_EINVAL, "dump_every = %ld, dump_phases = %ld: expected dump_every >= 0 "
                                  "and dump_phases >= 1", p->dump_every, p->dump_phases);
    if (p->dump_every == 0) return GV_OK;
    double period = 1.0 / (p->freq * p->dt);
    if (period < (double)p->dump_phases)
        return GV_FAIL(GV_EINVAL,
                       "dump_phases = %ld: more frames per cycle than the %g steps of a period "
                       "(f = %g, dt = %g); expected dump_phases <= %ld",
                       p->dump_phases, period, p->freq, p->dt, (long)period);
    size_t frames = md_dump_frames(p);
    if (frames == 0)
        return GV_FAIL(GV_EINVAL,
                       "dump_every = %ld: the measurement window (measure_cycles = %g after "
                       "transient_cycles = %g) holds no whole vibration cycle to dump from; "
                       "expected measure_cycles >= %g",
                       p->dump_every, p->measure_cycles, p->transient_cycles,
                       (double)(md_dump_first_cycle(p) + 1) - p->transient_cycles);
    if ((double)frames * (double)p->n > MD_DUMP_MAX_LINES)
        return GV_FAIL(GV_EINVAL,
                       "dump_every = %ld: %zu frames of N = %ld particles are %g particle "
                       "lines, more than %g; expected a larger dump_every or fewer dump_phases",
                       p->dump_every, frames, p->n, (double)frames * (double)p->n,
                       MD_DUMP_MAX_LINES);
    return GV_OK;
}

/* See md_params.h: the checks that involve several keys, in groups. */
int md_params_validate(const md_params *p)
{
    int rc = check_ranges(p);
    if (!rc) rc = check_relaxation(p);
    if (!rc) rc = check_time_step(p);
    if (!rc) rc = check_geometry(p);
    if (!rc) rc = check_budget(p);
    if (!rc) rc = check_dump(p);
    return rc;
}

/* See md.h. */
int md_params_from_scene(const gv_scene *sc, md_params *p)
{
    *p = md_params_default();
    p->n = gv_scene_int(sc, "N");
    p->width = gv_scene_real(sc, "W");
    p->amp = gv_scene_real(sc, "A");
    p->freq = gv_scene_real(sc, "f");
    p->seed = (uint64_t)gv_scene_int(sc, "seed");
    p->runs = gv_scene_int(sc, "runs");
    p->kn = gv_scene_real(sc, "kn");
    p->ks = gv_scene_real(sc, "ks");
    p->gamma_n = gv_scene_real(sc, "gamma_n");
    p->gamma_s = gv_scene_real(sc, "gamma_s");
    p->mu = gv_scene_real(sc, "mu");
    p->shear_rule =
        strcmp(gv_scene_str(sc, "shear_rule"), "rescale") == 0 ? MD_SHEAR_RESCALE : MD_SHEAR_TOTAL;
    p->dt = gv_scene_real(sc, "dt");
    p->gravity = gv_scene_real(sc, "g");
    p->radius_mean = gv_scene_real(sc, "radius_mean");
    p->radius_sd = gv_scene_real(sc, "radius_sd");
    p->density = gv_scene_real(sc, "density");
    p->mass = strcmp(gv_scene_str(sc, "mass"), "disk") == 0 ? MD_MASS_DISK : MD_MASS_SPHERE;
    p->integrator = md_integrator_find(gv_scene_str(sc, "integrator"));
    if (!p->integrator)
        return GV_FAIL(GV_EINVAL, "integrator = '%s': not one of md's integrators",
                       gv_esc(gv_scene_str(sc, "integrator")));
    p->relax_steps = gv_scene_int(sc, "relax_steps");
    p->relax_tol = gv_scene_real(sc, "relax_tol");
    p->relax_max_steps = gv_scene_int(sc, "relax_max_steps");
    p->transient_cycles = gv_scene_real(sc, "transient_cycles");
    p->measure_cycles = gv_scene_real(sc, "measure_cycles");
    p->sample_interval = gv_scene_int(sc, "sample_interval");
    p->cell_h = gv_scene_real(sc, "cell_h");
    p->phase_bins = gv_scene_int(sc, "phase_bins");
    p->species_classes = gv_scene_int(sc, "species_classes");
    p->profile_top = gv_scene_real(sc, "profile_top");
    p->top_gap = gv_scene_real(sc, "top_gap");
    p->skin = gv_scene_real(sc, "skin");
    p->fill_fraction = gv_scene_real(sc, "fill_fraction");
    p->checkpoint_seconds = gv_scene_real(sc, "checkpoint_seconds");
    p->dump_every = gv_scene_int(sc, "dump_every");
    p->dump_phases = gv_scene_int(sc, "dump_phases");
    /* x = A f, the paper's scaling variable (haff's key), may replace A: A = x / f */
    if (gv_scene_has(sc, "x")) {
        double x = gv_scene_real(sc, "x");
        if (gv_scene_is_user_set(sc, "A"))
            return GV_FAIL(GV_EINVAL, "A = %g and x = %g are both set: give one (x = A f)",
                           p->amp, x);
        p->amp = x / p->freq;
    }
    return md_params_validate(p);
}
