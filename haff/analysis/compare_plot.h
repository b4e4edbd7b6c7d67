/* compare_plot.h: the figure of `haff compare --plot FILE.png`: md's profiles against
 * every closure asked for.
 *
 * One figure per md run, each with two panels: the area fraction phi(y) and the granular
 * temperature T(y) (on a log axis when its range spans more than a factor 10). md's cells are
 * points with error bars (mean +- sem of its runs, at the cell's centre; the cells whose area
 * fraction is below 1% of the run's largest are left out); every closure is a line whose legend
 * names it, "(uncalibrated)" when its constants t, r, gamma, a are Haff's defaults of 1; with
 * kinetic among the closures a dashed vertical line marks the height where its Knudsen number
 * reaches 1. The height axis covers md's cells; the phi axis md's and every theory's values
 * there; the T axis md's values, widened by the theories whose T is in md's units (kinetic,
 * and qi, haff calibrated) by at most a factor 10 each way (a theory entirely outside it says
 * "off scale" in its legend entry, with its range there).
 *
 * Several runs: the first run's figure is FILE.png itself, run i's (i >= 1) FILE-NAME.png
 * beside it (haff_compare_plot_paths). Each PNG is written atomically (gnuplot writes into a
 * temporary file of the destination directory, renamed on success). The data and the gnuplot
 * script go to a temporary directory (mkdtemp under $TMPDIR, else /tmp), removed on every
 * path.
 */
#ifndef HAFF_COMPARE_PLOT_H
#define HAFF_COMPARE_PLOT_H

#include <stddef.h>

#include "gv_mdrun.h"

/* Checked before any work: gnuplot is on PATH and png is a writable output path (GV_EINVAL
 * with a message otherwise). */
int haff_compare_plot_check(const char *png);

/* Solve each closure on each run (the run's scene, then the scene text frag with origin
 * frag_path, NULL: none, then the nsets "key=value" of sets) and draw md against them into
 * png (and, for nruns > 1, the files of haff_compare_plot_paths). A closure without a
 * solution on a run says so in that figure's legend. GV_OK or a gv error code with its
 * message (GV_ELIB: gnuplot failed, its stderr in the message). */
int haff_compare_plot(const char *png, const gv_mdrun *runs, size_t nruns,
                      const char *const *closures, int nclos, const char *frag,
                      const char *frag_path, char **sets, int nsets);

/* The same with scene text of its own for each closure: closure c gets frags[c] (origin
 * frag_paths[c]; NULL: none), as `haff compare` layers each closure's calibration under the
 * --scene files. */
int haff_compare_plot_layers(const char *png, const gv_mdrun *runs, size_t nruns,
                             const char *const *closures, int nclos, const char *const *frags,
                             const char *const *frag_paths, char **sets, int nsets);

/* The nruns figure paths, malloc'd (free with gv_mdrun_free_list(paths, nruns)); NULL on
 * allocation failure. paths[0] is png; paths[i] is png with "-NAME" put before a final ".png"
 * (appended when there is none), NAME the run's name with every byte outside [A-Za-z0-9._-]
 * as '_', and "-2", "-3", ... after NAME while the path equals an earlier one. */
char **haff_compare_plot_paths(const char *png, const gv_mdrun *runs, size_t nruns);

#endif
