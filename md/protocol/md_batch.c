/* md_batch.c: the runs of one or many points on worker threads, with checkpoints (see
 * md_batch.h). */
#define _POSIX_C_SOURCE 200809L
#include "md_batch.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "gv_error.h"
#include "gv_output.h"

/* One task: run k of point `pt`. */
typedef struct {
    size_t pt;
    long k;
    volatile long steps; /* progress of this task, written by its worker only */
} task;

typedef struct {
    md_batch *b;
    task *tasks;
    size_t ntasks, next; /* next task to hand out */
    size_t running;      /* workers still running */
    int first_rc;        /* first failure (fail_fast) or stop */
    volatile int cancel;
    pthread_mutex_t lock;
    pthread_cond_t idle; /* a worker finished */
} pool;

int md_ncpu(void)
{
    return md_cores();
}

/* path = dir/name (GV_EINVAL when too long). */
static int join(char *out, size_t cap, const char *dir, const char *name)
{
    int w = snprintf(out, cap, "%s/%s", dir, name);
    if (w < 0 || (size_t)w >= cap)
        return GV_FAIL(GV_EINVAL, "path '%s/%s' is too long", dir, name);
    return GV_OK;
}

/* See md_batch.h. Only the keys the user set (file or command line): the defaults are those of
 * the build, and a default A beside a given x would read as a contradiction when the scene is
 * loaded again. */
char *md_scene_text(const gv_scene *sc, const char *comment)
{
    size_t cap = 1024, len = 0;
    char *t = malloc(cap);
    if (!t) return NULL;
    len = (size_t)snprintf(t, cap, "# %s\n", comment);
    if (len >= cap) len = cap - 1;
    for (size_t i = 0; i < gv_scene_size(sc); i++) {
        const char *v = gv_scene_value(sc, i);
        if (!v || !gv_scene_user_set_at(sc, i)) continue;
        const char *k = gv_scene_key(sc, i)->name;
        size_t need = strlen(k) + strlen(v) + 8;
        while (len + need >= cap) {
            cap *= 2;
            char *nt = realloc(t, cap);
            if (!nt) {
                free(t);
                return NULL;
            }
            t = nt;
        }
        len += (size_t)snprintf(t + len, cap - len, "%s = %s\n", k, v);
    }
    return t;
}

/* See md_batch.h. */
int md_write_scene(const gv_scene *sc, const char *path, const char *comment)
{
    char *text = md_scene_text(sc, comment);
    if (!text) return GV_FAIL(GV_ENOMEM, "out of memory");
    int rc = gv_write_text_atomic(path, text);
    free(text);
    return rc;
}

/* Create the point's directory and DIR/checkpoint with its scene (idempotent). Runs under
 * the pool lock: several runs of a point may call it at once. */
typedef struct {
    pool *pl;
    size_t pt;
} prep_arg;

static int prepare_dir_locked(md_batch *b, size_t i)
{
    md_point *pt = &b->points[i];
    char path[4200];
    struct stat st;
    int rc = GV_OK;
    if (stat(pt->dir, &st) != 0) {
        rc = gv_mkdir(pt->dir);
        if (rc) return rc;
        pt->made_dir = 1;
    }
    rc = join(path, sizeof path, pt->dir, "checkpoint");
    if (rc) return rc;
    if (stat(path, &st) == 0) return GV_OK;
    rc = gv_mkdir(path);
    if (rc) return rc;
    rc = join(path, sizeof path, pt->dir, "checkpoint/scene");
    if (rc) return rc;
    char comment[600];
    snprintf(comment, sizeof comment,
             "scene of the run in this directory (written by %s; resume with md run --resume)",
             b->program);
    return md_write_scene(pt->scene, path, comment);
}

static int prepare_cb(void *arg)
{
    prep_arg *a = arg;
    pthread_mutex_lock(&a->pl->lock);
    int rc = prepare_dir_locked(a->pl->b, a->pt);
    pthread_mutex_unlock(&a->pl->lock);
    return rc;
}

