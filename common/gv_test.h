/* gv_test.h: a minimal test harness shared by the test programs in tests/.
 *
 *     GV_CHECK(cond, "what it means");
 *     gv_check_close(got, want, rtol, atol, "T(0) at H/l = 10");
 *     return gv_test_summary("test_scene");
 *
 * Every check counts as passed or failed; the summary prints "N passed, N failed" and returns
 * the exit status (1 if anything failed). A program with no checks fails: a test must assert.
 */
#ifndef GV_TEST_H
#define GV_TEST_H

#include <stdint.h>
#include <stdio.h>

int gv_test_check(int ok, const char *file, int line, const char *expr, const char *what);
#define GV_CHECK(cond, what) gv_test_check(!!(cond), __FILE__, __LINE__, #cond, (what))

/* |got - want| <= atol + rtol |want|; prints both numbers on failure. */
int gv_check_close_at(double got, double want, double rtol, double atol, const char *file, int line,
                      const char *what);
#define gv_check_close(got, want, rtol, atol, what)                                                \
    gv_check_close_at((got), (want), (rtol), (atol), __FILE__, __LINE__, (what))

int gv_test_summary(const char *name);

/* Run a shell command, return its exit status (or -1). Output goes to the files given
 * (either may be NULL for /dev/null). */
int gv_test_run(const char *cmd, const char *out_path, const char *err_path);
/* A test's scratch directory made afresh (removed with what it holds, then created), and
 * DIR/stdout.txt and DIR/stderr.txt into out_path and err_path (n bytes each; NULL: not
 * wanted) for gv_test_run. 0, or -1 if the directory could not be made. */
int gv_test_fresh_dir(const char *dir, char *out_path, char *err_path, size_t n);

/* Read a whole file into a malloc'd string (NULL if it cannot be read). */
char *gv_test_slurp(const char *path);

/* The lines of a file that do not start with '#' (data without provenance), malloc'd;
 * NULL if the file cannot be read. */
char *gv_test_data_lines(const char *path);

/* The JSON document in the file at path (cJSON_Delete it), or NULL if it cannot be read or
 * parsed; j[k] as a number, or NAN when it is missing or not a number. */
struct cJSON;
struct cJSON *gv_test_json_file(const char *path);
double gv_test_num(const struct cJSON *j, const char *k);

/* 1 if the path exists. */
int gv_test_exists(const char *path);

/* Make a hand-edited md output set in `dir` consistent again, as a forger would: the digests
 * of fields.csv, fields_plate.csv and summary.csv (those present) written into summary.json's
 * identity.files. For tests of what only the run identity, not the file digests, can catch,
 * and of consumers given a run changed on purpose. 0 on success. */
int gv_test_md_reseal(const char *dir);

/* 1 if the file at path contains needle; on a miss the file is printed to stderr. */
int gv_test_file_has(const char *path, const char *needle);

/* Every command that `BIN --help` lists ("PROG NAME" at the start of a usage line; NAME not
 * an option) answers -h and --help: exit 0, "usage: PROG NAME" on stdout, nothing on stderr
 * (out_path, err_path: scratch files). One GV_CHECK per command and flag; returns the number
 * of commands found. */
int gv_test_every_help(const char *bin, const char *prog, const char *out_path,
                       const char *err_path);

/* Synthetic test data, deterministic for a seed: a 64-bit LCG (Knuth's MMIX multiplier and
 * increment) giving 53-bit uniforms in (0, 1), and standard normals by Box-Muller from two
 * successive uniforms. `state` is the seed, advanced by each call. */
double gv_test_uniform(uint64_t *state);
double gv_test_gauss(uint64_t *state);

#endif
