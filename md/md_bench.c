/* md_bench.c: throughput of the vibrated phase (ns per particle-step). */
#include "md_bench.h"

#include <stdlib.h>

#include "gv_error.h"

/* See md_bench.h. */
int md_bench_case(const md_params *base, long n, double width, const md_integrator_type *integ,
                  long relax_steps, long steps, int repeats, int threads, double *ns_median,
                  double *steps_per_rebuild)
{
    md_params p = *base;
    p.n = n;
    p.width = width;
    p.integrator = integ;
    int rc = md_params_validate(&p);
    if (rc) return rc;
    double *ns = calloc((size_t)repeats, sizeof *ns);
    md_system *sys = md_system_alloc(&p);
    if (!ns || !sys) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory in the benchmark");
        goto done;
    }
    sys->threads = threads;
    rc = md_system_insert(sys, md_run_seed(p.seed, 0));
    if (!rc) rc = integ->init(sys);
    for (long s = 0; !rc && s < relax_steps; s++) rc = integ->step(sys);
    if (rc) goto done;
    md_system_start_vibration(sys);
    /* one period unmeasured so the timed window is the vibrated state */
    long warm = (long)(1.0 / (p.freq * p.dt));
    for (long s = 0; !rc && s < warm; s++) rc = integ->step(sys);
    long rb0 = sys->rebuilds, st0 = sys->steps;
    for (int k = 0; !rc && k < repeats; k++) {
        double t0 = gv_now();
        for (long s = 0; !rc && s < steps; s++) rc = integ->step(sys);
        ns[k] = 1e9 * (gv_now() - t0) / ((double)steps * (double)n);
    }
    if (!rc) {
        *ns_median = gv_median(ns, (size_t)repeats);
        *steps_per_rebuild = (double)(sys->steps - st0) / (double)(sys->rebuilds - rb0 + 1);
    }
done:
    md_system_free(sys);
    free(ns);
    return rc;
}
