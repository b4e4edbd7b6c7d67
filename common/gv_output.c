/* gv_output.c: atomic files, provenance and JSON helpers (see gv_output.h). */
#define _POSIX_C_SOURCE 200809L
#include "gv_output.h"
#include "gv_error.h"
#include "gv_build_info.h"
#include "gv_util.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <gsl/gsl_version.h>
#include <sundials/sundials_version.h>

struct gv_afile {
    FILE *f;
    char *path;
    char *tmp;
};

/* The temporary files open right now, for the signal handler: SIGINT, SIGTERM and SIGHUP remove them
 * before the process dies (the final names are never touched). Slots hold the tmp strings of
 * open gv_afiles; a handler only reads them and calls unlink(), which is async-signal-safe.
 * Slots are claimed with a compare-and-swap, so threads writing files at once (md's parallel
 * runs) never share one; lock-free atomic loads are safe in a handler. A file opened while
 * every slot is taken is simply not cleaned up by a signal. */
#define MAX_OPEN_TMP 256
static const char *_Atomic open_tmp[MAX_OPEN_TMP];

static void tmp_register(const char *tmp)
{
    for (int i = 0; i < MAX_OPEN_TMP; i++) {
        const char *expect = NULL;
        if (atomic_compare_exchange_strong(&open_tmp[i], &expect, tmp)) return;
    }
}

static void tmp_unregister(const char *tmp)
{
    for (int i = 0; i < MAX_OPEN_TMP; i++) {
        const char *expect = tmp;
        atomic_compare_exchange_strong(&open_tmp[i], &expect, NULL);
    }
}

static const int stop_signals[3] = {SIGINT, SIGTERM, SIGHUP};

/* sig to handler h (SIG_DFL, or a function), with the stop signals held while h runs. */
static void set_action(int sig, void (*h)(int))
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = h;
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < 3; k++) sigaddset(&sa.sa_mask, stop_signals[k]);
    sigaction(sig, &sa, NULL);
}

void gv_on_stop_signals(void (*handler)(int))
{
    for (int k = 0; k < 3; k++) set_action(stop_signals[k], handler);
}

/* Remove the open temporary files, then die of the same signal (it is delivered, with the
 * default action, when the handler returns and the signal is no longer held). */
static void tmp_cleanup_handler(int sig)
{
    for (int i = 0; i < MAX_OPEN_TMP; i++) {
        const char *t = atomic_load(&open_tmp[i]);
        if (t) unlink(t);
    }
    set_action(sig, SIG_DFL);
    raise(sig);
}

void gv_output_install_signal_cleanup(void)
{
    gv_on_stop_signals(tmp_cleanup_handler);
}

gv_afile *gv_afile_open(const char *path)
{
    gv_afile *af = calloc(1, sizeof *af);
    size_t n = strlen(path);
    if (!af) goto nomem;
    af->path = malloc(n + 1);
    af->tmp = malloc(n + 16);
    if (!af->path || !af->tmp) goto nomem;
    memcpy(af->path, path, n + 1);
    snprintf(af->tmp, n + 16, "%s.tmp.XXXXXX", path);
    int fd = mkstemp(af->tmp);
    if (fd < 0) {
        GV_FAIL(GV_EIO, "cannot create a temporary file for '%s': %s", gv_esc(path),
                strerror(errno));
        free(af->path);
        free(af->tmp);
        free(af);
        return NULL;
    }
    /* mkstemp makes the file 0600; outputs are ordinary files */
    mode_t um = umask(0);
    umask(um);
    fchmod(fd, (mode_t)(0666 & ~um));
    af->f = fdopen(fd, "w");
    if (!af->f) {
        close(fd);
        unlink(af->tmp);
        GV_FAIL(GV_EIO, "cannot open '%s': %s", gv_esc(af->tmp), strerror(errno));
        free(af->path);
        free(af->tmp);
        free(af);
        return NULL;
    }
    tmp_register(af->tmp);
    return af;
nomem:
    if (af) {
        free(af->path);
        free(af->tmp);
        free(af);
    }
    GV_FAIL(GV_ENOMEM, "out of memory opening '%s'", gv_esc(path));
    return NULL;
}

