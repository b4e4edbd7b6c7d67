/* md_dump.c: the particle frames of run 0 at fixed phases (md_dump.h) and their extended XYZ
 * file, DIR/dump.xyz (md_print_dump, md_output.h). */
#include "md.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"
#include "gv_output.h"

/* Vibration step of phase bin b of cycle c: the nearest step to (c + b/K) periods. */
static long frame_step(const md_params *p, long c, long b)
{
    return md_cycle_steps(p, (double)c + (double)b / (double)p->dump_phases);
}

/* See md_dump.h. */
long md_dump_first_cycle(const md_params *p)
{
    long n_tr = md_cycle_steps(p, p->transient_cycles);
    long c = (long)floor(p->transient_cycles);
    while (frame_step(p, c, 0) < n_tr) c++;
    return c;
}

/* See md_dump.h. */
long md_dump_step(const md_params *p, size_t j)
{
    long k = p->dump_phases;
    long c = md_dump_first_cycle(p) + (long)(j / (size_t)k) * p->dump_every;
    return frame_step(p, c, (long)(j % (size_t)k));
}

/* See md_dump.h: whole cycles c0, c0 + E, ... whose last frame is in the window (steps n_tr,
 * the window's start, to n_tr + n_me). */
size_t md_dump_frames(const md_params *p)
{
    if (p->dump_every <= 0 || p->dump_phases <= 0) return 0;
    long end = md_cycle_steps(p, p->transient_cycles) + md_cycle_steps(p, p->measure_cycles);
    size_t frames = 0;
    for (long c = md_dump_first_cycle(p); frame_step(p, c, p->dump_phases - 1) <= end;
         c += p->dump_every)
        frames += (size_t)p->dump_phases;
    return frames;
}

/* See md_dump.h. */
int md_dump_init(md_dump *d, const md_params *p)
{
    memset(d, 0, sizeof *d);
    d->every = p->dump_every;
    d->nphase = p->dump_phases;
    d->n = (size_t)p->n;
    d->cap = md_dump_frames(p);
    size_t cap = d->cap ? d->cap : 1;
    d->r = calloc(d->n, sizeof *d->r);
    d->cls = calloc(d->n, 1);
    d->hdr = calloc(4 * cap, sizeof *d->hdr);
    d->st = calloc(4 * cap * d->n, sizeof *d->st);
    if (d->r && d->cls && d->hdr && d->st) return GV_OK;
    md_dump_free(d);
    return GV_FAIL(GV_ENOMEM, "out of memory for %zu frames of %zu particles (dump_every)", cap,
                   (size_t)p->n);
}

void md_dump_free(md_dump *d)
{
    if (!d) return;
    free(d->r);
    free(d->cls);
    free(d->hdr);
    free(d->st);
    memset(d, 0, sizeof *d);
}

/* See md_dump.h. */
md_dump *md_dump_new(const md_params *p)
{
    md_dump *d = malloc(sizeof *d);
    if (!d) {
        GV_FAIL(GV_ENOMEM, "out of memory for the dump");
        return NULL;
    }
    if (md_dump_init(d, p) == GV_OK) return d;
    free(d);
    return NULL;
}

void md_dump_delete(md_dump *d)
{
    md_dump_free(d);
    free(d);
}

/* See md_dump.h. */
void md_dump_capture(md_dump *d, const md_system *sys, const unsigned char *cls)
{
    if (d->nframes >= d->cap) return;
    const double w = sys->p.width;
    double *h = d->hdr + 4 * d->nframes, *s = d->st + 4 * d->n * d->nframes;
    double tv = sys->t - sys->t_vib0, ph = sys->p.freq * tv;
    h[0] = tv;
    h[1] = ph - floor(ph);
    md_wall_state(sys, sys->t, &h[2], &h[3]);
    for (size_t i = 0; i < d->n; i++) {
        size_t k = sys->id[i];
        double x = sys->x[i] - w * floor(sys->x[i] / w);
        if (x >= w) x = 0; /* x just below 0: x + w rounded to w */
        s[4 * k] = x;
        s[4 * k + 1] = sys->y[i];
        s[4 * k + 2] = sys->vx[i];
        s[4 * k + 3] = sys->vy[i];
        d->r[k] = sys->r[i];
        d->cls[k] = cls ? cls[k] : 0;
    }
    d->nframes++;
}