/* See md_batch.h. */
int md_lock_dir(const char *dir, int *fd)
{
    char path[4200];
    if (strlen(dir) > 4000) return GV_FAIL(GV_EINVAL, "'%s': too long", gv_esc(dir));
    snprintf(path, sizeof path, "%s/.lock", dir);
    *fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
    if (*fd < 0) return GV_FAIL(GV_EIO, "cannot create %s: %s", gv_esc(path), strerror(errno));
    struct flock fl;
    memset(&fl, 0, sizeof fl);
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    if (fcntl(*fd, F_SETLK, &fl) == 0) return GV_OK;
    close(*fd);
    *fd = -1;
    return GV_FAIL(GV_EINVAL, "%s: another md process is writing this directory (it holds "
                              "%s): wait for it to finish, or use another -o DIR",
                   gv_esc(dir), gv_esc(path));
}

/* See md_batch.h. */
void md_unlock_dir(const char *dir, int *fd)
{
    if (*fd < 0) return;
    char path[4200];
    snprintf(path, sizeof path, "%s/.lock", dir);
    unlink(path);
    close(*fd);
    *fd = -1;
}

/* Remove DIR/checkpoint and what is in it (only the files this program writes there). */
static void remove_checkpoints(const md_point *pt)
{
    char path[4200];
    for (long k = 0; k < pt->p.runs; k++) {
        snprintf(path, sizeof path, "%s/checkpoint/run-%04ld.ckpt", pt->dir, k);
        unlink(path);
        snprintf(path, sizeof path, "%s/checkpoint/run-%04ld.done", pt->dir, k);
        unlink(path);
    }
    snprintf(path, sizeof path, "%s/checkpoint/scene", pt->dir);
    unlink(path);
    snprintf(path, sizeof path, "%s/checkpoint", pt->dir);
    rmdir(path);
}

/* Write the point's output set (md_write_outputs), then drop its checkpoints. */
static int write_point(md_batch *b, md_point *pt)
{
    md_result_tally(&pt->res);
    pt->res.jobs = b->jobs;
    pt->res.run_threads = b->run_threads > 1 ? b->run_threads : 1;
    gv_provenance pv = {b->program, b->argc, b->argv, pt->scene, GV_USE_MD};
    char *text = NULL;
    int rc = gv_mkdir(pt->dir);
    if (!rc) rc = md_write_outputs(&pt->res, &pv, pt->dir, &text);
    if (rc) return rc;
    pt->json_text = text;
    pt->written = 1;
    remove_checkpoints(pt);
    return GV_OK;
}

/* Run one task: load its finished result, or run it (continuing from its checkpoint when
 * resuming), and keep the result. */
static int run_task(pool *pl, task *t)
{
    md_batch *b = pl->b;
    md_point *pt = &b->points[t->pt];
    const md_params *p = &pt->p;
    uint64_t seed = md_run_seed(p->seed, t->k);
    char ckpt[4200], done[4200];
    snprintf(ckpt, sizeof ckpt, "%s/checkpoint/run-%04ld.ckpt", pt->dir, t->k);
    snprintf(done, sizeof done, "%s/checkpoint/run-%04ld.done", pt->dir, t->k);
    if (strlen(pt->dir) > 4000) return GV_FAIL(GV_EINVAL, "-o %s: too long", pt->dir);
    md_run_result *out = &pt->res.run[t->k];
    struct stat st;
    const int dump = t->k == 0 && p->dump_every > 0; /* run 0's frames only (md/README.md) */
    if (b->resume && stat(done, &st) == 0)
        return md_run_result_load(done, p, seed, out, pt->res.ncell, dump);
    prep_arg pa = {pl, t->pt};
    md_run_control ctl;
    memset(&ctl, 0, sizeof ctl);
    int rc = md_run_control_env(&ctl);
    if (rc) return rc;
    ctl.ckpt_path = ckpt;
    ctl.interval = p->checkpoint_seconds;
    ctl.resume = b->resume;
    ctl.prepare = prepare_cb;
    ctl.prepare_arg = &pa;
    ctl.cancel = &pl->cancel;
    ctl.steps_done = &t->steps;
    ctl.run_index = t->k;
    ctl.threads = b->run_threads;
    ctl.dump = dump;
    rc = md_protocol_exec(p, seed, out, pt->res.ncell, &ctl);
    if (rc) return rc;
    if (p->checkpoint_seconds > 0) {
        /* the finished run survives a later kill of its siblings */
        rc = prepare_cb(&pa);
        if (!rc) rc = md_run_result_save(done, p, seed, out, pt->res.ncell);
        if (rc) return rc;
    }
    unlink(ckpt);
    return GV_OK;
}

