/* gv_opt.c: the table-driven option parser (see gv_opt.h). */
#include "gv_opt.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"
#include "gv_util.h"

int gv_opt_number(const char *name, const char *s, double *out)
{
    if (!s || !*s || strspn(s, "0123456789+-.eE") != strlen(s))
        return GV_FAIL(GV_EINVAL, "%s = '%s': not a decimal number", name,
                       s ? gv_esc(s) : "(missing)");
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(v))
        return GV_FAIL(GV_EINVAL, "%s = '%s': not a decimal number in range", name, gv_esc(s));
    *out = v;
    return GV_OK;
}

int gv_opt_value(const gv_opt *o, const char *s, double *out)
{
    double v = 0;
    int rc = gv_opt_number(o->name, s, &v);
    if (rc) return rc; /* not a number at all: that message, not the range's */
    if (o->type == GV_OPT_LONG) {
        if (v < o->lo || v > o->hi || v != floor(v))
            return GV_FAIL(GV_EINVAL, "%s = '%s': expected an integer in [%ld, %ld]", o->name,
                           gv_esc(s), (long)o->lo, (long)o->hi);
    } else {
        int lo_ok = (o->flags & GV_OPT_LO_CLOSED) ? v >= o->lo : v > o->lo;
        int hi_ok = (o->flags & GV_OPT_HI_OPEN) ? v < o->hi : v <= o->hi;
        if (!lo_ok || !hi_ok)
            return GV_FAIL(GV_EINVAL, "%s = '%s': expected a number in %c%g, %g%c", o->name,
                           gv_esc(s), (o->flags & GV_OPT_LO_CLOSED) ? '[' : '(',
                           o->lo, o->hi, (o->flags & GV_OPT_HI_OPEN) ? ')' : ']');
    }
    *out = v;
    return GV_OK;
}

/* The option of the table that `a` names ("--name", the alias, or "--name=value", "-o=value"
 * alike: *value then points after the '='). NULL when none does. */
static const gv_opt *find(const gv_opt *opts, size_t n, const char *a, const char **value)
{
    *value = NULL;
    const char *eq = a[0] == '-' ? strchr(a, '=') : NULL;
    size_t len = eq ? (size_t)(eq - a) : strlen(a);
    for (size_t k = 0; k < n; k++) {
        const gv_opt *o = &opts[k];
        if ((strlen(o->name) == len && !strncmp(o->name, a, len)) ||
            (!eq && o->alias && !strcmp(o->alias, a))) {
            if (eq) *value = eq + 1;
            return o;
        }
    }
    return NULL;
}

/* Store value v of option o. */
static int store(const gv_opt *o, const char *v)
{
    double x = 0;
    int rc = GV_OK;
    switch (o->type) {
    case GV_OPT_FLAG:
        *(int *)o->dest = 1;
        break;
    case GV_OPT_LONG:
        if (!(rc = gv_opt_value(o, v, &x))) *(long *)o->dest = (long)x;
        break;
    case GV_OPT_REAL:
        if (!(rc = gv_opt_value(o, v, &x))) *(double *)o->dest = x;
        break;
    case GV_OPT_TEXT:
        *(const char **)o->dest = v;
        break;
    case GV_OPT_CALL:
        rc = o->call(o->dest, o->name, v);
        break;
    }
    return rc;
}

int gv_opt_parse(int argc, char **argv, int first, const gv_opt *opts, size_t n, const char *cmd,
                 int (*positional)(void *ctx, const char *arg), void *ctx, int *help)
{
    *help = 0;
    for (int i = first; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            *help = 1;
            return GV_OK;
        }
    int rc = GV_OK;
    for (int i = first; i < argc && !rc; i++) {
        const char *a = argv[i], *v = NULL;
        if (a[0] != '-' || a[1] == '\0') {
            rc = positional ? positional(ctx, a)
                            : GV_FAIL(GV_EINVAL, "unexpected argument '%s' (see %s --help)",
                                      gv_esc(a), cmd);
            continue;
        }
        const gv_opt *o = find(opts, n, a, &v);
        if (!o) {
            rc = GV_FAIL(GV_EINVAL, "unknown option '%s' (see %s --help)", gv_esc(a), cmd);
        } else if (o->type == GV_OPT_FLAG) {
            rc = v ? GV_FAIL(GV_EINVAL, "%s takes no value (got '%s')", o->name, gv_esc(v))
                   : store(o, NULL);
        } else {
            if (!v && i + 1 >= argc) return GV_FAIL(GV_EINVAL, "%s needs a value", o->name);
            rc = store(o, v ? v : argv[++i]);
        }
    }
    return rc;
}

/* One piece of a help line at column *col, wrapped at 90 columns under the first line's text;
 * `space`: a space before it (a word), else glued to the previous one. */
static void put_piece(FILE *f, const char *w, size_t wl, size_t *col, int space)
{
    if (*col > 25 && *col + (space ? 1 : 0) + wl > 90) {
        fprintf(f, "\n%25s", "");
        *col = 25;
    } else if (*col > 25 && space) {
        fputc(' ', f);
        (*col)++;
    }
    fprintf(f, "%.*s", (int)wl, w);
    *col += wl;
}

void gv_opt_help(FILE *f, const gv_opt *opts, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        const gv_opt *o = &opts[k];
        char left[96], range[96] = "";
        snprintf(left, sizeof left, "%s%s%s%s%s", o->name, o->alias ? ", " : "",
                 o->alias ? o->alias : "", o->arg ? " " : "", o->arg ? o->arg : "");
        if (o->type == GV_OPT_LONG)
            snprintf(range, sizeof range, "an integer in [%.0f, %.0f]", o->lo, o->hi);
        else if (o->type == GV_OPT_REAL)
            snprintf(range, sizeof range, "in %c%g, %g%c",
                     (o->flags & GV_OPT_LO_CLOSED) ? '[' : '(', o->lo, o->hi,
                     (o->flags & GV_OPT_HI_OPEN) ? ')' : ']');
        fprintf(f, "  %-22s ", left);
        size_t col = 25;
        for (const char *w = o->help ? o->help : ""; *w;) {
            size_t wl = strcspn(w, " ");
            if (wl) put_piece(f, w, wl, &col, 1);
            w += wl;
            while (*w == ' ') w++;
        }
        if (range[0] && col > 25) put_piece(f, ";", 1, &col, 0);
        if (range[0]) put_piece(f, range, strlen(range), &col, 1); /* never split */
        fputc('\n', f);
    }
}
