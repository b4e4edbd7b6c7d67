/* md_main.c: the `md` command line: `md run` (the paper's protocol for one scene) and
 * `md bench` (throughput). Only this file decides exit statuses (0 ok, 2 bad input, 1 other). */
#define _POSIX_C_SOURCE 200809L
#include "gv_util.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gv_error.h"
#include "gv_opt.h"
#include "gv_output.h"
#include "md.h"
#include "md_batch.h"
#include "md_sweep.h"
#include "md_bench.h"
#include "md_snapshot.h"
#include "md_lammps.h"
#include "gv_lammps.h"

/* Top-level usage. */
static void usage(FILE *out)
{
    fprintf(out,
            "usage: md run [SCENE] [--set key=value ...] [--json] [-o DIR] [--quiet] [--jobs N]\n"
            "              [--dump E]\n"
            "       md run --resume DIR [--json] [--quiet] [--jobs N]\n"
            "       md sweep SWEEP [-o DIR] [--jobs N] [--json] [--quiet] [--list]\n"
            "       md snapshot DUMP [-o FILE.png|FILE.gif] [--frame K] [--cycle]\n"
            "       md bench [--repeats R] [--particle-steps P] [--relax-steps S]\n"
            "                [--skin S] [--threads T] [--n N --width W\n"
            "                [--integrator gear|verlet] [--checkpoint]]\n"
            "       md lammps [SCENE] [--set key=value ...] -o DIR [--run [--lmp LMP] [--jobs N]]\n"
            "       md --help | md run --help | md sweep --help | md snapshot --help |\n"
            "       md bench --help\n"
            "\n"
            "Two-dimensional soft-disk MD of a vibrated granular bed (J. Lee, \"Scaling "
            "behavior of\n"
            "granular particles in a vibrating box\", Sec. 2): contact forces of Eqs. (fn) "
            "and (fs),\n"
            "no rotation, periodic in x, a sinusoidally driven bottom plate.\n"
            "\n"
            "  run    insert, relax (fixed plates), vibrate transient_cycles, measure\n"
            "         measure_cycles; repeat for `runs` seeds; write DIR/fields.csv and\n"
            "         DIR/summary.json and print a summary. See `md run --help`.\n"
            "  sweep  run every point of a grid or table of scenes over the cores (and MPI\n"
            "         ranks under mpirun); reruns skip finished points. See `md sweep --help`.\n"
            "  snapshot  draw the particle frames of md run --dump E (DIR/dump.xyz): one\n"
            "         frame (PNG, GIF) or one cycle (animated GIF). See `md snapshot --help`.\n"
            "  bench  ns per particle-step in the vibrated phase for N = 50 (W = 1),\n"
            "         1000 (W = 20) and 5000 (W = 100), both integrators (median of repeats),\n"
            "         and the ratio gear/verlet.\n"
            "  lammps the scene's protocol as a LAMMPS (GRANULAR) input deck with md's own\n"
            "         grains; --run runs it; haff compare --md DIR reads the result beside\n"
            "         md's runs. See `md lammps --help`.\n"
            "\n"
            "Exit status: 0 success, 2 bad input (nothing written), 1 other failure\n"
            "(e.g. an unstable integration).\n");
}

/* Usage of `md run` with every scene key. */
static void run_help_options(FILE *out);
static void usage_run(FILE *out, const gv_scene *sc)
{
    fprintf(out,
            "usage: md run [SCENE] [--set key=value ...] [--json] [-o DIR] [--quiet] [--jobs N]\n"
            "              [--dump E]\n"
            "       md run --resume DIR [--json] [--quiet] [--jobs N]\n"
            "\n"
            "  SCENE                  INI scene file (key = value; '#' comments). Without it the\n"
            "                         embedded default scene is used (N = 50, W = 1, A = 0.05,\n"
            "                         f = 50, the paper's contact parameters).\n");
    run_help_options(out);
    fprintf(out,
            "\n"
            "Checkpoints: every checkpoint_seconds (default 60; 0: only on a signal) each run\n"
            "saves its whole state to DIR/checkpoint/run-K.ckpt, and a finished run its result\n"
            "to run-K.done; SIGINT/SIGTERM/SIGHUP save and exit 130/143/129. The directory is removed once\n"
            "the outputs are written. A damaged or mismatched checkpoint is refused (exit 2).\n"
            "\n"
            "Protocol: radii Gaussian(radius_mean, radius_sd) redrawn outside mean +- 2 sd;\n"
            "overlap-free random insertion at area fraction fill_fraction; relax_steps with\n"
            "plates fixed at y = 0 and top_gap, then on until the pile has settled (relax_tol,\n"
            "relax_max_steps; relax_steps = 0 needs relax_tol = 0: no relaxation at all);\n"
            "then the bottom plate moves as A sin(2 pi f t)\n"
            "(top plate with it); transient_cycles unmeasured; measure_cycles sampled every\n"
            "sample_interval steps. Run k uses a seed derived from `seed` (splitmix64).\n"
            "\n"
            "Outputs: fields.csv (provenance header; per cell [k h, (k+1) h) in the lab frame:\n"
            "area fraction rho, mass-weighted vx, vy, pooled T, per-snapshot T and internal T\n"
            "(the cell's mean velocity removed per phase bin of the cycle), each mean and sem\n"
            "over runs), fields_plate.csv (the same in the plate frame: y from the plate's\n"
            "position at each sample, velocities relative to it), summary.json (y_cm_rest, y_cm_vib, y_exp, y_center_*,\n"
            "np_over_n = pairs in contact / N, v_rms_rest, relax_steps, relax_settled,\n"
            "bottom cell and profile in both frames, timing,\n"
            "provenance) and summary.csv (the scalars as one CSV row, for scans); y_cm_area_*\n"
            "and y_exp_area: the same with each disk weighted by its area pi r^2; plate_power:\n"
            "the energy the bottom plate gives the grains, erg/(cm s), every step's F . v_i.\n"
            "Phase-resolved (bin b = phases [b/nb, (b+1)/nb) of the cycle, y_b = A sin(2 pi f t)):\n"
            "fields_phase.csv (per frame, bin and cell: rho, vx, vy, T (the bin's share of the\n"
            "pooled T), T_internal, samples), phase.csv (per frame and bin: the bottom cell and\n"
            "y_cm, mass- and area-weighted) and, with species_classes > 1, fields_species.csv\n"
            "(per radius class and cell: rho and pooled T, time-averaged and per bin).\n"
            "Particle frames (dump_every = E > 0, --dump E): dump.xyz, extended XYZ (OVITO,\n"
            "ASE) of run 0 at dump_phases phases b/K of every E-th whole cycle of the window\n"
            "(from its first), in the set and its manifest; md snapshot draws them.\n"
            "Sampling: every sample_interval steps (default 20 = 1e-4 s: 200 samples per cycle\n"
            "at f = 50 Hz, at phases spread evenly when the period is a multiple of it).\n"
            "\n"
            "Scene keys (name, default, meaning; allowed range):\n");
    gv_scene_print_keys(sc, out, GV_USE_MD);
    fprintf(out, "\nAlso checked: dt <= t_c/5 for a mean-radius pair; for the smallest pair\n"
                 "(radius_mean - 2 radius_sd) t_c/dt >= 4.1 (gear) or 3 (verlet), below which its\n"
                 "contacts gain energy on average; gamma_n dt and gamma_s dt <= 0.12 (gear) or 1\n"
                 "(verlet), the limits of explicit damping; W >= 2 (2 r_max + skin),\n"
                 "radius_sd < radius_mean/2, top_gap above the insertion region; before the run,\n"
                 "so that it cannot fail or mislead at its end: relax_steps > 0 when\n"
                 "relax_tol > 0, relax_max_steps >= relax_steps + 2 chunks, a measurement window\n"
                 "of at least sample_interval steps, at most 1e6 cells, and -o (writable, not a\n"
                 "directory in place of an output file). CSV fields that are undefined (sem of\n"
                 "one run, a cell no run occupied) are empty; the JSON has null.\n");
}

