/* test_md_scaleout.c: sweeps, parallel runs, MPI, checkpoints and resume, through the `md`
 * command line.
 *   - md run --jobs 1 and --jobs 3 give the same data (fields.csv, summary.csv without its
 *     timing column, summary.json without provenance and timing), and so do one run of
 *     N = 12000 with its force loop on 2 threads and on one, also across a kill and resume;
 *   - a run killed with SIGKILL in each phase (relaxation, settling, transient, measurement;
 *     the GV_MD_KILL_AT hook writes the checkpoint and kills at a chosen step), by an
 *     asynchronous SIGKILL after periodic checkpoints, or stopped by SIGTERM (exit 143),
 *     SIGINT (exit 130) or SIGHUP (exit 129), also doubled a few milliseconds apart (the second
 *     held until the checkpoint is on disk), then resumed with md run --resume, ends with the
 *     same data;
 *   - a corrupted or truncated checkpoint, or one of other parameters, is refused with
 *     exit 2 naming the file;
 *   - md sweep --jobs 1, --jobs 2 and mpirun -np 2 (when built with MPI) write identical
 *     sweep.csv and point data; a rerun skips complete points (it would be killed by the
 *     hook if it ran anything); a killed sweep resumes; a changed sweep file is refused;
 *     malformed sweep files exit 2 naming the line and write nothing.
 *
 * usage: test_md_scaleout PATH_TO_MD SCRATCH_DIR [MPIRUN]
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "gv_test.h"

static const char *md_bin, *scratch, *mpirun;
static char out_path[4096], err_path[4096];

/* Small, fast runs that still have every phase: 20000 relaxation steps, settling chunks of
 * 2000, 5 transient and 10 measured cycles at f = 50 Hz (4000 and 8000 steps), 3 runs. */
static const char *FAST = "--set relax_steps=20000 --set transient_cycles=5 "
                          "--set measure_cycles=10 --set runs=3";

