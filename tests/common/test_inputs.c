/* test_inputs.c: inputs that are not regular files, and control characters in headers, through
 * the haff and md command lines.
 *
 * Every file a program reads is refused when it is a FIFO with no writer, a device (/dev/null,
 * /dev/zero), a directory or a symbolic link to a FIFO or a device: exit status 2, a message
 * naming the path and what it is, nothing written. Each command runs under `timeout -k 5 10`,
 * so a program that opens the FIFO (and blocks) or reads /dev/zero (and never ends) exits 124,
 * or 137 when SIGTERM does not end it (md, its run thread blocked in open()), instead of
 * hanging the suite. Cases: haff solve --scene, md run SCENE, haff compare --md DIR
 * (DIR/fields.csv or DIR/summary.json), md run --resume DIR (DIR/checkpoint/run-0000.ckpt),
 * haff compare --scene, haff paper --qi-fit, md sweep SWEEP and md sweep --reuse.
 *
 * A scene path holding a newline, a tab and an ESC: the CSV provenance header of haff solve
 * and md run stays '#' lines (the path escaped as \n, \t, \x1b), and so does a message naming
 * a missing file of such a name.
 *
 * usage: test_inputs PATH_TO_HAFF PATH_TO_MD SCRATCH_DIR SOURCE_DIR
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h" /* GV_PRINTF */
#include "gv_test.h"

static const char *haff, *md, *scratch, *src;
static char out_path[4096], err_path[4096];

static int sh(const char *fmt, ...) GV_PRINTF(1, 2);
static void fixture(const char *what, const char *fmt, ...) GV_PRINTF(2, 3);

/* Run the formatted command under `timeout -k 5 10` (stdout, stderr captured); its exit
 * status. */
static int sh(const char *fmt, ...)
{
    char cmd[16384];
    int n = snprintf(cmd, sizeof cmd, "timeout -k 5 10 ");
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd + n, sizeof cmd - (size_t)n, fmt, ap);
    va_end(ap);
    return gv_test_run(cmd, out_path, err_path);
}

/* A shell command that must succeed (fixtures). */
static void fixture(const char *what, const char *fmt, ...)
{
    char cmd[16384];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    GV_CHECK(gv_test_run(cmd, NULL, NULL) == 0, what);
}

/* The inputs of each class, made under scratch: name (relative to scratch, or absolute), what
 * it is, and whether it is a symbolic link to that. */
typedef struct {
    const char *path, *noun;
    int link;
} input_class;

static const input_class classes[] = {
    {"fifo", "a FIFO", 0},      {"/dev/null", "a character device", 0},
    {"/dev/zero", "a character device", 0}, {"dir", "a directory", 0},
    {"link_fifo", "a FIFO", 1}, {"link_zero", "a character device", 1},
};

/* The words of the refusal of a `noun`, through a link or not. */
static const char *kind_text(const char *noun, int link)
{
    static char buf[200];
    snprintf(buf, sizeof buf, "is %s%s, not a regular file", link ? "a symbolic link to " : "",
             noun);
    return buf;
}
#define NCLASS (sizeof classes / sizeof classes[0])

/* An absolute path for class k. */
static void class_path(size_t k, char *out, size_t n)
{
    const char *p = classes[k].path;
    if (p[0] == '/')
        snprintf(out, n, "%s", p);
    else
        snprintf(out, n, "%s/%s", scratch, p);
}

/* Exit status st of `what` is a refusal: 2 (not 124 or 137: no hang), stderr naming `name`
 * and `kind`. */
static void refused(int st, const char *what, const char *name, const char *kind)
{
    char msg[9000];
    snprintf(msg, sizeof msg, "%s: exit 2 (got %d%s)", what, st,
             st == 124 || st == 137 ? ", timed out" : "");
    GV_CHECK(st == 2, msg);
    snprintf(msg, sizeof msg, "%s: the message names %s and says '%s'", what, name, kind);
    GV_CHECK(gv_test_file_has(err_path, name) && gv_test_file_has(err_path, kind), msg);
}

