/* fuzz_argv.h: what the command-line fuzz targets (fuzz_argv_md.c, fuzz_argv_haff.c) share,
 * in fuzz_argv_util.c: the input split into arguments, a scratch directory that every input
 * runs in, and a stand-in for gv_check_output_path that probes only inside it. */
#ifndef FUZZ_ARGV_H
#define FUZZ_ARGV_H

#include <stddef.h>
#include <stdint.h>

/* At most this many arguments after the program name (the rest of the input is ignored),
 * and inputs of at most this many bytes (long enough for the path-length checks at ~4000). */
#define FUZZ_ARGV_MAX 32
#define FUZZ_ARGV_MAX_INPUT 8192

/* Split the input at NUL and newline bytes into argv[1..] (a separator at the very end
 * starts no empty argument; one in the middle does), argv[0] = prog and argv[argc] = NULL,
 * as main() gets them; each argument is its own allocation, so that AddressSanitizer sees a
 * read past its end. Returns argc, or -1 for an input over FUZZ_ARGV_MAX_INPUT bytes. */
int fuzz_argv_split(const uint8_t *data, size_t size, const char *prog, char ***argv);
void fuzz_argv_free(int argc, char **argv);

/* A file of the scratch directory: path relative to it, and its text (NULL: a directory). */
typedef struct {
    const char *path, *text;
} fuzz_argv_file;

/* Create the scratch directory /tmp/fuzz_argv_TAG.XXXXXX with the given files (n of them,
 * parents before children), removed again at exit. Aborts if it cannot. */
void fuzz_argv_scratch(const char *tag, const fuzz_argv_file *files, size_t n);

/* One input: fuzz_argv_begin splits it (fuzz_argv_split; -1: skip the input), enters the
 * scratch directory and forgets the last error message (gv_errmsg() is "" until the next
 * GV_FAIL); fuzz_argv_end goes back to the directory libFuzzer runs in (its corpus and
 * artifact paths may be relative to that) and frees the arguments. */
int fuzz_argv_begin(const uint8_t *data, size_t size, const char *prog, char ***argv);
void fuzz_argv_end(int argc, char **argv);

/* The check of a parser's status rc: GV_OK, or a rejection that is invalid input (GV_EINVAL,
 * exit 2; or GV_ENOMEM) with a message; otherwise abort() with both, a finding. With
 * FUZZ_ARGV_VERBOSE set in the environment the status and message are printed (to see what
 * an input does: fuzz_argv_md FILE). */
void fuzz_argv_check(const char *what, int rc);

/* Call a program's main() (renamed) with argv; the process's SIGINT and SIGTERM handlers
 * (libFuzzer's) are put back after it, since main() installs the project's own. */
int fuzz_argv_call_main(int (*entry)(int, char **), int argc, char **argv);

/* gv_check_output_path as the programs call it in the fuzz targets (#define in their
 * translation units): the real check, whose probe file is created and removed at once, for
 * relative paths without ".." (inside the scratch directory); GV_EINVAL for other paths. */
int fuzz_check_output_path(const char *path, const char *what);

#endif
