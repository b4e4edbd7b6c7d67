/* md_batch.h: many runs at once. A batch is a list of points (a scene each, with its own
 * output directory); every run of every point is a task, and worker threads take the tasks
 * in order. `md run` is a batch of one point, `md sweep` one of many.
 *
 * Results do not depend on the number of threads: a run depends only on its parameters and
 * seed, a point's statistics are taken over its runs in run order once all are done, and
 * every output is written from those alone.
 *
 * Checkpoints: run k of a point keeps DIR/checkpoint/run-K.ckpt (the run's whole state,
 * written every checkpoint_seconds and when stopped by SIGINT/SIGTERM/SIGHUP) and, once finished,
 * DIR/checkpoint/run-K.done (its result). DIR/checkpoint/scene holds the point's scene.
 * When the point's outputs (fields.csv, summary.csv, then summary.json) are written, the
 * checkpoint directory is removed. A batch started with `resume` loads finished runs and
 * continues unfinished ones from their checkpoints.
 */
#ifndef MD_BATCH_H
#define MD_BATCH_H

#include "md.h"

typedef struct md_batch md_batch;

/* One point of a batch. The caller fills the first block; the batch fills the rest. */
typedef struct {
    md_params p;     /* parameters (validated) */
    char *dir;       /* output directory (malloc'd by the caller) */
    char *name;      /* name in messages and tables (malloc'd by the caller) */
    gv_scene *scene; /* the point's scene, for provenance and DIR/checkpoint/scene */
    int skip;        /* nonzero: not run here (1: complete already; 2: another MPI rank's) */
    /* filled by the batch */
    md_result res;     /* the runs (freed by md_batch_free_points) */
    long remaining;    /* runs not yet finished */
    int status;        /* GV_OK, or the first failure of one of its runs */
    char err[1024];    /* message of that failure */
    int written;       /* outputs written */
    int computed;      /* every run finished (its .done records hold the results) */
    char *json_text;   /* the summary JSON as written (md run prints it) */
    int made_dir;      /* the batch created dir */
} md_point;

struct md_batch {
    md_point *points;
    size_t npoints;
    int jobs;      /* worker threads (>= 1) */
    int run_threads; /* threads inside each run (its force loop and integrator; used only
                        for N >= MD_THREAD_MIN_N); <= 1: serial */
    int resume;    /* 1: use the run results and checkpoints found in the point directories */
    int fail_fast; /* 1: the first failure cancels every other run (md run) */
    /* provenance of the outputs */
    const char *program;
    int argc;
    char **argv;
    /* called (under the batch's lock) after a point's outputs are written; may be NULL */
    int (*point_done)(md_batch *b, size_t i);
    void *user;
    int progress; /* 1: progress bar on stderr (when it is a terminal) */
};

/* Run every task. GV_OK when every point was written; GV_ESTOPPED after a stop request
 * (checkpoints written); otherwise the first failure (points that failed keep their status
 * and message; with fail_fast their checkpoint directories are removed). */
int md_batch_run(md_batch *b);

/* Free what the batch allocated in the points (results, JSON text), and dir, name, scene. */
void md_batch_free_points(md_point *pts, size_t n);

/* Take the exclusive lock on DIR/.lock (an fcntl lock, created if need be, held until fd is
 * closed or the process ends; the threads of one process share it), so that two md
 * processes cannot both write one output directory: GV_EINVAL, naming DIR, when another
 * process holds it; GV_EIO when the file cannot be created. DIR must exist. */
int md_lock_dir(const char *dir, int *fd);
/* Give the lock up: DIR/.lock removed, then fd closed (set to -1; nothing when it is -1). A
 * process that opened the old file meanwhile is refused as before; one that opens it later
 * creates a new one and gets the lock, and finds DIR as this process left it. */
void md_unlock_dir(const char *dir, int *fd);
/* Is dir usable as an output directory of a run? Checked before the run, so that a long run
 * does not end in a path it cannot write (exit 1 after all the work): not empty or overlong;
 * an existing directory in which the output set (fields.csv, fields_plate.csv, summary.csv,
 * fields_phase.csv, phase.csv, fields_species.csv, dump.xyz, summary.json) can be created (none of them
 * a directory), or a new one whose parent exists and accepts files (gv_check_output_path's
 * probe file: access() would pass root and /proc). label names the option in messages
 * ("-o"). GV_OK or GV_EINVAL. */
int md_check_outdir(const char *dir, const char *label);
/* The same for a fresh run, which also may not hold an unfinished run's checkpoint (hours of
 * work are not thrown away by a repeated command). */
int md_fresh_outdir(const char *dir, const char *label);
/* A point of one run set (md run): parameters p, scene sc (taken: freed with the point, or
 * here when out of memory), output directory dir (created when missing, removed again on
 * failure if it was) locked for the whole run (md_lock_dir: a second md run or --resume into
 * it is refused before it touches anything). *out to be freed with md_batch_free_points
 * whatever this returns. */
int md_point_open(md_point **out, const md_params *p, gv_scene *sc, const char *dir,
                  int *lock_fd);
/* Run the point's runs on `jobs` threads (<= 0: the cores the process may use) as
 * md_run_layout spreads them: runs at a time, and from MD_RUN_THREAD_MIN_N particles on
 * threads inside each run where that is estimated faster (the results are the same either
 * way). resume: use the
 * checkpoints in the point's directory. program, argc, argv: the provenance; progress: a
 * progress bar on stderr when it is a terminal. As md_batch_run. */
int md_point_run(md_point *pt, int jobs, int resume, const char *program, int argc, char **argv,
                 int progress);
/* The cores this process may use (md_cores: its CPU affinity; at least 1). */
int md_ncpu(void);

/* A scene as text: "# comment", then the keys set by a file or the command line as
 * key = value lines (malloc'd; NULL when out of memory). A sweep's point scenes and
 * DIR/checkpoint/scene are written this way. */
char *md_scene_text(const gv_scene *sc, const char *comment);
/* Write md_scene_text(sc, comment) atomically to path. */
int md_write_scene(const gv_scene *sc, const char *path, const char *comment);

#endif