/* The FIFO, the directory and the two links every case uses. */
static void make_classes(void)
{
    fixture("fixtures", "cd '%s' && mkfifo fifo && mkdir dir && ln -s fifo link_fifo && "
                        "ln -s /dev/zero link_zero", scratch);
}

/* haff solve --scene X and md run X: refused, no output written. */
static void test_scene_inputs(void)
{
    for (size_t k = 0; k < NCLASS; k++) {
        char p[4200], what[4400], out[4200];
        class_path(k, p, sizeof p);
        snprintf(out, sizeof out, "%s/solve.csv", scratch);
        snprintf(what, sizeof what, "haff solve --scene %s", classes[k].path);
        const char *kind = kind_text(classes[k].noun, classes[k].link);
        refused(sh("%s solve --scene '%s' -o '%s'", haff, p, out), what, p, kind);
        GV_CHECK(!gv_test_exists(out), "haff solve: no output file");
        snprintf(out, sizeof out, "%s/md_out", scratch);
        snprintf(what, sizeof what, "md run %s", classes[k].path);
        refused(sh("%s run '%s' -o '%s' --quiet", md, p, out), what, p, kind);
        GV_CHECK(!gv_test_exists(out), "md run: no output directory");
    }
}

/* haff compare --md DIR with DIR/FILE (fields.csv, summary.json) of each class, the other file
 * a copy of a stored run's. */
static void test_compare_inputs(void)
{
    static const char *const files[2] = {"fields.csv", "summary.json"};
    for (int f = 0; f < 2; f++)
        for (size_t k = 0; k < NCLASS; k++) {
            char run[4200], p[4400], target[4200], what[9000];
            snprintf(run, sizeof run, "%s/run_%d_%zu", scratch, f, k);
            class_path(k, target, sizeof target);
            fixture("run directory", "mkdir -p '%s' && cp '%s/data/md/runs/figs1-4/n50_f50_x3/%s' "
                                     "'%s/' && ln -s '%s' '%s/%s'",
                    run, src, files[1 - f], run, target, run, files[f]);
            snprintf(p, sizeof p, "%s/%s", run, files[f]);
            snprintf(what, sizeof what, "haff compare --md DIR, DIR/%s a link to %s", files[f],
                     classes[k].path);
            /* DIR/FILE is a link to the class (to a link: to what that leads to) */
            refused(sh("%s compare --md '%s'", haff, run), what, p, kind_text(classes[k].noun, 1));
        }
    /* the FIFO itself in the run directory, not a link to it */
    char run[4200], p[4400];
    snprintf(run, sizeof run, "%s/run_fifo", scratch);
    fixture("run directory", "mkdir -p '%s' && cp '%s/data/md/runs/figs1-4/n50_f50_x3/summary.json' "
                             "'%s/' && mkfifo '%s/fields.csv'", run, src, run, run);
    snprintf(p, sizeof p, "%s/fields.csv", run);
    refused(sh("%s compare --md '%s'", haff, run), "haff compare --md DIR, DIR/fields.csv a FIFO",
            p, "is a FIFO, not a regular file");
}

/* md run --resume DIR with DIR/checkpoint/run-0000.ckpt (or .done) a FIFO, a link to /dev/zero
 * and a directory beside a valid checkpoint scene; the scene itself a FIFO. */