/* Run a shell command line, output captured; its exit status. */
static int sh(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int sh(const char *fmt, ...)
{
    char cmd[16384], full[16400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    snprintf(full, sizeof full, "{ %s ; }", cmd); /* the redirections cover every command */
    return gv_test_run(full, out_path, err_path);
}

/* The data lines of a summary.csv with the last (timing) field of each removed. */
static char *summary_rows(const char *path)
{
    char *s = gv_test_data_lines(path);
    if (!s) return NULL;
    char *out = malloc(strlen(s) + 1), *o = out;
    for (char *ln = s; ln && *ln;) {
        char *nl = strchr(ln, '\n');
        size_t len = nl ? (size_t)(nl - ln) : strlen(ln);
        char *comma = NULL;
        for (char *c = ln; c < ln + len; c++)
            if (*c == ',') comma = c;
        size_t keep = comma ? (size_t)(comma - ln) : len;
        memcpy(o, ln, keep);
        o += keep;
        *o++ = '\n';
        ln = nl ? nl + 1 : NULL;
    }
    *o = '\0';
    free(s);
    return out;
}

/* summary.json without what may differ between equal runs: provenance, timing and the file
 * digests (the files' provenance differs); the run identity stays. */
static cJSON *summary_data(const char *path)
{
    char *s = gv_test_slurp(path);
    cJSON *j = s ? cJSON_Parse(s) : NULL;
    free(s);
    if (!j) return NULL;
    cJSON_DeleteItemFromObject(j, "provenance");
    cJSON_DeleteItemFromObject(j, "wall_seconds");
    cJSON_DeleteItemFromObject(j, "ns_per_particle_step");
    cJSON_DeleteItemFromObject(cJSON_GetObjectItem(j, "identity"), "files");
    return j;
}

/* 1 if the outputs of two runs hold the same data, bit for bit (every table of the set). */
static int same_outputs(const char *a, const char *b)
{
    char pa[4200], pb[4200];
    int ok = 1;
    /* the tables of the set, their data lines bit for bit (the phase-resolved and per-species
     * ones too: a resumed run must carry their sums over) */
    static const char *const tables[] = {"fields.csv", "fields_plate.csv", "fields_phase.csv",
                                         "phase.csv", "fields_species.csv"};
    char *fa = NULL, *fb = NULL;
    for (size_t k = 0; k < sizeof tables / sizeof tables[0]; k++) {
        snprintf(pa, sizeof pa, "%s/%s", a, tables[k]);
        snprintf(pb, sizeof pb, "%s/%s", b, tables[k]);
        fa = gv_test_data_lines(pa);
        fb = gv_test_data_lines(pb);
        ok &= fa && fb && strlen(fa) > 100 && !strcmp(fa, fb);
        free(fa);
        free(fb);
    }
    snprintf(pa, sizeof pa, "%s/summary.csv", a);
    snprintf(pb, sizeof pb, "%s/summary.csv", b);
    fa = summary_rows(pa);
    fb = summary_rows(pb);
    ok &= fa && fb && !strcmp(fa, fb);
    free(fa);
    free(fb);
    snprintf(pa, sizeof pa, "%s/summary.json", a);
    snprintf(pb, sizeof pb, "%s/summary.json", b);
    cJSON *ja = summary_data(pa), *jb = summary_data(pb);
    ok &= ja && jb && cJSON_Compare(ja, jb, 1);
    cJSON_Delete(ja);
    cJSON_Delete(jb);
    return ok;
}

static int dir_has_ckpt(const char *dir)
{
    char cmd[4400];
    snprintf(cmd, sizeof cmd, "ls %s/checkpoint/*.ckpt >/dev/null 2>&1", dir);
    return gv_test_run(cmd, NULL, NULL) == 0;
}

static char ref[4200];

/* The uninterrupted reference, serial, and the same with three threads. */
static void test_jobs(void)
{
    snprintf(ref, sizeof ref, "%s/ref", scratch);
    GV_CHECK(sh("%s run %s --jobs 1 -o %s --quiet", md_bin, FAST, ref) == 0, "reference run");
    char d[4200];
    snprintf(d, sizeof d, "%s/jobs3", scratch);
    GV_CHECK(sh("%s run %s --jobs 3 -o %s --quiet", md_bin, FAST, d) == 0, "--jobs 3 run");
    GV_CHECK(same_outputs(ref, d), "md run --jobs 3 gives the data of --jobs 1, bit for bit");
    GV_CHECK(!gv_test_exists(strcat(d, "/checkpoint")), "a finished run leaves no checkpoint");
}

/* One run of N = 12000 (W = 240, about 10 layers): with --jobs 2 and runs = 1 the second
 * thread goes into the run's force loop and integrator (N >= MD_THREAD_MIN_N); the data must
 * be those of the serial run, also after a kill in the measurement and a resume with one
 * thread. A short protocol: 2000 relaxation steps, 1 transient and 2 measured cycles. */
static void test_threaded_run(void)
{
    const char *BIG = "--set N=12000 --set W=240 --set runs=1 --set relax_steps=2000 "
                      "--set relax_tol=0 --set transient_cycles=1 --set measure_cycles=2";
    char a[4200], b[4200], c[4200];
    snprintf(a, sizeof a, "%s/big1", scratch);
    snprintf(b, sizeof b, "%s/big2", scratch);
    snprintf(c, sizeof c, "%s/big_kill", scratch);
    GV_CHECK(sh("%s run %s --jobs 1 -o %s --quiet", md_bin, BIG, a) == 0, "N = 12000, serial");
    GV_CHECK(sh("%s run %s --jobs 2 -o %s --quiet", md_bin, BIG, b) == 0,
             "N = 12000, force loop on 2 threads");
    GV_CHECK(same_outputs(a, b), "N = 12000: the threaded force loop gives the serial data");
    /* the layout each run recorded (md_run_layout: one run, two cores given: both in it) */
    int per_a = -1, per_b = -1, at_b = -1;
    for (int k = 0; k < 2; k++) {
        char path[4300];
        snprintf(path, sizeof path, "%s/summary.json", k ? b : a);
        char *txt = gv_test_slurp(path);
        cJSON *j = txt ? cJSON_Parse(txt) : NULL;
        free(txt);
        const cJSON *th = cJSON_GetObjectItem(cJSON_GetObjectItem(j, "provenance"), "threads");
        const cJSON *per = cJSON_GetObjectItem(th, "per_run"), *at = cJSON_GetObjectItem(th, "runs_at_a_time");
        if (cJSON_IsNumber(per) && cJSON_IsNumber(at)) {
            if (k) per_b = per->valueint, at_b = at->valueint;
            else per_a = per->valueint;
        }
        cJSON_Delete(j);
    }
    GV_CHECK(per_a == 1 && per_b == 2 && at_b == 1,
             "N = 12000: summary.json records 1 thread (--jobs 1), and 1 run at a time on 2 threads (--jobs 2)");
    GV_CHECK(sh("GV_MD_KILL_AT=measure:1024 %s run %s --jobs 2 -o %s --quiet", md_bin, BIG, c) ==
                 137,
             "N = 12000 threaded, killed in the measurement");
    GV_CHECK(sh("%s run --resume %s --jobs 1 --quiet", md_bin, c) == 0,
             "resumed with one thread");
    GV_CHECK(same_outputs(a, c), "N = 12000: killed on 2 threads, resumed on 1: same data");
}

/* Kill in `phase` at `step` of run `run` through the hook, check the checkpoint, resume. */
static void kill_resume(const char *phase, long step, int run)
{
    char d[4200], what[512];
    snprintf(d, sizeof d, "%s/kill_%s", scratch, phase);
    int st = sh("GV_MD_KILL_AT=%s:%ld:%d %s run %s --jobs 2 -o %s --quiet", phase, step, run,
                md_bin, FAST, d);
    snprintf(what, sizeof what, "killed in the %s phase: exit 137 (SIGKILL)", phase);
    GV_CHECK(st == 137, what);
    snprintf(what, sizeof what, "killed in the %s phase: a checkpoint is left", phase);
    GV_CHECK(dir_has_ckpt(d), what);
    snprintf(what, sizeof what, "killed in the %s phase: no outputs yet", phase);
    char p[4300];
    snprintf(p, sizeof p, "%s/summary.json", d);
    GV_CHECK(!gv_test_exists(p), what);
    st = sh("%s run --resume %s --quiet", md_bin, d);
    snprintf(what, sizeof what, "resume after a kill in the %s phase exits 0", phase);
    GV_CHECK(st == 0, what);
    snprintf(what, sizeof what, "resumed after a kill in the %s phase: same data as the "
                                "uninterrupted run, bit for bit", phase);
    GV_CHECK(same_outputs(ref, d), what);
    GV_CHECK(sh("%s run --resume %s --quiet", md_bin, d) == 0 && gv_test_file_has(err_path, "complete"),
             "resuming a complete run says so and exits 0");
}

/* A run given x and f (A = x / f) survives a kill; a fresh md run into a directory with an
 * unfinished run's checkpoint is refused rather than starting over. */
static void test_resume_x_and_refusal(void)
{
    char r[4200], d[4200];
    snprintf(r, sizeof r, "%s/x_ref", scratch);
    snprintf(d, sizeof d, "%s/x_kill", scratch);
    GV_CHECK(sh("%s run %s --set x=2.5 --set f=50 --jobs 2 -o %s --quiet", md_bin, FAST, r) == 0,
             "a run given x and f");
    GV_CHECK(sh("GV_MD_KILL_AT=transient:1000:0 %s run %s --set x=2.5 --set f=50 --jobs 2 -o %s "
                "--quiet", md_bin, FAST, d) == 137,
             "x and f: killed");
    GV_CHECK(sh("%s run %s --set x=2.5 --set f=50 -o %s --quiet", md_bin, FAST, d) == 2 &&
                 gv_test_file_has(err_path, "--resume"),
             "md run into a directory with an unfinished checkpoint exits 2 and names --resume");
    GV_CHECK(dir_has_ckpt(d), "the refused command left the checkpoint alone");
    GV_CHECK(sh("%s run --resume %s --quiet", md_bin, d) == 0, "x and f: resumed");
    GV_CHECK(same_outputs(r, d), "x and f: resumed run has the data of the uninterrupted one");
}

static void test_kill_phases(void)
{
    kill_resume("relax", 5000, 0);
    kill_resume("settle", 1000, 1);
    kill_resume("transient", 2000, 2);
    kill_resume("measure", 3000, 1);
}

/* Signals from outside: an asynchronous SIGKILL after periodic checkpoints, SIGTERM, SIGINT,
 * SIGHUP, and two in quick succession. */
static void test_signals(void)
{
    /* longer runs (measure 100 cycles: about 0.3 s each in Release) */
    const char *LONG = "--set relax_steps=20000 --set transient_cycles=5 "
                       "--set measure_cycles=100 --set runs=3";
    char r[4200], d[4200];
    snprintf(r, sizeof r, "%s/long_ref", scratch);
    GV_CHECK(sh("%s run %s --jobs 2 -o %s --quiet", md_bin, LONG, r) == 0, "long reference");
    snprintf(d, sizeof d, "%s/long_kill", scratch);
    int st = sh("%s run %s --set checkpoint_seconds=0.02 --jobs 2 -o %s --quiet & p=$!; "
                "sleep 0.3; kill -KILL $p; wait $p",
                md_bin, LONG, d);
    GV_CHECK(st == 137, "asynchronous SIGKILL: exit 137");
    GV_CHECK(dir_has_ckpt(d), "asynchronous SIGKILL: periodic checkpoints were written");
    /* what a writer killed mid-write leaves (gv_afile's NAME.tmp.XXXXXX) goes on resume */
    GV_CHECK(sh("touch %s/fields.csv.tmp.Ab12Cd %s/checkpoint/run-0000.ckpt.tmp.XyZ123 "
                "%s/notes.tmp.txt", d, d, d) == 0,
             "stale temporary files of a killed write");
    GV_CHECK(sh("%s run --resume %s --quiet", md_bin, d) == 0, "resume after SIGKILL");
    GV_CHECK(sh("test ! -e %s/fields.csv.tmp.Ab12Cd && test ! -e %s/checkpoint/run-0000.ckpt.tmp.XyZ123 "
                "&& test -e %s/notes.tmp.txt", d, d, d) == 0,
             "the resume removed the killed write's temporary files, nothing else");
    GV_CHECK(same_outputs(r, d), "resumed after an asynchronous SIGKILL: same data");

    /* every stop signal writes a final checkpoint; a second one a few milliseconds after
     * the first (while the checkpoint is written) is held until it is on disk; at different
     * moments of the run */
    const char *sig[5] = {"TERM", "INT", "HUP", "INT", "TERM"};
    const int code[5] = {143, 130, 129, 130, 143};
    const char *again[5] = {"", "", "", "sleep 0.003; kill -INT $p; ", "kill -HUP $p; "};
    const char *delay[5] = {"0.3", "0.3", "0.2", "0.25", "0.15"};
    for (int k = 0; k < 5; k++) {
        char what[256];
        snprintf(d, sizeof d, "%s/long_%s%d", scratch, sig[k], k);
        st = sh("%s run %s --set checkpoint_seconds=0 --jobs 2 -o %s --quiet & p=$!; "
                "sleep %s; kill -%s $p; %swait $p",
                md_bin, LONG, d, delay[k], sig[k], again[k]);
        snprintf(what, sizeof what, "SIG%s%s: exit %d", sig[k], *again[k] ? " doubled" : "",
                 code[k]);
        /* TERM and HUP sent back to back may be pending together, and the kernel delivers
         * the lower-numbered HUP first: then HUP's status */
        GV_CHECK(st == code[k] || (k == 4 && st == 129), what);
        snprintf(what, sizeof what, "SIG%s writes a final checkpoint (checkpoint_seconds = 0)",
                 sig[k]);
        GV_CHECK(dir_has_ckpt(d), what);
        GV_CHECK(sh("%s run --resume %s --quiet", md_bin, d) == 0, "resume after a signal");
        snprintf(what, sizeof what, "resumed after SIG%s: same data", sig[k]);
        GV_CHECK(same_outputs(r, d), what);
    }
}

/* Damaged checkpoints are refused, naming the file. */
static void test_bad_checkpoints(void)
{
    char d[4200], what[256];
    const char *how[3] = {"flip", "truncate", "params"};
    for (int k = 0; k < 3; k++) {
        snprintf(d, sizeof d, "%s/bad_%s", scratch, how[k]);
        int st = sh("GV_MD_KILL_AT=transient:2000:1 %s run %s --jobs 1 -o %s --quiet", md_bin,
                    FAST, d);
        GV_CHECK(st == 137 && dir_has_ckpt(d), "a checkpoint to damage");
        if (k == 0) /* one byte in the middle of the particle data */
            st = sh("f=%s/checkpoint/run-0001.ckpt; n=$(wc -c <$f); "
                    "printf '\\377' | dd of=$f bs=1 seek=$((n / 2)) conv=notrunc 2>/dev/null",
                    d);
        else if (k == 1)
            st = sh("f=%s/checkpoint/run-0001.ckpt; n=$(wc -c <$f); "
                    "truncate -s $((n - 100)) $f", d);
        else /* the scene no longer matches the checkpoint */
            st = sh("sed -i 's/^measure_cycles = 10/measure_cycles = 11/' %s/checkpoint/scene",
                    d);
        GV_CHECK(st == 0, "damaged the checkpoint");
        st = sh("%s run --resume %s --quiet", md_bin, d);
        snprintf(what, sizeof what, "%s checkpoint: resume exits 2", how[k]);
        GV_CHECK(st == 2, what);
        snprintf(what, sizeof what, "%s checkpoint: the message names the file", how[k]);
        GV_CHECK(gv_test_file_has(err_path, k == 2 ? "checkpoint/run-000" : "run-0001.ckpt"), what);
        snprintf(what, sizeof what, "%s checkpoint: the refused files are kept", how[k]);
        GV_CHECK(dir_has_ckpt(d), what);
        snprintf(d + strlen(d), sizeof d - strlen(d), "/summary.json");
        GV_CHECK(!gv_test_exists(d), "no outputs from a refused checkpoint");
    }
    GV_CHECK(sh("%s run --resume %s/nowhere", md_bin, scratch) == 2 &&
                 gv_test_file_has(err_path, "no checkpoint"),
             "--resume of a directory without a checkpoint exits 2");
    GV_CHECK(sh("%s run --resume %s/bad_flip --set N=10", md_bin, scratch) == 2,
             "--resume with --set exits 2");
    GV_CHECK(sh("GV_MD_KILL_AT=nowhere:1 %s run -o %s/hook", md_bin, scratch) == 2,
             "a malformed GV_MD_KILL_AT exits 2");
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* md sweep: jobs and ranks give identical files; reruns skip; kills resume. */
static void test_sweep(void)
{
    char sw[4200];
    snprintf(sw, sizeof sw, "%s/t.sweep", scratch);
    write_text(sw, "# two axes and a points table: 8 points\n"
                   "relax_steps = 20000\ntransient_cycles = 5\nmeasure_cycles = 10\nruns = 2\n"
                   "f = 50, 100\nx = 1, 2\n[points]\nname, mu\nsmooth, 0\nrough, 0.2\n");
    char d1[4200], d2[4200], d3[4200], d4[4200];
    snprintf(d1, sizeof d1, "%s/sw_j1", scratch);
    snprintf(d2, sizeof d2, "%s/sw_j2", scratch);
    snprintf(d3, sizeof d3, "%s/sw_mpi", scratch);
    snprintf(d4, sizeof d4, "%s/sw_kill", scratch);
    GV_CHECK(sh("%s sweep %s -o %s --jobs 1", md_bin, sw, d1) == 0, "sweep --jobs 1");
    GV_CHECK(gv_test_file_has(out_path, "8 points, 8 complete"), "the sweep has 8 points");
    GV_CHECK(sh("%s sweep %s -o %s --jobs 2 --quiet", md_bin, sw, d2) == 0, "sweep --jobs 2");
    char a[4400], b[4400];
    snprintf(a, sizeof a, "%s/sweep.csv", d1);
    snprintf(b, sizeof b, "%s/sweep.csv", d2);
    char *ta = gv_test_slurp(a), *tb = gv_test_slurp(b);
    GV_CHECK(ta && tb && !strcmp(ta, tb), "sweep.csv of --jobs 1 and --jobs 2 identical");
    int rows = 0;
    for (const char *c = ta ? ta : ""; (c = strstr(c, "\nsmooth_")) || 0; c++) rows++;
    GV_CHECK(rows == 4 && ta && strstr(ta, "rough_f100_x2,"), "sweep.csv has every point");
    GV_CHECK(ta && !strstr(ta, "ns_per_particle_step"), "sweep.csv has no timing column");
    static const char *names[8] = {"smooth_f50_x1",  "rough_f50_x1",  "smooth_f50_x2",
                                   "rough_f50_x2",   "smooth_f100_x1", "rough_f100_x1",
                                   "smooth_f100_x2", "rough_f100_x2"};
    int same = 1;
    for (int i = 0; i < 8; i++) {
        snprintf(a, sizeof a, "%s/%s", d1, names[i]);
        snprintf(b, sizeof b, "%s/%s", d2, names[i]);
        same &= same_outputs(a, b);
    }
    GV_CHECK(same, "every point's data identical with --jobs 1 and 2");
    /* different points have different seeds: the rest pile depends on N, mu and the seed,
     * not on f and x, so two points that differ only there have the same pile only if
     * they share a seed */
    snprintf(a, sizeof a, "%s/smooth_f50_x1/summary.json", d1);
    snprintf(b, sizeof b, "%s/smooth_f100_x2/summary.json", d1);
    cJSON *j1 = summary_data(a), *j2 = summary_data(b);
    cJSON *r1 = j1 ? cJSON_GetObjectItem(cJSON_GetObjectItem(j1, "y_cm_rest"), "mean") : NULL;
    cJSON *r2 = j2 ? cJSON_GetObjectItem(cJSON_GetObjectItem(j2, "y_cm_rest"), "mean") : NULL;
    GV_CHECK(r1 && r2 && cJSON_IsNumber(r1) && cJSON_IsNumber(r2) &&
                 r1->valuedouble != r2->valuedouble,
             "points have their own seeds (their rest piles differ)");
    cJSON_Delete(j1);
    cJSON_Delete(j2);
    if (mpirun) {
        /* Open MPI's own allocations outlive MPI_Finalize (LeakSanitizer reports ~120 kB in
         * libmpi and its plugins): leak detection is off for this one command */
        int st = sh("ASAN_OPTIONS=detect_leaks=0 OMPI_ALLOW_RUN_AS_ROOT=1 "
                    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 %s -np 2 "
                    "--oversubscribe %s sweep %s -o %s --jobs 1 --quiet",
                    mpirun, md_bin, sw, d3);
        GV_CHECK(st == 0, "mpirun -np 2 md sweep");
        snprintf(b, sizeof b, "%s/sweep.csv", d3);
        char *tm = gv_test_slurp(b);
        GV_CHECK(ta && tm && !strcmp(ta, tm), "sweep.csv under mpirun -np 2 identical");
        free(tm);
        same = 1;
        for (int i = 0; i < 8; i++) {
            snprintf(a, sizeof a, "%s/%s", d1, names[i]);
            snprintf(b, sizeof b, "%s/%s", d3, names[i]);
            same &= same_outputs(a, b);
        }
        GV_CHECK(same, "every point's data identical under mpirun -np 2");
    } else {
        printf("  (built without MPI: the mpirun comparison is not run)\n");
    }
    /* the JSON summary of a complete sweep */
    GV_CHECK(sh("%s sweep %s -o %s --json", md_bin, sw, d1) == 0, "sweep --json");
    char *js = gv_test_slurp(out_path);
    cJSON *jo = js ? cJSON_Parse(js) : NULL;
    const cJSON *jl = jo ? cJSON_GetObjectItem(jo, "list") : NULL;
    const cJSON *jc = jo ? cJSON_GetObjectItem(jo, "complete") : NULL;
    const cJSON *j0 = jl ? cJSON_GetArrayItem(jl, 0) : NULL;
    const cJSON *js0 = j0 ? cJSON_GetObjectItem(j0, "status") : NULL;
    GV_CHECK(cJSON_IsNumber(jc) && jc->valuedouble == 8 && cJSON_GetArraySize(jl) == 8 &&
                 cJSON_IsString(js0) && !strcmp(js0->valuestring, "skipped"),
             "sweep --json lists 8 complete points, skipped on a rerun");
    cJSON_Delete(jo);
    free(js);
    /* a rerun runs nothing: the hook would kill it at its first poll */
    GV_CHECK(sh("GV_MD_KILL_AT=relax:0 %s sweep %s -o %s", md_bin, sw, d1) == 0 &&
                 gv_test_file_has(out_path, "8 already"),
             "a rerun skips the complete points");
    /* kill a sweep in mid-point, rerun, same files */
    int st = sh("GV_MD_KILL_AT=measure:3000:1 %s sweep %s -o %s --jobs 2 --quiet", md_bin, sw,
                d4);
    GV_CHECK(st == 137, "sweep killed in a point's measurement");
    GV_CHECK(sh("%s sweep %s -o %s --jobs 2 --quiet", md_bin, sw, d4) == 0, "sweep rerun");
    snprintf(b, sizeof b, "%s/sweep.csv", d4);
    tb = (free(tb), gv_test_slurp(b));
    GV_CHECK(ta && tb && !strcmp(ta, tb), "a killed and rerun sweep ends with the same sweep.csv");
    free(ta);
    free(tb);
    /* the sweep file changed under an existing DIR: refused */
    write_text(sw, "relax_steps = 20000\ntransient_cycles = 5\nmeasure_cycles = 10\nruns = 3\n"
                   "f = 50, 100\nx = 1, 2\n[points]\nname, mu\nsmooth, 0\nrough, 0.2\n");
    GV_CHECK(sh("%s sweep %s -o %s", md_bin, sw, d1) == 2 && gv_test_file_has(err_path, "differs"),
             "a point directory of another scene is refused (exit 2)");
}

/* Malformed sweep files: exit 2, the message names the problem, nothing is written. */
static void bad_sweep(const char *text, const char *needle)
{
    char sw[4200], d[4200], what[600];
    snprintf(sw, sizeof sw, "%s/bad.sweep", scratch);
    snprintf(d, sizeof d, "%s/bad_sweep_out", scratch);
    write_text(sw, text);
    int st = sh("%s sweep %s -o %s", md_bin, sw, d);
    snprintf(what, sizeof what, "bad sweep (%s): exit 2", needle);
    GV_CHECK(st == 2, what);
    snprintf(what, sizeof what, "bad sweep: message names '%s'", needle);
    GV_CHECK(gv_test_file_has(err_path, needle), what);
    GV_CHECK(!gv_test_exists(d), "bad sweep: nothing written");
}

static void test_bad_sweeps(void)
{
    bad_sweep("N = 50\nfoo = 1, 2\n", "foo");
    bad_sweep("N = 50, , 70\n", "empty item");
    bad_sweep("N = 50, -3\n", "bad.sweep:1");
    bad_sweep("N = 50\nN = 60\n", "already set");
    bad_sweep("[points]\nname, A\na, 0.01\na, 0.02\n", "two points are named 'a'");
    bad_sweep("[points]\nname, A\na, 0.01, 3\n", "values for the 2 columns");
    bad_sweep("A = 0.01\n[points]\nA\n0.02\n", "[points] column");
    bad_sweep("[points]\nname, dt\nfine, 1e-6\ncoarse, 3e-5\n", "point coarse");
    bad_sweep("A = 0.01\nx = 1, 2\n", "both set");
    bad_sweep("[points]\nname, N\n../up, 50\n", "point name");
    bad_sweep("N = 50\nname = n{N}_{nokey}\n", "nokey");
    bad_sweep("N = 50\nname = n{N\n", "unbalanced");
    /* names of the sweep's own files in DIR, refused before anything is written */
    bad_sweep("N = 50\nname = sweep.csv\n", "the sweep's own file");
    bad_sweep("[points]\nname, N\nsweep.csv.tmp.Ab12Cd, 50\n", "the sweep's own file");
    bad_sweep("x = 1, 2\nname = sweep.csv\n", "the sweep's own file");
    /* a name template, listed without running */
    char sw[4200], d[4200];
    snprintf(sw, sizeof sw, "%s/tmpl.sweep", scratch);
    snprintf(d, sizeof d, "%s/tmpl_out", scratch);
    write_text(sw, "N = 50, 60\nf = 20, 50\nx = 1\nname = n{N}_f{f}\n");
    GV_CHECK(sh("%s sweep %s -o %s --list", md_bin, sw, d) == 0 &&
                 gv_test_file_has(out_path, "n50_f20") && gv_test_file_has(out_path, "n60_f50") &&
                 !gv_test_exists(d),
             "a name template names the points; --list writes nothing");
    write_text(sw, "x = 1, 2\nf = 50\nname = a{A}_x{x}\n");
    GV_CHECK(sh("%s sweep %s -o %s --list", md_bin, sw, d) == 0 &&
                 gv_test_file_has(out_path, "a0.02_x1") && gv_test_file_has(out_path, "a0.04_x2"),
             "{A} of a point given x names the amplitude it runs, x / f");
    GV_CHECK(sh("%s sweep", md_bin) == 2, "md sweep without a file exits 2");
    GV_CHECK(sh("%s sweep --help", md_bin) == 0 && gv_test_file_has(out_path, "[points]"),
             "md sweep --help documents the syntax");
}

/* A grid of 2e5 points (400 x 500) is validated and listed one point at a time: the listing is
 * whole and md's peak resident memory stays under 200 MB (it was about 8 kB a point, 1.6 GB
 * here, when the points were all built first). Measured in a child process, whose
 * RUSAGE_CHILDREN then holds only this md; ASan's quarantine is kept small. */
static void test_big_list(void)
{
    char sw[4200], d[4200], lst[4300];
    snprintf(sw, sizeof sw, "%s/big.sweep", scratch);
    snprintf(d, sizeof d, "%s/big_out", scratch);
    snprintf(lst, sizeof lst, "%s/big.list", scratch);
    size_t cap = 400 * 12 + 500 * 12 + 64, len = 0;
    char *text = malloc(cap);
    if (!text) return;
    len += (size_t)snprintf(text + len, cap - len, "x = 1");
    for (int k = 1; k < 400; k++) len += (size_t)snprintf(text + len, cap - len, ", %g", 1 + 0.01 * k);
    len += (size_t)snprintf(text + len, cap - len, "\nf = 20");
    for (int k = 1; k < 500; k++) len += (size_t)snprintf(text + len, cap - len, ", %g", 20 + 0.1 * k);
    snprintf(text + len, cap - len, "\n");
    write_text(sw, text);
    free(text);
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        char cmd[13000];
        snprintf(cmd, sizeof cmd, "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}"
                                  "quarantine_size_mb=8\" %s sweep %s -o %s --list > %s",
                 md_bin, sw, d, lst);
        int st = system(cmd);
        struct rusage ru;
        getrusage(RUSAGE_CHILDREN, &ru);
        _exit(st != 0 ? 255 : ru.ru_maxrss / 1024 > 254 ? 254 : (int)(ru.ru_maxrss / 1024));
    }
    int status = 0;
    GV_CHECK(pid > 0 && waitpid(pid, &status, 0) == pid && WIFEXITED(status), "the listing ran");
    int mb = WEXITSTATUS(status);
    char what[200];
    snprintf(what, sizeof what, "md sweep --list of 2e5 points: exit 0, peak memory %d MB < 200 MB",
             mb);
    GV_CHECK(mb < 200, what);
    char *l = gv_test_slurp(lst);
    size_t lines = 0;
    for (const char *c = l; c && *c; c++) lines += *c == '\n';
    GV_CHECK(l && lines == 200001 && strstr(l, "x4.99_f69.9") && !gv_test_exists(d),
             "every point listed (the last x4.99_f69.9), nothing written");
    free(l);
}

/* A complete point counts only as the run its scene describes: outputs rerun by hand with
 * another setting, a summary.json of another point, a deleted fields.csv or an empty
 * summary.json are refused by the next sweep (exit 2, naming the directory and what is
 * wrong), never listed complete or reused. */
static void test_sweep_identity(void)
{
    char sw[4200], d[4200], p0[4400], p1[4400];
    snprintf(sw, sizeof sw, "%s/id.sweep", scratch);
    write_text(sw, "relax_steps = 20000\ntransient_cycles = 5\nmeasure_cycles = 10\nruns = 2\n"
                   "x = 1, 2\n");
    snprintf(d, sizeof d, "%s/sw_id", scratch);
    GV_CHECK(sh("%s sweep %s -o %s --quiet", md_bin, sw, d) == 0, "a two-point sweep");
    GV_CHECK(sh("%s sweep %s -o %s", md_bin, sw, d) == 0 && gv_test_file_has(out_path, "2 complete"),
             "rerun: both points complete");
    snprintf(p0, sizeof p0, "%s/x1", d);
    snprintf(p1, sizeof p1, "%s/x2", d);
    GV_CHECK(sh("test -d %s && test -d %s", p0, p1) == 0, "the points are x1 and x2");
    /* point x1 rerun by hand with another time step */
    GV_CHECK(sh("%s run %s/scene --set dt=4e-6 -o %s --quiet", md_bin, p0, p0) == 0,
             "x1 rerun by hand with dt = 4e-6");
    GV_CHECK(sh("%s sweep %s -o %s", md_bin, sw, d) == 2 && gv_test_file_has(err_path, "dt") &&
                 gv_test_file_has(err_path, "x1"),
             "the next sweep refuses x1's outputs, naming dt");
    GV_CHECK(sh("%s sweep %s -o %s --reuse %s --list", md_bin, sw, d, d) != 0 ||
                 !gv_test_file_has(out_path, "reusable"),
             "and does not offer them for reuse");
    GV_CHECK(sh("rm -rf %s && %s sweep %s -o %s --quiet", p0, md_bin, sw, d) == 0,
             "x1 removed and redone by the sweep");
    GV_CHECK(sh("cp %s/summary.json %s/summary.json && %s sweep %s -o %s", p1, p0, md_bin, sw, d) ==
                     2 &&
                 gv_test_file_has(err_path, "x1") && gv_test_file_has(err_path, "different runs"),
             "x2's summary.json in x1 is refused: the files are of different runs");
    GV_CHECK(sh("rm -rf %s && %s sweep %s -o %s --quiet", p0, md_bin, sw, d) == 0,
             "x1 redone again");
    GV_CHECK(sh("rm -f %s/fields.csv && %s sweep %s -o %s", p1, md_bin, sw, d) == 2 &&
                 gv_test_file_has(err_path, "fields.csv"),
             "a point without its fields.csv is refused, naming it");
    GV_CHECK(sh("rm -rf %s && %s sweep %s -o %s --quiet && : > %s/summary.json && %s sweep %s -o %s",
                p1, md_bin, sw, d, p1, md_bin, sw, d) == 2,
             "a point with an empty summary.json is refused");
    /* two sweeps started together into one directory: the second is refused while the first
     * writes its points (their locks), the first finishes, and a rerun finds both complete */
    char lk[4200], two[4200];
    snprintf(lk, sizeof lk, "%s/sw_lock", scratch);
    snprintf(two, sizeof two, "%s/long.sweep", scratch);
    write_text(two, "relax_steps = 20000\ntransient_cycles = 5\nmeasure_cycles = 100\nruns = 2\n"
                    "x = 1, 2\n");
    int st = sh("%s sweep %s -o %s --jobs 2 --quiet & p=$!; sleep 0.2; "
                "%s sweep %s -o %s --jobs 2 --quiet 2>%s/second.err; s=$?; wait $p; a=$?; "
                "test $s -eq 2 && test $a -eq 0",
                md_bin, two, lk, md_bin, two, lk, scratch);
    char err2[4300];
    snprintf(err2, sizeof err2, "%s/second.err", scratch);
    GV_CHECK(st == 0 && gv_test_file_has(err2, "another md process"),
             "a second sweep into the same points while the first runs: exit 2, naming the lock");
    GV_CHECK(sh("%s sweep %s -o %s", md_bin, two, lk) == 0 && gv_test_file_has(out_path, "2 complete"),
             "the first sweep's points are complete");
    /* a point left incomplete with a killed write's temporary file: the sweep that takes it
     * over (its lock held) removes the file and completes the point */
    GV_CHECK(sh("rm %s/x1/summary.json && touch %s/x1/summary.json.tmp.QQ12zz && %s sweep %s -o %s "
                "--quiet && test ! -e %s/x1/summary.json.tmp.QQ12zz && test -s %s/x1/summary.json",
                lk, lk, md_bin, two, lk, lk, lk) == 0,
             "the sweep redoing a point removes its stale temporary file");
}

/* A copy of text with the first `from` replaced by `to` (malloc'd; NULL when absent). */
static char *replace_first(const char *text, const char *from, const char *to)
{
    const char *at = strstr(text, from);
    if (!at) return NULL;
    size_t a = (size_t)(at - text), nf = strlen(from), nt = strlen(to), n = strlen(text);
    char *out = malloc(n - nf + nt + 1);
    if (!out) return NULL;
    memcpy(out, text, a);
    memcpy(out + a, to, nt);
    memcpy(out + a + nt, at + nf, n - a - nf + 1);
    return out;
}

/* In `path`, the first `from` replaced by `to`; 0 when done. */
static int edit_file(const char *path, const char *from, const char *to)
{
    char *t = gv_test_slurp(path), *u = t ? replace_first(t, from, to) : NULL;
    if (u) write_text(path, u);
    free(t);
    free(u);
    return u ? 0 : -1;
}

/* md run -o DIR is locked while it runs: a second md run, or --resume once the first has
 * checkpointed, into DIR is refused (exit 2), the first finishes. A point whose outputs record its keys but are of other
 * parameters as run (an md with another default dt, made by hand here: the dt line dropped,
 * the digests made consistent) is refused by its sweep through the run identity alone. */
static void test_run_lock_and_identity(void)
{
    char d[4200], e2[4300], e3[4300];
    snprintf(d, sizeof d, "%s/run_lock", scratch);
    snprintf(e2, sizeof e2, "%s/second_run.err", scratch);
    snprintf(e3, sizeof e3, "%s/resume_run.err", scratch);
    /* before its first checkpoint only the lock stands in the way; after it, --resume too.
     * The first run is long and stopped by SIGTERM once the second has been refused (exit
     * 143: it checkpoints and gives its lock up), so the test takes seconds in every build. */
    const char *lng = "--set relax_steps=20000 --set transient_cycles=5 --set "
                      "measure_cycles=100000 --set runs=2 --jobs 2";
    char lk[4600];
    snprintf(lk, sizeof lk, "%s/.lock", d);
    int st = sh("rm -rf %s; %s run %s -o %s --quiet & p=$!; sleep 0.3; timeout 60 %s run --set "
                "runs=1 -o %s --quiet 2>%s; s=$?; kill -TERM $p; wait $p; a=$?; test $s -eq 2 && test $a -eq 143",
                d, md_bin, lng, d, md_bin, d, e2);
    GV_CHECK(st == 0 && gv_test_file_has(e2, "another md process") && !gv_test_exists(lk),
             "md run -o DIR while another md run writes DIR: exit 2; the first, stopped, leaves "
             "no lock file");
    st = sh("rm -rf %s; %s run %s --set checkpoint_seconds=0.05 -o %s --quiet & p=$!; "
            "for k in $(seq 100); do test -e %s/checkpoint/scene && break; sleep 0.1; done; "
            "timeout 60 %s run --resume %s --quiet 2>%s; r=$?; kill -TERM $p; wait $p; a=$?; "
            "test $r -eq 2 && test $a -eq 143",
            d, md_bin, lng, d, d, md_bin, d, e3);
    GV_CHECK(st == 0 && gv_test_file_has(e3, "another md process"),
             "md run --resume DIR while the run writes DIR: exit 2");
    char sumj[4600], fl[4600], fp[4600];
    snprintf(sumj, sizeof sumj, "%s/summary.json", d);
    snprintf(fl, sizeof fl, "%s/fields.csv", d);
    GV_CHECK(sh("rm -rf %s; %s run %s -o %s --quiet", d, md_bin, FAST, d) == 0 &&
                 gv_test_exists(sumj) && gv_test_exists(fl) && !gv_test_exists(lk),
             "a finished run's outputs, and its lock file gone");
    /* the identity-only case, on a point of a one-point sweep */
    char sw[4200], sd[4200], pt[4400];
    snprintf(sw, sizeof sw, "%s/one.sweep", scratch);
    write_text(sw, "relax_steps = 20000\ntransient_cycles = 5\nmeasure_cycles = 10\nruns = 2\n"
                   "x = 1, 2\n");
    snprintf(sd, sizeof sd, "%s/sw_one", scratch);
    snprintf(pt, sizeof pt, "%s/x1", sd);
    GV_CHECK(sh("%s sweep %s -o %s --quiet && %s run %s/scene --set dt=4e-6 -o %s --quiet", md_bin,
                sw, sd, md_bin, pt, pt) == 0,
             "a sweep, and its point x1 rerun by hand with dt = 4e-6");
    snprintf(lk, sizeof lk, "%s/x2/.lock", sd);
    GV_CHECK(!gv_test_exists(lk), "a finished sweep leaves no lock file in its points");
    snprintf(sumj, sizeof sumj, "%s/summary.json", pt);
    snprintf(fl, sizeof fl, "%s/fields.csv", pt);
    snprintf(fp, sizeof fp, "%s/fields_plate.csv", pt);
    int edited = edit_file(fl, "# param dt = 4e-6  (--set)\n", "") == 0 &&
                 edit_file(fp, "# param dt = 4e-6  (--set)\n", "") == 0 &&
                 edit_file(sumj, "\"dt\":\t4e-06", "\"dt\":\t5e-06") == 0 &&
                 gv_test_md_reseal(pt) == 0;
    GV_CHECK(edited, "x1's outputs made to record the sweep's keys");
    GV_CHECK(sh("%s sweep %s -o %s", md_bin, sw, sd) == 2 &&
                 gv_test_file_has(err_path, "other parameters as run") &&
                 gv_test_file_has(err_path, "x1"),
             "the sweep refuses x1: its run identity is of other parameters");
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: test_md_scaleout PATH_TO_MD SCRATCH_DIR [MPIRUN]\n");
        return 2;
    }
    md_bin = argv[1];
    scratch = argv[2];
    mpirun = argc > 3 && argv[3][0] ? argv[3] : NULL;
    char cmd[4300];
    snprintf(cmd, sizeof cmd, "rm -rf %s && mkdir -p %s", scratch, scratch);
    if (gv_test_run(cmd, NULL, NULL) != 0) return 2;
    snprintf(out_path, sizeof out_path, "%s/stdout.txt", scratch);
    snprintf(err_path, sizeof err_path, "%s/stderr.txt", scratch);
    setenv("GV_NO_PROGRESS", "1", 1);
    test_jobs();
    test_threaded_run();
    test_kill_phases();
    test_resume_x_and_refusal();
    test_signals();
    test_bad_checkpoints();
    test_sweep();
    test_sweep_identity();
    test_run_lock_and_identity();
    test_bad_sweeps();
    test_big_list();
    return gv_test_summary("test_md_scaleout");
}
