/* md_protocol.c: the paper's protocol (Sec. 2.2): random insertion, relaxation with fixed
 * plates, an unmeasured transient of vibration, then a measured window with sampling, repeated
 * over independent runs. */
#include "md.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>

#include "gv_error.h"
#include "gv_output.h"
#include "gv_util.h"

/* Mean and standard error of the finite entries of v (gv_mean_sem_finite). */
void md_mean_sem_finite(const double *v, size_t n, double *mean, double *sem)
{
    gv_mean_sem_finite(v, n, mean, sem);
}

/* Free the arrays of one run's result. */
void md_run_result_profiles(md_run_result *r, double **out[MD_RUN_NFIELD])
{
    double **a[MD_RUN_NFIELD] = {&r->rho,   &r->vx,   &r->vy,   &r->T,      &r->T_snap,
                                 &r->T_int, &r->rho_p, &r->vx_p, &r->vy_p, &r->T_p,
                                 &r->T_snap_p, &r->T_int_p};
    memcpy(out, a, sizeof a);
}

/* See md.h. */
void md_run_result_free(md_run_result *r)
{
    double **a[MD_RUN_NFIELD];
    md_run_result_profiles(r, a);
    for (int k = 0; k < MD_RUN_NFIELD; k++) free(*a[k]);
    free(r->obs);
    md_dump_delete(r->dump);
    memset(r, 0, sizeof *r);
}

/* See md_observe.h. */
int md_run_result_alloc(md_run_result *r, const md_params *p, size_t ncell)
{
    double **a[MD_RUN_NFIELD];
    md_run_result_profiles(r, a);
    int bad = 0;
    for (int k = 0; k < MD_RUN_NFIELD; k++) bad |= !(*a[k] = calloc(ncell ? ncell : 1, sizeof(double)));
    r->dims = md_obs_dims_of(p, ncell);
    bad |= !(r->obs = calloc(md_obs_len(r->dims), sizeof(double)));
    if (!bad) return GV_OK;
    md_run_result_free(r);
    return GV_FAIL(GV_ENOMEM, "out of memory for the profiles");
}

/* ---- stop requests ---- */

/* A lock-free atomic: stored by the handler, read by every run's thread. */
static atomic_int stop_sig;

int md_stop_signal(void)
{
    return atomic_load(&stop_sig);
}

void md_stop_request(int sig)
{
    atomic_store(&stop_sig, sig);
}

/* The handler: record the first stop signal (a later one, while the runs write their
 * checkpoints, changes nothing: the exit status is the first's); the runs see it between
 * steps. */
static void stop_handler(int sig)
{
    int none = 0;
    atomic_compare_exchange_strong(&stop_sig, &none, sig);
}

void md_stop_install(int install)
{
    if (install) { /* sigaction: a second signal while the checkpoint is written is held
                      and recorded, never the default action that would end md inside it */
        gv_on_stop_signals(stop_handler);
    } else {
        gv_output_install_signal_cleanup();
    }
}

/* See md.h. */
int md_run_control_env(md_run_control *ctl)
{
    ctl->kill_phase = -1;
    ctl->kill_step = 0;
    ctl->kill_run = -1;
    const char *e = getenv("GV_MD_KILL_AT");
    if (!e || !*e) return GV_OK;
    static const char *const names[4] = {"relax", "settle", "transient", "measure"};
    char ph[16];
    long step = 0, run = -1;
    int got = sscanf(e, "%15[a-z]:%ld:%ld", ph, &step, &run);
    int k = -1;
    for (int i = 0; got >= 2 && i < 4; i++)
        if (!strcmp(ph, names[i])) k = i;
    if (k < 0 || step < 0)
        return GV_FAIL(GV_EINVAL,
                       "GV_MD_KILL_AT = '%s': expected PHASE:STEP[:RUN] with PHASE "
                       "relax|settle|transient|measure (a test hook)",
                       e);
    ctl->kill_phase = k;
    ctl->kill_step = step;
    ctl->kill_run = got == 3 ? run : -1;
    return GV_OK;
}

