/* md_bench.c: throughput of the vibrated phase (ns per particle-step) and its roofline: the
 * time of each phase of the step against the bound that the machine's measured bandwidth and
 * flop rate set for the bytes and flops the phase has to move and do. */
#define _POSIX_C_SOURCE 200809L
#include "md_bench.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "gv_error.h"
#include "gv_opt.h"

/* Bytes of the system's per-particle arrays and neighbour lists (capacities as allocated). */
static double footprint(const md_system *sys)
{
    const md_nlist *nl = &sys->nl;
    const double n = (double)sys->n;
    int arrays = 9 + 2 + 2 + 1; /* state, wall histories, x0/y0, scratch */
    if (sys->gear.px) arrays += 8 + 4;
    return n * (8.0 * arrays + 4 * 4 + 2 * 8 + 4 * 2) /* + id, cell_of, newpos, cell_list,
                                                        start, old_start, bot, top */
           + (double)nl->cap * (4 + 8) + (double)nl->old_cap * (4 + 8) +
           (double)nl->i_cap * (4 + 8) + (double)nl->hit_cap * (4 + 4) +
           (double)nl->cell_cap * 4;
}

/* One more window of `steps` steps with the phase timers on, into *ph. */
static int profile_window(md_system *sys, long steps, md_bench_phases *ph)
{
    memset(ph, 0, sizeof *ph);
    const long c0 = sys->nl.candidates, r0 = sys->nl.rebuilds;
    double entries = 0, hits = 0, bot = 0;
    sys->prof = &ph->prof;
    int rc = GV_OK;
    for (long s = 0; !rc && s < steps; s++) {
        rc = sys->p.integrator->step(sys);
        entries += (double)sys->nl.start[sys->n];
        hits += (double)sys->contacts;
        bot += (double)sys->nl.n_bot;
    }
    sys->prof = NULL;
    if (rc) return rc;
    const double n = (double)sys->n, ns = (double)steps;
    const long rb = sys->nl.rebuilds - r0;
    ph->steps = steps;
    ph->n = (long)sys->n;
    ph->gear = sys->p.integrator == &md_integrator_gear;
    ph->threads = md_threaded(sys) ? sys->threads : 1;
    ph->entries = entries / (ns * n);
    ph->hits = hits / (ns * n);
    ph->bot = bot / (ns * n);
    ph->candidates = rb > 0 ? (double)(sys->nl.candidates - c0) / ((double)rb * n) : 0;
    ph->footprint = footprint(sys);
    struct rusage ru;
    ph->rss = getrusage(RUSAGE_SELF, &ru) == 0 ? 1024.0 * (double)ru.ru_maxrss : 0;
    return GV_OK;
}

/* See md_bench.h. */
int md_bench_case(const md_params *base, long n, double width, const md_integrator_type *integ,
                  long relax_steps, long steps, int repeats, const md_thread_list *tl,
                  double *ns_median, double *steps_per_rebuild, double *bytes,
                  md_bench_phases *phases)
{
    md_params p = *base;
    const int nc = tl->n;
    int tmax = 1;
    for (int c = 0; c < nc; c++)
        if (tl->v[c] > tmax) tmax = tl->v[c];
    p.n = n;
    p.width = width;
    p.integrator = integ;
    int rc = md_params_validate(&p);
    if (rc) return rc;
    double *ns = calloc((size_t)repeats * (size_t)nc, sizeof *ns);
    md_system *sys = md_system_alloc(&p);
    if (!ns || !sys) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory in the benchmark");
        goto done;
    }
    sys->threads = tmax;
    rc = md_system_insert(sys, md_run_seed(p.seed, 0));
    if (!rc) rc = integ->init(sys);
    for (long s = 0; !rc && s < relax_steps; s++) rc = integ->step(sys);
    if (rc) goto done;
    md_system_start_vibration(sys);
    /* one period unmeasured so the timed window is the vibrated state */
    long warm = (long)(1.0 / (p.freq * p.dt));
    for (long s = 0; !rc && s < warm; s++) rc = integ->step(sys);
    long rb0 = sys->nl.rebuilds, st0 = sys->steps;
    for (int k = 0; !rc && k < repeats; k++)
        for (int c = 0; !rc && c < nc; c++) {
            sys->threads = tl->v[c];
            double t0 = gv_now();
            for (long s = 0; !rc && s < steps; s++) rc = integ->step(sys);
            ns[c * repeats + k] = 1e9 * (gv_now() - t0) / ((double)steps * (double)n);
        }
    if (!rc) {
        for (int c = 0; c < nc; c++) ns_median[c] = gv_median(ns + c * repeats, (size_t)repeats);
        *steps_per_rebuild = (double)(sys->steps - st0) / (double)(sys->nl.rebuilds - rb0 + 1);
        *bytes = footprint(sys);
    }
    for (int c = 0; !rc && phases && c < nc; c++) {
        sys->threads = tl->v[c];
        rc = profile_window(sys, steps, &phases[c]);
    }