static void test_resume_inputs(void)
{
    static const char *const ck[][3] = {
        {"run-0000.ckpt", "mkfifo", "is a FIFO, not a regular file"},
        {"run-0000.ckpt", "ln -s /dev/zero", "is a symbolic link to a character device"},
        {"run-0000.done", "mkfifo", "is a FIFO, not a regular file"},
        {"scene", "mkfifo", "is a FIFO, not a regular file"},
    };
    for (size_t c = 0; c < sizeof ck / sizeof ck[0]; c++) {
        char dir[4200], p[4300], what[9000];
        snprintf(dir, sizeof dir, "%s/resume_%zu", scratch, c);
        fixture("checkpoint directory", "mkdir -p '%s/checkpoint'", dir);
        snprintf(p, sizeof p, "%s/checkpoint/scene", dir);
        FILE *f = fopen(p, "w");
        GV_CHECK(f && fputs("runs = 1\n", f) >= 0, "checkpoint scene");
        if (f) fclose(f);
        snprintf(p, sizeof p, "%s/checkpoint/%s", dir, ck[c][0]);
        if (!strcmp(ck[c][0], "scene")) fixture("scene removed", "rm '%s'", p);
        if (ck[c][1][0] == 'l')
            fixture("checkpoint link", "%s '%s'", ck[c][1], p);
        else
            fixture("checkpoint FIFO", "mkfifo '%s'", p);
        snprintf(what, sizeof what, "md run --resume DIR, DIR/checkpoint/%s: %s", ck[c][0],
                 ck[c][1]);
        refused(sh("%s run --resume '%s' --quiet", md, dir), what, p, ck[c][2]);
        snprintf(p, sizeof p, "%s/summary.json", dir);
        GV_CHECK(!gv_test_exists(p), "md run --resume: nothing written");
    }
}

/* The other readers: haff compare --scene, haff paper --qi-fit, md sweep SWEEP, md sweep
 * --reuse DIR2 with DIR2/NAME/fields.csv a FIFO (refused before anything is copied). */
static void test_other_inputs(void)
{
    char fifo[4200], out[4200], run[4200];
    snprintf(fifo, sizeof fifo, "%s/fifo", scratch);
    snprintf(run, sizeof run, "%s/data/md/runs/figs1-4/n50_f50_x3", src);
    refused(sh("%s compare --md '%s' --scene '%s'", haff, run, fifo), "haff compare --scene FIFO",
            fifo, "is a FIFO, not a regular file");
    snprintf(out, sizeof out, "%s/paper_out", scratch);
    refused(sh("%s paper --md '%s/data/md/runs' --qi-fit '%s' -o '%s'", haff, src, fifo, out),
            "haff paper --qi-fit FIFO", fifo, "is a FIFO, not a regular file");
    snprintf(out, sizeof out, "%s/sweep_out", scratch);
    refused(sh("%s sweep '%s' -o '%s' --quiet", md, fifo, out), "md sweep FIFO", fifo,
            "is a FIFO, not a regular file");
    /* the paper's sweep reusing a copy of one of its points whose fields.csv is a FIFO */
    char from[4200], p[4400];
    snprintf(from, sizeof from, "%s/sweep_from", scratch);
    fixture("earlier sweep", "mkdir -p '%s/n50_f50_x3' && cp '%s/scene' '%s/summary.json' "
                             "'%s/n50_f50_x3/' && mkfifo '%s/n50_f50_x3/fields.csv'",
            from, run, run, from, from);
    snprintf(p, sizeof p, "%s/n50_f50_x3/fields.csv", from);
    refused(sh("%s sweep '%s/data/md/sweeps/figs1-4.sweep' -o '%s' --reuse '%s' --list", md, src,
               out, from),
            "md sweep --reuse DIR2, DIR2/NAME/fields.csv a FIFO", p,
            "is a FIFO, not a regular file");
}

/* The lines of the file at path before its first line not starting with '#' all start with
 * '#', and that line starts with `header` (a line split would put a piece of the path there). */
static int header_intact(const char *path, const char *header)
{
    char *t = gv_test_slurp(path);
    if (!t) return 0;
    const char *ln = t;
    while (*ln == '#') {
        const char *nl = strchr(ln, '\n');
        ln = nl ? nl + 1 : ln + strlen(ln);
    }
    int ok = strncmp(ln, header, strlen(header)) == 0;
    if (!ok) fprintf(stderr, "first line after the '#' lines of %s: %.80s\n", path, ln);
    free(t);
    return ok;
}

/* A copy of a valid scene under a name with a newline, a tab and an ESC: the CSV headers of
 * haff solve and md run stay whole and show the name escaped; a warning about the scene and
 * the message for a missing file of such a name name it escaped, on one line. */