static void *worker(void *arg)
{
    pool *pl = arg;
    md_batch *b = pl->b;
    pthread_mutex_lock(&pl->lock);
    for (;;) {
        if (pl->next >= pl->ntasks || pl->cancel || md_stop_signal()) break;
        task *t = &pl->tasks[pl->next++];
        md_point *pt = &b->points[t->pt];
        if (pt->status != GV_OK) continue; /* a sibling run failed: skip the rest */
        pthread_mutex_unlock(&pl->lock);
        int rc = run_task(pl, t);
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", gv_errmsg());
        pthread_mutex_lock(&pl->lock);
        if (rc == GV_ESTOPPED) {
            if (!pl->first_rc) pl->first_rc = rc;
            /* a cancelled run is not the cause of the failure */
            if (!pl->cancel) snprintf(pt->err, sizeof pt->err, "%s", msg);
            continue;
        }
        if (rc) {
            if (pt->status == GV_OK) {
                pt->status = rc;
                snprintf(pt->err, sizeof pt->err, "%s", msg);
            }
            if (!pl->first_rc || pl->first_rc == GV_ESTOPPED) pl->first_rc = rc;
            if (b->fail_fast) pl->cancel = 1;
            continue;
        }
        if (--pt->remaining == 0 && pt->status == GV_OK) {
            pt->computed = 1;
            rc = write_point(b, pt);
            if (!rc && b->point_done) rc = b->point_done(b, t->pt);
            if (rc) {
                pt->status = rc;
                snprintf(pt->err, sizeof pt->err, "%s", gv_errmsg());
                if (!pl->first_rc || pl->first_rc == GV_ESTOPPED) pl->first_rc = rc;
                if (b->fail_fast) pl->cancel = 1;
            }
        }
    }
    pl->running--;
    pthread_cond_signal(&pl->idle);
    pthread_mutex_unlock(&pl->lock);
    return NULL;
}

/* The tasks of the batch (every run of every point not skipped), their results allocated;
 * *total: the steps they take, for the progress bar. */
static int make_tasks(md_batch *b, pool *pl, double *total)
{
    size_t ntask = 0;
    *total = 0;
    for (size_t i = 0; i < b->npoints; i++) {
        md_point *pt = &b->points[i];
        pt->status = GV_OK;
        pt->computed = 0;
        pt->err[0] = '\0';
        if (pt->skip) continue;
        int rc = md_result_alloc(&pt->res, &pt->p);
        if (rc) return rc;
        pt->remaining = pt->p.runs;
        ntask += (size_t)pt->p.runs;
        *total += (double)pt->p.runs *
                  ((double)pt->p.relax_steps + (double)md_cycle_steps(&pt->p, pt->p.transient_cycles) +
                   (double)md_cycle_steps(&pt->p, pt->p.measure_cycles));
    }
    pl->ntasks = ntask;
    if (ntask == 0) return GV_OK;
    pl->tasks = calloc(ntask, sizeof *pl->tasks);
    if (!pl->tasks) return GV_FAIL(GV_ENOMEM, "out of memory for %zu tasks", ntask);
    for (size_t i = 0, t = 0; i < b->npoints; i++)
        for (long k = 0; !b->points[i].skip && k < b->points[i].p.runs; k++) {
            pl->tasks[t].pt = i;
            pl->tasks[t++].k = k;
        }
    return GV_OK;
}

