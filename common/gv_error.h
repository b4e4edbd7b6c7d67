/* gv_error.h: the project's one error vocabulary.
 *
 * Library functions return GV_OK (0) or a negative gv_status. The function that detects a
 * problem records a message with GV_FAIL(), which also returns the code, so the idiom is
 *
 *     if (h <= 0) return GV_FAIL(GV_EINVAL, "cell_h = %g: must be > 0", h);
 *
 * Callers propagate the code unchanged. Only main() turns a status into an exit status, with
 * gv_exit_status(): 0 for success, 2 for bad input (GV_EINVAL), 1 for everything else.
 * The recorded message is kept in a per-thread buffer; a later GV_FAIL of the same thread
 * overwrites it.
 */
#ifndef GV_ERROR_H
#define GV_ERROR_H

#include <stdio.h>

typedef enum {
    GV_OK = 0,
    GV_EINVAL = -1,    /* bad input: a scene key, a flag, a value out of range */
    GV_ENOMEM = -2,    /* allocation failed */
    GV_EIO = -3,       /* a file could not be read or written */
    GV_ECONV = -4,     /* a solver did not converge to the tolerance asked for */
    GV_ELIB = -5,      /* an external library (GSL, SUNDIALS, cJSON) reported failure */
    GV_EINTERNAL = -6, /* a bug: an invariant of this code was violated */
    GV_EUNSTABLE = -7, /* a simulation became unphysical (overlap blow-up, NaN) */
    GV_ESTOPPED = -8   /* stopped on request (SIGINT, SIGTERM, SIGHUP) after saving a checkpoint */
} gv_status;

#if defined(__GNUC__)
#define GV_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define GV_PRINTF(a, b)
#endif

/* Record a message for `code` (file and line of the caller) and return `code`. */
int gv_fail(int code, const char *file, int line, const char *fmt, ...) GV_PRINTF(4, 5);
#define GV_FAIL(code, ...) gv_fail((code), __FILE__, __LINE__, __VA_ARGS__)

/* The last recorded message ("" if none), and where it was recorded ("file:line"). */
const char *gv_errmsg(void);
const char *gv_errloc(void);

/* Short name of a status, e.g. "invalid input". */
const char *gv_status_name(int code);

/* Exit status for main(): 0 for GV_OK, 2 for GV_EINVAL, 1 otherwise. */
int gv_exit_status(int code);

/* Print each line of `lines` as "prog: warning: <line>" to `out`. */
void gv_print_warnings(FILE *out, const char *prog, const char *lines);

/* Print "prog: error: <message>" (plus the location when GV_DEBUG is set in the
 * environment) to `out` and return gv_exit_status(code). */
int gv_report(FILE *out, const char *prog, int code);

#endif
