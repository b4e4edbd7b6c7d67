/* cmd_compare.h: the parse step of `haff compare` (cmd_compare.c): the command line into the
 * options, validated before any md run is read. haff_compare_main (commands.h) parses with
 * this, then reads, solves and emits; tests/fuzz/fuzz_argv_haff.c calls it directly. */
#ifndef HAFF_CMD_COMPARE_H
#define HAFF_CMD_COMPARE_H

#include "haff_closure.h"

/* The options of `haff compare`; the lists point into argv (room for argc each), closures
 * into clos_buf (a parsed value must not be copied). */
typedef struct {
    char **mdpaths, **sets, **scenes;
    int nmd, nsets, nscenes, nclos, json, uncalibrated, uncertainty, phase;
    const char *closures[HAFF_MAX_CLOSURES];
    const char *out_path, *plot_path, *frame, *temperature;
    char clos_buf[256];
} haff_compare_args;

/* ARGV into *a (its defaults first: every closure in compare's order, lab frame, pooled T),
 * validated: --md given, -o and --plot writable (and gnuplot found). *help: -h/--help seen,
 * nothing else done. GV_OK, or GV_EINVAL / GV_ENOMEM with the message recorded. Free *a with
 * haff_compare_args_free whatever it returns. */
int haff_compare_parse(int argc, char **argv, haff_compare_args *a, int *help);
void haff_compare_args_free(haff_compare_args *a);

#endif
