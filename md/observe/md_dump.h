/* md_dump.h: particle frames of run 0 at fixed phases of the vibration cycle (md_dump.c), written
 * as DIR/dump.xyz (extended XYZ, readable by OVITO and ASE) with the run's output set.
 *
 * Schedule (scene keys dump_every = E >= 1, dump_phases = K): with P = 1/(f dt) steps per
 * period, frame (c, b) is taken at the vibration step llround((c + b/K) P) (md_cycle_steps),
 * steps counted from the start of the vibration, so at the plate's phase b/K to within half a
 * step. The cycles are c0, c0 + E, c0 + 2E, ... where c0 is the first cycle whose phase 0 lies
 * in the measurement window (step >= n_tr = llround(transient_cycles P), the window's first
 * state), and only whole cycles: a cycle is dumped when its last frame falls in the window
 * (step <= n_tr + llround(measure_cycles P)). Frames are kept in
 * memory (and in the run's checkpoint and result record, so a resumed run writes the same
 * bytes) and written once with the rest of the set.
 */
#ifndef MD_DUMP_H
#define MD_DUMP_H

#include <stddef.h>
#include <stdint.h>

#include "md_system.h"

/* Most particle lines (frames times N) one dump may hold: md_params_validate refuses more
 * (4 doubles each in memory, about 90 bytes of text). */
#define MD_DUMP_MAX_LINES 5e6

typedef struct md_dump {
    long every, nphase; /* dump_every, dump_phases */
    size_t n;           /* particles */
    size_t cap;         /* frames planned (md_dump_frames) */
    size_t nframes;     /* frames taken so far */
    double *r;          /* radius by insertion id (n) */
    unsigned char *cls; /* species class by insertion id (n; 0 with species_classes = 1) */
    double *hdr;        /* per frame: time from the start of the vibration, phase, y_b, v_b */
    double *st;         /* per frame and insertion id: x (in [0, W)), y, vx, vy */
} md_dump;

/* Frames the schedule holds for p (0 when dump_every = 0). */
size_t md_dump_frames(const md_params *p);
/* The first dumped cycle c0 and the vibration step of frame j (cycle c0 + (j / K) E, phase
 * bin j % K). */
long md_dump_first_cycle(const md_params *p);
long md_dump_step(const md_params *p, size_t j);
/* Allocate the frames of p's schedule (d zeroed first). GV_OK or GV_ENOMEM. */
int md_dump_init(md_dump *d, const md_params *p);
void md_dump_free(md_dump *d);
/* The same on the heap: a new md_dump for p (NULL on failure, GV_ENOMEM recorded), and
 * md_dump_free with the struct (NULL: nothing). */
md_dump *md_dump_new(const md_params *p);
void md_dump_delete(md_dump *d);
/* Take the next frame from sys (positions in insertion order, x wrapped into [0, W)); cls:
 * class by insertion id, or NULL (all 0). Nothing when every planned frame is taken. */
void md_dump_capture(md_dump *d, const md_system *sys, const unsigned char *cls);

#endif
