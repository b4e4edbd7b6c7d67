/* gv_util.h: small shared utilities: a monotonic clock, a progress bar, statistics, and the
 * escaping of control characters for headers, tables and messages. */
#ifndef GV_UTIL_H
#define GV_UTIL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* Process-wide settings, called once at the start of main(): GSL's error handler off (the
 * library checks the status of every GSL call instead of toggling the global handler inside
 * a solve, which threads could not share), and SIGINT/SIGTERM/SIGHUP handlers that remove the
 * temporary files of unfinished outputs (gv_output.h). */
void gv_init(void);

/* Seconds from an arbitrary origin, monotonic (CLOCK_MONOTONIC). */
double gv_now(void);

/* Progress bar with ETA on stderr, drawn only when stderr is a terminal (and GV_NO_PROGRESS
 * is unset). `total` is the number of work units. */
typedef struct {
    double total, t0, last_draw;
    int active;
    char label[48];
} gv_progress;

void gv_progress_start(gv_progress *p, const char *label, double total);
void gv_progress_update(gv_progress *p, double done);
/* Add `extra` units of work to the total (work found while running). */
void gv_progress_extend(gv_progress *p, double extra);
void gv_progress_finish(gv_progress *p);

/* Mean and standard error of the mean (sample standard deviation / sqrt(n)) of n values;
 * sem is NaN for n < 2. */
void gv_mean_sem(const double *v, size_t n, double *mean, double *sem);
/* The same over the finite entries of v only (NaN mean if none, NaN sem if fewer than 2). */
void gv_mean_sem_finite(const double *v, size_t n, double *mean, double *sem);

/* The interval of a sorted grid x[0..n-1] (n >= 2) that holds v: the index lo in [0, n-2]
 * with x[lo] <= v < x[lo+1]; v below x[0] gives 0, v at or above x[n-1] gives n-2. */
size_t gv_bracket(const double *x, size_t n, double v);

/* 64-bit FNV-1a of n bytes, continuing from h (start with GV_FNV1A64_INIT): the digest md
 * records of its parameters and output files, to tell one run's files from another's. It
 * detects accidental mixing and change, not deliberate forgery (it is not cryptographic). */
#define GV_FNV1A64_INIT 0xCBF29CE484222325ull
uint64_t gv_fnv1a64(const void *p, size_t n, uint64_t h);
/* A digest as md's outputs write it: "fnv1a64:" and 16 lower-case hex digits (out[32]). */
void gv_digest_text(uint64_t h, char out[32]);

/* Median of n values (the array is sorted in place). */
double gv_median(double *v, size_t n);

/* Escaping for display. Every byte below 0x20 and 0x7f becomes a C escape: \n, \r, \t, \a,
 * \b, \f, \v, or \xNN (two lower-case hex digits: ESC is \x1b); every other byte, backslash
 * and UTF-8 included, is copied. An escaped text holds no control character, so it cannot
 * split a '#' header line, a table row or a message, and escaping it again changes nothing
 * (a value escaped where it enters and again where it is written is not mangled). The
 * backslash is not doubled, so the rule is for reading, not for parsing back.
 *
 * gv_escape writes the escaped `in` to out[n] (NUL-terminated when n > 0; cut only between
 * two whole escapes) and returns the length of the whole escaped text, as snprintf does. */
size_t gv_escape(const char *in, char *out, size_t n);

/* Write `s` escaped to `f`. */
void gv_fputs_escaped(const char *s, FILE *f);

/* `s` escaped in one of 4 buffers of this thread, used in turn (up to 4 in one message;
 * cut at GV_ESC_MAX - 1 bytes): for GV_FAIL(..., "'%s'", gv_esc(path)). NULL gives "". */
#define GV_ESC_MAX 8192
const char *gv_esc(const char *s);

#endif
