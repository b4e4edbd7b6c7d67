/* md_bench.h: timing of the vibrated phase for `md bench`. */
#ifndef MD_BENCH_H
#define MD_BENCH_H

#include "md.h"

/* Insert n particles in a box of width `width` (other parameters from *base), relax for
 * relax_steps with fixed plates, vibrate one period, then time `repeats` windows of `steps`
 * steps. *ns_median receives the median wall time per particle-step (ns), *steps_per_rebuild
 * the mean number of steps between neighbour-list rebuilds in the timed windows. `threads`:
 * sys->threads of the run (used from n >= MD_THREAD_MIN_N; the results do not depend on it).
 * GV_OK, GV_EINVAL (parameters), GV_ENOMEM or GV_EUNSTABLE. */
int md_bench_case(const md_params *base, long n, double width, const md_integrator_type *integ,
                  long relax_steps, long steps, int repeats, int threads, double *ns_median,
                  double *steps_per_rebuild);

/* The same setup, then `repeats` checkpoints of the vibrated system written to ckpt_path
 * (md_checkpoint_save: the whole path of a run's checkpoint, fsync and rename included);
 * *ms_median: median wall time per checkpoint (ms), *bytes: the file's size. The file is
 * removed afterwards. */
int md_bench_checkpoint(const md_params *base, long n, double width,
                        const md_integrator_type *integ, long relax_steps, int repeats,
                        const char *ckpt_path, double *ms_median, double *bytes);

#endif