FILE *gv_afile_stream(gv_afile *af)
{
    return af->f;
}

/* Free the bookkeeping of af (the stream must be closed already). */
static void afile_release(gv_afile *af)
{
    tmp_unregister(af->tmp);
    free(af->path);
    free(af->tmp);
    free(af);
}

/* Flush, fsync and close af's temporary file (no rename): GV_OK or GV_EIO. */
static int afile_finish(gv_afile *af)
{
    int rc = GV_OK;
    if (fflush(af->f) != 0 || ferror(af->f) || fsync(fileno(af->f)) != 0)
        rc = GV_FAIL(GV_EIO, "error writing '%s': %s", gv_esc(af->path), strerror(errno));
    if (fclose(af->f) != 0 && rc == GV_OK)
        rc = GV_FAIL(GV_EIO, "error closing '%s': %s", gv_esc(af->path), strerror(errno));
    af->f = NULL;
    return rc;
}

int gv_afile_commit_set(gv_afile **af, size_t n)
{
    int rc = GV_OK;
    for (size_t i = 0; i < n; i++) /* every file on disk before any final name is touched */
        if (af[i]) {
            int r = afile_finish(af[i]);
            if (!rc) rc = r;
        }
    for (size_t i = 0; i < n; i++) {
        if (!af[i]) continue;
        if (rc == GV_OK && rename(af[i]->tmp, af[i]->path) != 0)
            rc = GV_FAIL(GV_EIO, "cannot rename onto '%s': %s", gv_esc(af[i]->path),
                         strerror(errno));
        else if (rc != GV_OK)
            unlink(af[i]->tmp);
        afile_release(af[i]);
        af[i] = NULL;
    }
    return rc;
}

int gv_afile_commit(gv_afile *af)
{
    return gv_afile_commit_set(&af, 1);
}

void gv_afile_abort(gv_afile *af)
{
    if (!af) return;
    fclose(af->f);
    unlink(af->tmp);
    afile_release(af);
}

/* name ends in ".tmp." and six characters of mkstemp's alphabet */
static int is_afile_tmp(const char *name)
{
    size_t n = strlen(name);
    if (n < 12 || strncmp(name + n - 11, ".tmp.", 5)) return 0;
    for (size_t i = n - 6; i < n; i++)
        if (!isalnum((unsigned char)name[i])) return 0;
    return 1;
}

int gv_remove_stale_tmp(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return 0;
    int removed = 0;
    for (struct dirent *e; (e = readdir(d));) {
        char path[4200];
        struct stat st;
        if (!is_afile_tmp(e->d_name)) continue;
        if (snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= (int)sizeof path) continue;
        if (lstat(path, &st) == 0 && S_ISREG(st.st_mode) && unlink(path) == 0) removed++;
    }
    closedir(d);
    return removed;
}

int gv_check_output_path(const char *path, const char *what)
{
    if (!path || !*path) return GV_FAIL(GV_EINVAL, "%s: empty file name", what);
    size_t len = strlen(path);
    if (len >= 4000) return GV_FAIL(GV_EINVAL, "%s: file name of %zu characters is too long", what, len);
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        return GV_FAIL(GV_EINVAL, "%s %s: is a directory", what, gv_esc(path));
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == dir)
        dir[1] = '\0';
    else
        *slash = '\0';
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return GV_FAIL(GV_EINVAL, "%s %s: directory '%s' does not exist", what, gv_esc(path),
                       gv_esc(dir));
    /* the very file the atomic writer will create (gv_afile_open: PATH.tmp.XXXXXX), made and
     * removed now: access() would not do (root passes it, and /proc refuses new files
     * regardless), and a probe with a shorter name would pass a final name that leaves no
     * room for the writer's suffix within the file system's name limit */
    char probe[4200];
    snprintf(probe, sizeof probe, "%s.tmp.XXXXXX", path);
    int fd = mkstemp(probe);
    if (fd < 0)
        return GV_FAIL(GV_EINVAL, "%s %s: cannot create files in '%s' (%s)", what,
                       gv_esc(path), gv_esc(dir), strerror(errno));
    close(fd);
    unlink(probe);
    return GV_OK;
}

