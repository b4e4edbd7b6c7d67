/* gv_lammps.h: a LAMMPS run of md's protocol (`md lammps SCENE -o DIR`, md/cli/md_lammps.c)
 * and its reader, which makes it one more md run for `haff compare`.
 *
 * A deck directory holds (md/README.md, "LAMMPS in and out"):
 *   in.gvbox       the LAMMPS input deck; `lmp -in in.gvbox -var run K` runs run K;
 *   data.run-K     md's grains of run K at md's start (radii, positions, masses);
 *   lammps.json    the manifest: format, the scene's keys, md's run identity of the scene,
 *                  the deck's identity (written into every output LAMMPS makes), the digest of
 *                  the deck and of each data file, md's cells, the protocol's step counts;
 * and, once LAMMPS has run, for each run K:
 *   rest-K.txt     one line: relaxation steps taken, settled, y_cm at rest (print);
 *   cells-K.txt    fix ave/chunk over the measurement window on md's lab cells: per cell the
 *                  per-sample sums of m, m vx, m vy, m |v|^2 and pi r^2, averaged over samples;
 *   com-K.txt      fix ave/time: y_cm (mass-weighted, from the plate's mean position) averaged
 *                  over the same samples;
 *   log-K.txt      LAMMPS's log.
 *
 * The reader is strict, as gv_mdrun's: a missing, truncated, malformed or non-regular file is
 * refused with GV_EINVAL naming the file and line, and so are a deck or data file whose digest
 * is not the manifest's, an output whose title names another deck or run, a block at another
 * time step, cells that are not md's, values out of their physical range, and a run of the
 * deck that has no outputs yet. Runs are combined as md combines its runs: per run its values
 * (area fraction, pooled T per cell, y_exp), then mean and sem over runs.
 */
#ifndef GV_LAMMPS_H
#define GV_LAMMPS_H

#include "gv_mdrun.h"

#define GV_LAMMPS_FORMAT "gvbox md lammps 1"
#define GV_LAMMPS_MANIFEST "lammps.json"
#define GV_LAMMPS_DECK "in.gvbox"
/* The files of run K: a pattern with one %s for K (the deck writes ${run} there). */
#define GV_LAMMPS_DATA "data.run-%s"
#define GV_LAMMPS_REST "rest-%s.txt"
#define GV_LAMMPS_CELLS "cells-%s.txt"
#define GV_LAMMPS_COM "com-%s.txt"
#define GV_LAMMPS_LOG "log-%s.txt"
/* The header lines LAMMPS writes above the blocks of the two averaging fixes of the deck. */
#define GV_LAMMPS_CELLS_HEADER                                                                     \
    "# Timestep Number-of-chunks Total-count\n"                                                    \
    "# Chunk Coord1 Ncount v_m v_mvx v_mvy v_mv2 v_area\n"
#define GV_LAMMPS_COM_HEADER "# TimeStep c_com[2]\n"

/* The name of run k's file of pattern pat (GV_LAMMPS_DATA ...) into out; with the text k in
 * place of the number (the deck's "${run}"). */
void gv_lammps_name(char out[64], const char *pat, long k);
void gv_lammps_name_text(char out[64], const char *pat, const char *k);

/* 1 if DIR holds a deck directory (DIR/lammps.json exists), 0 if not; GV_EINVAL when that
 * manifest is not a regular file. */
int gv_lammps_is_run(const char *dir);

/* Read the LAMMPS run in DIR into *r (zeroed first; free with gv_mdrun_free), in md's
 * conventions: cells [k h, (k+1) h) from the plate's mean position (lab frame), rho the area
 * fraction, T md's pooled T, y_exp = y_cm vibrated - at rest, each mean and sem over the runs;
 * r->source "lammps", r->identity the deck's identity. Only frame "lab" and temperature
 * "pooled" exist (the deck measures no plate frame, per-snapshot or internal T): others are
 * refused. T_snapshot and np_over_n are NaN. GV_OK, GV_EINVAL or GV_ENOMEM. */
int gv_lammps_read_view(const char *dir, const char *frame, const char *temperature, gv_mdrun *r);

/* The reading itself, for gv_mdrun_read_view (which sets r->dir and r->name and calls it for a
 * directory that holds lammps.json). */
int gv_lammps_read_into(gv_mdrun *r, const char *frame, const char *temperature);

#endif