done:
    md_system_free(sys);
    free(ns);
    return rc;
}

/* See md_bench.h. */
int md_thread_list_parse(md_thread_list *tl, const char *name, const char *text)
{
    char buf[256];
    if (strlen(text) >= sizeof buf)
        return GV_FAIL(GV_EINVAL, "%s = '%.40s...': too long", name, gv_esc(text));
    snprintf(buf, sizeof buf, "%s", text);
    tl->n = 0;
    char *s = buf;
    for (;;) {
        char *comma = strchr(s, ',');
        if (comma) *comma = '\0';
        double v;
        if (tl->n == MD_BENCH_MAX_THREAD_COUNTS)
            return GV_FAIL(GV_EINVAL, "%s = '%s': at most %d thread counts", name, gv_esc(text),
                           MD_BENCH_MAX_THREAD_COUNTS);
        if (gv_opt_number(name, s, &v) || v != (double)(long)v || v < 1 || v > MD_THREADS_MAX)
            return GV_FAIL(GV_EINVAL,
                           "%s = '%s': expected T or T,T,... with each an integer in [1, %d]",
                           name, gv_esc(text), MD_THREADS_MAX);
        tl->v[tl->n++] = (int)v;
        if (!comma) break;
        s = comma + 1;
    }
    return GV_OK;
}

/* See md_bench.h. */
int md_bench_checkpoint(const md_params *base, long n, double width,
                        const md_integrator_type *integ, long relax_steps, int repeats,
                        const char *ckpt_path, double *ms_median, double *bytes)
{
    md_params p = *base;
    p.n = n;
    p.width = width;
    p.integrator = integ;
    int rc = md_params_validate(&p);
    if (rc) return rc;
    md_observer ob;
    memset(&ob, 0, sizeof ob);
    double *ms = calloc((size_t)repeats, sizeof *ms);
    md_system *sys = md_system_alloc(&p);
    if (!ms || !sys) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory in the benchmark");
        goto done;
    }
    rc = md_observer_init(&ob, &p);
    if (!rc) rc = md_system_insert(sys, md_run_seed(p.seed, 0));
    if (!rc) rc = integ->init(sys);
    for (long s = 0; !rc && s < relax_steps; s++) rc = integ->step(sys);
    if (rc) goto done;
    md_system_start_vibration(sys);
    long warm = (long)(1.0 / (p.freq * p.dt));
    for (long s = 0; !rc && s < warm; s++) rc = integ->step(sys);
    md_run_state st;
    memset(&st, 0, sizeof st);
    st.phase = MD_PHASE_MEASURE;
    for (int k = 0; !rc && k < repeats; k++) {
        double t0 = gv_now();
        rc = md_checkpoint_save(ckpt_path, &p, md_run_seed(p.seed, 0), sys, &st, &ob);
        ms[k] = 1e3 * (gv_now() - t0);
    }
    if (!rc) {
        FILE *f = fopen(ckpt_path, "rb");
        long sz = -1;
        if (f && fseek(f, 0, SEEK_END) == 0) sz = ftell(f);
        if (f) fclose(f);
        *bytes = (double)sz;
        *ms_median = gv_median(ms, (size_t)repeats);
    }
    remove(ckpt_path);
done:
    md_observer_free(&ob);
    md_system_free(sys);
    free(ms);
    return rc;
}

