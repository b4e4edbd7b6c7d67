/* gvbox_md.h: the public C interface of gvbox's molecular dynamics (library gvbox_md): run the
 * paper's protocol on a scene, as `md run` does, and read a run's fields. Conventions
 * (handles, errors, units): gvbox.h.
 */
#ifndef GVBOX_MD_H
#define GVBOX_MD_H

#include "gvbox.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Run md's protocol on the scene (insert, relax with fixed plates, vibrate transient_cycles,
 * measure measure_cycles; `runs` seeds derived from `seed`) and write its output set into
 * outdir, exactly as `md run SCENE -o outdir` (fields.csv, fields_plate.csv, summary.csv,
 * summary.json and the phase tables; md/README.md). outdir is created when missing; it may not
 * hold an unfinished run's checkpoint, nor be locked by another run. jobs: threads (<= 0:
 * every core). The scene is not changed; its defaults are the schema's (gvbox.h), with
 * runs = 3. No progress is printed and no signal handler installed. The results depend on
 * the scene alone, not on jobs. GVBOX_OK, GVBOX_EINVAL (a key out of range, a bad
 * combination, an unusable outdir: nothing is written), GVBOX_EUNSTABLE (the integration
 * blew up), GVBOX_EIO, GVBOX_ENOMEM. */
GVBOX_API int gvbox_md_run(const gvbox_scene *sc, const char *outdir, int jobs,
                           gvbox_error *err);

/* Read the run in dir (as haff compare reads it: every file of its set checked to belong to
 * it) in a frame ("lab" or "plate"; NULL: lab) with a temperature ("pooled", "snapshot" or
 * "internal"; NULL: pooled) into a profile of md's cells:
 *   columns  y_lo (the cell's lower edge, cm), y (its centre), phi (area fraction, whole
 *            disks counted in the cell of their centre), phi_sem, T (mass-weighted, cm^2/s^2),
 *            T_sem: means over runs and their standard errors (NAN for a single run, or a
 *            cell no run occupied);
 *   scalars  x (A f), runs, cell_h, phi_cell0, phi_cell0_sem, T_cell0, T_cell0_sem (md's
 *            bottom cell [bottom_lo, bottom_hi)), bottom_lo, bottom_hi, y_exp, y_exp_sem
 *            (mass-weighted rise of the centre of mass over the rest pile), y_cm_rest,
 *            y_cm_rest_sem, np_over_n, np_over_n_sem (pairs in contact per grain),
 *            plate_power, plate_power_sem (the bottom plate's power into the grains,
 *            erg/(cm s); NAN for a run of md that predates it);
 *   texts    dir, frame, temperature, identity (the run identity its files record), and the
 *            scene keys the run set, each as "scene.KEY".
 * GVBOX_OK, GVBOX_EINVAL (a file missing, malformed or of another run), GVBOX_ENOMEM. */
GVBOX_API int gvbox_md_read(const char *dir, const char *frame, const char *temperature,
                            gvbox_profile **out, gvbox_error *err);

#ifdef __cplusplus
}
#endif

#endif