/* Everything one run carries between steps, for checkpoints. */
typedef struct {
    const md_params *p;
    uint64_t seed;
    md_system *sys;
    md_observer *ob;
    md_run_state *st;
    const md_run_control *ctl;
    double last_ckpt; /* gv_now() of the last checkpoint (or of the start) */
    long reported;    /* steps already added to ctl->steps_done */
    long n_tr;        /* steps of the transient */
    long next_dump;   /* measurement step of the next particle frame (-1: none) */
} run_ctx;

/* Steps between looks at the clock and the stop flags. */
#define POLL_EVERY 256

static int checkpoint(run_ctx *c)
{
    if (!c->ctl || !c->ctl->ckpt_path) return GV_OK;
    if (c->ctl->prepare) {
        int rc = c->ctl->prepare(c->ctl->prepare_arg);
        if (rc) return rc;
    }
    int rc = md_checkpoint_save(c->ctl->ckpt_path, c->p, c->seed, c->sys, c->st, c->ob);
    c->last_ckpt = gv_now();
    return rc;
}

/* Between steps: progress, stop requests, periodic checkpoints, the kill hook. */
static int poll_control(run_ctx *c)
{
    const md_run_control *ctl = c->ctl;
    if (!ctl) return GV_OK;
    if (ctl->steps_done) {
        *ctl->steps_done += c->sys->steps - c->reported;
        c->reported = c->sys->steps;
    }
    if (ctl->cancel && *ctl->cancel) return GV_FAIL(GV_ESTOPPED, "cancelled");
    int sig = md_stop_signal();
    if (sig) {
        int rc = checkpoint(c);
        if (rc) return rc;
        return GV_FAIL(GV_ESTOPPED, "stopped by signal %d%s", sig,
                       ctl->ckpt_path ? " after writing a checkpoint" : "");
    }
    if (ctl->kill_phase == c->st->phase && c->st->phase_step >= ctl->kill_step &&
        (ctl->kill_run < 0 || ctl->kill_run == ctl->run_index)) {
        int rc = checkpoint(c);
        if (rc) return rc;
        fprintf(stderr, "md: GV_MD_KILL_AT: checkpoint written at phase %d step %ld; killing\n",
                c->st->phase, c->st->phase_step);
        fflush(stderr);
        raise(SIGKILL);
    }
    if (ctl->ckpt_path && ctl->interval > 0 && gv_now() - c->last_ckpt >= ctl->interval &&
        checkpoint(c) != GV_OK) {
        /* a periodic checkpoint is insurance: its failure (a full disk) is reported and the
         * run goes on (the previous checkpoint stays; the next try is an interval later) */
        fprintf(stderr, "md: warning: run %ld: periodic checkpoint not written (%s); the run goes "
                        "on\n", ctl->run_index, gv_esc(gv_errmsg()));
    }
    return GV_OK;
}

/* The measurement step of the next frame of the dump (-1: none, or all taken). */
static long next_dump_step(const run_ctx *c)
{
    const md_dump *d = c->ob->dump;
    if (!d || d->nframes >= d->cap) return -1;
    return md_dump_step(c->p, d->nframes) - c->n_tr;
}

/* Take the particle frame due at this step, and note when the next is due. */
static void dump_frame(run_ctx *c)
{
    md_dump_capture(c->ob->dump, c->sys, c->ob->cls);
    c->next_dump = next_dump_step(c);
}

/* Take the steps of the current phase from st->phase_step + 1 to `steps`; sample every
 * sample_interval-th step of the phase into ob when `sample` (the step count within the
 * phase, not the time, decides, so a resumed run samples the same steps). */
