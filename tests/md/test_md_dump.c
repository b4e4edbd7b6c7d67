/* test_md_dump.c: md run --dump (run 0's particle frames at fixed phases, dump.xyz) and md
 * snapshot through the command line:
 *   - the schedule: the frames, cycles and phase bins the test derives from the window
 *     (md_dump.h's rule, computed here), each frame's phase b/K to half a step, its time, step,
 *     plate position A sin(2 pi phase) and velocity, ids in order, x in [0, W), z = 0, the
 *     radii the same in every frame;
 *   - positions against the physics: one disk riding the plate (Gamma = 0.16) sits at
 *     y = y_b + r and moves with the plate in every frame;
 *   - the set: dump.xyz is in summary.json's identity.files with its digest; without --dump
 *     no dump.xyz, and the tables' data are the same bytes with and without --dump;
 *   - resume: killed in run 0's measurement (after frames were taken), in its transient (before
 *     any), and in run 1 after run 0 finished (its frames then come from its result record):
 *     the resumed dump.xyz is byte-identical to the uninterrupted one;
 *   - md snapshot: a PNG of a frame (its size), an animated GIF of a cycle;
 *   - bad input exits 2 with a message naming the problem and writes nothing: --dump 0, -1,
 *     1.5, abc, 2e6, dump_phases = 0 or beyond a period, a window without a whole cycle, a
 *     dump too big, --dump with --resume, a directory named dump.xyz in -o; md snapshot on a
 *     missing, empty, truncated (inside a frame and at a frame's end) or foreign file, frames
 *     of two dumps, a FIFO, a directory, a frame not in the file, a bad -o, no gnuplot on PATH.
 *
 * usage: test_md_dump PATH_TO_MD SCRATCH_DIR
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "gv_test.h"
#include "gv_util.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static const char *md_bin, *scratch;
static char out_path[4200], err_path[4200];

/* N = 50, W = 1, f = 50 Hz, dt = 5e-6: P = 4000 steps per period; window of 10 cycles after a
 * transient of 5 */
static const char *FAST = "--set relax_steps=20000 --set transient_cycles=5 "
                          "--set measure_cycles=10 --set checkpoint_seconds=0 --quiet";

static int sh(const char *fmt, ...)
{
    char cmd[16000];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    return gv_test_run(cmd, out_path, err_path);
}

/* One frame of a dump as this test reads it (its own reader, independent of md's). */
typedef struct {
    long n, frame, frames, cycle, bin, step;
    double phase, time, yb, vb, W, A, f;
    double *v; /* per particle: id, r, x, y, z, vx, vy, vz, class */
} frame;

static double key_num(const char *line, const char *key)
{
    char pat[64];
    snprintf(pat, sizeof pat, " %s=", key);
    const char *p = strstr(line, pat);
    return p ? strtod(p + strlen(pat), NULL) : NAN;
}

/* The frames of the dump at path (NULL if it cannot be read or is malformed); *nf frames. */
static frame *read_frames(const char *path, size_t *nf, char **comment0)
{
    char *t = gv_test_slurp(path);
    *nf = 0;
    if (!t) return NULL;
    frame *fr = NULL;
    size_t cap = 0;
    char *save = NULL, *ln = strtok_r(t, "\n", &save);
    int bad = 0;
    while (ln && !bad) {
        if (*nf == cap) {
            cap = cap ? 2 * cap : 32;
            fr = realloc(fr, cap * sizeof *fr);
        }
        frame *f = &fr[(*nf)++];
        f->n = atol(ln);
        char *c = strtok_r(NULL, "\n", &save);
        if (!c || f->n < 1) {
            bad = 1;
            break;
        }
        if (comment0 && *nf == 1) *comment0 = strdup(c);
        f->frame = (long)key_num(c, "frame");
        f->frames = (long)key_num(c, "frames");
        f->cycle = (long)key_num(c, "cycle");
        f->bin = (long)key_num(c, "bin");
        f->step = (long)key_num(c, "step");
        f->phase = key_num(c, "phase");
        f->time = key_num(c, "time");
        f->yb = key_num(c, "plate_y");
        f->vb = key_num(c, "plate_vy");
        f->W = key_num(c, "W");
        f->A = key_num(c, "A");
        f->f = key_num(c, "f");
        f->v = malloc((size_t)f->n * 9 * sizeof *f->v);
        for (long k = 0; k < f->n && !bad; k++) {
            char *pl = strtok_r(NULL, "\n", &save);
            double *v = f->v + 9 * k;
            char sp[8];
            if (!pl || sscanf(pl, "%lf %7s %lf %lf %lf %lf %lf %lf %lf %lf", &v[0], sp, &v[1],
                              &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8]) != 10)
                bad = 1;
        }
        ln = strtok_r(NULL, "\n", &save);
    }
    free(t);
    if (bad) {
        for (size_t k = 0; k < *nf; k++) free(fr[k].v);
        free(fr);
        *nf = 0;
        return NULL;
    }
    return fr;
}

