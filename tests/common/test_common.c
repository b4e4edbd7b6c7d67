/* test_common.c: scenes (parsing, validation, messages), atomic files, provenance, the
 * error vocabulary, the statistics helpers, the escaping of control characters and the
 * refusal of inputs that are not regular files, of common/.
 *
 * Usage: test_common [SCRATCH_DIR]   (default: a fresh directory under /tmp)
 */
#define _POSIX_C_SOURCE 200809L /* mkdtemp */
#include "gv_error.h"
#include "gv_opt.h"
#include "gv_output.h"
#include "gv_scene.h"
#include "gv_test.h"
#include "gv_util.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <signal.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const gv_key keys[] = {
    {"N", GV_KEY_INT, "50", 1, 1e6, 0, NULL, "particles", 0},
    {"dt", GV_KEY_REAL, "5e-6", 0, 1e-3, GV_LO_OPEN, NULL, "time step (s)", 0},
    {"e_wall", GV_KEY_REAL, "0.9", 0, 1, GV_HI_OPEN, NULL, "restitution", 0},
    {"integrator", GV_KEY_CHOICE, "gear", 0, 0, 0, "gear|verlet", "integrator", 0},
    {"label", GV_KEY_STRING, "run", 0, 0, 0, NULL, "free text", 0},
    {"x", GV_KEY_REAL, NULL, 0, 10, GV_OPTIONAL, NULL, "optional", 0},
};
#define NK (sizeof keys / sizeof keys[0])

static int msg_has(const char *s)
{
    int ok = strstr(gv_errmsg(), s) != NULL;
    if (!ok) fprintf(stderr, "  message was: %s\n", gv_errmsg());
    return ok;
}

