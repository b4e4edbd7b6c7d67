/* md_test_util.h: small helpers shared by the md test programs (header-only, static). */
#ifndef MD_TEST_UTIL_H
#define MD_TEST_UTIL_H

#include <math.h>
#include <string.h>

#include "md.h"

/* Paper parameters for a hand-built system of n particles: no gravity, frictionless, plates
 * far away, a wide box; the caller adjusts. */
static inline md_params test_params(long n)
{
    md_params p = md_params_default();
    p.n = n;
    p.width = 10;
    p.gravity = 0;
    p.mu = 0;
    p.amp = 0;
    p.top_gap = 1e4;
    return p;
}

/* Index of the particle inserted as `id` (rebuilds renumber particles). */
static inline size_t pid(const md_system *sys, uint32_t id)
{
    return md_system_find(sys, id);
}

#endif