static void free_frames(frame *fr, size_t nf)
{
    for (size_t k = 0; k < nf; k++) free(fr[k].v);
    free(fr);
}

/* The test's own schedule (md_dump.h): P steps per period, the window's steps [n_tr, n_tr +
 * n_me]; cycles from the first whose phase 0 is at or after n_tr, every E-th, whole cycles. */
static size_t expected(double P, double transient, double measure, long E, long K, long *cyc,
                       size_t max)
{
    long n_tr = lround(transient * P), n_end = n_tr + lround(measure * P);
    long c = 0;
    while (lround(c * P) < n_tr) c++;
    size_t n = 0;
    for (; lround((c + (K - 1.0) / K) * P) <= n_end && n < max; c += E) cyc[n++] = c;
    return n;
}

/* The schedule, the columns and the plate in every frame of a default-bed dump. */
static void test_schedule(void)
{
    char d[4200], p[4300];
    snprintf(d, sizeof d, "%s/sched", scratch);
    GV_CHECK(sh("rm -rf %s && %s run %s --set runs=2 --dump 2 --set dump_phases=5 -o %s", d, md_bin,
                FAST, d) == 0,
             "md run --dump 2 --set dump_phases=5 exits 0");
    snprintf(p, sizeof p, "%s/dump.xyz", d);
    size_t nf;
    char *c0 = NULL;
    frame *fr = read_frames(p, &nf, &c0);
    GV_CHECK(fr != NULL, "dump.xyz read: a count line, a comment line and 10 columns per particle");
    if (!fr) return;
    long cyc[64];
    const double P = 1 / (50 * 5e-6);
    size_t ncyc = expected(P, 5, 10, 2, 5, cyc, 64);
    /* window: steps 20000 .. 60000; cycles 5, 7, 9, 11, 13 (13 + 4/5 periods = step 55200) */
    GV_CHECK(ncyc == 5 && cyc[0] == 5, "the test's schedule: 5 cycles from cycle 5");
    GV_CHECK(nf == 5 * ncyc, "frames: dump_phases per dumped cycle");
    int ok_hdr = 1, ok_phase = 1, ok_plate = 1, ok_cols = 1, ok_r = 1;
    for (size_t j = 0; j < nf; j++) {
        frame *f = &fr[j];
        long c = cyc[j / 5], b = (long)(j % 5);
        long step = lround((c + b / 5.0) * P);
        ok_hdr &= f->n == 50 && f->frame == (long)j && f->frames == (long)nf && f->cycle == c &&
                  f->bin == b && f->step == step && f->W == 1 && f->A == 0.05 && f->f == 50;
        double dph = fabs(f->phase - b / 5.0);
        ok_phase &= fmin(dph, 1 - dph) <= 0.5 / P + 1e-9 && fabs(f->time - step * 5e-6) < 1e-9;
        ok_plate &= fabs(f->yb - 0.05 * sin(2 * M_PI * f->phase)) < 1e-9 &&
                    fabs(f->vb - 2 * M_PI * 0.05 * 50 * cos(2 * M_PI * f->phase)) < 1e-7;
        for (long k = 0; k < f->n; k++) {
            const double *v = f->v + 9 * k;
            ok_cols &= v[0] == (double)k && v[2] >= 0 && v[2] < 1 && v[4] == 0 && v[7] == 0 &&
                       (v[8] == 0 || v[8] == 1) && v[3] > -0.05;
            ok_r &= v[1] >= 0.06 && v[1] <= 0.14 && v[1] == fr[0].v[9 * k + 1];
        }
    }
    GV_CHECK(ok_hdr, "every frame: N, frame index, cycle, bin, step and drive as scheduled");
    GV_CHECK(ok_phase, "every frame at phase b/K to half a step, at its step's time");
    GV_CHECK(ok_plate, "plate_y = A sin(2 pi phase), plate_vy = 2 pi A f cos(2 pi phase)");
    GV_CHECK(ok_cols, "ids 0..N-1 in order, x in [0, W), z = 0, class 0 or 1, above the plate");
    GV_CHECK(ok_r, "radii in [0.06, 0.14], the same in every frame");
    GV_CHECK(c0 && strstr(c0, "pbc=\"T F F\"") && strstr(c0, "Lattice=\"1 0 0 0 10000 0 0 0 ") &&
                 strstr(c0, " params=\"") && strstr(c0, " run=0 ") && strstr(c0, " seed="),
             "the first comment: the periodic box, run 0, its seed, the parameters");
    free(c0);
    free_frames(fr, nf);
    /* the manifest records dump.xyz and its digest */
    snprintf(p, sizeof p, "%s/summary.json", d);
    cJSON *j = gv_test_json_file(p);
    const cJSON *id = j ? cJSON_GetObjectItemCaseSensitive(j, "identity") : NULL;
    const cJSON *files = id ? cJSON_GetObjectItemCaseSensitive(id, "files") : NULL;
    const cJSON *dd = files ? cJSON_GetObjectItemCaseSensitive(files, "dump.xyz") : NULL;
    snprintf(p, sizeof p, "%s/dump.xyz", d);
    char *t = gv_test_slurp(p), dig[32] = "";
    if (t) gv_digest_text(gv_fnv1a64(t, strlen(t), GV_FNV1A64_INIT), dig);
    GV_CHECK(cJSON_IsString(dd) && !strcmp(dd->valuestring, dig),
             "summary.json's identity.files records dump.xyz with its digest");
    free(t);
    cJSON_Delete(j);
    /* without --dump: no dump.xyz, none in the manifest, the same data */
    char e[4200];
    snprintf(e, sizeof e, "%s/nodump", scratch);
    GV_CHECK(sh("rm -rf %s && %s run %s --set runs=2 -o %s", e, md_bin, FAST, e) == 0,
             "the same run without --dump");
    snprintf(p, sizeof p, "%s/dump.xyz", e);
    GV_CHECK(!gv_test_exists(p), "without --dump: no dump.xyz");
    snprintf(p, sizeof p, "%s/summary.json", e);
    char *sj = gv_test_slurp(p);
    GV_CHECK(sj && !strstr(sj, "\"dump.xyz\""), "without --dump: none in the manifest");
    free(sj);
    static const char *const tables[] = {"fields.csv", "fields_plate.csv", "fields_phase.csv",
                                         "phase.csv", "fields_species.csv"};
    int same = 1;
    for (size_t k = 0; k < 5; k++) {
        char pa[4300], pb[4300];
        snprintf(pa, sizeof pa, "%s/%s", d, tables[k]);
        snprintf(pb, sizeof pb, "%s/%s", e, tables[k]);
        char *ta = gv_test_data_lines(pa), *tb = gv_test_data_lines(pb);
        same &= ta && tb && !strcmp(ta, tb);
        free(ta);
        free(tb);
    }
    GV_CHECK(same, "the tables' data are the same bytes with and without --dump");
}

