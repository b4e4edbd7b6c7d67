/* haff_compare_plot.c: `haff compare --plot` (placeholder until the figure lands). */
#include "haff_compare_plot.h"

#include "gv_error.h"

int haff_compare_plot_check(const char *png)
{
    (void)png;
    return GV_FAIL(GV_EINVAL, "--plot: not built yet");
}

int haff_compare_plot(const char *png, const gv_mdrun *runs, size_t nruns,
                      const char *const *closures, int nclos, const char *frag,
                      const char *frag_path, char **sets, int nsets)
{
    (void)png, (void)runs, (void)nruns, (void)closures, (void)nclos, (void)frag,
        (void)frag_path, (void)sets, (void)nsets;
    return GV_FAIL(GV_EINVAL, "--plot: not built yet");
}
