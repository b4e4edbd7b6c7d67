/* gv_output.h: atomic output files, provenance, CSV tables and JSON summaries.
 *
 * Every file the programs write goes through gv_afile: the data is written to a temporary file
 * in the destination directory and renamed over the destination only on gv_afile_commit(), so
 * an interrupted or failed run never leaves a half-written file under the final name.
 *
 * Provenance: every CSV starts with '#' lines giving the program, project version and git hash,
 * library versions (GSL, SUNDIALS, cJSON), the command line and every scene parameter with its
 * origin, escaped (gv_escape: a control character in a path or value cannot split a line).
 * JSON summaries carry the same in a "provenance" object (cJSON escapes control characters).
 */
#ifndef GV_OUTPUT_H
#define GV_OUTPUT_H

#include <stddef.h>
#include <stdio.h>

#include <cjson/cJSON.h>

#include "gv_scene.h"

typedef struct gv_afile gv_afile;

/* Open a temporary file next to `path`. NULL on failure (GV_EIO recorded). */
gv_afile *gv_afile_open(const char *path);
FILE *gv_afile_stream(gv_afile *af);
/* Flush, close and rename onto the final path; frees af. On any failure the temporary file is
 * removed and GV_EIO returned. */
int gv_afile_commit(gv_afile *af);
/* Close and remove the temporary file; frees af. Safe with NULL. */
void gv_afile_abort(gv_afile *af);
/* Commit n files as one set (NULL entries skipped): every one is flushed, fsync'd and closed
 * first, and only when all of them are complete on disk are they renamed onto their final
 * names, in order; on any failure every temporary file is removed and no final name is
 * touched (a failing rename itself, after earlier ones, is the only partial case). Each af[i]
 * is released and set to NULL. GV_OK or GV_EIO with a message. */
int gv_afile_commit_set(gv_afile **af, size_t n);

/* Can a file be written at `path` (checked before any work is done)? GV_EINVAL, naming the
 * option `what` and the reason, for an empty or overlong path, an existing directory, or a
 * directory that does not exist or is not writable. */
int gv_check_output_path(const char *path, const char *what);

/* The stop signals, SIGINT, SIGTERM and SIGHUP (a closed terminal or ssh session), all sent
 * to `handler` through sigaction: it stays installed (no one-shot semantics), and while it
 * runs the other stop signals are held. */
void gv_on_stop_signals(void (*handler)(int));

/* The stop signals remove the temporary files of open gv_afiles, then end the process with
 * the signal (exit status 130, 143, 129). Called by gv_init(). */
void gv_output_install_signal_cleanup(void);

/* Every input file is checked with this before it is opened: GV_EINVAL unless `path` is a
 * regular file or a symbolic link to one. A FIFO (which blocks an open without a writer), a
 * character or block device (/dev/zero never ends), a directory or a socket is refused, with
 * a message naming `what` (put before the quoted path: "scene file "), the path (escaped,
 * gv_escape) and what it is: "scene file 'x' is a FIFO, not a regular file". Only stat() is
 * called: nothing is opened or read. A path that cannot be looked at is refused as well. */
int gv_check_input_file(const char *path, const char *what);

/* gv_check_input_file on every entry of directory `dir` but the directories in it, for a
 * directory whose files a program reads by name (md's DIR/checkpoint): GV_OK when `dir` does
 * not exist. */
int gv_check_input_dir(const char *dir, const char *what);

/* Read the whole file at `path` into a malloc'd buffer with a NUL appended (*len, if not NULL,
 * gets the size without it). `what` names the kind of file, put before the quoted path in
 * messages ("scene file "). GV_EINVAL if it is not a regular file (gv_check_input_file, and
 * the opened descriptor checked again: opened without blocking, so a FIFO put in place in
 * between cannot block), cannot be opened or read, is larger than `max` bytes (the limit of
 * its kind, stated in the message), or, with `text`, holds a NUL byte; GV_ENOMEM. Paths in
 * messages are escaped (gv_escape). */
int gv_read_file(const char *path, const char *what, size_t max, int text, char **buf,
                 size_t *len);

/* Write a whole string atomically. */
int gv_write_text_atomic(const char *path, const char *text);

/* Write `text` followed by a newline atomically (a JSON document, say). */
int gv_write_line_atomic(const char *path, const char *text);

/* Remove from `dir` the temporary files of gv_afile writes that a killed process left behind
 * (regular files named NAME.tmp.XXXXXX, the pattern gv_afile_open uses); for a caller that
 * owns the directory (holds its lock, or resumes its own run). Returns how many it removed. */
int gv_remove_stale_tmp(const char *dir);

/* Create directory `dir` (one level; an existing directory is fine). */
int gv_mkdir(const char *dir);

/* Version strings. */
const char *gv_project_version(void); /* e.g. "0.1.0" */
const char *gv_git_hash(void);        /* e.g. "3f2a1c9" or "3f2a1c9-dirty" or "unknown" */
const char *gv_gsl_version(void);
const char *gv_sundials_version(void);
const char *gv_cjson_version(void);

/* Context for provenance: the program and how it was called. */
typedef struct {
    const char *program; /* "haff solve", "md run" */
    int argc;
    char **argv;
    const gv_scene *scene; /* may be NULL */
    unsigned use;          /* list the keys of this program (gv_key.use) and any set by the
                              user; 0: every key with a value */
} gv_provenance;

/* 1 if key i of the scene belongs in the provenance of pv (see gv_provenance.use); never A's
 * default when x is set (the run's A is then x / f, not that value). */
int gv_provenance_lists(const gv_provenance *pv, size_t i);

/* Write '#'-prefixed provenance lines to a CSV stream. */
void gv_provenance_write_csv(FILE *out, const gv_provenance *pv);
/* A cJSON object with the same information; NULL on allocation failure. */
cJSON *gv_provenance_json(const gv_provenance *pv);

/* Add an array of n doubles as obj[name]; returns 0 or GV_ENOMEM. Non-finite values become
 * JSON null. */
int gv_json_add_array(cJSON *obj, const char *name, const double *v, size_t n);
/* Add {"mean": m, "sem": s} as obj[name]. */
int gv_json_add_mean_sem(cJSON *obj, const char *name, double mean, double sem);

/* Print `json` to a string (caller frees with free()); NULL on failure. */
char *gv_json_print(const cJSON *json);

#endif