/* The arguments of `md run`, parsed and validated by md_run_parse. */
typedef struct {
    int help;     /* --help or -h: print usage_run, nothing else */
    int complete; /* --resume DIR of a complete run (noted on stderr): nothing to do */
    int json, quiet;
    long jobs;
    const char *outdir, *resume_dir;
    gv_scene *sc; /* the scene with the --set values applied (the caller frees it) */
    md_params p;  /* its parameters, validated */
} md_run_args;

/* What the options of `md run` tell beyond md_run_args: the scene file, whether -o and --set
 * were given, and, once the scene is read (sc set), the --set values applied to it. */
typedef struct {
    const char *scene_path;
    const char *outdir_given;
    int have_set;
    gv_scene *sc;
    int set_x, set_a; /* the last of --set x / --set A given */
} run_ctx_args;

/* --set KEY=VALUE: noted on the first pass, applied in order on the second. */
static int run_set(void *dest, const char *name, const char *kv)
{
    (void)name;
    run_ctx_args *c = dest;
    c->have_set = 1;
    if (!c->sc) return GV_OK;
    int rc = gv_scene_set_kv(c->sc, kv, "--set");
    size_t kl = strcspn(kv, "= ");
    if (kl == 1 && kv[0] == 'x') c->set_x = 1, c->set_a = 0;
    if (kl == 1 && kv[0] == 'A') c->set_a = 1, c->set_x = 0;
    return rc;
}

/* --dump E: --set dump_every=E, with E an integer >= 1 (the scene key's 0, no frames, is
 * no use on the command line). */
static int run_dump(void *dest, const char *name, const char *v)
{
    const gv_opt o = {name, NULL, GV_OPT_LONG, NULL, 1, 1e6, 0, NULL, "E", NULL};
    double e;
    int rc = gv_opt_value(&o, v, &e);
    if (rc) return rc;
    char kv[64];
    snprintf(kv, sizeof kv, "dump_every=%ld", (long)e);
    return run_set(dest, "--set", kv);
}

static int run_scene_arg(void *ctx, const char *a)
{
    run_ctx_args *c = ctx;
    if (c->sc) return GV_OK; /* the second pass */
    if (c->scene_path)
        return GV_FAIL(GV_EINVAL, "more than one scene file: '%s' and '%s'", c->scene_path, a);
    c->scene_path = a;
    return GV_OK;
}

#define RUN_NOPT 7
/* md run's options, into o and c (the parser's and the help's one table). */
static void run_table(md_run_args *o, run_ctx_args *c, gv_opt opts[RUN_NOPT])
{
    const gv_opt t[RUN_NOPT] = {
        {"--set", NULL, GV_OPT_CALL, c, 0, 0, 0, run_set, "k=v",
         "override a scene key (repeatable; '-' and '_' are equal)"},
        {"-o", NULL, GV_OPT_TEXT, &c->outdir_given, 0, 0, 0, NULL, "DIR",
         "output directory (default: out); checked before the run, created and locked "
         "(DIR/.lock) while it runs"},
        {"--json", NULL, GV_OPT_FLAG, &o->json, 0, 0, 0, NULL, NULL,
         "print the summary JSON on stdout instead of the text summary"},
        {"--quiet", NULL, GV_OPT_FLAG, &o->quiet, 0, 0, 0, NULL, NULL, "no summary on stdout"},
        {"--jobs", NULL, GV_OPT_LONG, &o->jobs, 1, 4096, 0, NULL, "N",
         "use N threads (default: the cores this process may run on): runs at a time, and "
         "from N = 10000 particles on threads inside a run where that is estimated faster "
         "(the summary says which); the results do not depend on N"},
        {"--resume", NULL, GV_OPT_TEXT, &o->resume_dir, 0, 0, 0, NULL, "DIR",
         "continue the run whose checkpoint is in DIR/checkpoint (after SIGKILL, SIGINT, "
         "SIGTERM or SIGHUP); ends with the data of an uninterrupted run"},
        {"--dump", NULL, GV_OPT_CALL, c, 0, 0, 0, run_dump, "E",
         "write DIR/dump.xyz, run 0's particles at dump_phases phases of every E-th cycle "
         "of the window (--set dump_every=E; an integer in [1, 1e6]); draw with md snapshot"},
    };
    memcpy(opts, t, sizeof t);
}

/* The options of `md run` (run_table); with c->sc set, the pass that applies the --set
 * values. */
static int run_options(int argc, char **argv, md_run_args *o, run_ctx_args *c)
{
    gv_opt opts[RUN_NOPT];
    run_table(o, c, opts);
    int help = 0;
    int rc = gv_opt_parse(argc, argv, 2, opts, RUN_NOPT, "md run", run_scene_arg, c, &help);
    if (!rc && c->outdir_given) o->outdir = c->outdir_given;
    return rc;
}

/* The option lines of md run --help, from run_table. */
static void run_help_options(FILE *out)
{
    md_run_args o;
    run_ctx_args c;
    gv_opt opts[RUN_NOPT];
    run_table(&o, &c, opts);
    gv_opt_help(out, opts, RUN_NOPT);
}

/* --resume DIR: the scene is DIR/checkpoint/scene (into scene[n]) and the outputs go to DIR;
 * a complete run there is noted (o->complete) and nothing else done. */
static int resume_source(md_run_args *o, char *scene, size_t n)
{
    const char *dir = o->resume_dir;
    if (!*dir) return GV_FAIL(GV_EINVAL, "--resume: empty directory name");
    if (snprintf(scene, n, "%s/checkpoint/scene", dir) >= (int)n)
        return GV_FAIL(GV_EINVAL, "--resume %s: path too long", dir);
    struct stat st;
    if (stat(scene, &st) != 0) {
        char done[4200];
        snprintf(done, sizeof done, "%s/summary.json", dir);
        if (stat(done, &st) == 0) {
            fprintf(stderr, "md: %s: the run is complete (summary.json, no checkpoint): "
                            "nothing to resume\n", gv_esc(dir));
            o->complete = 1;
            return GV_OK;
        }
        return GV_FAIL(GV_EINVAL, "--resume %s: no checkpoint there (%s: %s)", dir, scene,
                       strerror(errno));
    }
    /* the run reads its checkpoints from there: a FIFO would block it, /dev/zero never end
     * (the whole directory is checked now, before anything is opened) */
    char ckdir[4200];
    snprintf(ckdir, sizeof ckdir, "%s/checkpoint", dir);
    int rc = gv_check_input_dir(ckdir, "checkpoint file ");
    if (!rc) o->outdir = dir;
    return rc;
}

/* A command's options parsed again (run_options, lammps_options) with c->sc set: the pass that
 * applies the --set values. */
typedef int (*options_pass)(int argc, char **argv, void *o, run_ctx_args *c);

/* The scene of md run and md lammps: the file scene_path (NULL: the embedded default scene),
 * the --set values applied in order (the second pass of the command's options), its
 * parameters validated into *p. As in haff, a command-line x replaces the scene's A (A = x /
 * f) and a command-line A the scene's x (the last of the two wins); both in one scene file is
 * a contradiction (md_params_from_scene). *out is the scene (NULL on failure). */