/* One disk riding the plate at Gamma = 0.16 (A = 0.01, f = 20): in every frame it sits on the
 * plate, y = y_b + r (less the overlap m (g + a)/k_n < 1e-6 cm), with the plate's velocity. */
static void test_one_disk(void)
{
    char d[4200], p[4300];
    snprintf(d, sizeof d, "%s/disk", scratch);
    GV_CHECK(sh("rm -rf %s && %s run %s --set N=1 --set radius_sd=0 --set A=0.01 --set f=20 "
                "--set runs=1 --dump 1 --set dump_phases=8 -o %s",
                d, md_bin, FAST, d) == 0,
             "one disk on the plate, --dump 1");
    snprintf(p, sizeof p, "%s/dump.xyz", d);
    size_t nf;
    frame *fr = read_frames(p, &nf, NULL);
    GV_CHECK(fr && nf == 8 * 10, "one disk: 8 frames in each of the window's 10 whole cycles");
    const double V = 2 * M_PI * 0.01 * 20;
    int ok_y = nf > 0, ok_v = nf > 0;
    double worst = 0;
    for (size_t j = 0; fr && j < nf; j++) {
        const double *v = fr[j].v;
        double dy = v[3] - (fr[j].yb + v[1]);
        worst = fmax(worst, fabs(dy));
        ok_y &= fabs(dy) < 1e-5 && fr[j].n == 1 && v[1] == 0.1;
        ok_v &= fabs(v[6] - fr[j].vb) < 1e-3 * V && fabs(v[5]) < 1e-9;
    }
    printf("one disk: largest |y - (y_b + r)| over %zu frames %.3g cm\n", nf, worst);
    GV_CHECK(ok_y, "one disk: y = y_b + r to 1e-5 cm in every frame");
    GV_CHECK(ok_v, "one disk: vy = the plate's velocity to 1e-3 of 2 pi A f, vx = 0");
    if (fr) free_frames(fr, nf);
}