/* ---- the roofline ---- */

/* a[i] = b[i] + s c[i]: STREAM's triad. */
MD_HOT __attribute__((noinline)) static void triad(size_t m, double *restrict a,
                                                   const double *restrict b,
                                                   const double *restrict c, double s)
{
    for (size_t i = 0; i < m; i++) a[i] = b[i] + s * c[i];
}

enum { STREAM_CHUNKS = 7 };

/* The threads of one triad measurement: the caller opens round k by setting `round` to k + 1
 * and every thread counts itself into `done` when its passes of the round are finished;
 * round = -1 tells the threads to quit (also when not all of them could be started). */
typedef struct {
    atomic_int round, done;
    size_t m;
    long reps;
} stream_ctl;

/* One thread's arrays (first touched by that thread) and its passes over them. */
typedef struct {
    stream_ctl *ctl;
    double *a, *b, *c;
    int ok;
} stream_arg;

static void stream_alloc(stream_arg *sa)
{
    const size_t m = sa->ctl->m;
    sa->a = malloc(m * sizeof *sa->a), sa->b = malloc(m * sizeof *sa->b),
    sa->c = malloc(m * sizeof *sa->c);
    sa->ok = sa->a && sa->b && sa->c;
    if (sa->ok)
        for (size_t i = 0; i < m; i++) sa->a[i] = 0, sa->b[i] = 1, sa->c[i] = 2;
}

static void stream_passes(stream_arg *sa)
{
    for (long r = 0; sa->ok && r < sa->ctl->reps; r++)
        triad(sa->ctl->m, sa->a, sa->b, sa->c, 1.0 + 1e-9 * (double)r);
}

static void stream_release(stream_arg *sa)
{
    free(sa->a);
    free(sa->b);
    free(sa->c);
}

static void *stream_thread(void *arg)
{
    stream_arg *sa = arg;
    stream_alloc(sa);
    atomic_fetch_add(&sa->ctl->done, 1);
    for (int seen = 0;;) {
        const int r = atomic_load(&sa->ctl->round);
        if (r < 0) break;
        if (r == seen) continue;
        seen = r;
        stream_passes(sa);
        atomic_fetch_add(&sa->ctl->done, 1);
    }
    stream_release(sa);
    return NULL;
}

/* See md_bench.h. */
double md_bench_stream(double bytes, int threads)
{
    if (threads < 1) threads = 1;
    if (threads > MD_THREADS_MAX) threads = MD_THREADS_MAX;
    stream_ctl ctl;
    ctl.m = (size_t)(bytes / (24.0 * threads));
    if (ctl.m < 512) ctl.m = 512;
    ctl.reps = (long)(2e7 / (double)ctl.m);
    if (ctl.reps < 1) ctl.reps = 1;
    atomic_init(&ctl.round, 0);
    atomic_init(&ctl.done, 0);
    stream_arg sa[MD_THREADS_MAX];
    pthread_t tid[MD_THREADS_MAX];
    for (int t = 0; t < threads; t++) sa[t] = (stream_arg){&ctl, NULL, NULL, NULL, 0};
    int started = 1;
    for (; started < threads; started++)
        if (pthread_create(&tid[started], NULL, stream_thread, &sa[started])) break;
    double best = 0;
    stream_alloc(&sa[0]);
    int ok = started == threads && sa[0].ok;
    while (ok && atomic_load(&ctl.done) < threads - 1) continue; /* all allocated */
    for (int ch = 0; ok && ch < STREAM_CHUNKS; ch++) {
        atomic_store(&ctl.done, 0);
        const double t0 = gv_now();
        atomic_store(&ctl.round, ch + 1);
        stream_passes(&sa[0]);
        while (atomic_load(&ctl.done) < threads - 1) continue;
        const double dt = gv_now() - t0;
        const double gbs = 24.0 * (double)ctl.m * (double)ctl.reps * threads / dt / 1e9;
        if (dt > 0 && gbs > best) best = gbs;
    }
    atomic_store(&ctl.round, -1);
    for (int t = 1; t < started; t++) {
        pthread_join(tid[t], NULL);
        if (!sa[t].ok) best = 0;
    }
    stream_release(&sa[0]);
    return ok ? best : 0;
}