static int load_scene(const char *scene_path, int argc, char **argv, options_pass pass, void *o,
                      run_ctx_args *c, gv_scene **out, md_params *p)
{
    size_t nkeys;
    const gv_key *keys = md_scene_keys(&nkeys);
    *out = NULL;
    gv_scene *sc = gv_scene_alloc(keys, nkeys);
    if (!sc) return GV_ENOMEM;
    int rc = scene_path ? gv_scene_load_file(sc, scene_path)
                        : gv_scene_load_text(sc, md_default_scene, "embedded default scene");
    c->sc = sc;
    if (!rc) rc = pass(argc, argv, o, c);
    if (!rc && c->set_x) rc = gv_scene_reset(sc, "A");
    if (!rc && c->set_a && gv_scene_has(sc, "x")) rc = gv_scene_unset(sc, "x");
    if (!rc && gv_scene_warnings(sc)) gv_print_warnings(stderr, "md", gv_scene_warnings(sc));
    if (!rc) rc = md_params_from_scene(sc, p);
    if (rc)
        gv_scene_free(sc);
    else
        *out = sc;
    return rc;
}

static int run_pass(int argc, char **argv, void *o, run_ctx_args *c)
{
    return run_options(argc, argv, o, c);
}

/* Parse and validate the arguments of `md run` (argv[1] is "run") into *o: everything
 * cmd_run checks before any work (the options, the scene file or the embedded default scene
 * with --set applied, its parameters, the environment's test hook, the output directory and
 * an unfinished run's checkpoint in it). Reads files and writes none (gv_check_output_path's
 * probe file apart); on failure o->sc is NULL. Used by cmd_run and tests/fuzz/fuzz_argv_md.c. */
static int md_run_parse(int argc, char **argv, md_run_args *o)
{
    run_ctx_args c = {NULL, NULL, 0, NULL, 0, 0};
    char resume_scene[4200];
    memset(o, 0, sizeof *o);
    o->outdir = "out";
    for (int i = 2; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            o->help = 1;
            return GV_OK;
        }
    int rc = run_options(argc, argv, o, &c);
    if (rc) return rc;
    const char *scene_path = c.scene_path;
    if (o->resume_dir) {
        if (scene_path || c.outdir_given || c.have_set)
            return GV_FAIL(GV_EINVAL, "--resume DIR takes the scene and the output directory "
                                      "from DIR: no SCENE, -o or --set with it");
        rc = resume_source(o, resume_scene, sizeof resume_scene);
        if (rc || o->complete) return rc;
        scene_path = resume_scene;
    }
    gv_scene *sc;
    rc = load_scene(scene_path, argc, argv, run_pass, o, &c, &sc, &o->p);
    md_run_control probe;
    if (!rc) rc = md_run_control_env(&probe); /* a malformed test hook is bad input, up front */
    if (!rc) rc = o->resume_dir ? md_check_outdir(o->outdir, "-o") : md_fresh_outdir(o->outdir, "-o");
    if (rc) {
        gv_scene_free(sc);
        return rc;
    }
    o->sc = sc;
    return GV_OK;
}

/* md run --help: the usage with every key's default and range. */
static int run_help(void)
{
    size_t nkeys;
    const gv_key *keys = md_scene_keys(&nkeys);
    gv_scene *ksc = gv_scene_alloc(keys, nkeys);
    if (!ksc) return GV_ENOMEM;
    usage_run(stdout, ksc);
    gv_scene_free(ksc);
    return GV_OK;
}

/* The one point of md run, taking a's scene (md_point_open). */
static int run_point(md_run_args *a, md_point **out, int *lock_fd)
{
    int rc = md_point_open(out, &a->p, a->sc, a->outdir, lock_fd);
    a->sc = NULL;
    return rc;
}

/* Run the point (md_point_run), after removing the temporary files a kill left behind when
 * resuming. */
static int run_batch(md_point *pt, const md_run_args *a, int argc, char **argv)
{
    if (a->resume_dir) { /* resuming its own run: the temporary files a kill left behind go */
        char ck[4300];
        snprintf(ck, sizeof ck, "%s/checkpoint", a->resume_dir);
        gv_remove_stale_tmp(a->resume_dir);
        gv_remove_stale_tmp(ck);
    }
    return md_point_run(pt, a->jobs > 0 ? (int)a->jobs : 0, a->resume_dir != NULL, "md run",
                        argc, argv, 1);
}

/* What md run prints: a stop's resume hint, or the settling warning and the summary. */
static void run_report(const md_point *pt, const md_run_args *a, int rc)
{
    const char *outdir = a->outdir;
    if (rc == GV_ESTOPPED) {
        fprintf(stderr, "md: stopped by signal %d; checkpoint in %s/checkpoint; continue with "
                        "md run --resume %s\n",
                md_stop_signal(), gv_esc(outdir), gv_esc(outdir));
        return;
    }
    if (rc) return;
    long unsettled = md_result_unsettled(&pt->res);
    if (unsettled > 0)
        fprintf(stderr,
                "md: warning: in %ld of %ld runs the pile had not settled (y_cm still moving by "
                ">= relax_tol = %g cm per chunk) after relax_max_steps = %ld steps; y_cm_rest "
                "and y_exp carry that bias (summary: relax_settled = false)\n",
                unsettled, pt->res.runs, pt->p.relax_tol, pt->p.relax_max_steps);
    if (a->json)
        printf("%s\n", pt->json_text);
    else if (!a->quiet) {
        md_print_summary(stdout, &pt->res);
        const char *od = gv_esc(outdir);
        const int dump = pt->res.runs > 0 && pt->res.run[0].dump;
        printf("  wrote %s/fields.csv, %s/fields_plate.csv, %s/summary.csv, %s/fields_phase.csv, "
               "%s/phase.csv%s%s%s%s%s%s and %s/summary.json\n",
               od, od, od, od, od, pt->p.species_classes > 1 ? ", " : "",
               pt->p.species_classes > 1 ? od : "",
               pt->p.species_classes > 1 ? "/fields_species.csv" : "", dump ? ", " : "",
               dump ? od : "", dump ? "/dump.xyz" : "", od);
    }
}

/* `md run` and `md run --resume DIR`: parse, lock DIR, run, report. */
static int cmd_run(int argc, char **argv)
{
    md_run_args a;
    md_point *pt = NULL;
    int lock_fd = -1;
    int rc = md_run_parse(argc, argv, &a);
    if (rc || a.complete) return rc;
    if (a.help) return run_help();
    rc = run_point(&a, &pt, &lock_fd);
    if (!rc) {
        rc = run_batch(pt, &a, argc, argv);
        run_report(pt, &a, rc);
    }
    if (pt && pt->dir) md_unlock_dir(pt->dir, &lock_fd);
    md_batch_free_points(pt, pt ? 1 : 0);
    gv_scene_free(a.sc);
    return rc;
}

/* ---- md lammps ---- */

typedef struct {
    int help, run, quiet;
    long jobs;
    const char *outdir, *lmp;
    gv_scene *sc; /* the scene with the --set values applied (the caller frees it) */
    md_params p;
    char lmp_path[4200]; /* --run: the LAMMPS executable found */
} md_lammps_args;

