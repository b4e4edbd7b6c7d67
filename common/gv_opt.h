/* gv_opt.h: the command-line options of every command of haff and md, as a table.
 *
 * A command describes its options once (name, alias, type, where the value goes, its range,
 * its help line) and gv_opt_parse reads argv against the table: one grammar for every number
 * of every command (gv_opt_number), one message for each kind of mistake, `--name value` and
 * `--name=value` alike, -h/--help found anywhere. gv_opt_help prints the table's help lines,
 * so the help cannot disagree with the parser.
 */
#ifndef GV_OPT_H
#define GV_OPT_H

#include <stddef.h>
#include <stdio.h>

typedef enum {
    GV_OPT_FLAG, /* no value: *(int *)dest = 1 */
    GV_OPT_LONG, /* an integer in [lo, hi]: *(long *)dest */
    GV_OPT_REAL, /* a number in (lo, hi] (see the flags): *(double *)dest */
    GV_OPT_TEXT, /* any text: *(const char **)dest (the last one given wins) */
    GV_OPT_CALL  /* call(dest, name, value) for each one given, in order (repeatable) */
} gv_opt_type;

/* GV_OPT_REAL ranges are (lo, hi] unless these say otherwise. */
#define GV_OPT_LO_CLOSED 1u
#define GV_OPT_HI_OPEN 2u

typedef struct {
    const char *name;  /* "--jobs" */
    const char *alias; /* "-o", or NULL */
    gv_opt_type type;
    void *dest;
    double lo, hi;
    unsigned flags;
    int (*call)(void *dest, const char *name, const char *value); /* GV_OPT_CALL */
    const char *arg;  /* the value's name in the help ("N"), NULL for a flag */
    const char *help; /* one line */
} gv_opt;

/* The one number grammar: decimal digits with an optional sign, point and exponent (2e7),
 * the whole text, finite; no hex, inf, nan or whitespace. GV_EINVAL naming `name` otherwise. */
int gv_opt_number(const char *name, const char *s, double *out);
/* A number in the range of option o (its type LONG or REAL); GV_EINVAL naming it. */
int gv_opt_value(const gv_opt *o, const char *s, double *out);

/* Parse argv[first..argc-1] against opts[0..n-1]. Anything not starting with '-' (or "-"
 * alone) is a positional argument, given to positional(ctx, arg) (NULL: refused). With -h or
 * --help anywhere, *help = 1 and nothing else is parsed. GV_OK or GV_EINVAL naming the
 * option, its value and what was expected; `cmd` ("md sweep") names the command whose --help
 * an unknown option points to. */
int gv_opt_parse(int argc, char **argv, int first, const gv_opt *opts, size_t n, const char *cmd,
                 int (*positional)(void *ctx, const char *arg), void *ctx, int *help);

/* The help lines of the table, with each number's range from the table itself:
 * "  --jobs N               worker threads; an integer in [1, 4096]". */
void gv_opt_help(FILE *f, const gv_opt *opts, size_t n);

#endif