static void test_scene(void)
{
    gv_scene *sc = gv_scene_alloc(keys, NK);
    GV_CHECK(sc != NULL, "alloc");
    if (!sc) return;
    GV_CHECK(gv_scene_int(sc, "N") == 50 && gv_scene_real(sc, "dt") == 5e-6, "defaults");
    GV_CHECK(!gv_scene_has(sc, "x") && isnan(gv_scene_real(sc, "x")), "optional unset");
    const char *text = "# comment\n\n[md]  \n N = 120   # trailing\ndt=1e-6\n"
                       "integrator = verlet ; other comment\nlabel = two words\n";
    GV_CHECK(gv_scene_load_text(sc, text, "t.scene") == GV_OK, "parse");
    GV_CHECK(gv_scene_int(sc, "N") == 120 && gv_scene_real(sc, "dt") == 1e-6, "values");
    GV_CHECK(!strcmp(gv_scene_str(sc, "integrator"), "verlet"), "choice");
    GV_CHECK(!strcmp(gv_scene_str(sc, "label"), "two words"), "string with spaces");
    GV_CHECK(gv_scene_is_user_set(sc, "N") && !gv_scene_is_user_set(sc, "e_wall"), "origin");
    int i = gv_scene_find(sc, "N");
    GV_CHECK(i >= 0 && !strcmp(gv_scene_origin(sc, (size_t)i), "t.scene:4"), "origin line");
    GV_CHECK(gv_scene_find(sc, "e-wall") == gv_scene_find(sc, "e_wall"), "'-' equals '_'");

    /* every rejection names the key, the value and the range */
    GV_CHECK(gv_scene_set(sc, "N", "0", "cli") == GV_EINVAL && msg_has("N") && msg_has("[1"),
             "N = 0 out of range");
    GV_CHECK(gv_scene_set(sc, "N", "2.5", "cli") == GV_EINVAL && msg_has("integer"),
             "N not an integer");
    GV_CHECK(gv_scene_set(sc, "dt", "0", "cli") == GV_EINVAL && msg_has("(0"), "dt = 0");
    GV_CHECK(gv_scene_set(sc, "dt", "1e-3x", "cli") == GV_EINVAL && msg_has("1e-3x"),
             "trailing junk");
    GV_CHECK(gv_scene_set(sc, "dt", "nan", "cli") == GV_EINVAL, "nan rejected");
    GV_CHECK(gv_scene_set(sc, "x", "1e-310", "cli") == GV_EINVAL && msg_has("smallest normal"),
             "a subnormal number is named as such");
    GV_CHECK(gv_scene_set(sc, "x", "1e400", "cli") == GV_EINVAL && msg_has("not a finite"),
             "an overflow is not finite");
    GV_CHECK(gv_scene_set(sc, "N", "18446744073709551615", "cli") == GV_EINVAL && msg_has("2^53"),
             "an integer beyond 2^53 is named as such");
    GV_CHECK(gv_scene_set(sc, "N", "2000000", "cli") == GV_EINVAL && msg_has("[1, 1000000]"),
             "integer ranges printed in full");
    GV_CHECK(gv_scene_set(sc, "dt", "inf", "cli") == GV_EINVAL, "inf rejected");
    GV_CHECK(gv_scene_set(sc, "dt", "", "cli") == GV_EINVAL, "empty rejected");
    GV_CHECK(gv_scene_set(sc, "e_wall", "1", "cli") == GV_EINVAL && msg_has("1)"),
             "open upper bound");
    GV_CHECK(gv_scene_set(sc, "integrator", "euler", "cli") == GV_EINVAL && msg_has("gear|verlet"),
             "choice lists allowed values");
    GV_CHECK(gv_scene_set(sc, "nope", "1", "cli") == GV_EINVAL && msg_has("nope"), "unknown key");
    GV_CHECK(gv_scene_int(sc, "N") == 120, "rejected value leaves the old one");
    GV_CHECK(gv_scene_set_kv(sc, "N=7", "cli") == GV_OK && gv_scene_int(sc, "N") == 7, "k=v");
    GV_CHECK(gv_scene_set_kv(sc, "N", "cli") == GV_EINVAL && msg_has("key=value"), "no '='");
    GV_CHECK(gv_scene_set(sc, "N", "1e5", "cli") == GV_OK && gv_scene_int(sc, "N") == 100000,
             "integer written as 1e5");
    GV_CHECK(gv_scene_set(sc, "x", "3", "cli") == GV_OK && gv_scene_unset(sc, "x") == GV_OK &&
                 !gv_scene_has(sc, "x"),
             "unset optional");
    GV_CHECK(gv_scene_unset(sc, "N") == GV_EINVAL, "cannot unset a key with a default");

    /* file-level errors carry file:line */
    GV_CHECK(gv_scene_load_text(sc, "N = 5\n\nbogus = 1\n", "f.scene") == GV_EINVAL &&
                 msg_has("f.scene:3") && msg_has("bogus"),
             "unknown key in a file names file:line");
    GV_CHECK(gv_scene_load_text(sc, "N 5\n", "g.scene") == GV_EINVAL && msg_has("g.scene:1"),
             "missing '='");
    GV_CHECK(gv_scene_load_text(sc, "N =\n", "h.scene") == GV_EINVAL && msg_has("no value"),
             "missing value");
    GV_CHECK(gv_scene_load_text(sc, "[md\n", "i.scene") == GV_EINVAL && msg_has("section"),
             "bad section header");
    /* warnings: a key set twice in one text (the later value wins) and a text without keys */
    GV_CHECK(gv_scene_warnings(sc) == NULL, "no warning so far");
    GV_CHECK(gv_scene_load_text(sc, "N = 5\ndt = 1e-6\nN = 6\n", "dup.scene") == GV_OK &&
                 gv_scene_int(sc, "N") == 6,
             "a duplicate key: the later value");
    GV_CHECK(gv_scene_warnings(sc) && strstr(gv_scene_warnings(sc), "dup.scene:3") &&
                 strstr(gv_scene_warnings(sc), "'N' set again (first at line 1)"),
             "a duplicate key is warned about, with both lines");
    GV_CHECK(gv_scene_load_text(sc, "# only a comment\n\n", "empty.scene") == GV_OK &&
                 strstr(gv_scene_warnings(sc), "empty.scene: the scene sets no keys"),
             "a scene without keys is warned about");
    GV_CHECK(gv_scene_load_text(sc, "N = 7\n", "other.scene") == GV_OK &&
                 !strstr(gv_scene_warnings(sc), "other.scene"),
             "a key set once per file is no duplicate");
    GV_CHECK(gv_scene_load_file(sc, "/nonexistent/x.scene") == GV_EINVAL &&
                 msg_has("/nonexistent/x.scene"),
             "missing file is bad input");
    gv_scene_free(sc);
}