#define LAMMPS_NOPT 6
/* md lammps's options, into o and c (the parser's and the help's one table). */
static void lammps_table(md_lammps_args *o, run_ctx_args *c, gv_opt opts[LAMMPS_NOPT])
{
    const gv_opt t[LAMMPS_NOPT] = {
        {"--set", NULL, GV_OPT_CALL, c, 0, 0, 0, run_set, "k=v",
         "override a scene key (repeatable; as md run)"},
        {"-o", NULL, GV_OPT_TEXT, &o->outdir, 0, 0, 0, NULL, "DIR",
         "the deck's directory (required; created; an earlier deck's files and LAMMPS outputs "
         "in it are replaced)"},
        {"--run", NULL, GV_OPT_FLAG, &o->run, 0, 0, 0, NULL, NULL,
         "then run LAMMPS on every run of the deck and print the result as haff compare reads it"},
        {"--lmp", NULL, GV_OPT_TEXT, &o->lmp, 0, 0, 0, NULL, "LMP",
         "the LAMMPS executable for --run (default: lmp from PATH)"},
        {"--jobs", NULL, GV_OPT_LONG, &o->jobs, 1, 4096, 0, NULL, "N",
         "--run: at most N LAMMPS processes at a time (default: all cores, at most `runs`)"},
        {"--quiet", NULL, GV_OPT_FLAG, &o->quiet, 0, 0, 0, NULL, NULL,
         "no progress on stderr, no summary on stdout"},
    };
    memcpy(opts, t, sizeof t);
}

static int lammps_pass(int argc, char **argv, void *o, run_ctx_args *c)
{
    gv_opt opts[LAMMPS_NOPT];
    lammps_table(o, c, opts);
    int help = 0;
    return gv_opt_parse(argc, argv, 2, opts, LAMMPS_NOPT, "md lammps", run_scene_arg, c, &help);
}

static void usage_lammps(FILE *out)
{
    fprintf(out,
            "usage: md lammps [SCENE] [--set key=value ...] -o DIR [--run [--lmp LMP] [--jobs N]]\n"
            "                 [--quiet]\n"
            "\n"
            "md's protocol on the scene (as md run reads it) as an input deck for LAMMPS's\n"
            "GRANULAR package: DIR/in.gvbox (pair gran/hooke/history and fix wall/gran ...\n"
            "wiggle with md's kn, ks, gamma_n, gamma_s and mu, md's relaxation with its settling\n"
            "test, transient and measurement, fix ave/chunk on md's lab cells, the centre of\n"
            "mass at rest and vibrated; its comments name every mapping and where the two\n"
            "models differ), DIR/data.run-K (md's own grains of run K at md's start) and\n"
            "DIR/lammps.json (the manifest: the scene, md's run identity, the deck's identity,\n"
            "digests). Run K of the deck: cd DIR && lmp -in in.gvbox -var run K; --run runs\n"
            "them all. `haff compare --md DIR` then reads the LAMMPS run beside md's runs\n"
            "(lab frame, pooled T, y_exp; mean and sem over the runs).\n"
            "\n");
    md_lammps_args o;
    run_ctx_args c;
    gv_opt opts[LAMMPS_NOPT];
    lammps_table(&o, &c, opts);
    gv_opt_help(out, opts, LAMMPS_NOPT);
    fprintf(out, "\nExit status: 0; 2 bad input (a scene key, -o, --lmp not found: nothing "
                 "written); 1 otherwise (LAMMPS failed: its log is named).\n");
}

/* -o DIR of md lammps: given, a directory (or a new one) that holds no md run, in which the
 * deck's files can be written. */
static int lammps_outdir(const char *dir)
{
    if (!dir) return GV_FAIL(GV_EINVAL, "md lammps needs -o DIR (see md lammps --help)");
    int rc = md_check_outdir(dir, "-o");
    if (rc) return rc;
    char path[4200];
    struct stat st;
    if (stat(dir, &st) != 0) return GV_OK; /* a new directory: md_check_outdir looked at its parent */
    snprintf(path, sizeof path, "%s/summary.json", dir);
    if (lstat(path, &st) == 0)
        return GV_FAIL(GV_EINVAL, "-o %s holds an md run (summary.json): a LAMMPS deck goes into "
                                  "a directory of its own", gv_esc(dir));
    static const char *const names[] = {GV_LAMMPS_DECK, GV_LAMMPS_MANIFEST};
    for (int k = 0; !rc && k < 2; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        rc = gv_check_output_path(path, "-o");
    }
    return rc;
}

static int md_lammps_parse(int argc, char **argv, md_lammps_args *o)
{
    run_ctx_args c = {NULL, NULL, 0, NULL, 0, 0};
    memset(o, 0, sizeof *o);
    o->lmp = "lmp";
    for (int i = 2; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            o->help = 1;
            return GV_OK;
        }
    int rc = lammps_pass(argc, argv, o, &c);
    if (!rc && (o->jobs || strcmp(o->lmp, "lmp")) && !o->run)
        rc = GV_FAIL(GV_EINVAL, "--lmp and --jobs go with --run");
    if (!rc) rc = load_scene(c.scene_path, argc, argv, lammps_pass, o, &c, &o->sc, &o->p);
    if (!rc) rc = lammps_outdir(o->outdir);
    if (!rc && o->run) rc = md_lammps_find(o->lmp, o->lmp_path, sizeof o->lmp_path);
    if (rc) {
        gv_scene_free(o->sc);
        o->sc = NULL;
    }
    return rc;
}

/* What md lammps prints: the files, or the LAMMPS run as the reader sees it. */
static int lammps_report(const md_lammps_args *a)
{
    const char *od = gv_esc(a->outdir);
    if (!a->run) {
        printf("md lammps: wrote %s/%s, %s/data.run-0 .. %ld and %s/%s; run K: cd %s && lmp -in "
               "%s -var run K (or md lammps ... --run)\n",
               od, GV_LAMMPS_DECK, od, a->p.runs - 1, od, GV_LAMMPS_MANIFEST, od, GV_LAMMPS_DECK);
        return GV_OK;
    }
    gv_mdrun r;
    int rc = gv_lammps_read_view(a->outdir, "lab", "pooled", &r);
    if (rc) return rc;
    char b[3][64];
    const gv_ms v[3] = {r.y_exp, r.rho0, r.T0};
    for (int k = 0; k < 3; k++)
        snprintf(b[k], sizeof b[k], isfinite(v[k].sem) ? "%.4g +- %.2g" : "%.4g", v[k].mean,
                 v[k].sem);
    printf("md lammps: %s, %ld runs of LAMMPS: y_exp %s cm, bottom cell [0, %g): phi %s, T %s "
           "cm^2/s^2 (lab frame, pooled T)\n",
           od, r.runs, b[0], r.bottom_hi, b[1], b[2]);
    gv_mdrun_free(&r);
    return GV_OK;
}

/* `md lammps`: parse, lock DIR, write the deck, run LAMMPS if asked, report. */
static int cmd_lammps(int argc, char **argv)
{
    md_lammps_args a;
    int rc = md_lammps_parse(argc, argv, &a);
    if (rc) return rc;
    if (a.help) {
        usage_lammps(stdout);
        return GV_OK;
    }
    int lock_fd = -1;
    rc = gv_mkdir(a.outdir);
    if (!rc) rc = md_lock_dir(a.outdir, &lock_fd);
    gv_provenance pv = {"md lammps", argc, argv, a.sc, GV_USE_MD};
    if (!rc) rc = md_lammps_write(&a.p, &pv, a.outdir);
    if (!rc && a.run) {
        long jobs = a.jobs ? a.jobs : md_ncpu();
        rc = md_lammps_run(&a.p, a.outdir, a.lmp_path, (int)(jobs < a.p.runs ? jobs : a.p.runs),
                           a.quiet);
    }
    if (!rc && !a.quiet) rc = lammps_report(&a);
    if (lock_fd >= 0) md_unlock_dir(a.outdir, &lock_fd);
    gv_scene_free(a.sc);
    return rc;
}