/* Killed and resumed: the same dump.xyz, byte for byte. */
static void kill_resume(const char *name, const char *hook, const char *extra, const char *ref)
{
    char d[4200], what[600];
    snprintf(d, sizeof d, "%s/kill_%s", scratch, name);
    int st = sh("rm -rf %s && GV_MD_KILL_AT=%s %s run %s --set runs=2 --dump 2 %s -o %s", d, hook,
                md_bin, FAST, extra, d);
    snprintf(what, sizeof what, "%s: killed (137), no dump.xyz yet", name);
    char p[4300], q[4300];
    snprintf(p, sizeof p, "%s/dump.xyz", d);
    GV_CHECK(st == 137 && !gv_test_exists(p), what);
    st = sh("%s run --resume %s --quiet", md_bin, d);
    snprintf(what, sizeof what, "%s: resumed (exit 0)", name);
    GV_CHECK(st == 0, what);
    snprintf(q, sizeof q, "%s/dump.xyz", ref);
    char *a = gv_test_slurp(p), *b = gv_test_slurp(q);
    snprintf(what, sizeof what, "%s: dump.xyz byte-identical to the uninterrupted run's", name);
    GV_CHECK(a && b && !strcmp(a, b), what);
    free(a);
    free(b);
}

/* The first frame's params="..." cut out of a dump's text (the rest moved up). */
static void strip_params(char *t)
{
    char *p = t ? strstr(t, " params=\"") : NULL, *q = p ? strchr(p + 9, '"') : NULL;
    if (q) memmove(p, q + 1, strlen(q + 1) + 1);
}

static void test_resume(void)
{
    char ref[4200], ref2[4200];
    snprintf(ref, sizeof ref, "%s/kref", scratch);
    snprintf(ref2, sizeof ref2, "%s/kref2", scratch);
    GV_CHECK(sh("rm -rf %s && %s run %s --set runs=2 --dump 2 -o %s", ref, md_bin, FAST, ref) == 0,
             "the uninterrupted run");
    GV_CHECK(sh("rm -rf %s && %s run %s --set runs=2 --dump 2 --set checkpoint_seconds=1000 "
                "--jobs 1 -o %s",
                ref2, md_bin, FAST, ref2) == 0,
             "the uninterrupted run with result records");
    /* run 0 killed at measurement step 30000: 8 of its 20 frames taken (cycles 5 and 7) */
    kill_resume("measure", "measure:30000:0", "", ref);
    kill_resume("transient", "transient:5000:0", "", ref);
    /* --jobs 1: run 0 finishes (its result record, frames included) before run 1 is killed */
    kill_resume("run1", "measure:1000:1", "--set checkpoint_seconds=1000 --jobs 1", ref2);
    char *a, *b, p[4300], q[4300];
    snprintf(p, sizeof p, "%s/dump.xyz", ref);
    snprintf(q, sizeof q, "%s/dump.xyz", ref2);
    a = gv_test_slurp(p);
    b = gv_test_slurp(q);
    strip_params(a);
    strip_params(b);
    GV_CHECK(a && b && !strcmp(a, b), "checkpoint_seconds and --jobs do not change dump.xyz "
                                      "(but for the first frame's params)");
    free(a);
    free(b);
}

