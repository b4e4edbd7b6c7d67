/* cycle_phase.h: the bed over one cycle (closures/kinetic_cycle.h) against md's phase-resolved
 * fields (common/gv_mdrun.h, gv_mdrun_phase), phase bin by phase bin: md's bottom cell [0,
 * cell_h) (phi, vy, pooled and internal T) and y_cm in both frames beside the theory's own per
 * bin values on the same cell, with the rms difference over the bins (cycle_phase.c). */
#ifndef HAFF_CYCLE_PHASE_H
#define HAFF_CYCLE_PHASE_H

#include <stddef.h>
#include <stdio.h>

#include <cjson/cJSON.h>

#include "gv_mdrun.h"
#include "kinetic_cycle.h"

/* the quantities, in the order of haff_phase_names */
enum { HAFF_PQ_PHI, HAFF_PQ_VY, HAFF_PQ_T, HAFF_PQ_TI, HAFF_PQ_YCM, HAFF_NPHASEQ };
extern const char *const haff_phase_names[HAFF_NPHASEQ];

/* md's phase tables and the theory's periodic state solved with as many phase bins, and md's
 * rest-pile y_cm (the lab frame's y_cm is compared as the rise above each one's rest pile) */
typedef struct {
    const gv_mdphase *ph;
    const haff_cycle_result *cy;
    double md_rest;
} haff_phase_cmp;

/* md's and the theory's value of quantity q in frame f (0 lab, 1 plate), bin b; y_cm as the
 * rise above each one's rest pile (lab) or the height above the plate (plate frame). */
void haff_phase_pair(const haff_phase_cmp *c, int f, int q, size_t b, gv_ms *md, double *th);
/* The rms over the bins of theory/md - 1 (the temperatures), or of the difference over md's
 * rms value (phi, vy, y_cm, which reach or pass through 0); NAN with no bin defined. */
double haff_phase_rms(const haff_phase_cmp *c, int f, int q);
/* The table of both frames, and the rms line of each. */
void haff_phase_print(FILE *out, const haff_phase_cmp *c);
/* o.phase = {bins, lab: {NAME: {md, md_sem, cycle, rms}}, plate: {...}}. */
void haff_phase_json(cJSON *o, const haff_phase_cmp *c);

#endif