/* What a file of mode m is, when not a regular file. */
static const char *file_kind(mode_t m)
{
    return S_ISFIFO(m)   ? "a FIFO"
           : S_ISCHR(m)  ? "a character device"
           : S_ISBLK(m)  ? "a block device"
           : S_ISDIR(m)  ? "a directory"
           : S_ISSOCK(m) ? "a socket"
                         : "a special file";
}

/* GV_EINVAL: path, of mode m, is not a regular file (saying so when a link led there). */
static int refuse_kind(const char *path, const char *what, mode_t m)
{
    struct stat lst;
    int link = lstat(path, &lst) == 0 && S_ISLNK(lst.st_mode);
    return GV_FAIL(GV_EINVAL, "%s'%s' is %s%s, not a regular file", what, gv_esc(path),
                   link ? "a symbolic link to " : "", file_kind(m));
}

int gv_check_input_file(const char *path, const char *what)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return GV_FAIL(GV_EINVAL, "cannot open %s'%s': %s", what, gv_esc(path), strerror(errno));
    return S_ISREG(st.st_mode) ? GV_OK : refuse_kind(path, what, st.st_mode);
}

int gv_check_input_dir(const char *dir, const char *what)
{
    DIR *d = opendir(dir);
    if (!d) return errno == ENOENT ? GV_OK : gv_check_input_file(dir, what);
    int rc = GV_OK;
    struct dirent *e;
    while (!rc && (e = readdir(d))) {
        char p[4200];
        struct stat st;
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        if (snprintf(p, sizeof p, "%s/%s", dir, e->d_name) >= (int)sizeof p) continue;
        if (stat(p, &st) == 0 && S_ISDIR(st.st_mode)) continue;
        rc = gv_check_input_file(p, what);
    }
    closedir(d);
    return rc;
}

/* GV_EINVAL: path is larger than max, the limit of its kind of file. */
static int too_large(const char *path, const char *what, size_t max)
{
    return GV_FAIL(GV_EINVAL, "%s'%s' is larger than %zu bytes (%.4g MiB), the limit for this "
                              "kind of file", what, gv_esc(path), max, (double)max / 1048576.0);
}

/* path opened for reading, if it is a regular file of at most max bytes. stat() first, so
 * that a FIFO or a device is never opened; then the descriptor is opened without blocking
 * and checked again (the path may have changed in between), and set back to blocking. */
static int open_input(const char *path, const char *what, size_t max, FILE **out)
{
    *out = NULL;
    int rc = gv_check_input_file(path, what);
    if (rc) return rc;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return GV_FAIL(GV_EINVAL, "cannot open %s'%s': %s", what, gv_esc(path), strerror(errno));
    struct stat st;
    int fl = fcntl(fd, F_GETFL);
    if (fstat(fd, &st) != 0 || fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) != 0)
        rc = GV_FAIL(GV_EINVAL, "cannot read %s'%s': %s", what, gv_esc(path), strerror(errno));
    else if (!S_ISREG(st.st_mode))
        rc = refuse_kind(path, what, st.st_mode);
    else if ((uintmax_t)st.st_size > max)
        rc = too_large(path, what, max);
    else if (!(*out = fdopen(fd, "rb")))
        rc = GV_FAIL(GV_EIO, "cannot read %s'%s': %s", what, gv_esc(path), strerror(errno));
    if (rc) close(fd);
    return rc;
}