static int advance(run_ctx *c, long steps, int sample)
{
    md_system *sys = c->sys;
    const md_integrator_type *integ = sys->p.integrator;
    const long every = sys->p.sample_interval;
    for (long s = c->st->phase_step + 1; s <= steps; s++) {
        int rc = integ->step(sys);
        if (rc) return rc;
        if (sample) { /* the plate's power every step: its contacts last ~9 steps */
            c->ob->sum_power += md_plate_power(sys);
            c->ob->power_steps++;
            if (s % every == 0) md_observer_sample(c->ob, sys);
        }
        if (s == c->next_dump) dump_frame(c);
        c->st->phase_step = s;
        if (s % POLL_EVERY == 0) {
            rc = poll_control(c);
            if (rc) return rc;
        }
    }
    return GV_OK;
}

/* The system a run starts from: its checkpoint when resuming (looked up without opening it:
 * a FIFO put there would block an open; md_checkpoint_load refuses anything but a regular
 * file), else inserted at random and relaxed from the relaxation phase on. */
static int start_system(const md_params *p, uint64_t seed, const md_run_control *ctl,
                        md_system **sys, md_run_state *st, md_observer *ob)
{
    if (ctl && ctl->resume && ctl->ckpt_path && access(ctl->ckpt_path, F_OK) == 0)
        return md_checkpoint_load(ctl->ckpt_path, p, seed, sys, st, ob);
    if (!(*sys = md_system_alloc(p))) return GV_ENOMEM;
    int rc = md_system_insert(*sys, seed);
    if (!rc) rc = p->integrator->init(*sys);
    st->phase = MD_PHASE_RELAX;
    return rc;
}

/* The settling phase, one chunk per call: relax on in chunks until y_cm has moved less than
 * relax_tol over each of two consecutive chunks (one quiet chunk could be the turning point of
 * a collective bounce), up to relax_max_steps; then note the rest state and start the
 * vibration. From the random insertion the nearly elastic pile takes longer to settle than
 * the paper's fixed 1e5 steps, and that bias would enter y_exp = y_cm_vib - y_cm_rest directly
 * (measured: md/README.md, "Protocol"). */
static int settle_chunk(run_ctx *c, long chunk)
{
    const md_params *p = c->p;
    md_run_state *st = c->st;
    md_system *sys = c->sys;
    if (p->relax_tol > 0 && st->relax_steps + chunk <= p->relax_max_steps) {
        int rc = advance(c, chunk, 0);
        if (rc) return rc;
        st->relax_steps += chunk;
        st->phase_step = 0;
        double y = md_ycm(sys);
        st->quiet = fabs(y - st->y_before) < p->relax_tol ? st->quiet + 1 : 0;
        st->y_before = y;
        if (st->quiet == 2) st->relax_settled = 1;
        if (st->quiet < 2) return GV_OK; /* next chunk */
    }
    st->y_cm_rest = md_ycm(sys);
    st->y_cm_area_rest = md_ycm_area(sys);
    st->y_center_rest = md_ycenter(sys, c->ob->yscratch);
    double v2 = 0;
    for (size_t i = 0; i < sys->n; i++) v2 += sys->vx[i] * sys->vx[i] + sys->vy[i] * sys->vy[i];
    st->v_rms_rest = sqrt(v2 / (double)sys->n);
    md_system_start_vibration(sys);
    st->phase = MD_PHASE_TRANSIENT;
    return GV_OK;
}