/* v[i] = v[i] a + b over 256 doubles (2 KB, in L1), `reps` times: 2 flops per element. */
MD_HOT __attribute__((noinline)) static void muladd(double *restrict v, long reps, double a,
                                                    double b)
{
    for (long r = 0; r < reps; r++)
        for (int i = 0; i < 256; i++) v[i] = v[i] * a + b;
}

/* See md_bench.h. */
double md_bench_peak_gflops(void)
{
    double v[256], best = 0;
    for (int i = 0; i < 256; i++) v[i] = i;
    const long reps = 100000;
    for (int k = 0; k < 5; k++) {
        const double t0 = gv_now();
        muladd(v, reps, 0.999999, 1e-6);
        const double dt = gv_now() - t0;
        if (dt > 0 && 512.0 * reps / dt / 1e9 > best) best = 512.0 * reps / dt / 1e9;
    }
    return v[7] == v[7] ? best : 0; /* v is read: the kernel cannot be dropped */
}

/* The traffic model of one phase: bytes and flops per particle and call. */
typedef struct {
    const char *name;
    double bytes, flops;
    double ws; /* bytes per particle of the largest single loop of the phase (its working set) */
} phase_model;

/* Bytes and flops per particle of one call of each phase, counted from the loops of
 * md_force.c, md_integrator.c and md_neighbor.c: every array element a pass touches counted
 * once (8-byte doubles, 4-byte indices; gathered neighbours that the same pass already brought
 * in are not counted again; no write-allocate, as STREAM counts). E entries, H contacts, B
 * bottom-plate candidates and C rebuild candidates per particle. */
static void phase_models(const md_bench_phases *ph, phase_model pm[MD_PH_N])
{
    const double E = ph->entries, H = ph->hits, B = ph->bot, C = ph->candidates;
    /* force: fx, fy written and m read (24); x, y (16); per entry i, j, (r_i + r_j)^2 and its
     * flag written and read (18), 8 flops; per contact the hit, ds read and written, fx, fy of
     * j read and written, the six arrays of j (x, y, vx, vy, r, m), the live list (108), ~50
     * flops with a sqrt and a division; per plate candidate y, r, vx, vy, m, ds, fx, fy (80),
     * ~15 flops */
    pm[MD_PH_FORCE] = (phase_model){"force", 24 + 16 + 18 * E + 108 * H + 80 * B,
                                    1 + 8 * E + 50 * H + 15 * B, 16 + 18 * E};
    /* Gear, per coordinate: q_p, v_p, q2..q5, f, 1/m read, q, v, q_p, v_p, q2..q5 written
     * (128), 42 flops; the y pass also does the displacement test (x_p, x0, y0: 24, 8 flops).
     * Verlet: kick and drift (q, v, f, 1/m read, v, q written: 48 and 5 flops per
     * coordinate; the y pass's displacement test 24 and 8), closing kick (vx, vy, fx, fy,
     * 1/m read, vx, vy written: 56, 6 flops); two calls a step */
    pm[MD_PH_INTEGRATE] = ph->gear ? (phase_model){"gear corrector + disp. test", 280, 92, 152}
                                   : (phase_model){"verlet kicks + disp. test", 88, 12, 72};
    /* displacement test on its own (after an initialisation): x, y, x0, y0 (32), 8 flops */
    pm[MD_PH_MOVED] = (phase_model){"displacement test", 32, 8, 32};
    /* rebuild, binning: wrap and check x, y, vx, vy, x written (40); cell of each (x, y read
     * again, cell written, count: 24); order and new position (8); the permutation of every
     * per-particle array (read, written, order read: 20 each; Gear 23 arrays, Verlet 11) and
     * of the ids (12); ~6 flops */
    pm[MD_PH_BIN] = (phase_model){"rebuild: cells, reorder",
                                  40 + 24 + 8 + 20 * (ph->gear ? 23 : 11) + 12, 6, 40};
    /* rebuild, pair search: x, y, r (24), start (8), the kept entries written (i, j, ds,
     * (r_i + r_j)^2: 24 each); ~11 flops per candidate */
    pm[MD_PH_LIST] = (phase_model){"rebuild: pair search", 24 + 8 + 24 * E, 11 * C, 32 + 24 * E};
    /* rebuild, history and plates: old start and ds (8 + 8 per entry); y, r, x read, x0, y0
     * and the wall histories written (56); ~4 flops */
    pm[MD_PH_CARRY] = (phase_model){"rebuild: history, plates", 8 + 8 * E + 56, 4, 56};
}

