/* compare.h: one closure solved on one md run's scene and compared with md like for like
 * (compare.c): what `haff compare` (cli/cmd_compare.c), haff paper and haff fit share, with
 * the closures' embedded calibrations and the tables' number formats. */
#ifndef HAFF_COMPARE_H
#define HAFF_COMPARE_H

#include <stddef.h>

#include <cjson/cJSON.h>

#include "bed.h"
#include "gv_mdrun.h"
#include "haff_solve.h"



/* One closure on one md run, averaged over md's cells (see compare.c). */
typedef struct {
    int ok;        /* solved */
    char err[300]; /* why not */
    double rho0, T0, y_exp, dist;
    int ncells, valid, converged;
    const char *constants; /* haff_constants_label of the solve: none, calibrated, uncalibrated */
    double lo[3], hi[3];   /* haff compare --uncertainty: spread of rho0, T0, y_exp over the
                              closure's variants (theory/nominal - 1); NAN: not evaluated */
    int nvar_failed;       /* variants without a solution */
} haff_theory;

/* Solve closure `cname` on the run's scene (then the keys of the scene text `frag`, origin
 * frag_path, NULL: none; then the nsets "key=value" of sets), sampled on `out_points` points,
 * into *res, and the area fraction profile into *phi (malloc'd; qi and haff: phi_rest rho /
 * rho_rest). GV_OK or the error of the scene or the solve (*res to be freed either way). */
int haff_solve_on_run(const gv_mdrun *run, const char *cname, const char *frag,
                      const char *frag_path, char **sets, int nsets, const char *out_points,
                      haff_result *res, double **phi);

/* Solve closure `cname` on the run's scene, then the keys of the scene text `frag` (origin
 * frag_path; NULL: none), then the nsets "key=value" of sets; compare into *th (th->ok = 0
 * with th->err when there is no solution). cname HAFF_CYCLE_COLUMN is the kinetic closure's
 * time-dependent model (haff cycle), cycle-averaged on md's cells in the run's frame and
 * temperature. */
#define HAFF_CYCLE_COLUMN "cycle"
struct haff_cycle_result;
/* The cycle column's solve on the run's scene (then frag and sets; haff cycle's defaults,
 * nphase phase bins, 0: the scene's phase_bins) into *cy (free with haff_cycle_result_free
 * whatever it returns). GV_OK also when no periodic state was reached within the periods
 * allowed (cy->converged = 0); else the error, recorded. */
int haff_compare_cycle_run(const gv_mdrun *run, const char *frag, const char *frag_path,
                           char **sets, int nsets, int nphase, struct haff_cycle_result *cy);
/* The cycle column of the run from a solved cycle: averaged on md's cells in the run's frame
 * and temperature (snapshot: NAN), as haff_compare_solve fills it. */
void haff_compare_cycle_theory(const gv_mdrun *run, const struct haff_cycle_result *cy,
                               haff_theory *th);
void haff_compare_solve(const gv_mdrun *run, const char *cname, const char *frag,
                        const char *frag_path, char **sets, int nsets, haff_theory *th);

/* The calibration of closure cname's constants against data/md, embedded at build time
 * (data/haff/calibration_qi.scene, calibration_haff.scene: haff fit --save with its
 * provenance), or NULL for a closure with nothing to calibrate (kinetic). *origin gets the
 * name for messages and provenance. */
const char *haff_calibration(const char *cname, const char **origin);

/* "mean +- sem" with the widths of haff compare's and haff fit's tables ("mean" alone when the
 * sem is undefined, a single run; "-" when the mean is): no table shows nan. Returns buf. */
const char *haff_fmt_ms(char *buf, size_t n, gv_ms v);

/* o[k] = v, or null when v is not finite. */
void haff_json_num_or_null(cJSON *o, const char *k, double v);

#endif
