/* main.c: the `haff` program: continuum theories of a vibrated bed (after J. Lee,
 * cond-mat/9502028). It dispatches argv[1] to one command (commands.h, one file each) and
 * decides the exit status: 0 success, 1 failure (I/O, library, no solution), 2 bad input,
 * 3 a solution that misses the tolerance asked for (written, with converged = false).
 */
#include "gv_error.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "gv_util.h"
#include "commands.h"
#include "haff_closure.h"

#include <stdio.h>
#include <string.h>


/* One-line summary of the commands. */
static void usage(FILE *out)
{
    fprintf(out, "usage: haff solve [options]     steady profile for one x = A f\n"
                 "       haff sweep [options]     T0, rho0, y_exp over a range of x (continuation)\n"
                 "       haff compare --md DIR    every closure against md runs (haff compare --help)\n"
                 "       haff fit --closure qi|haff --md DIR   Haff's constants from md runs (haff fit --help)\n"
                 "       haff paper --md DIR -o OUT  the paper's tables and figure data (haff paper --help)\n"
                 "       haff asymptotics [options]  the paper's asymptotic I0 against the exact one\n"
                 "       haff bench [options]     work-precision benchmark (haff bench --help)\n"
                 "       haff keys                scene keys, defaults and ranges\n"
                 "       haff --version\n");
}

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
    if (!strcmp(argv[1], "solve")) return haff_solve_main(argc, argv);
    if (!strcmp(argv[1], "sweep")) return haff_sweep_main(argc, argv);
    if (!strcmp(argv[1], "bench")) return haff_bench_main(argc, argv);
    if (!strcmp(argv[1], "fit")) {
        int rc = haff_fit_main(argc, argv);
        return rc ? gv_report(stderr, "haff", rc) : 0;
    }
    if (!strcmp(argv[1], "paper")) {
        int rc = haff_paper_main(argc, argv);
        return rc ? gv_report(stderr, "haff", rc) : 0;
    }
    if (!strcmp(argv[1], "asymptotics")) {
        int rc = haff_asymptotics_main(argc, argv);
        return rc ? gv_report(stderr, "haff", rc) : 0;
    }
    if (!strcmp(argv[1], "compare")) {
        int rc = haff_compare_main(argc, argv);
        return rc ? gv_report(stderr, "haff", rc) : 0;
    }
    if (!strcmp(argv[1], "keys")) {
        gv_scene *sc = haff_scene_alloc();
        if (!sc) return gv_report(stderr, "haff", GV_ENOMEM);
        gv_scene_print_keys(sc, stdout, GV_USE_HAFF);
        gv_scene_free(sc);
        return 0;
    }
    fprintf(stderr, "haff: error: unknown command '%s'\n", gv_esc(argv[1]));
    usage(stderr);
    return 2;
}
