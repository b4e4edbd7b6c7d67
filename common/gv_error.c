/* gv_error.c: recording and reporting of errors (see gv_error.h). */
#include "gv_error.h"
#include "gv_util.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

/* one message per thread (sweeps and threads may fail independently) */
static _Thread_local char msg_buf[2048];
static _Thread_local char loc_buf[256];

int gv_fail(int code, const char *file, int line, const char *fmt, ...)
{
    /* format into a scratch buffer first: the arguments may include gv_errmsg() itself (a
     * message that wraps the previous one) */
    char tmp[sizeof msg_buf];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    memcpy(msg_buf, tmp, sizeof msg_buf);
    const char *base = strrchr(file, '/');
    snprintf(loc_buf, sizeof loc_buf, "%s:%d", base ? base + 1 : file, line);
    return code;
}

const char *gv_errmsg(void)
{
    return msg_buf;
}

const char *gv_errloc(void)
{
    return loc_buf;
}

const char *gv_status_name(int code)
{
    switch (code) {
    case GV_OK: return "success";
    case GV_EINVAL: return "invalid input";
    case GV_ENOMEM: return "out of memory";
    case GV_EIO: return "input/output error";
    case GV_ECONV: return "no convergence";
    case GV_ELIB: return "library failure";
    case GV_EINTERNAL: return "internal error";
    case GV_EUNSTABLE: return "unstable simulation";
    case GV_ESTOPPED: return "stopped";
    default: return "unknown error";
    }
}

int gv_exit_status(int code)
{
    if (code == GV_OK) return 0;
    if (code == GV_EINVAL) return 2;
    return 1;
}

int gv_report(FILE *out, const char *prog, int code)
{
    if (code != GV_OK) {
        const char *m = msg_buf[0] ? msg_buf : gv_status_name(code);
        /* escaped: a control character of a path or value in the message cannot split the
         * line or reach the terminal (gv_escape) */
        fprintf(out, "%s: error: ", prog);
        gv_fputs_escaped(m, out);
        if (getenv("GV_DEBUG")) fprintf(out, " [%s, %s]", gv_status_name(code), loc_buf);
        fputc('\n', out);
    }
    return gv_exit_status(code);
}

void gv_print_warnings(FILE *out, const char *prog, const char *lines)
{
    while (lines && *lines) { /* one line each, its control characters escaped */
        const char *nl = strchr(lines, '\n');
        size_t len = nl ? (size_t)(nl - lines) : strlen(lines);
        char line[1024];
        snprintf(line, sizeof line, "%.*s", (int)(len < sizeof line ? len : sizeof line - 1), lines);
        fprintf(out, "%s: warning: ", prog);
        gv_fputs_escaped(line, out);
        fputc('\n', out);
        lines = nl ? nl + 1 : NULL;
    }
}
