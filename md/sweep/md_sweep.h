/* md_sweep.h: parameter sweeps (`md sweep`).
 *
 * A sweep file is a scene file in which
 *   - any key may hold a comma-separated list of values: each such key is an axis, and the
 *     points are the product of the axes, the first axis in the file varying slowest;
 *   - an optional [points] section lists explicit points as a table: its first line names
 *     the columns (scene keys, and optionally `name`), each further line is one point. With
 *     axes as well, every axis combination is taken with every row.
 * A key may be an axis or a column or a single value, not two of these. Point i (0-based, in
 * the order above) runs with seed = md_point_seed(seed, i), seed being the point's `seed`
 * value (so every point's runs are independent of every other point's). Its name is the
 * `name` column, or a template given as `name = n50_f{f}_x{x}` ({key}: the point's value),
 * or else the varying keys and values joined as KEYVALUE_KEYVALUE (e.g. f20_x0.5; "point"
 * when nothing varies). Point i writes DIR/NAME/: scene (its full scene,
 * runnable by `md run`), fields.csv, summary.csv and summary.json; DIR/sweep.csv collects the
 * completed points in point order (the columns of summary.csv after name and seed, without
 * the timing column, so the file depends only on the results).
 *
 * A rerun with the same sweep file and DIR skips the complete points (summary.json present
 * and the same scene) and continues the others from their checkpoints. A point directory
 * whose scene differs from the sweep's point is refused (the sweep file changed: use a new
 * DIR).
 */
#ifndef MD_SWEEP_H
#define MD_SWEEP_H

#include "md_batch.h"

struct md_sweep_spec; /* the parsed sweep file (md_sweep.c) */

/* A sweep holds a few words per point (seed, skip flag, sweep.csv row of a complete point):
 * the points themselves are built one at a time from the parsed file (md_sweep_get), so that
 * loading, validating, listing and reusing a grid of 1e6 points take bounded memory; only
 * running them materializes the points (md_sweep_materialize). */
typedef struct {
    md_point *points;   /* NULL until md_sweep_materialize */
    size_t npoints;
    uint64_t *seeds;    /* the seed of each point */
    char **scene_text;  /* the text of DIR/NAME/scene of each point (with points) */
    char *dir;
    char **rows;        /* sweep.csv row of each completed point (NULL: not complete) */
    char *header;       /* sweep.csv header line */
    size_t nskipped;    /* complete before this run */
    unsigned char *skip; /* per point: 0 to run; 1 complete already; 2 left to others
                            (another MPI rank, --reuse-only); copied into points[i].skip */
    int *lock_fd;       /* per point: the descriptor holding DIR/NAME/.lock (-1: none) */
    struct md_sweep_spec *spec;
} md_sweep;

/* Parse and validate the sweep file at `path` into sw for output directory `dir`: every
 * point is built once and checked (its parameters, its name: unique, safe in a path and not
 * one of the sweep's own files), and so is what DIR already holds of it. Nothing is written.
 * GV_EINVAL naming the line or point for bad input. */
int md_sweep_load(md_sweep *sw, const char *path, const char *dir);
void md_sweep_free(md_sweep *sw);
/* Point i built into *pt (its scene, parameters, name and dir; with text non-NULL also its
 * scene file's text), to release with md_sweep_put. */
int md_sweep_get(const md_sweep *sw, size_t i, md_point *pt, char **text);
void md_sweep_put(md_point *pt, char *text);
/* Build every point into sw->points and sw->scene_text (with sw->skip), for running. */
int md_sweep_materialize(md_sweep *sw);
/* Take the points that `from` (an earlier sweep's DIR, e.g. data/md/runs/S) holds complete
 * with the same scene (the scene file's text after its comment line): copy their files into
 * DIR/NAME and mark them complete, so that only the others run. Points of another scene are
 * left to run. dry: only count. GV_OK (*nreused: how many), or the error of a copy. */
int md_sweep_reuse(md_sweep *sw, const char *from, int dry, size_t *nreused);
/* Create DIR and the point directories with their scene files, for the points this process
 * runs (skip == 0), each locked first (md_lock_dir, held until md_sweep_free or the process
 * ends): a point another md process is writing is refused (GV_EINVAL) before its scene file
 * is touched, so two writers of one point cannot both succeed. Needs the points
 * materialized. */
int md_sweep_prepare(md_sweep *sw);
/* Rewrite DIR/sweep.csv from the completed points (atomically, under an advisory lock on
 * DIR/.sweep.lock so that processes sharing DIR take turns). Needs the points materialized. */
int md_sweep_write_table(md_sweep *sw);
/* md_batch.point_done for sweeps: note the point's row and rewrite sweep.csv. */
int md_sweep_point_done(md_batch *b, size_t i);
#endif