static void test_control_characters(void)
{
    char scene[4200], out[4400], odir[4200];
    snprintf(scene, sizeof scene, "%s/sc\nene\tx\033.scene", scratch);
    FILE *f = fopen(scene, "w");
    GV_CHECK(f != NULL, "scene with a newline, a tab and an ESC in its name");
    if (!f) return;
    fputs("x = 2\nruns = 1\n", f);
    fclose(f);
    const char *esc = "sc\\nene\\tx\\x1b.scene";
    snprintf(out, sizeof out, "%s/nl.csv", scratch);
    GV_CHECK(sh("%s solve --scene '%s' -o '%s'", haff, scene, out) == 0,
             "haff solve --scene NAME-WITH-NEWLINE runs");
    GV_CHECK(header_intact(out, "y,T,"), "haff solve: every provenance line starts with '#'");
    GV_CHECK(gv_test_file_has(out, esc), "haff solve: the path appears escaped");
    char origin[256];
    snprintf(origin, sizeof origin, "# param x = 2  (%s/%s:1)", scratch, esc);
    GV_CHECK(gv_test_file_has(out, origin), "haff solve: the origin of x escaped");
    snprintf(odir, sizeof odir, "%s/nl_md", scratch);
    GV_CHECK(sh("%s run '%s' --set relax_tol=0 --set relax_steps=10 --set transient_cycles=0 "
                "--set measure_cycles=0.01 -o '%s' --quiet", md, scene, odir) == 0,
             "md run NAME-WITH-NEWLINE runs");
    snprintf(out, sizeof out, "%s/fields.csv", odir);
    GV_CHECK(header_intact(out, "k,y_lo,"), "md fields.csv: every provenance line starts with '#'");
    GV_CHECK(gv_test_file_has(out, esc), "md fields.csv: the path appears escaped");
    snprintf(out, sizeof out, "%s/summary.csv", odir);
    GV_CHECK(header_intact(out, "N,W,"), "md summary.csv: every provenance line starts with '#'");
    /* a warning naming such a path (a key set twice): escaped, one line */
    f = fopen(scene, "w");
    GV_CHECK(f && fputs("x = 2\nx = 2\n", f) >= 0, "scene setting x twice");
    if (f) fclose(f);
    GV_CHECK(sh("%s solve --scene '%s' -o '%s/nl2.csv'", haff, scene, scratch) == 0,
             "haff solve: a warning only");
    char *w = gv_test_slurp(err_path);
    char want[4400];
    snprintf(want, sizeof want, "haff: warning: %s/%s:2: key 'x' set again", scratch, esc);
    GV_CHECK(w && strstr(w, want) && strchr(w, '\n') == w + strlen(w) - 1,
             "the warning names the scene escaped, on one line");
    free(w);
    /* a message naming such a path: escaped, one line */
    snprintf(scene, sizeof scene, "%s/no\nsuch\tfile", scratch);
    GV_CHECK(sh("%s solve --scene '%s'", haff, scene) == 2, "missing scene: exit 2");
    char *e = gv_test_slurp(err_path);
    GV_CHECK(e && strstr(e, "no\\nsuch\\tfile") && strchr(e, '\n') == e + strlen(e) - 1,
             "missing scene: the message names it escaped, on one line");
    free(e);
}

int main(int argc, char **argv)
{
    if (argc < 5) {
        fprintf(stderr, "usage: test_inputs PATH_TO_HAFF PATH_TO_MD SCRATCH_DIR SOURCE_DIR\n");
        return 2;
    }
    haff = argv[1];
    md = argv[2];
    scratch = argv[3];
    src = argv[4];
    if (gv_test_fresh_dir(scratch, out_path, err_path, sizeof out_path)) return 2;
    make_classes();
    test_scene_inputs();
    test_compare_inputs();
    test_resume_inputs();
    test_other_inputs();
    test_control_characters();
    return gv_test_summary("test_inputs");
}
