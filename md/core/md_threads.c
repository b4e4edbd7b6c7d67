/* md_threads.c: the worker pool of the threaded per-particle loops (md.h, "threads").
 *
 * A system with threads = T > 1 owns a pool of T - 1 POSIX threads, started the first time a
 * threaded loop runs and joined by md_system_free (or restarted when T changes). A task
 * fn(ctx, t, T) is handed over and collected by one barrier: the caller publishes fn and
 * ctx, passes the barrier, runs part 0, and passes the barrier again when every part is done;
 * the workers wait at the same barrier in a loop. Tasks use the same barrier between their
 * phases (md_threads_barrier). A force evaluation needs three barrier passes, each other
 * threaded loop (the integrators' updates, the list's displacement test) two, about 9 per
 * step, so a pass has to cost about a microsecond, not the tens of microseconds of waking a
 * sleeping thread: a waiter spins on the barrier's generation (C11 atomics) for up to
 * MD_SPIN_S = 2 ms before it sleeps on a condition variable, from MD_SPIN_BUSY_S = 50 us on
 * with a sched_yield between polls (on a loaded machine the thread it waits for may be queued
 * on its core: a pure 2 ms spin made two threads 2.7 times slower than the old 70 us spin
 * with one competing busy process, the yield 1.2 times faster). Within a run of steps the workers
 * thus never sleep (the serial gaps, the rebuild's counting sort and history carry included,
 * are shorter); they sleep through long ones (the observers at large N, the end of a run).
 * (A spin of 4000 polls, ~70 us on the 2-core VM, was too short: a part ~70 us late, from
 * an imbalance or a short preemption, made the other sleep, its wake-up (25-80 us on the VM)
 * made it late at the next barrier in turn, and at N = 1e5 a third of all passes then slept:
 * two threads ran at 13-15 ns per particle-step against 9 on one.) With more threads than the
 * cores the process may run on (its CPU affinity, md_cores) a spinning waiter would hold the
 * core of a thread it waits for, so such a pool does not spin. Measured at N = 1e5 on that
 * VM: a hand-off of an empty task (two passes) takes ~ 1.2 us; a spinning waiter leaves the
 * barrier ~ 0.3 us after the last arrival.
 *
 * The splits of the threaded loops are learnt from the parts' measured times (md_split_parts,
 * md_split_before, md_split_learn): they change which thread does which particles, never a
 * result.
 */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include "md.h"

#include <sched.h>

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <unistd.h>

/* How long a waiter polls the barrier's generation before it sleeps (seconds), and for how
 * much of that it polls without yielding its core. */
#define MD_SPIN_S 2e-3
#define MD_SPIN_BUSY_S 5e-5
/* Polls between two reads of the clock while spinning. */
#define MD_SPIN_POLLS 256

/* One spin-wait hint (x86 PAUSE: lets the sibling hyperthread run, saves power). */
static inline void cpu_relax(void)
{
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
    __builtin_ia32_pause();
#endif
}

/* A reusable barrier for `n` threads: the last to arrive resets the count and advances the
 * generation; the others wait for the generation to change. */
typedef struct {
    atomic_uint arrived;
    atomic_uint gen;
    atomic_uint n; /* atomic: lowered while workers wait if a start fails */
    int spin;      /* 1: poll up to MD_SPIN_S before sleeping; 0 with more threads than cores */
    pthread_mutex_t mu;
    pthread_cond_t cv;
} md_barrier;

typedef struct md_pool md_pool;

typedef struct {
    md_pool *pool;
    int t;
} md_worker;

struct md_pool {
    int nt;         /* threads, the caller included; 0 while no workers run */
    md_barrier bar; /* valid while nt > 0 */
    md_task_fn fn;  /* the current task (written by the caller before the start barrier) */
    void *ctx;
    int quit;
    pthread_t *tid;
    md_worker *arg;
    void *scratch; /* md_threads_scratch (kept across restarts of the workers) */
    size_t scratch_bytes;
};

/* Wait at the barrier (every one of its n threads calls this once per round). Memory written
 * by any thread before its call is visible to every thread after the call returns: the
 * arrivals are read-modify-writes of one counter (acq_rel), and the release of the
 * generation (release) is read by the waiters (acquire), or ordered by the mutex. */
