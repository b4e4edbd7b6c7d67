/* gvbox_haff.h: the public C interface of gvbox's continuum theory (library gvbox_haff): the
 * steady bed of a scene under one closure, sweeps in the drive x = A f, and the comparison of
 * the closures with md runs. What `haff solve`, `haff sweep` and `haff compare` compute,
 * without their printing. Conventions (handles, errors, units): gvbox.h.
 */
#ifndef GVBOX_HAFF_H
#define GVBOX_HAFF_H

#include "gvbox.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Flags of gvbox_haff_solve. */
#define GVBOX_HAFF_UNCERTAINTY 1u /* also the error band of `haff solve --uncertainty` */

/* The steady profile of the scene's bed under its closure (scene key `closure`: qi, haff,
 * kinetic or auto, the default; auto takes kinetic, or qi where Haff's constants are
 * calibrated and its validity check passes) with the scene's method, points and tolerance.
 * The scene is not changed. *out gets a profile (free with gvbox_profile_free) of
 *   columns  y (cm, from the theory's wall: the text wall_plane says where it sits), T
 *            (cm^2/s^2), lnT, s (mean gap, cm), rho (qi, haff: units of the rest pile's
 *            density; kinetic: the area fraction), phi (area fraction), p (dyn/cm), q (upward
 *            heat flux, erg/(cm s));
 *   scalars  x (A f, cm/s), H (rest height, cm), T_wall, phi_wall, s_wall, rho_wall (at
 *            y = 0), y_exp (cm: rise of the centre of mass over the rest pile), B2 = T_wall/x^2,
 *            y_fail (lowest height where the closure's validity test fails; NAN: nowhere),
 *            error_estimate (estimated max relative error of T), tol, converged and valid
 *            (1 or 0), nodes, solve_seconds;
 *            with GVBOX_HAFF_UNCERTAINTY: for q in T_wall, phi_wall, y_exp, q_var_lo and
 *            q_var_hi (the spread, value/nominal - 1, over the closure's documented variants),
 *            and md_err_phi_cell0, md_err_T_cell0, md_err_y_exp (the closure's measured
 *            error, theory/md - 1, at the nearest md run of data/md; NAN when none);
 *   texts    closure (the one solved), closure_asked, auto_reason (with auto), method,
 *            constants (none, calibrated or uncalibrated: uncalibrated qi and haff have no T in
 *            physical units), wall_plane, discretisation, temperature;
 *   warnings the solver's (a solution that misses the tolerance comes back with converged = 0
 *            and a warning, not an error).
 * GVBOX_OK, GVBOX_EINVAL (a key the closure cannot use, a bad combination), GVBOX_ECONV (no
 * solution at all), GVBOX_ENOMEM. */
GVBOX_API int gvbox_haff_solve(const gvbox_scene *sc, unsigned flags, gvbox_profile **out,
                               gvbox_error *err);

/* The scene's bed at each of the n drives x[i] (cm/s), each solve starting from the last
 * (what `haff sweep` runs). *out gets a table of n rows with number columns x, T_wall,
 * phi_wall, s_wall, y_exp, error_estimate, converged, valid; a drive with no solution has NAN
 * values and converged = 0. The closure is the scene's (auto: the physical one, kinetic,
 * unless qi is calibrated). GVBOX_OK, GVBOX_EINVAL (no drives, a drive <= 0), GVBOX_ENOMEM. */
GVBOX_API int gvbox_haff_sweep(const gvbox_scene *sc, const double *x, size_t n,
                               gvbox_table **out, gvbox_error *err);

/* Every closure of the comma-separated list `closures` (NULL: "qi,haff,kinetic"; "cycle" is
 * the kinetic closure's time-dependent model, haff cycle) on every md run found at md_path (a
 * run directory, or a folder searched for runs below it), like for like as `haff compare`:
 * the theory averaged over md's bottom cell in md's frame (`frame`: "lab" or "plate"; NULL:
 * lab) with md's temperature (`temperature`: "pooled", "snapshot" or "internal"; NULL:
 * pooled); qi and haff with the calibration gvbox ships. *out gets one row per run and closure:
 *   text columns   run (its directory), closure, constants, error (why a closure has no
 *                  solution; empty when it has);
 *   number columns N, W, f, x, md_phi_cell0, md_phi_cell0_sem, phi_cell0, md_T_cell0,
 *                  md_T_cell0_sem, T_cell0, md_y_exp, md_y_exp_sem, y_exp (md's y_exp and the
 *                  theory's are both mass-weighted rises of the centre of mass), valid,
 *                  converged (1 or 0).
 * md's sem is the standard error over its runs (NAN for a single run). GVBOX_OK, GVBOX_EINVAL
 * (no run found, a run's files malformed or not of one set, an unknown closure, frame or
 * temperature), GVBOX_ENOMEM. */
GVBOX_API int gvbox_haff_compare(const char *md_path, const char *closures, const char *frame,
                                 const char *temperature, gvbox_table **out, gvbox_error *err);

#ifdef __cplusplus
}
#endif

#endif