static int dir_count_prefix(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    int n = 0;
    if (!d) return -1;
    struct dirent *e;
    while ((e = readdir(d)))
        if (!strncmp(e->d_name, prefix, strlen(prefix))) n++;
    closedir(d);
    return n;
}

static void test_atomic(const char *dir)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/atomic.txt", dir);
    remove(path);
    gv_afile *af = gv_afile_open(path);
    GV_CHECK(af != NULL, "open temp");
    if (!af) return;
    fprintf(gv_afile_stream(af), "partial");
    GV_CHECK(!gv_test_exists(path), "nothing under the final name before commit");
    gv_afile_abort(af);
    GV_CHECK(!gv_test_exists(path) && dir_count_prefix(dir, "atomic.txt") == 0,
             "abort leaves nothing, not even the temporary");
    GV_CHECK(gv_write_text_atomic(path, "hello\n") == GV_OK, "commit");
    char *t = gv_test_slurp(path);
    GV_CHECK(t && !strcmp(t, "hello\n") && dir_count_prefix(dir, "atomic.txt") == 1,
             "committed content, temporary gone");
    free(t);
    GV_CHECK(gv_write_text_atomic("/nonexistent-dir/x", "a") == GV_EIO &&
                 msg_has("/nonexistent-dir/x"),
             "unwritable path reported");
}

/* A set of files is committed all or nothing (gv_afile_commit_set): with the second file
 * unwritable in full (a file-size limit stands in for a full disk), neither final name
 * changes and no temporary file is left; committed one by one, the first would have been
 * replaced. */
static void test_commit_set(const char *dir)
{
    char a[4096], b[4096];
    snprintf(a, sizeof a, "%s/set_a.txt", dir);
    snprintf(b, sizeof b, "%s/set_b.txt", dir);
    GV_CHECK(gv_write_text_atomic(a, "old a\n") == GV_OK && gv_write_text_atomic(b, "old b\n") == GV_OK,
             "the previous set");
    pid_t pid = fork();
    if (pid == 0) {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit rl = {4096, 4096};
        setrlimit(RLIMIT_FSIZE, &rl);
        gv_afile *f[2] = {gv_afile_open(a), gv_afile_open(b)};
        if (!f[0] || !f[1]) _exit(3);
        fprintf(gv_afile_stream(f[0]), "new a\n");
        for (int k = 0; k < 2000; k++) fprintf(gv_afile_stream(f[1]), "0123456789\n");
        _exit(gv_afile_commit_set(f, 2) == GV_EIO ? 0 : 1);
    }
    int st = 0;
    GV_CHECK(pid > 0 && waitpid(pid, &st, 0) == pid && WIFEXITED(st) && WEXITSTATUS(st) == 0,
             "the set whose second file cannot be written fails with GV_EIO");
    char *ta = gv_test_slurp(a), *tb = gv_test_slurp(b);
    GV_CHECK(ta && tb && !strcmp(ta, "old a\n") && !strcmp(tb, "old b\n"),
             "both final files keep the previous set");
    free(ta);
    free(tb);
    GV_CHECK(dir_count_prefix(dir, "set_a.txt.") == 0 && dir_count_prefix(dir, "set_b.txt.") == 0,
             "no temporary file left");
}

/* SIGTERM, SIGINT and SIGHUP during a write remove the temporary file (gv_init installs the
 * handler) and end the process with the signal; the final name is never created. */
