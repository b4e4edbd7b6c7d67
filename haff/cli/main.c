/* main.c: the `haff` program: continuum theories of a vibrated bed (after J. Lee,
 * cond-mat/9502028). It dispatches argv[1] to one command (commands.h, one file each) and
 * decides the exit status: 0 success, 1 failure (I/O, library, no solution), 2 bad input,
 * 3 a solution that misses the tolerance asked for (written, with converged = false).
 */
#include "gv_error.h"
#include "gv_opt.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "gv_util.h"
#include "cmd_fit.h"
#include "commands.h"
#include "haff_closure.h"

#include <stdio.h>
#include <string.h>


/* One-line summary of the commands. */
static void usage(FILE *out)
{
    char fit[128];
    fprintf(out, "usage: haff solve [options]     steady profile for one x = A f\n"
                 "       haff sweep [options]     T0, rho0, y_exp over a range of x (continuation)\n"
                 "       haff compare --md DIR    every closure against md runs (haff compare --help)\n"
                 "       haff fit --closure %s --md DIR   Haff's constants from md runs (haff fit --help)\n"
                 "       haff paper --md DIR -o OUT  the paper's tables and figure data (haff paper --help)\n"
                 "       haff asymptotics [options]  the paper's asymptotic I0 against the exact one\n"
                 "       haff cycle [options]     the bed over one vibration cycle (haff cycle --help)\n"
                 "       haff bench [options]     work-precision benchmark (haff bench --help)\n"
                 "       haff keys                scene keys, defaults and ranges\n"
                 "       haff --version\n",
            haff_fit_closures(fit, sizeof fit, "|"));
}

/* haff keys: the scene keys haff reads, their defaults and ranges; no options but -h. */
static int keys_main(int argc, char **argv)
{
    int help, rc = gv_opt_parse(argc, argv, 2, NULL, 0, "haff keys", NULL, NULL, &help);
    if (rc) return rc;
    if (help) {
        printf("usage: haff keys\n\n"
               "The scene keys haff reads (scene files, --set, --KEY), one a line: name, default,\n"
               "help and the allowed values.\n");
        return GV_OK;
    }
    gv_scene *sc = haff_scene_alloc();
    if (!sc) return GV_ENOMEM;
    gv_scene_print_keys(sc, stdout, GV_USE_HAFF);
    gv_scene_free(sc);
    return GV_OK;
}

/* The commands: each returns a gv status (< 0, its message recorded) or an exit status
 * (0, or 3 for solve and sweep: a result that misses its tolerance). */
static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
} commands[] = {
    {"solve", haff_solve_main},   {"sweep", haff_sweep_main},
    {"bench", haff_bench_main},   {"fit", haff_fit_main},
    {"paper", haff_paper_main},   {"asymptotics", haff_asymptotics_main},
    {"compare", haff_compare_main}, {"keys", keys_main},
    {"cycle", haff_cycle_main},
};

int main(int argc, char **argv)
{
    gv_init();
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("haff %s (git %s), GSL %s, SUNDIALS %s, cJSON %s\n", gv_project_version(),
               gv_git_hash(), gv_gsl_version(), gv_sundials_version(), gv_cjson_version());
        return 0;
    }
    for (size_t k = 0; k < sizeof commands / sizeof commands[0]; k++) {
        if (strcmp(argv[1], commands[k].name)) continue;
        int rc = commands[k].run(argc, argv);
        /* the one place where a status becomes the exit status */
        return rc < 0 ? gv_report(stderr, "haff", rc) : rc;
    }
    fprintf(stderr, "haff: error: unknown command '%s'\n", gv_esc(argv[1]));
    usage(stderr);
    return 2;
}
