/* gv_keys.c: the shared scene schema (see gv_keys.h). Ranges reject physically meaningless
 * values; combinations (dt against the contact time, H/l, e_wall < 1 ...) are checked by the
 * program that uses them. */
#include "gv_keys.h"

#include <string.h>

#include "gv_error.h"

#define M GV_USE_MD
#define H GV_USE_HAFF
#define MH (GV_USE_MD | GV_USE_HAFF)

static gv_key keys[] = {
    /* ---- the bed and its drive (both programs) ---- */
    {"N", GV_KEY_INT, "50", 1, 1e6, 0, NULL, "number of particles", MH},
    {"W", GV_KEY_REAL, "1", 0, 1e4, GV_LO_OPEN, NULL, "periodic box width (cm)", MH},
    {"A", GV_KEY_REAL, "0.05", 0, 1e3, 0, NULL, "plate amplitude (cm)", MH},
    {"f", GV_KEY_REAL, "50", 0, 1e5, GV_LO_OPEN, NULL, "plate frequency (Hz)", MH},
    {"g", GV_KEY_REAL, "981", 0, 1e6, 0, NULL, "gravitational acceleration (cm/s^2)", MH},
    {"kn", GV_KEY_REAL, "5e6", 0, 1e12, GV_LO_OPEN, NULL, "normal spring constant (dyn/cm)", MH},
    {"ks", GV_KEY_REAL, "1e4", 0, 1e12, 0, NULL, "tangential spring constant (dyn/cm)", MH},
    {"gamma_n", GV_KEY_REAL, "1e3", 0, 1e9, 0, NULL, "normal damping rate (1/s), times m_e", MH},
    {"gamma_s", GV_KEY_REAL, "0", 0, 1e9, 0, NULL, "tangential damping rate (1/s), times m_e", MH},
    {"mu", GV_KEY_REAL, "0.2", 0, 100, 0, NULL, "Coulomb friction coefficient", MH},
    {"radius_mean", GV_KEY_REAL, "0.1", 0, 100, GV_LO_OPEN, NULL, "mean radius (cm)", MH},
    {"radius_sd", GV_KEY_REAL, "0.02", 0, 100, 0, NULL,
     "radius standard deviation (cm); radii redrawn outside mean +- 2 sd; < radius_mean/2", MH},
    {"density", GV_KEY_REAL, "0.5", 0, 1e3, GV_LO_OPEN, NULL,
     "particle density (g/cm^3 for mass=sphere, g/cm^2 for mass=disk)", MH},
    {"mass", GV_KEY_CHOICE, "sphere", 0, 0, 0, "sphere|disk",
     "sphere: m = density 4/3 pi r^3; disk: m = density pi r^2", MH},

    /* ---- md only ---- */
    {"seed", GV_KEY_INT, "1", 0, 9007199254740991.0, 0, NULL,
     "random seed; run k uses a seed derived from it", M},
    {"runs", GV_KEY_INT, "3", 1, 1000, 0, NULL, "independent runs (mean and sem over runs)", M},
    {"shear_rule", GV_KEY_CHOICE, "total", 0, 0, 0, "total|rescale",
     "total: paper's total shear displacement; rescale: LAMMPS-style cap on ds", M},
    {"dt", GV_KEY_REAL, "5e-6", 0, 1, GV_LO_OPEN, NULL, "time step (s), at most t_c/5", M},
    {"integrator", GV_KEY_CHOICE, "gear", 0, 0, 0, "gear|verlet",
     "gear: 5th-order Gear predictor-corrector; verlet: velocity Verlet", M},
    {"relax_steps", GV_KEY_INT, "100000", 0, 1e9, 0, NULL,
     "steps with fixed plates after insertion (paper: 1e5)", M},
    {"relax_tol", GV_KEY_REAL, "1e-4", 0, 10, 0, NULL,
     "then relax on, in chunks of max(relax_steps/10, 1000) steps, until y_cm moves less than "
     "this over each of two consecutive chunks (cm); 0: exactly relax_steps",
     M},
    {"relax_max_steps", GV_KEY_INT, "2000000", 0, 1e9, 0, NULL,
     "cap on the relaxation; a run stopped there is reported as not settled", M},
    {"transient_cycles", GV_KEY_REAL, "50", 0, 1e6, 0, NULL, "vibration cycles not measured", M},
    {"measure_cycles", GV_KEY_REAL, "200", 0, 1e6, GV_LO_OPEN, NULL, "vibration cycles measured",
     M},
    {"sample_interval", GV_KEY_INT, "20", 1, 1e7, 0, NULL, "steps between samples while measuring",
     M},
    {"cell_h", GV_KEY_REAL, "0.2", 0, 1e3, GV_LO_OPEN, NULL, "observation cell height (cm)", M},
    {"phase_bins", GV_KEY_INT, "20", 1, 1000, 0, NULL,
     "phase bins of the vibration cycle for the internal temperature T_internal (the mean "
     "velocity of each cell removed per bin)",
     M},
    {"species_classes", GV_KEY_INT, "2", 1, 100, 0, NULL,
     "radius classes of the per-species fields (fields_species.csv): the grains of each run "
     "ranked by radius (ties by insertion order), class s = floor(rank K / N); 2: the smaller "
     "and the larger half; 1: no per-species fields",
     M},
    {"profile_top", GV_KEY_REAL, "50", 0, 1e5, GV_LO_OPEN, NULL,
     "top of the observed range (cm, lab frame)", M},
    {"top_gap", GV_KEY_REAL, "1e4", 0, 1e9, GV_LO_OPEN, NULL,
     "top plate height above the bottom plate (cm); paper: 1e5 mean radii", M},
    {"skin", GV_KEY_REAL, "0.05", 0, 10, GV_LO_OPEN, NULL, "neighbour-list skin (cm)", M},
    {"fill_fraction", GV_KEY_REAL, "0.35", 0, 0.45, GV_LO_OPEN, NULL,
     "area fraction of the random insertion region", M},
    {"dump_every", GV_KEY_INT, "0", 0, 1e6, 0, NULL,
     "particle frames of run 0 (DIR/dump.xyz, extended XYZ): dump_phases frames in every "
     "dump_every-th vibration cycle of the measurement window, at phases b/dump_phases; 0: none "
     "(md run --dump E sets it); does not change the results",
     M},
    {"dump_phases", GV_KEY_INT, "20", 1, 1000, 0, NULL,
     "frames per dumped cycle, at the plate's phases 0, 1/K, ..., (K-1)/K (K = dump_phases)", M},
    {"checkpoint_seconds", GV_KEY_REAL, "60", 0, 1e7, 0, NULL,
     "wall-clock seconds between checkpoints of a run in its -o directory (0: only when "
     "stopped by SIGINT/SIGTERM/SIGHUP); results do not depend on it",
     M},

    /* ---- haff only ---- */
    /* closure: the names of GV_CLOSURES (gv_keys.h), haff's registry; haff installs the help
     * with each closure's description (gv_scene_keys_set_help) */
    {"closure", GV_KEY_CHOICE, "auto", 0, 0, 0, GV_CLOSURE_CHOICES,
     "the continuum closure (haff keys lists them)", H},
    {"method", GV_KEY_CHOICE, "bvp", 0, 0, 0, "exact|bvp|paper|relax",
     "exact closed form (qi), numerical BVP on KINSOL, the paper's asymptotic formulas (qi), or "
     "time relaxation on IDA (kinetic)",
     H},
    {"x", GV_KEY_REAL, NULL, 0, 1e4, GV_OPTIONAL, NULL,
     "wall velocity scale x = A f (cm/s); replaces A f (md: A = x / f; not with A)", MH},
    {"H", GV_KEY_REAL, NULL, 0, 1e6, GV_LO_OPEN | GV_OPTIONAL, NULL,
     "rest height of the pile (cm); default N pi <r^2> / (W phi_rest)", H},
    {"phi_rest", GV_KEY_REAL, "0.83", 0.5, 0.9069, GV_LO_OPEN | GV_HI_OPEN, NULL,
     "area fraction of the rest pile (md's settled piles: 0.852, 0.815, 0.827 for N = 50, 100, "
     "150); kinetic: chi diverges there",
     H},
    {"t", GV_KEY_REAL, "1", 0, 1e6, GV_LO_OPEN, NULL, "Haff's pressure constant t", H},
    {"r", GV_KEY_REAL, "1", 0, 1e6, GV_LO_OPEN, NULL, "Haff's conductivity constant r", H},
    {"gamma", GV_KEY_REAL, "1", 0, 1e6, GV_LO_OPEN, NULL, "Haff's dissipation constant gamma", H},
    {"a", GV_KEY_REAL, "1", 0, 1e6, GV_LO_OPEN, NULL, "wall constant a of Eq. (bc)", H},
    {"e_wall", GV_KEY_REAL, NULL, 0, 1, GV_HI_OPEN | GV_OPTIONAL, NULL,
     "particle-wall restitution e_w; default from kn, gamma_n and the masses", H},
    {"e_pp", GV_KEY_REAL, NULL, 0, 1, GV_OPTIONAL, NULL,
     "particle-particle restitution (kinetic); default from kn, gamma_n and the masses", H},
    {"d", GV_KEY_REAL, NULL, 0, 100, GV_LO_OPEN | GV_OPTIONAL, NULL,
     "mean particle diameter (cm); default 2 radius_mean", H},
    {"D", GV_KEY_REAL, "3", 1, 3, 0, NULL, "exponent D in rho = m/(d+s)^D", H},
    {"rho_rest", GV_KEY_REAL, "1", 0, 1e6, GV_LO_OPEN, NULL,
     "density of the rest pile (sets the units of rho, qi)", H},
    {"wall", GV_KEY_CHOICE, "plate", 0, 0, 0, "plate|contact",
     "kinetic: the theory's wall at the plate's mean position, or sigma/2 above it", H},
    {"wall_rate", GV_KEY_CHOICE, "momentum", 0, 0, 0, "momentum|contact|gas",
     "kinetic wall collision rate: momentum balance (plate force = weight), contact density "
     "p/T, or the gas density at the wall",
     H},
    {"wall_flux", GV_KEY_REAL, NULL, 0, 1e12, GV_LO_OPEN | GV_OPTIONAL, NULL,
     "kinetic, steady: the net energy entering the bed at the plate (erg/(cm s), per unit "
     "width) in place of the moving wall's phase-averaged input and losses (haff cycle reports "
     "its own as plate_flux_net); default: the moving wall",
     H},
    {"spring_loss", GV_KEY_CHOICE, "on", 0, 0, 0, "on|off",
     "kinetic: add the dissipation of md's tangential spring (1 - beta^2)/2", H},
    {"enskog", GV_KEY_CHOICE, "on", 0, 0, 0, "on|off",
     "kinetic: dense-gas (Enskog) terms; off = dilute Boltzmann gas", H},
    {"points", GV_KEY_INT, NULL, 2, 1e6, GV_OPTIONAL, NULL,
     "profile points (exact, paper; default 101) or BVP mesh nodes (default: adaptive)", H},
    {"out_points", GV_KEY_INT, NULL, 2, 1e6, GV_OPTIONAL, NULL,
     "sample the profile on this many uniform points in y (dense output)", H},
    {"tol", GV_KEY_REAL, "1e-10", 1e-14, 0.5, 0, NULL, "relative accuracy in T", H},
    {"stages", GV_KEY_INT, "6", 1, 6, 0, NULL, "Gauss points per BVP interval (order 2*stages)", H},
    {"threshold", GV_KEY_REAL, "0.1", 0, 10, GV_LO_OPEN, NULL,
     "s/d above which the QI assumption counts as broken", H},
};

#undef M
#undef H
#undef MH

const gv_key *gv_scene_keys(size_t *nkeys)
{
    *nkeys = sizeof keys / sizeof keys[0];
    return keys;
}

int gv_scene_keys_set_help(const char *name, const char *help)
{
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        if (strcmp(keys[i].name, name)) continue;
        keys[i].help = help;
        return GV_OK;
    }
    return GV_FAIL(GV_EINTERNAL, "gv_scene_keys_set_help: no key '%s'", name);
}

gv_scene *gv_scene_alloc_all(void)
{
    size_t n;
    const gv_key *k = gv_scene_keys(&n);
    return gv_scene_alloc(k, n);
}