static void test_signal_cleanup(const char *dir)
{
    int sigs[3] = {SIGTERM, SIGINT, SIGHUP};
    for (int k = 0; k < 3; k++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/sig%d.txt", dir, k);
        pid_t pid = fork();
        if (pid == 0) {
            gv_init();
            gv_afile *af = gv_afile_open(path);
            if (!af) _exit(3);
            fprintf(gv_afile_stream(af), "partial\n");
            fflush(gv_afile_stream(af));
            raise(sigs[k]);
            _exit(4); /* not reached */
        }
        int st = 0;
        GV_CHECK(pid > 0 && waitpid(pid, &st, 0) == pid, "child ran");
        GV_CHECK(WIFSIGNALED(st) && WTERMSIG(st) == sigs[k], "the process ends with the signal");
        char name[64];
        snprintf(name, sizeof name, "sig%d.txt", k);
        GV_CHECK(dir_count_prefix(dir, name) == 0, "no temporary file and no final file left");
    }
}

static void test_provenance(const char *dir)
{
    gv_scene *sc = gv_scene_alloc(keys, NK);
    char *argv[] = {"prog", "--N", "7"};
    if (!sc) return;
    gv_scene_set(sc, "N", "7", "command line");
    gv_provenance pv = {"test prog", 3, argv, sc, 0};
    char path[4096];
    snprintf(path, sizeof path, "%s/prov.csv", dir);
    gv_afile *af = gv_afile_open(path);
    if (af) {
        gv_provenance_write_csv(gv_afile_stream(af), &pv);
        gv_afile_commit(af);
    }
    char *t = gv_test_slurp(path);
    GV_CHECK(t && strstr(t, "# program: test prog") && strstr(t, "# param N = 7  (command line)") &&
                 strstr(t, "GSL ") && strstr(t, "SUNDIALS ") && strstr(t, "# command: prog --N 7"),
             "CSV provenance lines");
    free(t);
    cJSON *j = gv_provenance_json(&pv);
    cJSON *par = cJSON_GetObjectItem(j, "parameters");
    GV_CHECK(j && cJSON_GetObjectItem(par, "N") && cJSON_GetObjectItem(par, "N")->valuedouble == 7,
             "JSON provenance parameters");
    GV_CHECK(cJSON_IsString(cJSON_GetObjectItem(par, "integrator")), "choice as string");
    GV_CHECK(strlen(gv_git_hash()) > 0 && strlen(gv_sundials_version()) > 0, "versions");
    cJSON_Delete(j);
    gv_scene_free(sc);
}

static void test_errors_and_stats(void)
{
    GV_CHECK(gv_exit_status(GV_OK) == 0 && gv_exit_status(GV_EINVAL) == 2 &&
                 gv_exit_status(GV_EIO) == 1 && gv_exit_status(GV_ECONV) == 1,
             "exit status mapping");
    GV_CHECK(GV_FAIL(GV_ECONV, "x = %d", 3) == GV_ECONV && !strcmp(gv_errmsg(), "x = 3"),
             "GV_FAIL records and returns");
    double v[] = {1, 2, 3, 4};
    double m, s;
    gv_mean_sem(v, 4, &m, &s);
    /* sample sd of 1..4 is sqrt(5/3); sem = sd / 2 */
    gv_check_close(m, 2.5, 1e-15, 0, "mean");
    gv_check_close(s, sqrt(5.0 / 3.0) / 2, 1e-15, 0, "sem");
    gv_mean_sem(v, 1, &m, &s);
    GV_CHECK(m == 1 && isnan(s), "sem of one value is NaN");
    double grid[] = {0, 1, 2.5, 4};
    GV_CHECK(gv_bracket(grid, 4, -1) == 0 && gv_bracket(grid, 4, 0) == 0 &&
                 gv_bracket(grid, 4, 0.99) == 0 && gv_bracket(grid, 4, 1) == 1 &&
                 gv_bracket(grid, 4, 3) == 2 && gv_bracket(grid, 4, 4) == 2 &&
                 gv_bracket(grid, 4, 9) == 2,
             "gv_bracket: interior, nodes and both ends");
    double w[] = {5, 1, 4, 2, 3};
    GV_CHECK(gv_median(w, 5) == 3, "median odd");
    double u[] = {4, 1, 3, 2};
    GV_CHECK(gv_median(u, 4) == 2.5, "median even");
    gv_progress pr;
    gv_progress_start(&pr, "test", 10);
    gv_progress_extend(&pr, 5);
    gv_progress_extend(&pr, -3);
    GV_CHECK(pr.total == 15, "gv_progress_extend adds work, ignores negative amounts");
}

