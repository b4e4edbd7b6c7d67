/* cmd_fit.h: the parse step of `haff fit` (cmd_fit.c): the command line into the options,
 * validated before any md run is read. haff_fit_main (commands.h) parses with this, then
 * reads, fits and emits; tests/fuzz/fuzz_argv_haff.c calls it directly. */
#ifndef HAFF_CMD_FIT_H
#define HAFF_CMD_FIT_H

#include "haff_closure.h"

/* The options of `haff fit`; mdpaths point into argv (room for argc). */
typedef struct {
    char **mdpaths;
    int nmd, json, allow_nosem;
    double xmin, xmax;
    const char *save, *closure;
    const haff_closure *cl; /* the closure fitted (--closure) */
    int solves;             /* its fit solves the closure at every residual (else a closed form) */
} haff_fit_args;

/* ARGV into *a (its defaults first: x in [0, 3]), validated: a closure haff fit fits, --md
 * given, the x range, --save writable. *help: -h/--help seen, nothing else done. GV_OK, or
 * GV_EINVAL / GV_ENOMEM with the message recorded. Free *a with haff_fit_args_free whatever
 * it returns. */
int haff_fit_parse(int argc, char **argv, haff_fit_args *a, int *help);
void haff_fit_args_free(haff_fit_args *a);

/* The closures haff fit fits, in the registry's order, separated by sep ("qi|haff"). */
const char *haff_fit_closures(char *buf, size_t len, const char *sep);

#endif
