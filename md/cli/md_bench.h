/* md_bench.h: timing of the vibrated phase for `md bench`, and its roofline. */
#ifndef MD_BENCH_H
#define MD_BENCH_H

#include <stdio.h>

#include "md.h"

/* Thread counts of `md bench --threads T[,T...]`. */
#define MD_BENCH_MAX_THREAD_COUNTS 8
typedef struct {
    int v[MD_BENCH_MAX_THREAD_COUNTS];
    int n;
} md_thread_list;

/* What one profiled window of md_bench_case measured: the phase timers (md_prof) and the
 * counts that the traffic model of md_bench_roofline needs. */
typedef struct {
    md_prof prof;       /* wall seconds and calls per phase */
    long steps, n;      /* steps of the profiled window, particles */
    int gear;           /* 1: Gear, 0: Verlet */
    int threads;        /* threads the per-particle loops ran on (1: serial) */
    double entries;     /* neighbour-list entries per particle (mean over the steps) */
    double hits;        /* pairs in contact per particle (mean over the steps) */
    double bot;         /* particles on the bottom plate's list, per particle */
    double candidates;  /* pairs examined per particle and rebuild */
    double footprint;   /* bytes of the system's per-particle arrays and lists */
    double rss;         /* peak resident set of the process (bytes; 0 if unknown) */
} md_bench_phases;

/* Insert n particles in a box of width `width` (other parameters from *base), relax for
 * relax_steps with fixed plates, vibrate one period, then time `repeats` rounds of one window
 * of `steps` steps per thread count of tl (sys->threads, used from n >= MD_THREAD_MIN_N; the
 * trajectory does not depend on it), in turn on the same system: the counts are compared
 * interleaved, in the same state. ns_median[c] receives the median wall time per
 * particle-step (ns) of count c, *steps_per_rebuild the mean number of steps between
 * neighbour-list rebuilds in the timed windows, *bytes the system's footprint (its arrays and
 * lists as allocated) at the end. The relaxation runs on the largest count.
 * With phases != NULL one more window per count runs with the phase timers on (after the
 * timed ones, so the timers never slow those down) and fills phases[c].
 * GV_OK, GV_EINVAL (parameters), GV_ENOMEM or GV_EUNSTABLE. */
int md_bench_case(const md_params *base, long n, double width, const md_integrator_type *integ,
                  long relax_steps, long steps, int repeats, const md_thread_list *tl,
                  double *ns_median, double *steps_per_rebuild, double *bytes,
                  md_bench_phases *phases);
/* Parse "T" or "T,T,..." (each an integer in [1, MD_THREADS_MAX], at most
 * MD_BENCH_MAX_THREAD_COUNTS) into *tl; GV_EINVAL naming `name`. */
int md_thread_list_parse(md_thread_list *tl, const char *name, const char *text);

/* The machine's side of the roofline: a STREAM-like triad a[i] = b[i] + s c[i] on `threads`
 * threads over arrays of `bytes` in all (best of several passes; GB/s counting 24 bytes per
 * element, no write-allocate, as STREAM does), and the rate of a vectorised multiply-add
 * kernel in L1 on one thread (GFLOP/s; no FMA, as md's arithmetic). */
double md_bench_stream(double bytes, int threads);
double md_bench_peak_gflops(void);

/* Print the roofline of one profiled case on `out`: per phase ns per particle-step, the bytes
 * and flops per particle-step of the traffic model (every array element a phase touches
 * counted once per pass: the compulsory traffic), the bandwidth and flop rate reached, and the
 * time at the bound max(bytes / B, flops / F) with the fraction of it reached: B is
 * md_bench_stream on the case's threads over the phase's working set (the bytes of its
 * largest single loop times N), F md_bench_peak_gflops times the threads (both measured here). */
void md_bench_roofline(FILE *out, const md_bench_phases *ph);
/* One line: the triad's bandwidth on `threads` threads at 32 KB, 256 KB, 4 MB, 64 MB and
 * 512 MB (L1, L2, L3, memory on the usual machines) and the multiply-add rate. */
void md_bench_ladder(FILE *out, int threads);

/* The same setup, then `repeats` checkpoints of the vibrated system written to ckpt_path
 * (md_checkpoint_save: the whole path of a run's checkpoint, fsync and rename included);
 * *ms_median: median wall time per checkpoint (ms), *bytes: the file's size. The file is
 * removed afterwards. */
int md_bench_checkpoint(const md_params *base, long n, double width,
                        const md_integrator_type *integ, long relax_steps, int repeats,
                        const char *ckpt_path, double *ms_median, double *bytes);

#endif
