/* gv_util.c: clock, progress bar, small statistics and escaping (see gv_util.h). */
#define _POSIX_C_SOURCE 200809L
#include "gv_util.h"
#include "gv_output.h"

#include <gsl/gsl_errno.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

double gv_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void gv_progress_start(gv_progress *p, const char *label, double total)
{
    memset(p, 0, sizeof *p);
    p->total = total > 0 ? total : 1;
    p->t0 = gv_now();
    p->last_draw = -1;
    p->active = isatty(STDERR_FILENO) && !getenv("GV_NO_PROGRESS");
    snprintf(p->label, sizeof p->label, "%s", label);
}

void gv_progress_update(gv_progress *p, double done)
{
    if (!p->active) return;
    double t = gv_now();
    if (p->last_draw >= 0 && t - p->last_draw < 0.2) return;
    p->last_draw = t;
    double frac = done / p->total;
    if (frac < 0) frac = 0;
    if (frac > 1) frac = 1;
    double el = t - p->t0, eta = frac > 0 ? el * (1 - frac) / frac : 0;
    char bar[31];
    int fill = (int)(frac * 30);
    for (int i = 0; i < 30; i++) bar[i] = i < fill ? '#' : '.';
    bar[30] = '\0';
    fprintf(stderr, "\r%s [%s] %5.1f%%  elapsed %.1fs  ETA %.1fs ", p->label, bar, 100 * frac, el,
            eta);
    fflush(stderr);
}

void gv_progress_extend(gv_progress *p, double extra)
{
    if (extra > 0) p->total += extra;
}

void gv_progress_finish(gv_progress *p)
{
    if (!p->active) return;
    p->last_draw = -1;
    gv_progress_update(p, p->total);
    fprintf(stderr, "\n");
}

void gv_mean_sem(const double *v, size_t n, double *mean, double *sem)
{
    double s = 0;
    for (size_t i = 0; i < n; i++) s += v[i];
    double m = n ? s / (double)n : NAN;
    double ss = 0;
    for (size_t i = 0; i < n; i++) ss += (v[i] - m) * (v[i] - m);
    *mean = m;
    *sem = n > 1 ? sqrt(ss / (double)(n - 1) / (double)n) : NAN;
}

void gv_mean_sem_finite(const double *v, size_t n, double *mean, double *sem)
{
    double s = 0, s2 = 0;
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(v[i])) {
            s += v[i];
            k++;
        }
    *mean = k ? s / (double)k : NAN;
    if (k < 2) {
        *sem = NAN;
        return;
    }
    for (size_t i = 0; i < n; i++)
        if (isfinite(v[i])) s2 += (v[i] - *mean) * (v[i] - *mean);
    *sem = sqrt(s2 / (double)(k - 1) / (double)k);
}

uint64_t gv_fnv1a64(const void *p, size_t n, uint64_t h)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 0x100000001B3ull;
    }
    return h;
}

void gv_digest_text(uint64_t h, char out[32])
{
    snprintf(out, 32, "fnv1a64:%016llx", (unsigned long long)h);
}

size_t gv_bracket(const double *x, size_t n, double v)
{
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (x[mid] <= v)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

/* qsort comparison of doubles (no NaNs expected). */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double gv_median(double *v, size_t n)
{
    if (n == 0) return NAN;
    qsort(v, n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void gv_init(void)
{
    gsl_set_error_handler_off();
    gv_output_install_signal_cleanup();
}

/* The escape of byte c into e (NUL-terminated); its length, 1 for a byte copied as it is. */
static size_t escape_byte(unsigned char c, char e[5])
{
    static const char letter[] = "abtnvfr"; /* the C escapes of 0x07 .. 0x0d */
    if (c >= 0x20 && c != 0x7f) {
        e[0] = (char)c;
        e[1] = '\0';
        return 1;
    }
    if (c >= 0x07 && c <= 0x0d) return (size_t)snprintf(e, 5, "\\%c", letter[c - 0x07]);
    return (size_t)snprintf(e, 5, "\\x%02x", c);
}

size_t gv_escape(const char *in, char *out, size_t n)
{
    size_t len = 0, w = 0;
    int full = 0; /* once an escape does not fit, nothing more is written */
    for (const unsigned char *p = (const unsigned char *)in; *p; p++) {
        char e[5];
        size_t k = escape_byte(*p, e);
        if (!full && w + k < n) {
            memcpy(out + w, e, k);
            w += k;
        } else {
            full = 1;
        }
        len += k;
    }
    if (n > 0) out[w] = '\0';
    return len;
}

void gv_fputs_escaped(const char *s, FILE *f)
{
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        char e[5];
        escape_byte(*p, e);
        fputs(e, f);
    }
}

const char *gv_esc(const char *s)
{
    static _Thread_local char buf[4][GV_ESC_MAX];
    static _Thread_local unsigned next;
    char *b = buf[next++ % 4];
    gv_escape(s ? s : "", b, GV_ESC_MAX);
    return b;
}