/* The scene's values as run, "key=value ..." (the keys the provenance lists, without their
 * origins, so that a resumed run writes the same text): characters that would end the
 * quoted comment value are replaced by '_'. */
static void print_params(FILE *f, const gv_provenance *pv)
{
    fputs(" params=\"", f);
    int first = 1;
    for (size_t i = 0; pv->scene && i < gv_scene_size(pv->scene); i++) {
        if (!gv_provenance_lists(pv, i)) continue;
        fprintf(f, "%s%s=", first ? "" : " ", gv_scene_key(pv->scene, i)->name);
        for (const char *v = gv_scene_value(pv->scene, i); *v; v++)
            fputc(*v == '"' || *v == '\\' || (unsigned char)*v < 32 || *v == ' ' ? '_' : *v, f);
        first = 0;
    }
    fputc('"', f);
}

/* See md_output.h. One frame: the particle count, the comment line (the cell, the columns,
 * the frame's time, phase and plate, the run), then a line per particle in insertion order.
 * The command line and date are left out (summary.json has them and this file's digest), so
 * that an interrupted and resumed run writes the same bytes as an uninterrupted one. */
void md_print_dump(FILE *f, const md_result *res, const gv_provenance *pv)
{
    const md_params *p = &res->p;
    const md_dump *d = res->runs > 0 ? res->run[0].dump : NULL;
    if (!d) return;
    char id[32];
    gv_digest_text(md_run_identity(p), id);
    const double zthick = 2 * md_radius_max(p);
    for (size_t j = 0; j < d->nframes; j++) {
        const double *h = d->hdr + 4 * j, *s = d->st + 4 * d->n * j;
        long K = d->nphase, b = (long)(j % (size_t)K);
        long c = md_dump_first_cycle(p) + (long)(j / (size_t)K) * d->every;
        fprintf(f, "%zu\n", d->n);
        fprintf(f,
                "Lattice=\"%.10g 0 0 0 %.10g 0 0 0 %.10g\" Origin=\"0 %.12g 0\" pbc=\"T F F\" "
                "Properties=id:I:1:species:S:1:radius:R:1:pos:R:3:velo:R:3:class:I:1 "
                "frame=%zu frames=%zu cycle=%ld bin=%ld dump_phases=%ld dump_every=%ld "
                "phase_nominal=%.12g phase=%.12g time=%.12g step=%ld plate_y=%.12g "
                "plate_vy=%.12g N=%ld W=%.10g A=%.10g f=%.10g top_gap=%.10g run=0 "
                "seed=%llu scene_seed=%llu run_identity=%s md=\"%s (git %s)\" "
                "units=\"CGS: cm, s, cm/s; y from the plate's mean position, x periodic in [0, "
                "W); time from the start of the vibration, phase = frac(f time), plate_y = A "
                "sin(2 pi phase), plate_vy its velocity; the box from the plate to the top "
                "plate (Origin, Lattice), z = 0\"",
                p->width, p->top_gap, zthick, h[2], j, d->nframes, c, b, K, d->every,
                (double)b / (double)K, h[1], h[0], md_dump_step(p, j), h[2], h[3], p->n, p->width,
                p->amp, p->freq, p->top_gap, (unsigned long long)md_run_seed(p->seed, 0),
                (unsigned long long)p->seed, id, gv_project_version(), gv_git_hash());
        if (j == 0) print_params(f, pv);
        fputc('\n', f);
        for (size_t k = 0; k < d->n; k++)
            fprintf(f, "%zu X %.9g %.9g %.9g 0 %.9g %.9g 0 %u\n", k, d->r[k], s[4 * k],
                    s[4 * k + 1], s[4 * k + 2], s[4 * k + 3], (unsigned)d->cls[k]);
    }
}