#ifdef GV_HAVE_MPI
#include <mpi.h>
#endif

/* Started by mpirun (Open MPI, or a PMI launcher)? Only then is MPI initialised, so that a
 * plain `md sweep` pays nothing for it. */
static int under_mpirun(void)
{
    return getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMI_SIZE") || getenv("PMIX_RANK");
}

/* The arguments of `md sweep`, parsed by md_sweep_parse. */
typedef struct {
    int help;
    const char *path, *outdir, *reuse;
    int json, quiet, list, reuse_only;
    long jobs;
} md_sweep_args;

static int sweep_file_arg(void *ctx, const char *a)
{
    md_sweep_args *o = ctx;
    if (o->path) return GV_FAIL(GV_EINVAL, "more than one sweep file: '%s' and '%s'", o->path, a);
    o->path = a;
    return GV_OK;
}

#define SWEEP_NOPT 7
/* md sweep's options, into o (the parser's and the help's one table). */
static void sweep_table(md_sweep_args *o, gv_opt opts[SWEEP_NOPT])
{
    const gv_opt t[SWEEP_NOPT] = {
        {"-o", NULL, GV_OPT_TEXT, &o->outdir, 0, 0, 0, NULL, "DIR",
         "output directory (default: sweep)"},
        {"--jobs", NULL, GV_OPT_LONG, &o->jobs, 1, 4096, 0, NULL, "N",
         "worker threads (default: all cores; under mpirun: cores / local ranks); every run "
         "of every point is one task"},
        {"--json", NULL, GV_OPT_FLAG, &o->json, 0, 0, 0, NULL, NULL,
         "print a JSON summary of the points on stdout"},
        {"--quiet", NULL, GV_OPT_FLAG, &o->quiet, 0, 0, 0, NULL, NULL, "no summary on stdout"},
        {"--list", NULL, GV_OPT_FLAG, &o->list, 0, 0, 0, NULL, NULL,
         "list the points (validated) and which DIR holds complete; run nothing"},
        {"--reuse", NULL, GV_OPT_TEXT, &o->reuse, 0, 0, 0, NULL, "DIR2",
         "take the points that DIR2 (an earlier sweep's DIR, such as data/md/runs/NAME) holds "
         "complete with the same scene: their files are copied into DIR and only the other "
         "points run"},
        {"--reuse-only", NULL, GV_OPT_FLAG, &o->reuse_only, 0, 0, 0, NULL, NULL,
         "with --reuse: run nothing; the points DIR2 lacks are left out"},
    };
    memcpy(opts, t, sizeof t);
}

/* Parse the arguments of `md sweep` (argv[1] is "sweep") into *o: the options (sweep_table)
 * and the environment's test hook; the sweep file itself is md_sweep_load's. Used by
 * cmd_sweep and tests/fuzz/fuzz_argv_md.c. */
static int md_sweep_parse(int argc, char **argv, md_sweep_args *o)
{
    memset(o, 0, sizeof *o);
    o->outdir = "sweep";
    gv_opt opts[SWEEP_NOPT];
    sweep_table(o, opts);
    int rc = gv_opt_parse(argc, argv, 2, opts, SWEEP_NOPT, "md sweep", sweep_file_arg, o,
                          &o->help);
    if (rc || o->help) return rc;
    if (!o->path) return GV_FAIL(GV_EINVAL, "md sweep needs a sweep file (see md sweep --help)");
    if (o->reuse_only && !o->reuse) return GV_FAIL(GV_EINVAL, "--reuse-only needs --reuse DIR2");
    md_run_control probe;
    return md_run_control_env(&probe);
}

/* The ranks of an MPI sweep (rank 0 of 1 without mpirun). */
typedef struct {
    int rank, size, mpi;
} sweep_ranks;

static int sweep_mpi_init(int *argc, char ***argv, sweep_ranks *r)
{
    r->rank = 0, r->size = 1, r->mpi = 0;
#ifdef GV_HAVE_MPI
    if (under_mpirun()) {
        int provided;
        if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
            return GV_FAIL(GV_ELIB, "MPI_Init_thread failed");
        r->mpi = 1;
        MPI_Comm_rank(MPI_COMM_WORLD, &r->rank);
        MPI_Comm_size(MPI_COMM_WORLD, &r->size);
    }
#else
    (void)argc, (void)argv;
    if (under_mpirun())
        fprintf(stderr, "md: warning: started by mpirun, but this md was built without MPI: "
                        "every rank runs the whole sweep\n");
#endif
    return GV_OK;
}

static void sweep_barrier(const sweep_ranks *r)
{
#ifdef GV_HAVE_MPI
    if (r->mpi) MPI_Barrier(MPI_COMM_WORLD);
#else
    (void)r;
#endif
}

/* --reuse DIR2: the points complete there copied in (rank 0; the others load what it wrote);
 * with --reuse-only the others are left out. */
static int sweep_reuse(md_sweep *sw, const md_sweep_args *a, const sweep_ranks *r)
{
    struct stat rst;
    if (stat(a->reuse, &rst) != 0 || !S_ISDIR(rst.st_mode))
        return GV_FAIL(GV_EINVAL, "--reuse %s: not a directory", a->reuse);
    size_t nre = 0;
    int rc = md_sweep_reuse(sw, a->reuse, a->list || r->rank != 0, &nre);
    if (rc) return rc;
    if (r->rank == 0 && !a->quiet && !a->json)
        fprintf(stderr, "md sweep: %zu point%s %s from %s\n", nre, nre == 1 ? "" : "s",
                a->list ? "reusable" : "reused", gv_esc(a->reuse));
    if (a->reuse_only && !a->list) { /* the other points are left out, not run */
        size_t left = 0;
        for (size_t i = 0; i < sw->npoints; i++)
            if (!sw->skip[i]) {
                sw->skip[i] = 2;
                left++;
            }
        if (left && r->rank == 0 && !a->quiet && !a->json)
            fprintf(stderr, "md sweep: --reuse-only: %zu point%s not in %s left out\n", left,
                    left == 1 ? "" : "s", gv_esc(a->reuse));
    }
    if (r->mpi && !a->list) {
        sweep_barrier(r);
        if (r->rank != 0) {
            md_sweep_free(sw);
            return md_sweep_load(sw, a->path, a->outdir);
        }
    }
    return GV_OK;
}

/* --list: the points, validated, and what DIR holds of them, built one at a time. */
static int sweep_list(const md_sweep *sw)
{
    printf("%-6s %-32s %-17s %8s %10s %10s %s\n", "index", "name", "seed", "N", "f", "A",
           "state");
    for (size_t i = 0; i < sw->npoints; i++) {
        md_point pt;
        int rc = md_sweep_get(sw, i, &pt, NULL);
        if (rc) return rc;
        printf("%-6zu %-32s %-17llu %8ld %10g %10g %s\n", i, pt.name,
               (unsigned long long)sw->seeds[i], pt.p.n, pt.p.freq, pt.p.amp,
               sw->skip[i] ? "complete" : "to run");
        md_sweep_put(&pt, NULL);
    }
    return GV_OK;
}