/* gv_escape: each control character class, copied bytes, the length, a cut between whole
 * escapes, idempotence; gv_esc's four buffers. */
static void test_escape(void)
{
    char out[64];
    size_t n = gv_escape("a\nb\tc\rd\033e\x7f\x01\\f\xc3\xa9", out, sizeof out);
    GV_CHECK(!strcmp(out, "a\\nb\\tc\\rd\\x1be\\x7f\\x01\\f\xc3\xa9") && n == strlen(out),
             "gv_escape: \\n \\t \\r, \\xNN for ESC, DEL and 0x01; backslash and UTF-8 copied");
    char again[64];
    gv_escape(out, again, sizeof again);
    GV_CHECK(!strcmp(out, again), "gv_escape: escaping an escaped text changes nothing");
    char small[5];
    n = gv_escape("ab\ncd", small, sizeof small);
    GV_CHECK(n == 6 && !strcmp(small, "ab\\n"), "gv_escape: cut after a whole escape, full length");
    n = gv_escape("abc\n", small, sizeof small);
    GV_CHECK(n == 5 && !strcmp(small, "abc"), "gv_escape: an escape that does not fit is left out");
    GV_CHECK(gv_escape("x", NULL, 0) == 1, "gv_escape: n = 0 only measures");
    const char *e[4] = {gv_esc("1\n"), gv_esc("2\t"), gv_esc(NULL), gv_esc("4")};
    GV_CHECK(!strcmp(e[0], "1\\n") && !strcmp(e[1], "2\\t") && !strcmp(e[2], "") &&
                 !strcmp(e[3], "4"),
             "gv_esc: four results usable at once");
}

/* A FIFO (no writer), a device and a directory are refused by gv_check_input_file and
 * gv_read_file with a message saying what they are, without blocking (an alarm ends the test
 * if the FIFO is opened); a regular file and a link to one are read; a control character in a
 * path is escaped in the message; the CSV and JSON provenance of a value whose origin holds a
 * newline. */
static void test_inputs(const char *dir)
{
    char fifo[4096], link[4096], file[4096];
    snprintf(fifo, sizeof fifo, "%s/in.fifo", dir);
    snprintf(link, sizeof link, "%s/in.link", dir);
    snprintf(file, sizeof file, "%s/in.txt", dir);
    unlink(fifo);
    unlink(link);
    GV_CHECK(mkfifo(fifo, 0600) == 0 && symlink("in.fifo", link) == 0, "FIFO and link made");
    alarm(20);
    char *buf = NULL;
    GV_CHECK(gv_read_file(fifo, "test file ", 100, 1, &buf, NULL) == GV_EINVAL && !buf &&
                 msg_has("test file '") && msg_has("in.fifo' is a FIFO, not a regular file"),
             "gv_read_file: a FIFO is refused, named");
    GV_CHECK(gv_read_file(link, "", 100, 1, &buf, NULL) == GV_EINVAL &&
                 msg_has("is a symbolic link to a FIFO, not a regular file"),
             "gv_read_file: a link to a FIFO is refused");
    GV_CHECK(gv_read_file("/dev/zero", "", 100, 0, &buf, NULL) == GV_EINVAL &&
                 msg_has("'/dev/zero' is a character device"),
             "gv_read_file: /dev/zero is refused");
    GV_CHECK(gv_check_input_file(dir, "") == GV_EINVAL && msg_has("is a directory"),
             "gv_check_input_file: a directory is refused");
    GV_CHECK(gv_check_input_dir(dir, "") == GV_EINVAL && msg_has("in.fifo"),
             "gv_check_input_dir: the FIFO in the directory is found");
    alarm(0);
    unlink(link);
    unlink(fifo);
    GV_CHECK(gv_write_text_atomic(file, "0123456789") == GV_OK && symlink("in.txt", link) == 0,
             "regular file and a link to it");
    size_t len = 0;
    GV_CHECK(gv_read_file(link, "", 100, 1, &buf, &len) == GV_OK && len == 10, "link to a file read");
    free(buf);
    GV_CHECK(gv_read_file(file, "test file ", 9, 1, &buf, NULL) == GV_EINVAL &&
                 msg_has("larger than 9 bytes"),
             "the size limit is stated");
    unlink(link);
    GV_CHECK(gv_check_input_dir(dir, "") == GV_OK, "gv_check_input_dir: regular files only");
    GV_CHECK(gv_read_file("/nonexistent/a\nb", "", 100, 1, &buf, NULL) == GV_EINVAL &&
                 msg_has("/nonexistent/a\\nb") && !strchr(gv_errmsg(), '\n'),
             "a newline in a path is escaped in the message");
}

