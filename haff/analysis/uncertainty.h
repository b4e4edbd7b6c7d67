/* uncertainty.h: the error band of `haff solve --uncertainty`.
 *
 * Two parts, both beside the answer, never folded into one number:
 *   (a) the spread of T_wall, phi_wall and y_exp over the closure's documented variants, each
 *       solved with one scene key changed from the answer's scene (kinetic: wall_rate contact,
 *       spring_loss off, wall contact, phi_rest over md's settled piles 0.815 and 0.852; qi
 *       and haff: phi_rest the same, and D = 2, the disk value of the density law);
 *   (b) the closure's measured error against md at the nearest md run of data/md (by x, f and
 *       N/W on log scales), from data/haff/md_error.csv (haff compare on data/md, with the
 *       shipped calibration; embedded at build time): theory/md - 1 of md's bottom cell
 *       (phi_cell0, T_cell0: the theory averaged over md's cell [0, cell_h)) and of y_exp.
 * A variant without a solution is named and left out of the spread.
 */
#ifndef HAFF_UNCERTAINTY_H
#define HAFF_UNCERTAINTY_H

#include "gv_scene.h"
#include "haff_solve.h"

#define HAFF_MAX_VARIANTS 8

typedef struct {
    char name[48];      /* "wall_rate=contact" */
    int ok;             /* solved */
    double value[3];    /* T_wall, phi_wall, y_exp */
} haff_variant;

typedef struct {
    double nominal[3];       /* T_wall, phi_wall, y_exp of the answer */
    int nvar;
    haff_variant var[HAFF_MAX_VARIANTS];
    double lo[3], hi[3];     /* min and max of value/nominal - 1 over the solved variants
                                (0 included: the answer itself); NAN where undefined */
    int has_md;              /* a measured error was found for the closure */
    char md_run[96];         /* the md run's directory as data/haff/md_error.csv names it */
    double md_x, md_f, md_N, md_W;
    double md_err[3];        /* theory/md - 1 of phi_cell0, T_cell0, y_exp */
} haff_uncertainty;

/* The three names of value[] and of md_err[]. */
extern const char *const haff_band_names[3];
extern const char *const haff_md_err_names[3];

/* The variants of closure cname as "key=value" settings (its table's `variants`). */
const char *const *haff_variant_list(const char *cname, int *n);

/* Evaluate the band of the answer res of request rq, solved from scene sc. The variants
 * change one key of sc at a time and put it back as it was (value and origin). GV_OK or a
 * gv error (allocation; a variant that fails to solve is not an error). */
int haff_uncertainty_eval(gv_scene *sc, const haff_request *rq, const haff_result *res,
                          haff_uncertainty *u);

#endif