/* Deal the unfinished points out over the ranks (every rank sees the same list: the barrier
 * keeps any rank from finishing a point before all have looked), materialize and prepare
 * them, and run this rank's. */
static int sweep_run(md_sweep *sw, const md_sweep_args *a, const sweep_ranks *r, int argc,
                     char **argv, md_batch *b)
{
    size_t todo = 0;
    memset(b, 0, sizeof *b); /* b->points stays NULL unless the batch runs */
    for (size_t i = 0; i < sw->npoints; i++)
        if (!sw->skip[i]) {
            if ((long)(todo % (size_t)r->size) != r->rank) sw->skip[i] = 2; /* another rank's */
            todo++;
        }
    sweep_barrier(r);
    int rc = md_sweep_materialize(sw);
    if (!rc) rc = md_sweep_prepare(sw);
    if (!rc && r->rank == 0) rc = md_sweep_write_table(sw);
    if (rc) return rc;
    b->points = sw->points;
    b->npoints = sw->npoints;
    if (a->jobs > 0)
        b->jobs = (int)a->jobs;
    else {
        const char *local = getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
        int per = local ? atoi(local) : (r->mpi ? r->size : 1);
        b->jobs = md_ncpu() / (per > 0 ? per : 1);
        if (b->jobs < 1) b->jobs = 1;
    }
    b->resume = 1;
    b->fail_fast = 0;
    b->program = "md sweep";
    b->argc = argc;
    b->argv = argv;
    b->point_done = md_sweep_point_done;
    b->user = sw;
    b->progress = r->rank == 0;
    return md_batch_run(b);
}

/* The --json report of a finished sweep. */
static void sweep_json(const md_sweep *sw, const char *outdir, size_t complete, int ranks,
                       int jobs)
{
    cJSON *o = cJSON_CreateObject(), *arr = cJSON_CreateArray();
    if (o && arr) {
        cJSON_AddStringToObject(o, "dir", outdir);
        cJSON_AddNumberToObject(o, "points", (double)sw->npoints);
        cJSON_AddNumberToObject(o, "complete", (double)complete);
        cJSON_AddNumberToObject(o, "skipped", (double)sw->nskipped);
        cJSON_AddNumberToObject(o, "ranks", ranks);
        cJSON_AddNumberToObject(o, "jobs", jobs);
        cJSON_AddItemToObject(o, "list", arr);
        for (size_t i = 0; i < sw->npoints; i++) {
            const md_point *pt = &sw->points[i];
            cJSON *e = cJSON_CreateObject();
            if (!e) break;
            cJSON_AddStringToObject(e, "name", pt->name);
            char seed[32];
            snprintf(seed, sizeof seed, "%llu", (unsigned long long)sw->seeds[i]);
            cJSON_AddStringToObject(e, "seed", seed);
            const char *status = sw->rows[i] ? (pt->skip == 1 ? "skipped" : "done")
                                 : pt->status != GV_OK ? "failed" : "missing";
            cJSON_AddStringToObject(e, "status", status);
            if (pt->status != GV_OK) cJSON_AddStringToObject(e, "error", pt->err);
            cJSON_AddItemToArray(arr, e);
        }
        char *t = gv_json_print(o);
        if (t) printf("%s\n", t);
        free(t);
    }
    cJSON_Delete(o);
    if (!arr || !o) cJSON_Delete(arr);
}

/* After the batch: the failed points named, sweep.csv rewritten (rank 0), the report. */
static int sweep_report(md_sweep *sw, const md_sweep_args *a, const sweep_ranks *r,
                        const md_batch *b, int rc)
{
    int stopped = rc == GV_ESTOPPED;
    size_t failed = 0;
    for (size_t i = 0; i < sw->npoints; i++) {
        const md_point *pt = &sw->points[i];
        if (pt->skip || pt->status == GV_OK) continue;
        failed++;
        fprintf(stderr, "md: point %s failed: %s\n", gv_esc(pt->name), gv_esc(pt->err));
    }
    if (!stopped) sweep_barrier(r);
    if (r->rank == 0 && !stopped) {
        int rc2 = md_sweep_write_table(sw);
        if (!rc) rc = rc2;
        char lock[4200]; /* every rank is past its last table write (barrier) */
        snprintf(lock, sizeof lock, "%s/.sweep.lock", a->outdir);
        unlink(lock);
    }
    size_t complete = 0;
    for (size_t i = 0; i < sw->npoints; i++) complete += sw->rows[i] != NULL;
    if (stopped)
        fprintf(stderr, "md: stopped by signal %d; checkpoints written; rerun the same command "
                        "to continue\n", md_stop_signal());
    if (r->rank == 0 && !stopped && a->json)
        sweep_json(sw, a->outdir, complete, r->size, b->jobs);
    else if (r->rank == 0 && !stopped && !a->quiet)
        printf("md sweep: %zu point%s, %zu complete (%zu already before this run)%s%s; "
               "%s/sweep.csv\n",
               sw->npoints, sw->npoints == 1 ? "" : "s", complete, sw->nskipped,
               failed ? ", failed on rank 0: " : "", failed ? "see above" : "", a->outdir);
    return rc;
}

/* Usage of `md sweep`. */
static void usage_sweep(FILE *out)
{
    fprintf(out,
            "usage: md sweep SWEEP [-o DIR] [--reuse DIR2 [--reuse-only]] [--jobs N] [--json]\n"
            "                [--quiet] [--list]\n"
            "       mpirun -np R md sweep SWEEP -o DIR [--jobs N]\n"
            "\n"
            "Run every point of a sweep file and collect the results.\n"
            "\n"
            "SWEEP is a scene file in which a key may hold a comma-separated list (an axis; the\n"
            "points are the product of the axes, the first axis varying slowest), followed\n"
            "optionally by a [points] table of explicit points:\n"
            "\n"
            "    N = 50\n"
            "    f = 20, 50, 100\n"
            "    x = 0.5, 1, 2          # x = A f: md runs A = x / f\n"
            "    [points]               # optional; the first line names the columns\n"
            "    name, mu, ks\n"
            "    smooth, 0, 0\n"
            "    rough, 0.5, 1e4\n"
            "\n"
            "With both, every axis combination is taken with every row. Point i gets the seed\n"
            "md_point_seed(seed, i), so no two points share runs. Point NAME (the name column,\n"
            "a template `name = n50_f{f}_x{x}` ({key}: the point's value), or else the varying\n"
            "keys and values: f20_x0.5) writes DIR/NAME/scene (runnable by md\n"
            "run), fields.csv, summary.csv and summary.json; DIR/sweep.csv (name, seed and the\n"
            "summary.csv columns without the timing one) is rewritten atomically as points\n"
            "finish and depends only on the results, not on --jobs or the number of ranks.\n"
            "\n"
            "\n");
    md_sweep_args dummy;
    gv_opt opts[SWEEP_NOPT];
    sweep_table(&dummy, opts);
    gv_opt_help(out, opts, SWEEP_NOPT);
    fprintf(out,
            "\n"
            "Rerunning the same command skips complete points, continues interrupted ones from\n"
            "their checkpoints (checkpoint_seconds) and refuses a DIR whose point scenes differ\n"
            "from the sweep file's. SIGINT/SIGTERM write checkpoints and exit 130/143. Under\n"
            "mpirun (a build with MPI) the unfinished points are dealt out over the ranks.\n"
            "Every point is validated before anything is written; bad input exits 2.\n");
}