/* Start nth workers and draw the progress bar until every one is done; joined on return. */
static int run_workers(md_batch *b, pool *pl, pthread_t *th, int nth, double total)
{
    gv_progress prog;
    if (b->progress) gv_progress_start(&prog, b->program, total);
    md_stop_install(1);
    int started = 0, rc = GV_OK;
    pthread_mutex_lock(&pl->lock);
    for (int i = 0; i < nth; i++) {
        if (pthread_create(&th[i], NULL, worker, pl) != 0) {
            rc = GV_FAIL(GV_ENOMEM, "cannot start worker thread %d of %d", i + 1, nth);
            pl->cancel = 1;
            break;
        }
        started++;
        pl->running++;
    }
    while (pl->running > 0) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_nsec += 250000000L;
        if (ts.tv_nsec >= 1000000000L) {
            ts.tv_sec++;
            ts.tv_nsec -= 1000000000L;
        }
        pthread_cond_timedwait(&pl->idle, &pl->lock, &ts);
        if (b->progress) {
            double done = 0;
            for (size_t t = 0; t < pl->ntasks; t++) done += (double)pl->tasks[t].steps;
            gv_progress_update(&prog, done);
        }
    }
    pthread_mutex_unlock(&pl->lock);
    for (int i = 0; i < started; i++) pthread_join(th[i], NULL);
    md_stop_install(0);
    if (b->progress) gv_progress_finish(&prog);
    return rc;
}

/* After a failure that is not a stop: in a fresh md run (fail_fast) no checkpoint directory
 * of a failed point is left behind (resuming would only fail again), but a point whose runs
 * all finished keeps its .done records (its outputs failed to be written, a full disk say,
 * and md run --resume writes them from those). A resume that fails (a damaged or mismatched
 * checkpoint) leaves the files as they were. Then the message of the first failure. */
static void after_failure(md_batch *b)
{
    for (size_t i = 0; b->fail_fast && !b->resume && i < b->npoints; i++) {
        if (b->points[i].computed) continue;
        remove_checkpoints(&b->points[i]);
        if (b->points[i].made_dir) { /* with the lock file of md run, if any */
            char lock[4200];
            snprintf(lock, sizeof lock, "%s/.lock", b->points[i].dir);
            unlink(lock);
            rmdir(b->points[i].dir);
        }
    }
    for (size_t i = 0; i < b->npoints; i++) {
        const md_point *pt = &b->points[i];
        if (pt->status == GV_OK) continue;
        int kept = pt->computed && pt->p.checkpoint_seconds > 0;
        GV_FAIL(pt->status, "%s%s%s%s", pt->err, kept ? "; the runs' results are kept in " : "",
                kept ? gv_esc(pt->dir) : "",
                kept ? "/checkpoint: md run --resume writes the outputs from them" : "");
        break;
    }
}

/* See md_batch.h. */
int md_batch_run(md_batch *b)
{
    pool pl;
    memset(&pl, 0, sizeof pl);
    pl.b = b;
    double total;
    int rc = make_tasks(b, &pl, &total);
    if (rc || pl.ntasks == 0) return rc;
    int nth = b->jobs > 0 ? b->jobs : 1;
    if ((size_t)nth > pl.ntasks) nth = (int)pl.ntasks;
    pthread_t *th = calloc((size_t)(b->jobs > 0 ? b->jobs : 1), sizeof *th);
    if (!th) {
        free(pl.tasks);
        return GV_FAIL(GV_ENOMEM, "out of memory for %zu tasks", pl.ntasks);
    }
    pthread_mutex_init(&pl.lock, NULL);
    pthread_cond_init(&pl.idle, NULL);
    rc = run_workers(b, &pl, th, nth, total);
    if (!rc) rc = pl.first_rc;
    if (!rc && md_stop_signal()) rc = GV_ESTOPPED;
    if (rc && rc != GV_ESTOPPED) after_failure(b);
    if (rc == GV_ESTOPPED)
        GV_FAIL(GV_ESTOPPED, "stopped by signal %d; checkpoints written", md_stop_signal());
    pthread_cond_destroy(&pl.idle);
    pthread_mutex_destroy(&pl.lock);
    free(pl.tasks);
    free(th);
    return rc;
}

