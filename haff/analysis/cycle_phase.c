/* cycle_phase.c: the time-dependent model (kinetic_cycle.h) against md's phase-resolved fields,
 * phase bin by phase bin (cycle_phase.h): what `haff cycle --phase` and `haff compare --phase`
 * print, write and draw. */
#include "cycle_phase.h"

#include <math.h>
#include <stdlib.h>

#include "compare.h"
#include "gv_output.h"

const char *const haff_phase_names[HAFF_NPHASEQ] = {"phi_cell0", "vy_cell0", "T_cell0",
                                                    "T_internal_cell0", "y_cm"};

/* md's and the theory's value of quantity q in frame f (0 lab, 1 plate), bin b; y_cm as the
 * rise above each one's rest pile (lab) or the plate (plate frame: y_cm - y_b). */
void haff_phase_pair(const haff_phase_cmp *J, int f, int q, size_t b, gv_ms *md, double *th)
{
    const gv_mdphase *P = J->ph;
    const haff_cycle_result *r = J->cy;
    const haff_cycle_cells *c = f ? &r->plate : &r->lab;
    long k = haff_cycle_cell_at(r, 0);
    size_t kb = (size_t)(k < 0 ? 0 : k) * (size_t)r->nphase + b;
    double nan = NAN;
    switch (q) {
    case HAFF_PQ_PHI: *md = P->rho0[f][b], *th = k >= 0 ? c->phi_b[kb] : nan; break;
    case HAFF_PQ_VY: *md = P->vy0[f][b], *th = k >= 0 ? c->vy_b[kb] : nan; break;
    case HAFF_PQ_T: *md = P->T0[f][b], *th = k >= 0 ? c->T_b[kb] : nan; break;
    case HAFF_PQ_TI: *md = P->T0_internal[f][b], *th = k >= 0 ? c->T_int_b[kb] : nan; break;
    default: {
        /* lab: the rise above each one's rest pile; plate: the height above the plate, the
         * theory's y_cm minus the bin's mean plate position (md's y_b, the same samples) */
        *md = P->y_cm[f][b];
        if (!f) md->mean -= J->md_rest;
        *th = f ? r->ycm_b[b] - P->y_b[b] : r->ycm_b[b] - r->y_cm_rest;
        break;
    }
    }
}

/* The rms over the bins of theory/md - 1 for the temperatures; for phi, vy and y_cm (which
 * pass through or reach 0: md's bottom cell empties when the plate throws the bed) the rms
 * difference over md's rms value. Bins where either is undefined are left out. */
double haff_phase_rms(const haff_phase_cmp *J, int f, int q)
{
    double s = 0, ref = 0;
    size_t n = 0;
    for (size_t b = 0; b < J->ph->nbin; b++) {
        gv_ms md;
        double th;
        haff_phase_pair(J, f, q, b, &md, &th);
        if (!isfinite(md.mean) || !isfinite(th)) continue;
        if (q == HAFF_PQ_PHI || q == HAFF_PQ_VY || q == HAFF_PQ_YCM) {
            s += (th - md.mean) * (th - md.mean);
            ref += md.mean * md.mean;
        } else {
            s += pow(th / md.mean - 1, 2);
        }
        n++;
    }
    if (!n) return NAN;
    return q == HAFF_PQ_PHI || q == HAFF_PQ_VY || q == HAFF_PQ_YCM ? sqrt(s / ref)
                                                                   : sqrt(s / (double)n);
}

void haff_phase_print(FILE *out, const haff_phase_cmp *J)
{
    const char *fr[2] = {"lab", "plate"};
    for (int f = 0; f < 2; f++) {
        fprintf(out, "\n%s frame, bottom cell [0, %g) and y_cm by phase bin (md +- sem, cycle):\n",
                fr[f], J->cy->cell_h);
        fprintf(out, "%-5s %-7s", "bin", "phase");
        for (int q = 0; q < HAFF_NPHASEQ; q++) fprintf(out, " %-26s", haff_phase_names[q]);
        fprintf(out, "\n");
        for (size_t b = 0; b < J->ph->nbin; b++) {
            fprintf(out, "%-5zu %-7.3f", b, (b + 0.5) / (double)J->ph->nbin);
            for (int q = 0; q < HAFF_NPHASEQ; q++) {
                gv_ms md;
                double th;
                char cell[64];
                haff_phase_pair(J, f, q, b, &md, &th);
                snprintf(cell, sizeof cell, "%.4g +- %.2g %.4g", md.mean, md.sem, th);
                fprintf(out, " %-26s", cell);
            }
            fprintf(out, "\n");
        }
        fprintf(out, "rms over the bins:");
        for (int q = 0; q < HAFF_NPHASEQ; q++)
            fprintf(out, " %s %.1f%%", haff_phase_names[q], 100 * haff_phase_rms(J, f, q));
        fprintf(out, "  (phi, vy, y_cm: rms difference over md's rms value)\n");
    }
}

void haff_phase_json(cJSON *o, const haff_phase_cmp *J)
{
    cJSON *ph = cJSON_AddObjectToObject(o, "phase");
    if (!ph) return;
    size_t nb = J->ph->nbin;
    cJSON_AddNumberToObject(ph, "bins", (double)nb);
    const char *fr[2] = {"lab", "plate"};
    double *a = malloc(3 * nb * sizeof *a);
    if (!a) return;
    for (int f = 0; f < 2; f++) {
        cJSON *F = cJSON_AddObjectToObject(ph, fr[f]);
        for (int q = 0; F && q < HAFF_NPHASEQ; q++) {
            cJSON *Q = cJSON_AddObjectToObject(F, haff_phase_names[q]);
            if (!Q) break;
            for (size_t b = 0; b < nb; b++) {
                gv_ms md;
                haff_phase_pair(J, f, q, b, &md, &a[2 * nb + b]);
                a[b] = md.mean;
                a[nb + b] = md.sem;
            }
            gv_json_add_array(Q, "md", a, nb);
            gv_json_add_array(Q, "md_sem", a + nb, nb);
            gv_json_add_array(Q, "cycle", a + 2 * nb, nb);
            haff_json_num_or_null(Q, "rms", haff_phase_rms(J, f, q));
        }
    }
    free(a);
}