int gv_read_file(const char *path, const char *what, size_t max, int text, char **out,
                 size_t *outlen)
{
    *out = NULL;
    FILE *f;
    int rc = open_input(path, what, max, &f);
    if (rc) return rc;
    size_t cap = 4096, len = 0;
    char *buf = malloc(cap);
    rc = buf ? GV_OK : GV_FAIL(GV_ENOMEM, "out of memory reading %s'%s'", what, gv_esc(path));
    while (!rc) {
        if (len + 1 >= cap) {
            if (cap > max) { /* the file grew since it was opened */
                rc = too_large(path, what, max);
                break;
            }
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                rc = GV_FAIL(GV_ENOMEM, "out of memory reading %s'%s'", what, gv_esc(path));
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + len, 1, cap - 1 - len, f);
        len += got;
        if (got == 0) break;
    }
    if (!rc && ferror(f)) rc = GV_FAIL(GV_EINVAL, "error reading %s'%s'", what, gv_esc(path));
    fclose(f);
    if (!rc) {
        buf[len] = '\0';
        if (text && strlen(buf) != len)
            rc = GV_FAIL(GV_EINVAL, "%s'%s' contains a NUL byte (not a text file)", what,
                         gv_esc(path));
    }
    if (rc) {
        free(buf);
        return rc;
    }
    *out = buf;
    if (outlen) *outlen = len;
    return GV_OK;
}

int gv_write_text_atomic(const char *path, const char *text)
{
    gv_afile *af = gv_afile_open(path);
    if (!af) return GV_EIO;
    if (fputs(text, af->f) == EOF) {
        gv_afile_abort(af);
        return GV_FAIL(GV_EIO, "error writing '%s'", gv_esc(path));
    }
    return gv_afile_commit(af);
}

int gv_write_line_atomic(const char *path, const char *text)
{
    gv_afile *af = gv_afile_open(path);
    if (!af) return GV_EIO;
    if (fputs(text, af->f) == EOF || fputc('\n', af->f) == EOF) {
        gv_afile_abort(af);
        return GV_FAIL(GV_EIO, "error writing '%s'", gv_esc(path));
    }
    return gv_afile_commit(af);
}

int gv_mkdir(const char *dir)
{
    if (mkdir(dir, 0777) == 0) return GV_OK;
    struct stat st;
    if (errno == EEXIST && stat(dir, &st) == 0 && S_ISDIR(st.st_mode)) return GV_OK;
    return GV_FAIL(GV_EIO, "cannot create directory '%s': %s", gv_esc(dir), strerror(errno));
}

const char *gv_project_version(void)
{
    return GV_PROJECT_VERSION;
}

const char *gv_git_hash(void)
{
    return gv_build_git_hash;
}

const char *gv_gsl_version(void)
{
    return gsl_version;
}

const char *gv_sundials_version(void)
{
    static _Thread_local char buf[64];
    if (!buf[0] && SUNDIALSGetVersion(buf, (int)sizeof buf) != 0) snprintf(buf, sizeof buf, "?");
    return buf;
}

const char *gv_cjson_version(void)
{
    return cJSON_Version();
}

/* ISO 8601 UTC time of the run. */
static const char *now_utc(void)
{
    static _Thread_local char buf[32];
    time_t t = time(NULL);
    struct tm tmv;
    gmtime_r(&t, &tmv);
    strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tmv);
    return buf;
}

int gv_provenance_lists(const gv_provenance *pv, size_t i)
{
    if (!gv_scene_value(pv->scene, i)) return 0;
    /* with x = A f given, both programs run A = x / f: A's default value is not the one run */
    int x = gv_scene_find(pv->scene, "x");
    if (!strcmp(gv_scene_key(pv->scene, i)->name, "A") && !gv_scene_user_set_at(pv->scene, i) &&
        x >= 0 && gv_scene_user_set_at(pv->scene, (size_t)x))
        return 0;
    return !pv->use || (gv_scene_key(pv->scene, i)->use & pv->use) ||
           gv_scene_user_set_at(pv->scene, i);
}

/* Every user text (arguments, values, origins) is escaped (gv_escape): a newline in a path
 * would end the '#' line and start a data line. */