/* The protocol's phases from the current one to the end (md_phase). */
static int run_phases(run_ctx *c)
{
    const md_params *p = c->p;
    md_run_state *st = c->st;
    const long n_tr = md_cycle_steps(p, p->transient_cycles);
    const long n_me = md_cycle_steps(p, p->measure_cycles);
    const long chunk = md_relax_chunk(p);
    int rc = GV_OK;
    while (!rc && st->phase != MD_PHASE_DONE) {
        switch (st->phase) {
        case MD_PHASE_RELAX: /* fixed plates for relax_steps; then settling, if asked for */
            if ((rc = advance(c, p->relax_steps, 0)) != GV_OK) break;
            st->relax_steps = p->relax_steps;
            st->relax_settled = 1;
            st->phase_step = 0;
            st->phase = MD_PHASE_SETTLE;
            if (p->relax_tol > 0) {
                st->relax_settled = 0;
                st->y_before = md_ycm(c->sys);
            }
            break;
        case MD_PHASE_SETTLE:
            rc = settle_chunk(c, chunk);
            break;
        case MD_PHASE_TRANSIENT:
            if ((rc = advance(c, n_tr, 0)) != GV_OK) break;
            st->phase_step = 0;
            st->phase = MD_PHASE_MEASURE;
            break;
        case MD_PHASE_MEASURE:
            c->next_dump = next_dump_step(c);
            if (st->phase_step == 0 && c->next_dump == 0) dump_frame(c); /* the window's start */
            if ((rc = advance(c, n_me, 1)) != GV_OK) break;
            st->phase_step = 0;
            st->phase = MD_PHASE_DONE;
            break;
        default:
            rc = GV_FAIL(GV_EINTERNAL, "run in unknown phase %d", st->phase);
        }
    }
    if (!rc && c->ob->dump && c->ob->dump->nframes != c->ob->dump->cap)
        rc = GV_FAIL(GV_EINTERNAL, "the dump took %zu of its %zu frames",
                     c->ob->dump->nframes, c->ob->dump->cap);
    if (!rc && c->ob->samples < 1)
        rc = GV_FAIL(GV_EINVAL,
                     "measure_cycles = %g gives %ld steps, fewer than sample_interval = %ld: "
                     "no sample taken",
                     p->measure_cycles, n_me, p->sample_interval);
    return rc;
}

/* The finished run's result from its observer and state. */
static void collect(const run_ctx *c, md_run_result *out, double t0)
{
    const md_params *p = c->p;
    const md_observer *ob = c->ob;
    const md_run_state *st = c->st;
    double ns = (double)ob->samples;
    md_observer_fields(ob, p, MD_FRAME_LAB, out->rho, out->vx, out->vy, out->T, out->T_snap,
                       out->T_int);
    md_observer_fields(ob, p, MD_FRAME_PLATE, out->rho_p, out->vx_p, out->vy_p, out->T_p,
                       out->T_snap_p, out->T_int_p);
    out->relax_steps = st->relax_steps;
    out->relax_settled = st->relax_settled;
    md_observer_phase(ob, p, out);
    out->y_cm_rest = st->y_cm_rest;
    out->y_cm_area_rest = st->y_cm_area_rest;
    out->y_cm_area_vib = ob->sum_ycma / ns;
    out->plate_power = ob->power_steps ? ob->sum_power / (double)ob->power_steps / p->width : NAN;
    out->y_center_rest = st->y_center_rest;
    out->v_rms_rest = st->v_rms_rest;
    out->y_cm_vib = ob->sum_ycm / ns;
    out->y_center_vib = ob->sum_ycenter / ns;
    out->np_over_n = ob->sum_contacts / ns / (double)p->n;
    out->outside_fraction = (double)ob->lab.outside / (ns * (double)p->n);
    out->steps = c->sys->steps;
    out->rebuilds = c->sys->nl.rebuilds;
    out->wall_seconds = gv_now() - t0;
}

/* The particle frames of a run that takes them (ctl->dump), before its checkpoint is read. */
static int start_dump(const md_params *p, const md_run_control *ctl, md_observer *ob)
{
    if (!ctl || !ctl->dump || p->dump_every <= 0) return GV_OK;
    return (ob->dump = md_dump_new(p)) ? GV_OK : GV_ENOMEM;
}

/* See md_run.h. The phases follow the paper's protocol; the fields follow the definitions in
 * md_observe.c (rho 0 in empty cells, velocities and temperatures NaN there). */
