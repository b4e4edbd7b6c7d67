/* cmd_solve.h: the parse step of `haff solve` and `haff sweep` (cmd_solve.c): the command line
 * into a scene, the request and the outputs, validated before any work. The commands
 * (haff_solve_main, haff_sweep_main in commands.h) parse with these, then solve and emit;
 * tests/fuzz/fuzz_argv_haff.c calls them directly. */
#ifndef HAFF_CMD_SOLVE_H
#define HAFF_CMD_SOLVE_H

#include "gv_scene.h"
#include "haff_solve.h"

/* The options of solve and sweep besides the scene's. */
typedef struct {
    int json, uncertainty;
    const char *csv_path, *summary_path;
    /* sweep */
    double x_from, x_to;
    long n;
    int log_spacing;
} haff_solve_opts;

/* A parsed command line: the options, the scene (the embedded default, every --scene FILE,
 * the scene-key options), and the request built from it. */
typedef struct {
    haff_solve_opts o;
    gv_scene *sc;
    haff_request rq;
    int auto_closure; /* solve: closure = auto, resolved later by the solve */
} haff_solve_args;

/* `haff solve` ARGV into *a, validated: everything solve checks before any work (the request:
 * closure, model, method, with closure = auto starting at the calibrated choice; the output
 * paths, which gv_check_output_path probes). *help: -h/--help seen, nothing else done. GV_OK,
 * or GV_EINVAL / GV_ENOMEM with the message recorded. Free *a with haff_solve_args_free
 * whatever it returns. */
int haff_solve_parse(int argc, char **argv, haff_solve_args *a, int *help);
/* `haff sweep` ARGV into *a (its defaults first), validated: the range of x and the request
 * at the first x. As haff_solve_parse otherwise. */
int haff_sweep_parse(int argc, char **argv, haff_solve_args *a, int *help);
void haff_solve_args_free(haff_solve_args *a);

#endif