/* md run refuses bad dump settings: exit 2, the problem named, no directory. */
static void bad_run(const char *args, const char *needle)
{
    char d[4200], what[700];
    snprintf(d, sizeof d, "%s/bad", scratch);
    int st = sh("rm -rf %s && %s run %s %s -o %s", d, md_bin, FAST, args, d);
    snprintf(what, sizeof what, "md run %s: exit 2 naming '%s', nothing written", args, needle);
    GV_CHECK(st == 2 && gv_test_file_has(err_path, needle) && !gv_test_exists(d), what);
}

static void test_bad_run(void)
{
    bad_run("--dump 0", "--dump");
    bad_run("--dump -1", "--dump");
    bad_run("--dump 1.5", "--dump");
    bad_run("--dump abc", "--dump");
    bad_run("--dump 2e6", "--dump");
    bad_run("--dump", "--dump");
    bad_run("--set dump_every=-1", "dump_every");
    bad_run("--dump 1 --set dump_phases=0", "dump_phases");
    bad_run("--dump 1 --set f=1000 --set dump_phases=500", "dump_phases");
    bad_run("--dump 1 --set measure_cycles=0.9", "whole vibration cycle");
    bad_run("--dump 1 --set dump_phases=1000 --set measure_cycles=200", "particle lines");
    char d[4200], p[4300];
    snprintf(d, sizeof d, "%s/kref", scratch);
    GV_CHECK(sh("%s run --resume %s --dump 3", md_bin, d) == 2 &&
                 gv_test_file_has(err_path, "--resume DIR takes the scene"),
             "--dump with --resume: exit 2");
    snprintf(d, sizeof d, "%s/dirdump", scratch);
    snprintf(p, sizeof p, "%s/dump.xyz", d);
    GV_CHECK(sh("rm -rf %s && mkdir -p %s && %s run %s --dump 2 -o %s", d, p, md_bin, FAST, d) ==
                     2 &&
                 gv_test_file_has(err_path, "dump.xyz"),
             "-o DIR holding a directory dump.xyz: exit 2 naming it");
}

/* The PNG's width and height from its IHDR chunk (0 if not a PNG). */
static void png_size(const char *path, long *w, long *h)
{
    *w = *h = 0;
    FILE *f = fopen(path, "rb");
    unsigned char b[24];
    if (f && fread(b, 1, 24, f) == 24 && !memcmp(b, "\x89PNG", 4) && !memcmp(b + 12, "IHDR", 4)) {
        *w = (long)b[16] << 24 | (long)b[17] << 16 | (long)b[18] << 8 | b[19];
        *h = (long)b[20] << 24 | (long)b[21] << 16 | (long)b[22] << 8 | b[23];
    }
    if (f) fclose(f);
}

/* md snapshot on bad input: exit 2, the problem named, no picture and no temporary file. */
static void bad_snap(const char *in, const char *args, const char *needle)
{
    char o[4200], what[800];
    snprintf(o, sizeof o, "%s/snapout", scratch);
    int st = sh("rm -rf %s && mkdir %s && %s snapshot %s %s", o, o, md_bin, in, args);
    int named = gv_test_file_has(err_path, needle);
    int empty = sh("test -z \"$(ls -A %s)\"", o) == 0;
    snprintf(what, sizeof what, "md snapshot %s %s: exit 2 naming '%s', nothing written", in, args,
             needle);
    GV_CHECK(st == 2 && named && empty, what);
}