static void barrier_wait(md_barrier *b)
{
    const unsigned g = atomic_load_explicit(&b->gen, memory_order_acquire);
    if (atomic_fetch_add_explicit(&b->arrived, 1, memory_order_acq_rel) + 1 ==
        atomic_load_explicit(&b->n, memory_order_acquire)) {
        atomic_store_explicit(&b->arrived, 0, memory_order_relaxed);
        pthread_mutex_lock(&b->mu);
        atomic_store_explicit(&b->gen, g + 1, memory_order_release);
        pthread_cond_broadcast(&b->cv);
        pthread_mutex_unlock(&b->mu);
        return;
    }
    if (b->spin) {
        /* poll; from MD_SPIN_BUSY_S on yield the core between polls (on a loaded machine
         * the thread waited for may be queued behind this one), from MD_SPIN_S on sleep */
        const double t0 = gv_now();
        int yield = 0;
        for (unsigned s = 1;; s++) {
            if (atomic_load_explicit(&b->gen, memory_order_acquire) != g) return;
            cpu_relax();
            if (s % MD_SPIN_POLLS == 0) {
                const double waited = gv_now() - t0;
                if (waited > MD_SPIN_S) break;
                yield = waited > MD_SPIN_BUSY_S;
            }
            if (yield) sched_yield();
        }
    }
    pthread_mutex_lock(&b->mu);
    while (atomic_load_explicit(&b->gen, memory_order_acquire) == g)
        pthread_cond_wait(&b->cv, &b->mu);
    pthread_mutex_unlock(&b->mu);
}

/* A worker: wait for a task, run its part, report at the barrier; until told to quit. */
static void *worker_main(void *arg)
{
    const md_worker *w = arg;
    md_pool *pl = w->pool;
    for (;;) {
        barrier_wait(&pl->bar);
        if (pl->quit) break;
        pl->fn(pl->ctx, w->t, pl->nt);
        barrier_wait(&pl->bar);
    }
    return NULL;
}

/* Stop and join the workers (the pool struct and its scratch stay). */
static void pool_stop(md_pool *pl)
{
    if (pl->nt <= 0) return;
    pl->quit = 1;
    barrier_wait(&pl->bar);
    for (int t = 1; t < pl->nt; t++) pthread_join(pl->tid[t], NULL);
    pthread_mutex_destroy(&pl->bar.mu);
    pthread_cond_destroy(&pl->bar.cv);
    free(pl->tid);
    free(pl->arg);
    pl->tid = NULL;
    pl->arg = NULL;
    pl->nt = 0;
    pl->quit = 0;
}

/* Start nt - 1 workers. 0, or -1 (nothing left running). */
static int pool_start(md_pool *pl, int nt)
{
    pl->tid = calloc((size_t)nt, sizeof *pl->tid);
    pl->arg = calloc((size_t)nt, sizeof *pl->arg);
    if (!pl->tid || !pl->arg) goto fail;
    if (pthread_mutex_init(&pl->bar.mu, NULL)) goto fail;
    if (pthread_cond_init(&pl->bar.cv, NULL)) {
        pthread_mutex_destroy(&pl->bar.mu);
        goto fail;
    }
    atomic_init(&pl->bar.arrived, 0);
    atomic_init(&pl->bar.gen, 0);
    atomic_init(&pl->bar.n, (unsigned)nt);
    pl->bar.spin = nt <= md_cores(); /* no spinning with more threads than cores */
    pl->quit = 0;
    int started = 1;
    for (; started < nt; started++) {
        pl->arg[started] = (md_worker){pl, started};
        if (pthread_create(&pl->tid[started], NULL, worker_main, &pl->arg[started])) break;
    }
    pl->nt = nt;
    if (started == nt) return 0;
    /* some workers run: let exactly those quit (a barrier of the caller and them) */
    atomic_store_explicit(&pl->bar.n, (unsigned)started, memory_order_release);
    pl->nt = started;
    pool_stop(pl);
fail:
    free(pl->tid);
    free(pl->arg);
    pl->tid = NULL;
    pl->arg = NULL;
    pl->nt = 0;
    return -1;
}

/* The pool of sys with workers for sys->threads, or NULL (sys->threads set to 1). */
static md_pool *pool_get(md_system *sys)
{
    if (!sys->pool) {
        sys->pool = calloc(1, sizeof *sys->pool);
        if (!sys->pool) {
            sys->threads = 1;
            return NULL;
        }
    }
    md_pool *pl = sys->pool;
    int nt = sys->threads > MD_THREADS_MAX ? MD_THREADS_MAX : sys->threads;
    if (pl->nt != nt) {
        pool_stop(pl);
        if (pool_start(pl, nt)) {
            sys->threads = 1;
            return NULL;
        }
    }
    return pl;
}