/* Provenance of a value set with an origin holding a newline and a tab, and of such an
 * argument: the CSV lines stay '#' lines, the JSON string keeps the text (cJSON escapes it). */
static void test_provenance_escaped(const char *dir)
{
    gv_scene *sc = gv_scene_alloc(keys, NK);
    char *argv[] = {"prog", "a\nb\tc"};
    if (!sc) return;
    GV_CHECK(gv_scene_set(sc, "label", "v\x1bw", "file\nname:3") == GV_OK, "a string value set");
    gv_provenance pv = {"test prog", 2, argv, sc, 0};
    char path[4096];
    snprintf(path, sizeof path, "%s/prov_esc.csv", dir);
    gv_afile *af = gv_afile_open(path);
    if (af) {
        gv_provenance_write_csv(gv_afile_stream(af), &pv);
        gv_afile_commit(af);
    }
    char *t = gv_test_slurp(path);
    int lines_ok = t != NULL;
    for (const char *ln = t; lines_ok && *ln; ln = strchr(ln, '\n') + 1)
        lines_ok = ln[0] == '#' && strchr(ln, '\n');
    GV_CHECK(lines_ok, "CSV provenance: every line starts with '#'");
    GV_CHECK(t && strstr(t, "# command: prog a\\nb\\tc\n") &&
                 strstr(t, "# param label = v\\x1bw  (file\\nname:3)\n"),
             "CSV provenance: argument, value and origin escaped");
    free(t);
    cJSON *j = gv_provenance_json(&pv);
    char *txt = j ? cJSON_PrintUnformatted(j) : NULL;
    int raw = 0;
    for (const char *c = txt; c && *c; c++) raw |= (unsigned char)*c < 0x20;
    cJSON *back = txt ? cJSON_Parse(txt) : NULL;
    const cJSON *arg = cJSON_GetArrayItem(cJSON_GetObjectItem(back, "command"), 1);
    GV_CHECK(txt && !raw && cJSON_IsString(arg) && !strcmp(arg->valuestring, "a\nb\tc"),
             "JSON provenance: no raw control character, the argument parses back");
    cJSON_Delete(back);
    free(txt);
    cJSON_Delete(j);
    gv_scene_free(sc);
}

/* gv_opt: a --set-like option called in order, positional arguments collected. */
static int opt_call(void *dest, const char *name, const char *v)
{
    (void)name;
    char *acc = dest;
    strncat(acc, v, 63 - strlen(acc));
    strncat(acc, ";", 63 - strlen(acc));
    return GV_OK;
}

static int opt_pos(void *ctx, const char *a)
{
    int *n = ctx;
    (*n)++;
    return strcmp(a, "bad") ? GV_OK : GV_FAIL(GV_EINVAL, "positional '%s' refused", a);
}

