/* fuzz_argv_util.c: the helpers of the command-line fuzz targets (fuzz_argv.h). */
#define _POSIX_C_SOURCE 200809L
#include "fuzz_argv.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gv_error.h"
#include "gv_output.h"

int fuzz_argv_split(const uint8_t *data, size_t size, const char *prog, char ***argv)
{
    *argv = NULL;
    if (size > FUZZ_ARGV_MAX_INPUT) return -1;
    char **v = calloc(FUZZ_ARGV_MAX + 2, sizeof *v);
    if (!v) return -1;
    int argc = 0;
    v[argc++] = strdup(prog);
    size_t i = 0;
    while (i < size && argc <= FUZZ_ARGV_MAX) {
        size_t j = i;
        while (j < size && data[j] != '\0' && data[j] != '\n') j++;
        char *a = malloc(j - i + 1);
        if (!a) break;
        memcpy(a, data + i, j - i);
        a[j - i] = '\0';
        v[argc++] = a;
        i = j + 1; /* past the separator; at the end of the input none follows */
    }
    for (int k = 0; k < argc; k++)
        if (!v[k]) {
            fuzz_argv_free(argc, v);
            return -1;
        }
    *argv = v;
    return argc;
}

void fuzz_argv_free(int argc, char **argv)
{
    if (!argv) return;
    for (int k = 0; k < argc; k++) free(argv[k]);
    free(argv);
}

static char scratch[64];
static const fuzz_argv_file *scratch_files;
static size_t scratch_nfiles;
static int home_fd = -1;

/* Remove the scratch files (children first) and the directory. */
static void scratch_remove(void)
{
    char path[256];
    for (size_t k = scratch_nfiles; k-- > 0;) {
        snprintf(path, sizeof path, "%s/%s", scratch, scratch_files[k].path);
        if (scratch_files[k].text)
            unlink(path);
        else
            rmdir(path);
    }
    rmdir(scratch);
}

void fuzz_argv_scratch(const char *tag, const fuzz_argv_file *files, size_t n)
{
    snprintf(scratch, sizeof scratch, "/tmp/fuzz_argv_%s.XXXXXX", tag);
    home_fd = open(".", O_RDONLY | O_DIRECTORY);
    if (home_fd < 0 || !mkdtemp(scratch)) {
        perror("fuzz_argv: scratch directory");
        abort();
    }
    scratch_files = files;
    scratch_nfiles = n;
    char path[256];
    for (size_t k = 0; k < n; k++) {
        snprintf(path, sizeof path, "%s/%s", scratch, files[k].path);
        int ok;
        if (!files[k].text) {
            ok = mkdir(path, 0755) == 0;
        } else {
            FILE *f = fopen(path, "w");
            ok = f && fputs(files[k].text, f) >= 0;
            if (f && fclose(f) != 0) ok = 0;
        }
        if (!ok) {
            perror(path);
            abort();
        }
    }
    atexit(scratch_remove);
}

int fuzz_argv_begin(const uint8_t *data, size_t size, const char *prog, char ***argv)
{
    int argc = fuzz_argv_split(data, size, prog, argv);
    if (argc < 0) return -1;
    if (chdir(scratch) != 0) abort();
    (void)GV_FAIL(GV_OK, "%s", "");
    return argc;
}

void fuzz_argv_end(int argc, char **argv)
{
    if (fchdir(home_fd) != 0) abort();
    fuzz_argv_free(argc, argv);
}

void fuzz_argv_check(const char *what, int rc)
{
    if (getenv("FUZZ_ARGV_VERBOSE"))
        fprintf(stderr, "fuzz_argv: %s: %s%s%s\n", what, gv_status_name(rc), rc ? ": " : "",
                rc ? gv_errmsg() : "");
    if (rc == GV_OK || ((rc == GV_EINVAL || rc == GV_ENOMEM) && *gv_errmsg())) return;
    fprintf(stderr, "fuzz_argv: %s rejected the command line with status %d (%s) and message "
                    "'%s' (expected invalid input with a message: exit 2)\n",
            what, rc, gv_status_name(rc), gv_errmsg());
    abort();
}

int fuzz_argv_call_main(int (*entry)(int, char **), int argc, char **argv)
{
    struct sigaction si, st;
    sigaction(SIGINT, NULL, &si);
    sigaction(SIGTERM, NULL, &st);
    int rc = entry(argc, argv);
    sigaction(SIGINT, &si, NULL);
    sigaction(SIGTERM, &st, NULL);
    return rc;
}

int fuzz_check_output_path(const char *path, const char *what)
{
    if (path && (path[0] == '/' || strstr(path, "..")))
        return GV_FAIL(GV_EINVAL, "%s %s: not probed outside the fuzz scratch directory", what,
                       path);
    return gv_check_output_path(path, what);
}