/* `md sweep`: parse, load and validate, reuse, then list or run and report. */
static int cmd_sweep(int argc, char **argv)
{
    md_sweep_args a;
    int rc = md_sweep_parse(argc, argv, &a);
    if (rc || a.help) {
        if (!rc) usage_sweep(stdout);
        return rc;
    }
    sweep_ranks r;
    rc = sweep_mpi_init(&argc, &argv, &r);
    if (rc) return rc;
    md_sweep sw;
    rc = md_sweep_load(&sw, a.path, a.outdir);
    if (!rc) {
        if (a.reuse) rc = sweep_reuse(&sw, &a, &r);
        if (!rc && a.list && r.rank == 0) rc = sweep_list(&sw);
        if (!rc && !a.list) {
            md_batch b;
            rc = sweep_run(&sw, &a, &r, argc, argv, &b);
            if (b.points) rc = sweep_report(&sw, &a, &r, &b, rc); /* the batch ran */
        }
        md_sweep_free(&sw);
    }
#ifdef GV_HAVE_MPI
    if (r.mpi) MPI_Finalize();
#endif
    return rc;
}

/* Steps per timed window for P particle-steps at N particles: P/N, at least 10 (P/N was 0 for
 * N = 5000 with P < 5000, which divided by zero in the timing). */
static long bench_steps(long pst, long n)
{
    return pst / n > 10 ? pst / n : 10;
}

/* The default cases of `md bench`: N and W. */
static const long bench_cn[3] = {50, 1000, 5000};
static const double bench_cw[3] = {1, 20, 100};

/* The arguments of `md bench`, parsed and validated by md_bench_parse. */
typedef struct {
    int help; /* --help or -h: print usage_bench, nothing else */
    long repeats, pst, relax, n;
    md_thread_list threads;
    int ckpt, roofline;
    double width;
    const md_integrator_type *only;
    md_params base; /* what every case starts from (--skin) */
} md_bench_args;

/* Parse and validate the arguments of `md bench` (argv[1] is "bench") into *o: the options
 * and every case it would run (before any is run). Used by cmd_bench and
 * tests/fuzz/fuzz_argv_md.c. */
static int bench_integrator(void *dest, const char *name, const char *v)
{
    const md_integrator_type **only = dest;
    if (!(*only = md_integrator_find(v)))
        return GV_FAIL(GV_EINVAL, "%s = '%s': expected gear|verlet", name, gv_esc(v));
    return GV_OK;
}

/* The values md bench's options set, with their defaults. */
typedef struct {
    long repeats, pst, relax, n;
    md_thread_list threads;
    int ckpt, roofline;
    double width, skin;
    const md_integrator_type *only;
} bench_vars;

static int bench_threads(void *dest, const char *name, const char *v)
{
    return md_thread_list_parse(dest, name, v);
}

#define BENCH_NOPT 10
/* md bench's options, into v (the parser's and the help's one table). */
static void bench_table(bench_vars *v, gv_opt opts[BENCH_NOPT])
{
    const gv_opt t[BENCH_NOPT] = {
        {"--repeats", NULL, GV_OPT_LONG, &v->repeats, 1, 1000, 0, NULL, "R",
         "timed windows per case (default 5)"},
        {"--particle-steps", NULL, GV_OPT_LONG, &v->pst, 1000, 1e11, 0, NULL, "P",
         "particle-steps per window (default 2e7)"},
        {"--relax-steps", NULL, GV_OPT_LONG, &v->relax, 0, 1e8, 0, NULL, "S",
         "relaxation steps (default 40000)"},
        {"--skin", NULL, GV_OPT_REAL, &v->skin, 0, 1, GV_OPT_HI_OPEN, NULL, "S",
         "neighbour-list skin, cm (default 0.05)"},
        {"--threads", NULL, GV_OPT_CALL, &v->threads, 0, 0, 0, bench_threads, "T[,T...]",
         "threads of each run (default 1); a list (one case) is timed interleaved"},
        {"--n", NULL, GV_OPT_LONG, &v->n, 1, 1e6, 0, NULL, "N", "one case: N particles"},
        {"--width", NULL, GV_OPT_REAL, &v->width, 0, 1e5, 0, NULL, "W", "one case: width, cm"},
        {"--integrator", NULL, GV_OPT_CALL, &v->only, 0, 0, 0, bench_integrator, "NAME",
         "one case: gear or verlet (default both)"},
        {"--checkpoint", NULL, GV_OPT_FLAG, &v->ckpt, 0, 0, 0, NULL, NULL,
         "one case: time its checkpoints instead"},
        {"--roofline", NULL, GV_OPT_FLAG, &v->roofline, 0, 0, 0, NULL, NULL,
         "also time each phase and print it against the machine's bound"},
    };
    memcpy(opts, t, sizeof t);
}

static int md_bench_parse(int argc, char **argv, md_bench_args *o)
{
    bench_vars bv = {5, 20000000, 40000, 0, {{1}, 1}, 0, 0, 0, 0, NULL};
    memset(o, 0, sizeof *o);
    gv_opt opts[BENCH_NOPT];
    bench_table(&bv, opts);
    int rc = gv_opt_parse(argc, argv, 2, opts, BENCH_NOPT, "md bench", NULL, NULL, &o->help);
    if (rc || o->help) return rc;
    long repeats = bv.repeats, pst = bv.pst, relax = bv.relax, n = bv.n;
    int ckpt = bv.ckpt;
    double width = bv.width, skin = bv.skin;
    if (ckpt && bv.roofline) return GV_FAIL(GV_EINVAL, "--roofline does not go with --checkpoint");
    if (bv.threads.n > 1 && (n == 0 || ckpt))
        return GV_FAIL(GV_EINVAL, "--threads with a list applies to a single timed case: give --n "
                                  "and --width (and no --checkpoint)");
    const md_integrator_type *only = bv.only;
    if ((n > 0) != (width > 0)) return GV_FAIL(GV_EINVAL, "--n and --width go together");
    if (only && n == 0)
        return GV_FAIL(GV_EINVAL, "--integrator applies to a single case: give --n and --width");
    if (ckpt && n == 0)
        return GV_FAIL(GV_EINVAL, "--checkpoint applies to a single case: give --n and --width");
    md_params base = md_params_default();
    if (skin > 0) base.skin = skin;
    /* Every case is validated before any is run, and a rejection names the options (the
     * message of md_params_validate names scene keys such as W, which bench sets from them). */
    for (int c = 0; c < (n > 0 ? 1 : 3); c++) {
        md_params q = base;
        q.n = n > 0 ? n : bench_cn[c];
        q.width = n > 0 ? width : bench_cw[c];
        if (md_params_validate(&q)) {
            char why[1024];
            snprintf(why, sizeof why, "%s", gv_errmsg());
            return GV_FAIL(GV_EINVAL, "md bench case N = %ld, W = %g (--n, --width, --skin): %s",
                           q.n, q.width, why);
        }
    }
    o->repeats = repeats;
    o->pst = pst;
    o->relax = relax;
    o->n = n;
    o->threads = bv.threads;
    o->ckpt = ckpt;
    o->roofline = bv.roofline;
    o->width = width;
    o->only = only;
    o->base = base;
    return GV_OK;
}

