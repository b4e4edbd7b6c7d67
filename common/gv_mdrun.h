/* gv_mdrun.h: reading the outputs of an md run (DIR/fields.csv, fields_plate.csv and
 * summary.json, as md/observe/md_output.c writes them), for the comparison of theory with
 * simulation.
 *
 * fields.csv: '#' provenance lines, among them "# param KEY = VALUE  (ORIGIN)" for every scene
 * key; a header line; one line per cell with the columns named in the header (numbers, or an
 * empty field for an undefined value). summary.json: the scalars as {"mean", "sem"}, the
 * bottom cell, "derived" and "provenance". Every number is parsed strictly; a file that is
 * missing, truncated or malformed is refused with GV_EINVAL naming the file and the line (or
 * the JSON key), and so is a run a consumer cannot trust: an area fraction outside [0, 1.5]
 * (whole disks are counted in the cell of their centre), a temperature outside [0, 1e12], a
 * negative sem, a fields.csv without its '# param' lines or not of the frame asked for, a
 * summary.json whose provenance records a scene key otherwise than fields.csv, and a set
 * whose files do not belong together: both files record the run identity (a digest of md's
 * parameters as run) and summary.json the digest of every other file of its set, each checked
 * when present (fields_plate.csv and summary.csv too), so a file of another run, one changed
 * afterwards or a set renamed only in part is refused, as is a run without these records
 * (written before md kept them). The phase-resolved and per-species tables (fields_phase.csv,
 * phase.csv, fields_species.csv; md/README.md Notes N2) have readers of their own below,
 * held to the same checks.
 */
#ifndef GV_MDRUN_H
#define GV_MDRUN_H

#include <stddef.h>

#include "gv_scene.h"

typedef struct {
    double mean, sem; /* NaN when undefined (sem of a single run) */
} gv_ms;

typedef struct {
    char *dir;  /* the run's directory */
    char *name; /* its last path component */
    /* scene: the keys the run set (origin not "default"), as text */
    size_t nparam;
    char **key, **value;
    /* scalars from summary.json */
    gv_ms y_exp, y_cm_rest, np_over_n;
    gv_ms plate_power; /* the bottom plate's power into the grains, erg/(cm s) per unit width;
                          NaN where not recorded (runs of md before it, LAMMPS runs) */
    gv_ms rho0, T0, T0_snapshot; /* the bottom cell [bottom_lo, bottom_hi) */
    double bottom_lo, bottom_hi;
    double x;  /* A f */
    long runs;
    /* profile from fields.csv (ncell entries; NaN where undefined) */
    size_t ncell;
    double *y_lo, *y, *rho, *rho_sem, *T, *T_sem, *Ts, *Ts_sem;
    double cell_h;
    char frame[8];        /* the view read (gv_mdrun_read_view): "lab" or "plate" */
    char temperature[16]; /* "pooled", "snapshot" or "internal": what T and T0 hold */
    char identity[32];      /* the run identity both files record ("fnv1a64:" 16 hex) */
    char fields_digest[32]; /* the digest of the fields file read, as summary.json records it */
    char source[8];         /* "md", or "lammps": a LAMMPS run of md's protocol (gv_lammps.h) */
} gv_mdrun;

/* Read DIR/fields.csv and DIR/summary.json into *r, or, when DIR is a deck directory of `md
 * lammps` (DIR/lammps.json, no summary.json), the LAMMPS run there (gv_lammps.h) (zeroed first; free with gv_mdrun_free).
 * GV_OK, GV_EINVAL (a file missing or malformed, named with its line) or GV_ENOMEM. */
int gv_mdrun_read(const char *dir, gv_mdrun *r);
/* The same in a chosen view: frame "lab" (fields.csv, summary.json's "bottom") or "plate"
 * (fields_plate.csv, "bottom_plate"); temperature "pooled" (column T), "snapshot"
 * (T_snapshot) or "internal" (T_internal), read into T, T_sem and T0. gv_mdrun_read is the
 * lab frame, pooled. GV_EINVAL also for an unknown frame or temperature. */
int gv_mdrun_read_view(const char *dir, const char *frame, const char *temperature, gv_mdrun *r);
void gv_mdrun_free(gv_mdrun *r);

/* The phase-resolved outputs of a run (DIR/fields_phase.csv and DIR/phase.csv, md/README.md
 * Notes N2): frame 0 = lab, 1 = plate; per cell and phase bin at [f][b * ncell[f] + c], per
 * bin at [f][b]; every value {mean, sem} over runs (NaN where undefined). */
typedef struct {
    char identity[32]; /* the run identity both files and summary.json record */
    size_t nbin;       /* phase bins: bin b covers phases [b/nbin, (b+1)/nbin) */
    size_t ncell[2];   /* cells per frame */
    double *y_lo[2], *y[2];   /* ncell[f]: cell [y_lo, y_lo + h), centre y */
    double *samples, *y_b, *v_b; /* nbin: samples per run in the bin, plate position, velocity */
    gv_ms *rho[2], *vx[2], *vy[2], *T[2], *T_internal[2], *m_share[2], *n[2];
    gv_ms *rho0[2], *vx0[2], *vy0[2], *T0[2], *T0_internal[2], *y_cm[2], *y_cm_area[2];
} gv_mdphase;

/* Read DIR/fields_phase.csv and DIR/phase.csv into *ph (zeroed first; free with
 * gv_mdphase_free). Refused with GV_EINVAL naming the file and line: a missing, truncated or
 * non-regular file (a FIFO, a device), a header other than md's, a wrong field count, a
 * non-number, rows not in md's order (frame, bin, cell) or not a full grid, values out of
 * range, and files not of the set summary.json records (identity and digests, as for
 * fields.csv). GV_OK, GV_EINVAL or GV_ENOMEM. */
int gv_mdrun_phase(const char *dir, gv_mdphase *ph);
void gv_mdphase_free(gv_mdphase *ph);

/* The per-species fields of a run (DIR/fields_species.csv, written with species_classes > 1):
 * per frame f, class s, bin b (-1: the whole window, then 0 .. nbin-1) and cell c at
 * [f][(s * (nbin + 1) + b + 1) * ncell[f] + c]; per class its grains per run and radius range
 * (from the file's '# class' lines). */
typedef struct {
    char identity[32];
    size_t nclass, nbin, ncell[2];
    double *y_lo[2];
    gv_ms *rho[2], *T[2];
    double *count, *r_min, *r_max; /* nclass */
} gv_mdspecies;

/* Read DIR/fields_species.csv into *sp (zeroed first; free with gv_mdspecies_free), refused
 * as gv_mdrun_phase refuses its files (and a '# class' line missing or malformed). */
int gv_mdrun_species(const char *dir, gv_mdspecies *sp);
void gv_mdspecies_free(gv_mdspecies *sp);

/* Apply the run's scene keys to sc (gv_scene_set with origin "DIR/fields.csv"). Keys the
 * schema of sc does not know are skipped. GV_OK or the error of gv_scene_set. */
int gv_mdrun_apply_scene(const gv_mdrun *r, gv_scene *sc);

/* The run directories under `path`: path itself when it holds summary.json, else its
 * subdirectories (two levels deep at most) that do, in lexical order. *dirs is a malloc'd
 * array of malloc'd strings (free with gv_mdrun_free_list). GV_EINVAL if none is found. */
int gv_mdrun_find(const char *path, char ***dirs, size_t *n);
void gv_mdrun_free_list(char **dirs, size_t n);

#endif