/* See md.h. */
int md_threads_run(md_system *sys, md_task_fn fn, void *ctx)
{
    md_pool *pl = pool_get(sys);
    if (!pl) return -1;
    pl->fn = fn;
    pl->ctx = ctx;
    barrier_wait(&pl->bar);
    fn(ctx, 0, pl->nt);
    barrier_wait(&pl->bar);
    return 0;
}

/* See md.h. */
void md_threads_barrier(md_system *sys)
{
    barrier_wait(&sys->pool->bar);
}

/* See md.h. */
void *md_threads_scratch(md_system *sys, size_t bytes)
{
    md_pool *pl = pool_get(sys);
    if (!pl) return NULL;
    if (bytes > pl->scratch_bytes) {
        size_t nb = pl->scratch_bytes ? pl->scratch_bytes : 4096;
        while (nb < bytes) nb *= 2;
        void *p = realloc(pl->scratch, nb);
        if (!p) return NULL;
        pl->scratch = p;
        pl->scratch_bytes = nb;
    }
    return pl->scratch;
}

/* See md_system.h. */
double md_split_before(const md_split *sp, int nt, int t)
{
    if (sp->nt != nt) return (double)t / nt;
    double acc = 0;
    for (int s = 0; s < t; s++) acc += sp->share[s];
    return acc;
}

/* See md_system.h. */
void md_split_parts(const md_split *sp, size_t n, int nt, size_t lo[])
{
    const size_t blocks = n / 8;
    lo[0] = 0;
    for (int t = 1; t < nt; t++) {
        size_t b = (size_t)(md_split_before(sp, nt, t) * (double)blocks + 0.5);
        if (b > blocks) b = blocks;
        lo[t] = b * 8 < lo[t - 1] ? lo[t - 1] : b * 8;
    }
    lo[nt] = n;
}

/* See md_system.h. */
void md_split_learn(md_split *sp, int nt, const double amount[], const double sec[])
{
    if (nt < 2 || nt > MD_THREADS_MAX) return;
    if (sp->nt != nt) {
        sp->nt = nt;
        for (int t = 0; t < nt; t++) sp->share[t] = 1.0 / nt;
    }
    /* the work per second of each part; a part without work or time keeps its share */
    double speed[MD_THREADS_MAX], sum = 0, sum_share = 0, total = 0;
    for (int t = 0; t < nt; t++) total += amount[t] > 0 ? amount[t] : 0;
    if (!(total > 0)) return;
    for (int t = 0; t < nt; t++) {
        speed[t] = amount[t] > 0 && sec[t] > 0 ? amount[t] / sec[t] : 0;
        if (speed[t] > 0) sum += speed[t], sum_share += sp->share[t];
    }
    if (!(sum > 0) || !(sum_share > 0)) return;
    double norm = 0;
    for (int t = 0; t < nt; t++) {
        if (speed[t] > 0) {
            const double want = sum_share * speed[t] / sum, have = sp->share[t];
            double next = have + 0.2 * (want - have);
            if (next > 1.2 * have) next = 1.2 * have;
            if (next < 0.8 * have) next = 0.8 * have;
            sp->share[t] = next > 0.25 / nt ? next : 0.25 / nt; /* never starved of work */
        }
        norm += sp->share[t];
    }
    for (int t = 0; t < nt; t++) sp->share[t] /= norm;
}

/* See md_system.h. */
int md_cores(void)
{
#ifdef CPU_COUNT
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
#endif
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n >= 1 ? (int)(n > 4096 ? 4096 : n) : 1;
}

/* See md_system.h. */
void md_run_layout(long n, long runs, int avail, int *jobs, int *threads)
{
    if (avail < 1) avail = 1;
    if (runs < 1) runs = 1;
    int best_j = avail < runs ? avail : (int)runs, best_t = 1;
    if (n >= MD_RUN_THREAD_MIN_N) {
        double best = 1e300;
        for (int t = 1; t <= avail && t <= MD_THREADS_MAX; t++) {
            int j = avail / t;
            if (j > runs) j = (int)runs;
            const double speedup = t == 1 ? 1.0 : 0.5 * MD_THREAD_SPEEDUP2 * t;
            const double time = (double)((runs + j - 1) / j) / speedup;
            if (time < best * (1 - 1e-9)) best = time, best_j = j, best_t = t;
        }
    }
    *jobs = best_j;
    *threads = best_t;
}

/* See md.h. */
void md_threads_free(md_system *sys)
{
    if (!sys || !sys->pool) return;
    pool_stop(sys->pool);
    free(sys->pool->scratch);
    free(sys->pool);
    sys->pool = NULL;
}