/* See md_batch.h. */
void md_batch_free_points(md_point *pts, size_t n)
{
    if (!pts) return;
    for (size_t i = 0; i < n; i++) {
        md_result_free(&pts[i].res);
        free(pts[i].json_text);
        free(pts[i].dir);
        free(pts[i].name);
        gv_scene_free(pts[i].scene);
    }
    free(pts);
}

/* See md_batch.h. */
int md_check_outdir(const char *dir, const char *label)
{
    if (!*dir) return GV_FAIL(GV_EINVAL, "%s: empty directory name", label);
    size_t len = strlen(dir);
    if (len >= 3900)
        return GV_FAIL(GV_EINVAL, "%s: directory name of %zu characters is too long", label, len);
    char d[4096];
    snprintf(d, sizeof d, "%s", dir);
    while (len > 1 && d[len - 1] == '/') d[--len] = '\0';
    struct stat st;
    if (stat(d, &st) != 0) {
        /* a name over the file system's limit (NAME_MAX) mkdir refuses too, after the run */
        if (errno == ENAMETOOLONG)
            return GV_FAIL(GV_EINVAL, "%s %s: %s", label, dir, strerror(errno));
        return gv_check_output_path(d, label);
    }
    if (!S_ISDIR(st.st_mode))
        return GV_FAIL(GV_EINVAL, "%s %s: exists and is not a directory", label, dir);
    static const char *const names[] = {"fields.csv",       "fields_plate.csv", "summary.csv",
                                        "fields_phase.csv", "phase.csv",        "fields_species.csv",
                                        "dump.xyz",         "summary.json"};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
        char path[4200];
        snprintf(path, sizeof path, "%s/%s", d, names[k]);
        int rc = gv_check_output_path(path, label);
        if (rc) return rc;
    }
    return GV_OK;
}

/* See md_batch.h. */
int md_fresh_outdir(const char *dir, const char *label)
{
    int rc = md_check_outdir(dir, label);
    if (rc) return rc;
    char ck[4200];
    struct stat st;
    snprintf(ck, sizeof ck, "%s/checkpoint", dir);
    if (stat(ck, &st) == 0)
        return GV_FAIL(GV_EINVAL,
                       "%s %s holds the checkpoint of an unfinished run: continue it with md run "
                       "--resume %s, or remove %s to start over",
                       label, dir, dir, ck);
    return GV_OK;
}

/* See md_batch.h. */
int md_point_open(md_point **out, const md_params *p, gv_scene *sc, const char *dir,
                  int *lock_fd)
{
    md_point *pt = *out = calloc(1, sizeof *pt);
    if (!pt) {
        gv_scene_free(sc);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    pt->p = *p;
    pt->dir = strdup(dir);
    pt->name = strdup(dir);
    pt->scene = sc;
    if (!pt->dir || !pt->name) return GV_FAIL(GV_ENOMEM, "out of memory");
    struct stat dst;
    pt->made_dir = stat(pt->dir, &dst) != 0;
    int rc = gv_mkdir(pt->dir);
    if (!rc) rc = md_lock_dir(pt->dir, lock_fd);
    if (rc && pt->made_dir) rmdir(pt->dir);
    return rc;
}

/* See md_batch.h. */
int md_point_run(md_point *pt, int jobs, int resume, const char *program, int argc, char **argv,
                 int progress)
{
    md_batch b;
    memset(&b, 0, sizeof b);
    b.points = pt;
    b.npoints = 1;
    int avail = jobs > 0 ? jobs : md_ncpu();
    md_run_layout(pt->p.n, pt->p.runs, avail, &b.jobs, &b.run_threads);
    b.resume = resume;
    b.fail_fast = 1;
    b.program = program;
    b.argc = argc;
    b.argv = argv;
    b.progress = progress;
    return md_batch_run(&b);
}
