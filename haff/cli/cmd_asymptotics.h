/* cmd_asymptotics.h: the parse step of `haff asymptotics` (cmd_asymptotics.c): the options,
 * the scene's QI bed and the output paths, validated before any work. haff_asymptotics_main
 * (commands.h) parses with this, then computes and emits; tests/fuzz/fuzz_argv_haff.c calls
 * it directly. */
#ifndef HAFF_CMD_ASYMPTOTICS_H
#define HAFF_CMD_ASYMPTOTICS_H

#include <stddef.h>

#include "gv_scene.h"
#include "qi_exact.h"

/* The options of `haff asymptotics` besides the scene's. */
typedef struct {
    double z_min, z_max, tol;
    long n;
    int terms, json;
    const char *csv, *summary, *plot;
} haff_asymptotics_opts;

/* A parsed command line: the options, the scene, and its QI bed (closure qi, method exact). */
typedef struct {
    haff_asymptotics_opts o;
    gv_scene *sc;
    haff_qi_params p;
    size_t ny; /* the heights of the T(y) comparison */
} haff_asymptotics_args;

/* ARGV into *a (its defaults first), validated: the z range, the scene's QI bed (the checks of
 * haff solve --closure qi), the output paths (gv_check_output_path). Whether gnuplot and its
 * script are there for --plot is checked by the command after this, before any work.
 * *help: -h/--help seen, nothing else done. GV_OK, or GV_EINVAL / GV_ENOMEM with the message
 * recorded. Free *a with haff_asymptotics_args_free whatever it returns. */
int haff_asymptotics_parse(int argc, char **argv, haff_asymptotics_args *a, int *help);
void haff_asymptotics_args_free(haff_asymptotics_args *a);

#endif