static void test_snapshot(void)
{
    char dump[4300], png[4300], gif[4300];
    snprintf(dump, sizeof dump, "%s/sched/dump.xyz", scratch);
    snprintf(png, sizeof png, "%s/frame.png", scratch);
    snprintf(gif, sizeof gif, "%s/cycle.gif", scratch);
    GV_CHECK(sh("%s snapshot %s -o %s --frame 7", md_bin, dump, png) == 0,
             "md snapshot --frame 7 exits 0");
    long w, h;
    png_size(png, &w, &h);
    printf("snapshot: %ld x %ld px\n", w, h);
    GV_CHECK(w >= 400 && h > w, "a PNG taller than wide (W = 1 cm, the bed a few cm high)");
    GV_CHECK(sh("%s snapshot %s -o %s --frame 7 --cycle", md_bin, dump, gif) == 0 &&
                 gv_test_file_has(err_path, "frames 5 to 9"),
             "md snapshot --cycle: the frames of frame 7's cycle, 5 to 9");
    char *g = gv_test_slurp(gif);
    GV_CHECK(g && !strncmp(g, "GIF89a", 6), "an animated GIF (GIF89a)");
    free(g);
    char bad[4300], o[4300];
    snprintf(o, sizeof o, "%s/snapout/x.png", scratch);
    char arg[4400];
    snprintf(arg, sizeof arg, "-o %s", o);
    snprintf(bad, sizeof bad, "%s/missing.xyz", scratch);
    bad_snap(bad, arg, "missing.xyz");
    snprintf(bad, sizeof bad, "%s/empty.xyz", scratch);
    sh(": > %s", bad);
    bad_snap(bad, arg, "empty");
    snprintf(bad, sizeof bad, "%s/cut.xyz", scratch);
    sh("head -c 20000 %s > %s && true", dump, bad);
    bad_snap(bad, arg, "truncated");
    snprintf(bad, sizeof bad, "%s/cut2.xyz", scratch);
    sh("head -n %d %s > %s && true", 3 * 52, dump, bad); /* three whole frames of the 25 */
    bad_snap(bad, arg, "announce");
    snprintf(bad, sizeof bad, "%s/mixed.xyz", scratch); /* frame 2 of another dump's count */
    sh("sed '%ds/ frames=25 / frames=24 /' %s > %s && true", 2 * 52 + 2, dump, bad);
    bad_snap(bad, arg, "frames (not the first's)");
    snprintf(bad, sizeof bad, "%s/sched/fields.csv", scratch);
    bad_snap(bad, arg, "particle count");
    snprintf(bad, sizeof bad, "%s/fifo.xyz", scratch);
    sh("rm -f %s && mkfifo %s", bad, bad);
    bad_snap(bad, arg, "FIFO");
    snprintf(bad, sizeof bad, "%s/sched", scratch);
    bad_snap(bad, arg, "directory");
    char a25[4500];
    snprintf(a25, sizeof a25, "%s --frame 25", arg);
    bad_snap(dump, a25, "--frame 25");
    char oo[4400];
    snprintf(oo, sizeof oo, "-o %s/snapout/x.jpg", scratch);
    bad_snap(dump, oo, ".png or .gif");
    snprintf(oo, sizeof oo, "-o %s/snapout/x.png --cycle", scratch);
    bad_snap(dump, oo, ".gif");
    snprintf(oo, sizeof oo, "-o %s/snapout/nodir/x.png", scratch);
    bad_snap(dump, oo, "-o");
    char cmd[9000];
    snprintf(cmd, sizeof cmd,
             "rm -rf %s/snapout && mkdir %s/snapout && PATH=/nonexistent %s "
             "snapshot %s -o %s",
             scratch, scratch, md_bin, dump, o);
    GV_CHECK(gv_test_run(cmd, out_path, err_path) == 2 && gv_test_file_has(err_path, "gnuplot") &&
                 !gv_test_exists(o),
             "no gnuplot on PATH: exit 2 naming it, nothing written");
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: test_md_dump PATH_TO_MD SCRATCH_DIR\n");
        return 2;
    }
    md_bin = argv[1];
    scratch = argv[2];
    if (gv_test_fresh_dir(scratch, out_path, err_path, sizeof out_path)) return 1;
    test_schedule();
    test_one_disk();
    test_resume();
    test_bad_run();
    test_snapshot();
    return gv_test_summary("test_md_dump");
}