/* Usage of `md bench`: its options from the parser's table, then what the cases are. */
static void usage_bench(FILE *out)
{
    bench_vars bv;
    gv_opt opts[BENCH_NOPT];
    bench_table(&bv, opts);
    fprintf(out, "usage: md bench [--repeats R] [--particle-steps P] [--relax-steps S]\n"
                 "                [--skin S] [--threads T[,T...]] [--roofline]\n"
                 "                [--n N --width W [--integrator gear|verlet] [--checkpoint]]\n"
                 "\n");
    gv_opt_help(out, opts, BENCH_NOPT);
    fprintf(out,
            "\n"
            "Each case inserts N particles (paper parameters, A = 0.05, f = 50), relaxes for S\n"
            "steps with fixed plates, vibrates one period, then times R windows of P/N steps\n"
            "(at least 10) and prints the median ns per particle-step. With --n and --width\n"
            "only that case is run (used by md/bench_lammps.sh); otherwise N = 50/W = 1,\n"
            "1000/20, 5000/100 with both integrators and the machine-independent ratio\n"
            "gear/verlet. --threads T runs the step (force loop, integrator, list rebuild) on T\n"
            "threads when N >= 10000 (the trajectory is bitwise the same; the default cases are\n"
            "all below 10000). --checkpoint times R checkpoints of the vibrated system in a\n"
            "temporary directory under /tmp instead (ms each, the file size, and the share of\n"
            "the default checkpoint_seconds = 60). --roofline runs one more window per case\n"
            "with timers around each phase (force loop, corrector-predictor or kicks,\n"
            "displacement test, the rebuild's three parts) and prints, per phase, ns per\n"
            "particle-step, the bytes and flops per particle-step of md's traffic model, the\n"
            "rates reached, and the fraction of the bound max(bytes / B, flops / F) reached;\n"
            "B is a STREAM triad measured over the phase's working set on the case's threads,\n"
            "F a vector multiply-add kernel in L1 (times the threads).\n"
            "\n"
            "Values are decimal (2e7 allowed; no hex, inf, nan, spaces or trailing text).\n"
            "Every case is validated before any runs (e.g. W >= 2 (2 r_max + skin)); bad input\n"
            "exits 2 with a message naming the option.\n");
}

/* The roofline of one profiled case (md_bench_roofline), the machine measured for it. */
static void bench_roofline(const md_bench_phases *ph)
{
    printf("\n");
    md_bench_roofline(stdout, ph);
}

/* `md bench`. */
static int cmd_bench(int argc, char **argv)
{
    md_bench_args a;
    int rc = md_bench_parse(argc, argv, &a);
    if (rc) return rc;
    if (a.help) {
        usage_bench(stdout);
        return GV_OK;
    }
    long repeats = a.repeats, pst = a.pst, relax = a.relax, n = a.n;
    const int threads = a.threads.v[0];
    int ckpt = a.ckpt;
    double width = a.width;
    const md_integrator_type *only = a.only;
    md_params base = a.base;
    const long *cn = bench_cn;
    const double *cw = bench_cw;
    if (n > 0) {
        const md_integrator_type *one[2] = {only, NULL};
        const md_integrator_type *const *list = only ? one : md_integrators;
        for (int k = 0; list[k]; k++) {
            double spr;
            long steps = bench_steps(pst, n);
            if (ckpt) {
                /* the cost of one checkpoint of this system, and its share of the default
                 * interval (checkpoint_seconds = 60) */
                char dir[] = "/tmp/md_bench_ckpt.XXXXXX", path[64];
                if (!mkdtemp(dir))
                    return GV_FAIL(GV_EIO, "cannot create a temporary directory in /tmp");
                snprintf(path, sizeof path, "%s/bench.ckpt", dir);
                double ms, bytes;
                rc = md_bench_checkpoint(&base, n, width, list[k], relax, (int)repeats, path,
                                         &ms, &bytes);
                rmdir(dir);
                if (rc) return rc;
                printf("md N=%ld W=%g integrator=%s checkpoint_ms=%.4g checkpoint_MB=%.4g "
                       "fraction_of_60s=%.3g%%\n",
                       n, width, list[k]->name, ms, bytes / 1e6, 100 * ms / 1e3 / 60);
                fflush(stdout);
                continue;
            }
            md_bench_phases ph[MD_BENCH_MAX_THREAD_COUNTS];
            double nsc[MD_BENCH_MAX_THREAD_COUNTS];
            double bytes;
            rc = md_bench_case(&base, n, width, list[k], relax, steps, (int)repeats, &a.threads,
                               nsc, &spr, &bytes, a.roofline ? ph : NULL);
            if (rc) return rc;
            struct rusage ru;
            const double rss = getrusage(RUSAGE_SELF, &ru) == 0 ? (double)ru.ru_maxrss / 1024 : 0;
            for (int c = 0; c < a.threads.n; c++)
                printf("md N=%ld W=%g integrator=%s threads=%d steps=%ld steps_per_rebuild=%.1f "
                       "bytes_per_particle=%.0f peak_rss_MB=%.4g ns_per_particle_step=%.4g\n",
                       n, width, list[k]->name, a.threads.v[c], steps, spr, bytes / (double)n,
                       rss, nsc[c]);
            for (int c = 0; a.roofline && c < a.threads.n; c++) bench_roofline(&ph[c]);
            fflush(stdout);
        }
        for (int c = 0; a.roofline && c < a.threads.n; c++) md_bench_ladder(stdout, a.threads.v[c]);
        return GV_OK;
    }
    printf("# md bench: vibrated phase, A = 0.05 cm, f = 50 Hz, dt = 5e-6 s, paper contact "
           "parameters;\n# median of %ld repeats of %ld particle-steps, one core\n",
           repeats, pst);
    printf("%8s %6s %14s %14s %12s\n", "N", "W", "gear ns/p-s", "verlet ns/p-s", "gear/verlet");
    md_bench_phases ph[3][2];
    for (int c = 0; c < 3; c++) {
        double ng, nv, spr, bytes;
        long steps = bench_steps(pst, cn[c]);
        rc = md_bench_case(&base, cn[c], cw[c], &md_integrator_gear, relax, steps, (int)repeats,
                           &a.threads, &ng, &spr, &bytes, a.roofline ? &ph[c][0] : NULL);
        if (!rc)
            rc = md_bench_case(&base, cn[c], cw[c], &md_integrator_verlet, relax, steps,
                               (int)repeats, &a.threads, &nv, &spr, &bytes,
                               a.roofline ? &ph[c][1] : NULL);
        if (rc) return rc;
        printf("%8ld %6g %14.4g %14.4g %12.3f\n", cn[c], cw[c], ng, nv, ng / nv);
        fflush(stdout);
    }
    if (a.roofline) md_bench_ladder(stdout, (int)threads);
    for (int c = 0; a.roofline && c < 3; c++)
        for (int k = 0; k < 2; k++) bench_roofline(&ph[c][k]);
    return GV_OK;
}

/* Dispatch to a command; the only place that turns a status into an exit code (0, 1, 2). */
int main(int argc, char **argv)
{
    gv_init();
    int rc;
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "run"))
        rc = cmd_run(argc, argv);
    else if (!strcmp(argv[1], "bench"))
        rc = cmd_bench(argc, argv);
    else if (!strcmp(argv[1], "sweep"))
        rc = cmd_sweep(argc, argv);
    else if (!strcmp(argv[1], "snapshot"))
        rc = md_snapshot_main(argc, argv);
    else if (!strcmp(argv[1], "lammps"))
        rc = cmd_lammps(argc, argv);
    else
        rc = GV_FAIL(GV_EINVAL, "unknown command '%s' (expected run, sweep, snapshot, bench or lammps; see md --help)",
                     argv[1]);
    if (rc == GV_ESTOPPED && md_stop_signal()) return 128 + md_stop_signal(); /* 130, 143 */
    if (rc) return gv_report(stderr, "md", rc);
    return 0;
}