/* Parse the words of `line` (split at spaces) against a small table; *err the message. */
static int opt_run(const char *line, long *jobs, double *w, int *flag, const char **dir,
                   char *acc, int *npos, int *help)
{
    char buf[256], *argv[32];
    int argc = 0;
    snprintf(buf, sizeof buf, "prog cmd %s", line);
    for (char *t = strtok(buf, " "); t && argc < 31; t = strtok(NULL, " ")) argv[argc++] = t;
    argv[argc] = NULL;
    const gv_opt opts[] = {
        {"--jobs", NULL, GV_OPT_LONG, jobs, 1, 4096, 0, NULL, "N", "worker threads"},
        {"--width", NULL, GV_OPT_REAL, w, 0, 1e4, 0, NULL, "W", "width"},
        {"--flag", NULL, GV_OPT_FLAG, flag, 0, 0, 0, NULL, NULL, "a flag"},
        {"--dir", "-o", GV_OPT_TEXT, dir, 0, 0, 0, NULL, "DIR", "a directory"},
        {"--set", NULL, GV_OPT_CALL, acc, 0, 0, 0, opt_call, "KV", "repeatable"},
    };
    return gv_opt_parse(argc, argv, 2, opts, sizeof opts / sizeof opts[0], "prog cmd", opt_pos,
                        npos, help);
}

/* The one option grammar: decimal numbers only, ranges, both value forms, flags without a
 * value, a missing value, an unknown option, positional arguments, --help anywhere. */
static void test_options(void)
{
    long jobs = 0;
    double w = 0;
    int flag = 0, npos = 0, help = 0;
    const char *dir = NULL;
    char acc[64] = "";
    GV_CHECK(opt_run("--jobs 3 --width=2.5 --flag -o d1 --set a=1 x --set=b=2 y", &jobs, &w,
                     &flag, &dir, acc, &npos, &help) == GV_OK &&
                 jobs == 3 && w == 2.5 && flag && dir && !strcmp(dir, "d1") &&
                 !strcmp(acc, "a=1;b=2;") && npos == 2 && !help,
             "gv_opt: values, both forms, a flag, an alias, a repeated option in order, "
             "positional arguments");
    GV_CHECK(opt_run("--jobs 2e1", &jobs, &w, &flag, &dir, acc, &npos, &help) == GV_OK &&
                 jobs == 20, "gv_opt: 2e1 is the integer 20");
    static const struct { const char *line, *needle; } bad[] = {
        {"--jobs 0x10", "not a decimal number"},  {"--jobs inf", "not a decimal number"},
        {"--jobs 1.5", "expected an integer in [1, 4096]"},
        {"--jobs 0", "expected an integer in [1, 4096]"},
        {"--width 0", "expected a number in (0, 10000]"},
        {"--width 1e400", "not a decimal number in range"},
        {"--width nan", "not a decimal number"}, {"--width 1,5", "not a decimal number"},
        {"--jobs", "--jobs needs a value"},    {"--flag=1", "--flag takes no value"},
        {"--bogus", "unknown option '--bogus' (see prog cmd --help)"},
        {"bad", "positional 'bad' refused"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        char what[160];
        acc[0] = '\0';
        int rc = opt_run(bad[k].line, &jobs, &w, &flag, &dir, acc, &npos, &help);
        snprintf(what, sizeof what, "gv_opt: '%s' refused naming '%s' (%s)", bad[k].line,
                 bad[k].needle, gv_errmsg());
        GV_CHECK(rc == GV_EINVAL && strstr(gv_errmsg(), bad[k].needle), what);
    }
    GV_CHECK(opt_run("--bogus -h", &jobs, &w, &flag, &dir, acc, &npos, &help) == GV_OK && help,
             "gv_opt: -h anywhere asks for help before anything is parsed");
}

int main(int argc, char **argv)
{
    gv_init();
    /* the scratch directory: ctest passes one; run by hand, a fresh one under /tmp (never the
     * working directory, which a run from the source tree would litter) */
    char tmpl[] = "/tmp/test_common.XXXXXX";
    const char *dir = argc > 1 ? argv[1] : mkdtemp(tmpl);
    if (!dir) {
        perror("test_common: mkdtemp");
        return 1;
    }
    test_scene();
    test_atomic(dir);
    test_signal_cleanup(dir);
    test_commit_set(dir);
    test_provenance(dir);
    test_errors_and_stats();
    test_escape();
    test_options();
    test_inputs(dir);
    test_provenance_escaped(dir);
    return gv_test_summary("test_common");
}