void gv_provenance_write_csv(FILE *out, const gv_provenance *pv)
{
    fprintf(out, "# program: %s\n", gv_esc(pv->program));
    fprintf(out, "# version: %s (git %s)\n", gv_project_version(), gv_git_hash());
    fprintf(out, "# libraries: GSL %s, SUNDIALS %s, cJSON %s\n", gv_gsl_version(),
            gv_sundials_version(), gv_cjson_version());
    fprintf(out, "# date: %s\n", now_utc());
    fprintf(out, "# command:");
    for (int i = 0; i < pv->argc; i++) {
        fputc(' ', out);
        gv_fputs_escaped(pv->argv[i], out);
    }
    fprintf(out, "\n");
    if (pv->scene) {
        for (size_t i = 0; i < gv_scene_size(pv->scene); i++) {
            const char *v = gv_scene_value(pv->scene, i);
            if (!gv_provenance_lists(pv, i)) continue;
            fprintf(out, "# param %s = ", gv_scene_key(pv->scene, i)->name);
            gv_fputs_escaped(v, out);
            fputs("  (", out);
            gv_fputs_escaped(gv_scene_origin(pv->scene, i), out);
            fprintf(out, "%s)\n",
                    pv->use && gv_scene_is_unused(pv->scene, i) ? "; not used" : "");
        }
    }
}

cJSON *gv_provenance_json(const gv_provenance *pv)
{
    cJSON *o = cJSON_CreateObject();
    if (!o) return NULL;
    cJSON_AddStringToObject(o, "program", pv->program);
    cJSON_AddStringToObject(o, "version", gv_project_version());
    cJSON_AddStringToObject(o, "git", gv_git_hash());
    cJSON_AddStringToObject(o, "gsl", gv_gsl_version());
    cJSON_AddStringToObject(o, "sundials", gv_sundials_version());
    cJSON_AddStringToObject(o, "cjson", gv_cjson_version());
    cJSON_AddStringToObject(o, "date", now_utc());
    cJSON *cmd = cJSON_AddArrayToObject(o, "command");
    for (int i = 0; cmd && i < pv->argc; i++)
        cJSON_AddItemToArray(cmd, cJSON_CreateString(pv->argv[i]));
    if (pv->scene) {
        cJSON *par = cJSON_AddObjectToObject(o, "parameters");
        for (size_t i = 0; par && i < gv_scene_size(pv->scene); i++) {
            const gv_key *k = gv_scene_key(pv->scene, i);
            const char *v = gv_scene_value(pv->scene, i);
            if (!gv_provenance_lists(pv, i)) continue;
            if (k->type == GV_KEY_REAL || k->type == GV_KEY_INT)
                cJSON_AddNumberToObject(par, k->name, strtod(v, NULL));
            else
                cJSON_AddStringToObject(par, k->name, v);
        }
    }
    return o;
}

int gv_json_add_array(cJSON *obj, const char *name, const double *v, size_t n)
{
    cJSON *a = cJSON_AddArrayToObject(obj, name);
    if (!a) return GV_FAIL(GV_ENOMEM, "out of memory building JSON");
    for (size_t i = 0; i < n; i++) {
        cJSON *x = isfinite(v[i]) ? cJSON_CreateNumber(v[i]) : cJSON_CreateNull();
        if (!x) return GV_FAIL(GV_ENOMEM, "out of memory building JSON");
        cJSON_AddItemToArray(a, x);
    }
    return GV_OK;
}

int gv_json_add_mean_sem(cJSON *obj, const char *name, double mean, double sem)
{
    cJSON *o = cJSON_AddObjectToObject(obj, name);
    if (!o) return GV_FAIL(GV_ENOMEM, "out of memory building JSON");
    if (isfinite(mean))
        cJSON_AddNumberToObject(o, "mean", mean);
    else
        cJSON_AddNullToObject(o, "mean");
    if (isfinite(sem))
        cJSON_AddNumberToObject(o, "sem", sem);
    else
        cJSON_AddNullToObject(o, "sem");
    return GV_OK;
}

char *gv_json_print(const cJSON *json)
{
    return cJSON_Print(json);
}