/* See md_bench.h. */
void md_bench_ladder(FILE *out, int threads)
{
    static const double size[5] = {32e3, 256e3, 4e6, 64e6, 512e6};
    fprintf(out, "# machine: triad GB/s on %d thread(s):", threads);
    for (int k = 0; k < 5; k++)
        fprintf(out, " %.4g MB %.4g%s", size[k] / 1e6, md_bench_stream(size[k], threads),
                k < 4 ? "," : ";");
    fprintf(out, " vector mul+add %.4g GFLOP/s a thread\n", md_bench_peak_gflops());
}

/* See md_bench.h. */
void md_bench_roofline(FILE *out, const md_bench_phases *ph)
{
    phase_model pm[MD_PH_N];
    phase_models(ph, pm);
    const double gflops = md_bench_peak_gflops() * ph->threads;
    const double ps = (double)ph->steps * (double)ph->n; /* particle-steps of the window */
    double tot_ns = 0, tot_b = 0, tot_f = 0, tot_bound = 0;
    fprintf(out,
            "# roofline N=%ld integrator=%s threads=%d steps=%ld entries/particle=%.3f "
            "contacts/particle=%.4f plate/particle=%.3f candidates/particle/rebuild=%.2f "
            "footprint_MB=%.3g bytes/particle=%.0f peak_rss_MB=%.4g\n",
            ph->n, ph->gear ? "gear" : "verlet", ph->threads, ph->steps, ph->entries, ph->hits,
            ph->bot, ph->candidates, ph->footprint / 1e6, ph->footprint / (double)ph->n,
            ph->rss / 1e6);
    fprintf(out, "# bound_ns = max(bytes / B, flops / F): B the triad on %d thread(s) over the "
                 "phase's working set (ws: its largest loop's bytes), F = %.4g GFLOP/s\n",
            ph->threads, gflops);
    fprintf(out, "%-26s %8s %7s %8s %8s %8s %7s %7s %8s %8s %8s\n", "phase", "calls/st",
            "ns/p-s", "B/p-s", "flop/p-s", "ws_MB", "GB/s", "GFLOP/s", "B_GB/s", "bound_ns",
            "of_bound");
    for (int k = 0; k < MD_PH_N; k++) {
        const double per = (double)ph->prof.calls[k] / (double)ph->steps; /* calls per step */
        const double ns = 1e9 * ph->prof.sec[k] / ps;
        const double b = pm[k].bytes * per, f = pm[k].flops * per;
        const double ws = pm[k].ws * (double)ph->n;
        const double bw = md_bench_stream(ws, ph->threads);
        const double bound_b = bw > 0 ? b / bw : 0, bound_f = gflops > 0 ? f / gflops : 0;
        const double bound = bound_b > bound_f ? bound_b : bound_f;
        tot_ns += ns, tot_b += b, tot_f += f, tot_bound += bound;
        fprintf(out, "%-26s %8.4f %7.3f %8.1f %8.2f %8.3g %7.1f %7.2f %8.1f %8.3f %7.1f%%\n",
                pm[k].name, per, ns, b, f, ws / 1e6, ns > 0 ? b / ns : 0, ns > 0 ? f / ns : 0, bw,
                bound, ns > 0 ? 100 * bound / ns : 0);
    }
    fprintf(out, "%-26s %8s %7.3f %8.1f %8.2f %8s %7.1f %7.2f %8s %8.3f %7.1f%%\n",
            "step (phases)", "", tot_ns, tot_b, tot_f, "", tot_ns > 0 ? tot_b / tot_ns : 0,
            tot_ns > 0 ? tot_f / tot_ns : 0, "", tot_bound,
            tot_ns > 0 ? 100 * tot_bound / tot_ns : 0);
}
