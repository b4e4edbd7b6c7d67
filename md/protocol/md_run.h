/* md_run.h: runs that survive being killed: the protocol's phases and state, stop requests, the run
 * control (md_protocol.c) and the checkpoint files (md_checkpoint.c). */
#ifndef MD_RUN_H
#define MD_RUN_H

#include <stdint.h>

#include "md_observe.h"

/* ---- runs that survive being killed (md_protocol.c, md_checkpoint.c) ---- */

/* The phases of one run of the protocol, in order. */
typedef enum {
    MD_PHASE_RELAX = 0,     /* relax_steps with fixed plates */
    MD_PHASE_SETTLE = 1,    /* chunks until y_cm is quiet (relax_tol > 0) */
    MD_PHASE_TRANSIENT = 2, /* vibrated, not measured */
    MD_PHASE_MEASURE = 3,   /* vibrated, sampled */
    MD_PHASE_DONE = 4
} md_phase;

/* Where a run stands: together with the particle system and the observer's sums this is all
 * a run needs to continue exactly as if it had never stopped. */
typedef struct {
    int phase;         /* md_phase */
    long phase_step;   /* steps taken in the phase (SETTLE: in the current chunk) */
    long relax_steps;  /* relaxation steps of the finished RELAX phase and chunks */
    int quiet;         /* consecutive quiet chunks so far */
    int relax_settled; /* as in md_run_result */
    double y_before;   /* y_cm at the start of the current chunk */
    double y_cm_rest, y_center_rest, v_rms_rest; /* at the end of the relaxation */
    double y_cm_area_rest;                       /* area-weighted, likewise */
} md_run_state;

/* How a run is driven from outside. Zeroed: no checkpoints, never stopped. */
typedef struct {
    const char *ckpt_path; /* checkpoint file of this run; NULL: none is written */
    double interval;       /* seconds between checkpoints (0: only when stopping) */
    int resume;            /* 1: continue from ckpt_path if that file exists */
    int threads;           /* threads of the run's per-particle loops (sys->threads; <= 1:
                              serial; they run only for n >= MD_THREAD_MIN_N) */
    /* called before each checkpoint is written (creates its directory); may be NULL */
    int (*prepare)(void *arg);
    void *prepare_arg;
    volatile int *cancel;  /* nonzero: stop at once without a checkpoint (a sibling failed) */
    /* progress: steps done are added here (may be NULL); written by one thread per run */
    volatile long *steps_done;
    /* test hook: when the run is in phase kill_phase with at least kill_step steps done in
     * it, write the checkpoint and kill the process with SIGKILL (kill_phase < 0: off);
     * set from the environment variable GV_MD_KILL_AT (md_run_control_env) */
    int kill_phase;
    long kill_step;
    long kill_run; /* only the run with this index (-1: any) */
    long run_index;
    int dump; /* 1: take the particle frames of p's dump schedule (md_dump.h) into the
                 result's dump (md_batch: run 0 when dump_every > 0) */
} md_run_control;

/* Set by SIGINT/SIGTERM while runs are in flight (md_stop_install): the signal number. Every
 * run checks it between steps, writes its checkpoint and returns GV_ESTOPPED. */
int md_stop_signal(void);
void md_stop_request(int sig);
/* Route SIGINT and SIGTERM to md_stop_request (install = 1), or back to gv_init's handlers
 * that remove temporary files and end the process (install = 0). */
void md_stop_install(int install);

/* Parse GV_MD_KILL_AT = "PHASE:STEP[:RUN]" (PHASE relax|settle|transient|measure) into ctl
 * (kill_phase = -1 when unset). GV_EINVAL for a malformed value. */
int md_run_control_env(md_run_control *ctl);

/* One run as md_protocol_single, under ctl (NULL: plain). GV_ESTOPPED after a stop request
 * (checkpoint written when ctl->ckpt_path is set). */
int md_protocol_exec(const md_params *p, uint64_t seed, md_run_result *out, size_t ncell,
                     const md_run_control *ctl);

/* Checkpoint files (binary, this machine's byte order; a header names the format version,
 * the build and a hash of the parameters and seed; a trailing FNV-1a checksum covers the
 * rest). Save: atomically (temporary file, fsync, rename). Load: GV_EINVAL naming the file
 * for a file that is truncated, corrupted, of another format or of other parameters. */
int md_checkpoint_save(const char *path, const md_params *p, uint64_t seed,
                       const md_system *sys, const md_run_state *st, const md_observer *ob);
/* *sys is allocated here; ob must be initialised (md_observer_init) for p. */
int md_checkpoint_load(const char *path, const md_params *p, uint64_t seed, md_system **sys,
                       md_run_state *st, md_observer *ob);
/* The result of a finished run (its profiles allocated on load), with its particle frames
 * when it has them (r->dump); load: dump = 1 for a run that takes them (they must be there,
 * of p's schedule, every frame; 0: they must not). */
int md_run_result_save(const char *path, const md_params *p, uint64_t seed,
                       const md_run_result *r, size_t ncell);
int md_run_result_load(const char *path, const md_params *p, uint64_t seed, md_run_result *r,
                       size_t ncell, int dump);

#endif