int md_protocol_exec(const md_params *p, uint64_t seed, md_run_result *out, size_t ncell,
                     const md_run_control *ctl)
{
    memset(out, 0, sizeof *out);
    md_observer ob;
    memset(&ob, 0, sizeof ob);
    md_run_state st;
    memset(&st, 0, sizeof st);
    double t0 = gv_now();
    md_system *sys = NULL;
    int rc = md_run_result_alloc(out, p, ncell);
    if (!rc) rc = md_observer_init(&ob, p);
    if (!rc && ob.ncell != ncell)
        rc = GV_FAIL(GV_EINTERNAL, "observer has %zu cells, expected %zu", ob.ncell, ncell);
    if (!rc) rc = start_dump(p, ctl, &ob);
    if (!rc) rc = start_system(p, seed, ctl, &sys, &st, &ob);
    if (!rc) rc = md_observer_classes(&ob, sys);
    if (!rc) {
        if (ctl && ctl->threads > 1)
            sys->threads = ctl->threads > MD_THREADS_MAX ? MD_THREADS_MAX : ctl->threads;
        run_ctx c = {p, seed, sys, &ob, &st, ctl, t0, sys->steps,
                     md_cycle_steps(p, p->transient_cycles), -1};
        rc = run_phases(&c);
        if (!rc) {
            if (ctl && ctl->steps_done) *ctl->steps_done += sys->steps - c.reported;
            collect(&c, out, t0);
            out->dump = ob.dump; /* the frames go with the result */
            ob.dump = NULL;
        }
    }
    md_observer_free(&ob);
    md_system_free(sys);
    if (rc) md_run_result_free(out);
    return rc;
}

/* See md.h. */
int md_protocol_single(const md_params *p, uint64_t seed, md_run_result *out, size_t ncell)
{
    return md_protocol_exec(p, seed, out, ncell, NULL);
}

/* See md.h. */
int md_protocol_run(const md_params *p, md_result *res, gv_progress *progress)
{
    memset(res, 0, sizeof *res);
    int rc = md_params_validate(p);
    if (rc) return rc;
    rc = md_result_alloc(res, p);
    if (rc) return rc;
    double per_run = (double)p->relax_steps + (double)md_cycle_steps(p, p->transient_cycles) +
                     (double)md_cycle_steps(p, p->measure_cycles);
    if (progress) gv_progress_start(progress, "md run", per_run * (double)p->runs);
    for (long k = 0; k < p->runs; k++) {
        rc = md_protocol_single(p, md_run_seed(p->seed, k), &res->run[k], res->ncell);
        if (rc) goto fail;
        if (progress) gv_progress_update(progress, per_run * (double)(k + 1));
    }
    md_result_tally(res);
    if (progress) gv_progress_finish(progress);
    return GV_OK;
fail:
    if (progress) gv_progress_finish(progress);
    md_result_free(res);
    return rc;
}

/* See md.h. */
int md_result_alloc(md_result *res, const md_params *p)
{
    memset(res, 0, sizeof *res);
    res->p = *p;
    res->ncell = md_observer_ncell(p, &res->k_first);
    res->run = calloc((size_t)p->runs, sizeof *res->run);
    if (!res->run) return GV_FAIL(GV_ENOMEM, "out of memory for %ld runs", p->runs);
    return GV_OK;
}

/* See md.h. */
void md_result_tally(md_result *res)
{
    res->runs = res->p.runs;
    res->steps = 0;
    res->wall_seconds = 0;
    for (long k = 0; k < res->runs; k++) {
        res->steps += res->run[k].steps;
        res->wall_seconds += res->run[k].wall_seconds;
    }
}

/* See md.h. */
long md_result_unsettled(const md_result *res)
{
    long k = 0;
    for (long r = 0; r < res->runs; r++) k += !res->run[r].relax_settled;
    return k;
}

/* Free the per-run arrays of res (safe when nothing was allocated). */
void md_result_free(md_result *res)
{
    if (!res->run) return;
    for (long k = 0; k < res->p.runs; k++) md_run_result_free(&res->run[k]);
    free(res->run);
    res->run = NULL;
    res->runs = 0;
}
