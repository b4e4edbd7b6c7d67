/* haff_compare_plot.h: the figure of `haff compare --plot FILE.png`: md's profiles against
 * every closure asked for. */
#ifndef HAFF_COMPARE_PLOT_H
#define HAFF_COMPARE_PLOT_H

#include <stddef.h>

#include "gv_mdrun.h"

/* Checked before any work: gnuplot is on PATH and png is a writable output path (GV_EINVAL
 * with a message otherwise). */
int haff_compare_plot_check(const char *png);

/* Solve each closure on each run (the run's scene, then the scene text frag with origin
 * frag_path, NULL: none, then the nsets "key=value" of sets) and draw md against them into
 * png. GV_OK or a gv error code with its message. */
int haff_compare_plot(const char *png, const gv_mdrun *runs, size_t nruns,
                      const char *const *closures, int nclos, const char *frag,
                      const char *frag_path, char **sets, int nsets);

#endif
