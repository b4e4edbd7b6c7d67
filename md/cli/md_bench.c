/* md_bench.c: throughput of the vibrated phase (ns per particle-step). */
#include "md_bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
    long rb0 = sys->nl.rebuilds, st0 = sys->steps;
    for (int k = 0; !rc && k < repeats; k++) {
        double t0 = gv_now();
        for (long s = 0; !rc && s < steps; s++) rc = integ->step(sys);
        ns[k] = 1e9 * (gv_now() - t0) / ((double)steps * (double)n);
    }
    if (!rc) {
        *ns_median = gv_median(ns, (size_t)repeats);
        *steps_per_rebuild = (double)(sys->steps - st0) / (double)(sys->nl.rebuilds - rb0 + 1);
    }
done:
    md_system_free(sys);
    free(ns);
    return rc;
}

/* See md_bench.h. */
int md_bench_checkpoint(const md_params *base, long n, double width,
                        const md_integrator_type *integ, long relax_steps, int repeats,
                        const char *ckpt_path, double *ms_median, double *bytes)
{
    md_params p = *base;
    p.n = n;
    p.width = width;
    p.integrator = integ;
    int rc = md_params_validate(&p);
    if (rc) return rc;
    md_observer ob;
    memset(&ob, 0, sizeof ob);
    double *ms = calloc((size_t)repeats, sizeof *ms);
    md_system *sys = md_system_alloc(&p);
    if (!ms || !sys) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory in the benchmark");
        goto done;
    }
    rc = md_observer_init(&ob, &p);
    if (!rc) rc = md_system_insert(sys, md_run_seed(p.seed, 0));
    if (!rc) rc = integ->init(sys);
    for (long s = 0; !rc && s < relax_steps; s++) rc = integ->step(sys);
    if (rc) goto done;
    md_system_start_vibration(sys);
    long warm = (long)(1.0 / (p.freq * p.dt));
    for (long s = 0; !rc && s < warm; s++) rc = integ->step(sys);
    md_run_state st;
    memset(&st, 0, sizeof st);
    st.phase = MD_PHASE_MEASURE;
    for (int k = 0; !rc && k < repeats; k++) {
        double t0 = gv_now();
        rc = md_checkpoint_save(ckpt_path, &p, md_run_seed(p.seed, 0), sys, &st, &ob);
        ms[k] = 1e3 * (gv_now() - t0);
    }
    if (!rc) {
        FILE *f = fopen(ckpt_path, "rb");
        long sz = -1;
        if (f && fseek(f, 0, SEEK_END) == 0) sz = ftell(f);
        if (f) fclose(f);
        *bytes = (double)sz;
        *ms_median = gv_median(ms, (size_t)repeats);
    }
    remove(ckpt_path);
done:
    md_observer_free(&ob);
    md_system_free(sys);
    free(ms);
    return rc;
}
