/* md_checkpoint.c: checkpoint files of one run (the whole dynamic state, so that a resumed
 * run continues bit for bit) and result files of finished runs.
 *
 * Format (version 2: the plate frame and the phase bins were added; version 3: the
 * phase-resolved and per-species sums and the area-weighted y_cm; version 4: the plate's
 * power), native byte order and
 * type sizes, checked on load:
 *     magic "GVMDCKPT" or "GVMDRSLT" (8 bytes)
 *     u32 version, u32 byte-order mark 0x01020304, u32 sizeof(double), u32 sizeof(long)
 *     u64 parameter hash (md_params_hash), u64 seed of the run
 *     char[48] project version and git hash of the writer (informative)
 *     payload (below)
 *     u64 FNV-1a hash of every byte before it
 * Checkpoint payload: the run state (md_run_state); the system's scalars (time, steps,
 * vibration start, wall state, rebuild count, contacts, list sizes); every per-particle array
 * (position, velocity, force, radius, mass, wall shear histories, positions at the last
 * rebuild, insertion ids, Gear derivatives and predictions); the neighbour list with its
 * shear histories, contact (live) list and plate lists; the observer's sums of both frames
 * (lab and plate), with the phase-bin count, per phase bin and per species class (the classes
 * themselves are recomputed from the radii on load: md_observer_classes). Together these are everything a step reads:
 * the random generator is used only at insertion (not after), and scratch arrays are rebuilt
 * before they are read.
 * Result payload: the scalars of md_run_result, its twelve profiles (MD_RUN_NFIELD) and its
 * phase-resolved and per-species values (obs, md_obs_len doubles).
 */
#include "md.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"
#include "gv_output.h"
#include "gv_util.h"

#define CK_VERSION 4u
#define CK_BOM 0x01020304u


/* ---- a growable byte buffer for writing ---- */
typedef struct {
    unsigned char *p;
    size_t len, cap;
    int oom;
} wbuf;

static void put(wbuf *b, const void *src, size_t n)
{
    if (b->oom || n == 0) return;
    if (b->len + n > b->cap) {
        size_t nc = b->cap ? b->cap : 4096;
        while (nc < b->len + n) nc *= 2;
        unsigned char *np = realloc(b->p, nc);
        if (!np) {
            b->oom = 1;
            return;
        }
        b->p = np;
        b->cap = nc;
    }
    memcpy(b->p + b->len, src, n);
    b->len += n;
}
static void put_u32(wbuf *b, uint32_t v) { put(b, &v, sizeof v); }
static void put_u64(wbuf *b, uint64_t v) { put(b, &v, sizeof v); }
static void put_i64(wbuf *b, long v)
{
    int64_t w = v;
    put(b, &w, sizeof w);
}
static void put_f64(wbuf *b, double v) { put(b, &v, sizeof v); }

/* ---- a bounds-checked reader ---- */
typedef struct {
    const unsigned char *p;
    size_t len, pos;
    int bad;
} rbuf;

static void get(rbuf *b, void *dst, size_t n)
{
    if (b->bad || n > b->len - b->pos) {
        b->bad = 1;
        memset(dst, 0, n);
        return;
    }
    memcpy(dst, b->p + b->pos, n);
    b->pos += n;
}
static uint32_t get_u32(rbuf *b)
{
    uint32_t v;
    get(b, &v, sizeof v);
    return v;
}
static uint64_t get_u64(rbuf *b)
{
    uint64_t v;
    get(b, &v, sizeof v);
    return v;
}
static long get_i64(rbuf *b)
{
    int64_t v;
    get(b, &v, sizeof v);
    return (long)v;
}
static double get_f64(rbuf *b)
{
    double v;
    get(b, &v, sizeof v);
    return v;
}

/* ---- the parameter hash ---- */

/* See md.h. The values are hashed as bit patterns in a fixed order; the integrator by name. */
uint64_t md_params_hash(const md_params *p)
{
    wbuf b = {0};
    put_i64(&b, p->n);
    const double d[] = {p->width,         p->amp,          p->freq,
                        p->kn,            p->ks,           p->gamma_n,
                        p->gamma_s,       p->mu,           p->dt,
                        p->gravity,       p->radius_mean,  p->radius_sd,
                        p->density,       p->relax_tol,    p->transient_cycles,
                        p->measure_cycles, p->cell_h,      p->profile_top,
                        p->top_gap,       p->skin,         p->fill_fraction};
    for (size_t k = 0; k < sizeof d / sizeof d[0]; k++) put_f64(&b, d[k]);
    put_i64(&b, p->shear_rule);
    put_i64(&b, p->mass);
    put_i64(&b, p->relax_steps);
    put_i64(&b, p->relax_max_steps);
    put_i64(&b, p->sample_interval);
    put_i64(&b, p->phase_bins);
    put_u64(&b, p->seed);
    put_i64(&b, p->species_classes);
    put(&b, p->integrator->name, strlen(p->integrator->name));
    uint64_t h = b.oom ? 0 : gv_fnv1a64(b.p, b.len, GV_FNV1A64_INIT);
    free(b.p);
    return h;
}

/* See md.h. */
uint64_t md_run_identity(const md_params *p)
{
    unsigned char b[16];
    uint64_t h = md_params_hash(p), runs = (uint64_t)p->runs;
    for (int k = 0; k < 8; k++) {
        b[k] = (unsigned char)(h >> (8 * k));
        b[8 + k] = (unsigned char)(runs >> (8 * k));
    }
    return gv_fnv1a64(b, sizeof b, GV_FNV1A64_INIT);
}

/* ---- header and trailer ---- */

static void put_header(wbuf *b, const char *magic, const md_params *p, uint64_t seed)
{
    put(b, magic, 8);
    put_u32(b, CK_VERSION);
    put_u32(b, CK_BOM);
    put_u32(b, (uint32_t)sizeof(double));
    put_u32(b, (uint32_t)sizeof(long));
    put_u64(b, md_params_hash(p));
    put_u64(b, seed);
    char who[48] = {0};
    snprintf(who, sizeof who, "%s %s", gv_project_version(), gv_git_hash());
    put(b, who, sizeof who);
}

/* Append the checksum and write the buffer atomically to path. */
static int write_buf(wbuf *b, const char *path)
{
    if (!b->oom) put_u64(b, gv_fnv1a64(b->p, b->len, GV_FNV1A64_INIT));
    if (b->oom) {
        free(b->p);
        return GV_FAIL(GV_ENOMEM, "out of memory writing the checkpoint '%s'", gv_esc(path));
    }
    gv_afile *af = gv_afile_open(path);
    if (!af) {
        free(b->p);
        return GV_EIO;
    }
    size_t w = fwrite(b->p, 1, b->len, gv_afile_stream(af));
    free(b->p);
    if (w != b->len) {
        gv_afile_abort(af);
        return GV_FAIL(GV_EIO, "error writing '%s': %s", gv_esc(path), strerror(errno));
    }
    return gv_afile_commit(af);
}

/* Read the whole file at `file` and check magic, checksum, format and parameters; on success
 * *b reads the payload (b->p owned by the caller). Every refusal is GV_EINVAL naming the
 * file (escaped: `path`): the user pointed at a file that cannot be resumed from. Only a
 * regular file is read (gv_read_file: not a FIFO, not /dev/zero); no size limit but memory. */
static int read_file_checked(const char *file, const char *magic, const md_params *p,
                             uint64_t seed, rbuf *b, unsigned char **owned)
{
    *owned = NULL;
    char *text, path[GV_ESC_MAX];
    size_t len;
    gv_escape(file, path, sizeof path);
    int rc = gv_read_file(file, magic[4] == 'C' ? "checkpoint " : "run result ", SIZE_MAX / 2,
                          0, &text, &len);
    if (rc) return rc;
    unsigned char *buf = (unsigned char *)text;
    const size_t head = 8 + 4 * 4 + 8 + 8 + 48;
    if (len < head + 8) {
        free(buf);
        return GV_FAIL(GV_EINVAL, "'%s': truncated (%zu bytes): not a complete checkpoint", path,
                       len);
    }
    if (memcmp(buf, magic, 8) != 0) {
        free(buf);
        return GV_FAIL(GV_EINVAL, "'%s': not an md %s file (bad magic)", path,
                       magic[4] == 'C' ? "checkpoint" : "run result");
    }
    uint64_t stored;
    memcpy(&stored, buf + len - 8, 8);
    if (gv_fnv1a64(buf, len - 8, GV_FNV1A64_INIT) != stored) {
        free(buf);
        return GV_FAIL(GV_EINVAL, "'%s': checksum mismatch: the file is truncated or corrupted",
                       path);
    }
    rbuf r = {buf, len - 8, 8, 0};
    uint32_t ver = get_u32(&r), bom = get_u32(&r), sd = get_u32(&r), sl = get_u32(&r);
    if (ver != CK_VERSION || bom != CK_BOM || sd != sizeof(double) || sl != sizeof(long)) {
        free(buf);
        return GV_FAIL(GV_EINVAL,
                       "'%s': format version %u (byte order %08x) written on another kind of "
                       "machine or by another version (this one reads version %u)",
                       path, ver, bom, CK_VERSION);
    }
    uint64_t hash = get_u64(&r), s = get_u64(&r);
    if (hash != md_params_hash(p) || s != seed) {
        free(buf);
        return GV_FAIL(GV_EINVAL,
                       "'%s': written for other parameters or another seed than this run's "
                       "(the scene changed since the checkpoint?)",
                       path);
    }
    char who[48];
    get(&r, who, sizeof who);
    *b = r;
    *owned = buf;
    return GV_OK;
}

/* ---- checkpoints ---- */

/* The per-particle double arrays of sys in a fixed order (Gear's only when allocated). */
static size_t particle_arrays(const md_system *sys, double **a)
{
    size_t k = 0;
    double *base[] = {sys->x,      sys->y,      sys->vx, sys->vy, sys->fx,    sys->fy, sys->r,
                      sys->m,      sys->inv_m,  sys->ds_bot, sys->ds_top, sys->nl.x0, sys->nl.y0};
    for (size_t i = 0; i < sizeof base / sizeof base[0]; i++) a[k++] = base[i];
    for (int i = 0; i < 4; i++)
        if (sys->gear.gx[i]) {
            a[k++] = sys->gear.gx[i];
            a[k++] = sys->gear.gy[i];
        }
    if (sys->gear.px) {
        a[k++] = sys->gear.px;
        a[k++] = sys->gear.py;
        a[k++] = sys->gear.pvx;
        a[k++] = sys->gear.pvy;
    }
    return k;
}

/* The observer's accumulated sums of one frame (the scratch arrays are zero between
 * samples): 7 arrays of ncell entries into a, 6 of ncell * nphase into ph, and (nspecies > 1)
 * 5 of nspecies * ncell * nphase into sp. */
static void observer_arrays(const md_cells *f, double **a, double **ph, double **sp)
{
    double *list[] = {f->sm, f->smvx, f->smvy, f->smvx2, f->smvy2, f->sarea, f->tsnap_sum};
    for (size_t i = 0; i < 7; i++) a[i] = list[i];
    double *pl[] = {f->pm, f->pmvx, f->pmvy, f->pmv2, f->parea, f->pn};
    for (size_t i = 0; i < 6; i++) ph[i] = pl[i];
    double *sl[] = {f->sm_s, f->smvx_s, f->smvy_s, f->smv2_s, f->sarea_s};
    for (size_t i = 0; i < 5; i++) sp[i] = sl[i];
}

/* ---- the particle frames of a dumping run (md_dump.h) ----
 * After the observer's sums (checkpoint) or the result's values (result record), only when
 * the run takes frames, so that every other file keeps its format: a tag, the schedule
 * (dump_every, dump_phases, particles, frames planned), the frames taken, then the radii,
 * classes, frame headers and states of those frames. */
#define DUMP_TAG 0x504d5544u /* "DUMP" */

static void put_dump(wbuf *b, const md_dump *d)
{
    if (!d) return;
    put_u32(b, DUMP_TAG);
    put_i64(b, d->every);
    put_i64(b, d->nphase);
    put_u64(b, d->n);
    put_u64(b, d->cap);
    put_u64(b, d->nframes);
    put(b, d->r, d->n * sizeof *d->r);
    put(b, d->cls, d->n);
    put(b, d->hdr, 4 * d->nframes * sizeof *d->hdr);
    put(b, d->st, 4 * d->n * d->nframes * sizeof *d->st);
}

/* Into d, initialised for this run's schedule (md_dump_init): the section must be there
 * exactly when d is, and of d's schedule. NULL, or what is inconsistent. */
static const char *get_dump(rbuf *b, md_dump *d)
{
    if (!d) return b->pos != b->len ? "particle frames where the run takes none" : NULL;
    if (b->pos == b->len) return "no particle frames (dump_every) where the run takes them";
    uint32_t tag = get_u32(b);
    long every = get_i64(b), nphase = get_i64(b);
    size_t n = (size_t)get_u64(b), cap = (size_t)get_u64(b), nf = (size_t)get_u64(b);
    if (b->bad || tag != DUMP_TAG || every != d->every || nphase != d->nphase || n != d->n ||
        cap != d->cap || nf > cap)
        return "particle frames of another schedule";
    get(b, d->r, n * sizeof *d->r);
    get(b, d->cls, n);
    get(b, d->hdr, 4 * nf * sizeof *d->hdr);
    get(b, d->st, 4 * n * nf * sizeof *d->st);
    d->nframes = nf;
    return b->bad ? "particle frames (length)" : NULL;
}

/* See md.h. */
int md_checkpoint_save(const char *path, const md_params *p, uint64_t seed,
                       const md_system *sys, const md_run_state *st, const md_observer *ob)
{
    wbuf b = {0};
    put_header(&b, "GVMDCKPT", p, seed);
    /* run state */
    put_i64(&b, st->phase);
    put_i64(&b, st->phase_step);
    put_i64(&b, st->relax_steps);
    put_i64(&b, st->quiet);
    put_i64(&b, st->relax_settled);
    put_f64(&b, st->y_before);
    put_f64(&b, st->y_cm_rest);
    put_f64(&b, st->y_center_rest);
    put_f64(&b, st->v_rms_rest);
    put_f64(&b, st->y_cm_area_rest);
    /* system scalars */
    size_t n = sys->n, len = sys->nl.start[n];
    put_u64(&b, n);
    put_f64(&b, sys->t);
    put_i64(&b, sys->steps);
    put_i64(&b, sys->vibrating);
    put_f64(&b, sys->t_vib0);
    put_f64(&b, sys->wall_y);
    put_f64(&b, sys->wall_v);
    put_i64(&b, sys->nl.rebuilds);
    put_i64(&b, sys->contacts);
    put_f64(&b, sys->max_overlap);
    put_u64(&b, len);
    put_u64(&b, sys->nl.n_live);
    put_u64(&b, sys->nl.n_bot);
    put_u64(&b, sys->nl.n_top);
    /* particles */
    double *arr[32];
    size_t na = particle_arrays(sys, arr);
    put_u64(&b, na);
    for (size_t k = 0; k < na; k++) put(&b, arr[k], n * sizeof(double));
    put(&b, sys->id, n * sizeof *sys->id);
    /* neighbour list */
    for (size_t i = 0; i <= n; i++) put_u64(&b, sys->nl.start[i]);
    put(&b, sys->nl.j, len * sizeof *sys->nl.j);
    put(&b, sys->nl.i, len * sizeof *sys->nl.i);
    put(&b, sys->nl.ds, len * sizeof *sys->nl.ds);
    put(&b, sys->nl.rs2, len * sizeof *sys->nl.rs2);
    put(&b, sys->nl.live, sys->nl.n_live * sizeof *sys->nl.live);
    put(&b, sys->nl.bot, sys->nl.n_bot * sizeof *sys->nl.bot);
    put(&b, sys->nl.top, sys->nl.n_top * sizeof *sys->nl.top);
    /* observer */
    put_u64(&b, ob->ncell);
    put_u64(&b, (uint64_t)ob->nphase);
    const md_cells *fr[2] = {&ob->lab, &ob->plate};
    put_u64(&b, ob->nspecies);
    const size_t ncb = ob->ncell * (size_t)ob->nphase;
    for (int w = 0; w < 2; w++) {
        double *oa[7], *ph[6], *sp[5];
        observer_arrays(fr[w], oa, ph, sp);
        for (size_t k = 0; k < 7; k++) put(&b, oa[k], ob->ncell * sizeof(double));
        for (size_t k = 0; k < 6; k++) put(&b, ph[k], ncb * sizeof(double));
        for (size_t k = 0; ob->nspecies && k < 5; k++)
            put(&b, sp[k], ob->nspecies * ncb * sizeof(double));
        for (size_t c = 0; c < ob->ncell; c++) put_i64(&b, fr[w]->tsnap_n[c]);
        put_i64(&b, fr[w]->outside);
    }
    for (size_t k = 0; k < (size_t)ob->nphase; k++) put_i64(&b, ob->bin_n[k]);
    const double *bins[4] = {ob->bin_yb, ob->bin_vb, ob->bin_ycm, ob->bin_ycma};
    for (size_t k = 0; k < 4; k++) put(&b, bins[k], (size_t)ob->nphase * sizeof(double));
    put_i64(&b, ob->samples);
    put_f64(&b, ob->sum_ycm);
    put_f64(&b, ob->sum_ycenter);
    put_f64(&b, ob->sum_contacts);
    put_f64(&b, ob->sum_ycma);
    put_f64(&b, ob->sum_power);
    put_i64(&b, ob->power_steps);
    put_dump(&b, ob->dump);
    return write_buf(&b, path);
}

/* Allocate the neighbour-list arrays of a restored system for a list of len entries. */
static int alloc_list(md_system *sys, size_t len)
{
    size_t cap = len ? len : 1;
    sys->nl.j = malloc(cap * sizeof *sys->nl.j);
    sys->nl.ds = malloc(cap * sizeof *sys->nl.ds);
    sys->nl.i = malloc(cap * sizeof *sys->nl.i);
    sys->nl.rs2 = malloc(cap * sizeof *sys->nl.rs2);
    sys->nl.hit = malloc(cap * sizeof *sys->nl.hit);
    sys->nl.live = malloc(cap * sizeof *sys->nl.live);
    if (!sys->nl.j || !sys->nl.ds || !sys->nl.i || !sys->nl.rs2 || !sys->nl.hit ||
        !sys->nl.live)
        return GV_FAIL(GV_ENOMEM, "out of memory restoring a neighbour list of %zu entries",
                       len);
    sys->nl.cap = sys->nl.i_cap = sys->nl.hit_cap = cap;
    return GV_OK;
}

/* The run state and the system's scalars; *n (particles) and the list sizes read. NULL, or
 * what is inconsistent. */
static const char *load_state(rbuf *b, md_system *sys, md_run_state *st, size_t *n,
                              size_t sizes[4])
{
    memset(st, 0, sizeof *st);
    st->phase = (int)get_i64(b);
    st->phase_step = get_i64(b);
    st->relax_steps = get_i64(b);
    st->quiet = (int)get_i64(b);
    st->relax_settled = (int)get_i64(b);
    st->y_before = get_f64(b);
    st->y_cm_rest = get_f64(b);
    st->y_center_rest = get_f64(b);
    st->v_rms_rest = get_f64(b);
    st->y_cm_area_rest = get_f64(b);
    *n = (size_t)get_u64(b);
    const char *why = NULL;
    if (b->bad || *n != sys->n || st->phase < MD_PHASE_RELAX || st->phase >= MD_PHASE_DONE ||
        st->phase_step < 0)
        why = "run state";
    sys->t = get_f64(b);
    sys->steps = get_i64(b);
    sys->vibrating = (int)get_i64(b);
    sys->t_vib0 = get_f64(b);
    sys->wall_y = get_f64(b);
    sys->wall_v = get_f64(b);
    sys->nl.rebuilds = get_i64(b);
    sys->contacts = get_i64(b);
    sys->max_overlap = get_f64(b);
    for (int k = 0; k < 4; k++) sizes[k] = (size_t)get_u64(b); /* len, live, bot, top */
    /* every count is bounded by what the file can hold before anything is allocated */
    size_t left = b->len - b->pos;
    if (!why && (b->bad || sizes[0] > left / 8 || sizes[1] > sizes[0] || sizes[2] > *n ||
                 sizes[3] > *n))
        why = "system sizes";
    return why;
}

/* The particle arrays, ids and list offsets. NULL, or what is inconsistent. */
static const char *load_particles(rbuf *b, md_system *sys, size_t n, size_t len)
{
    double *arr[32];
    size_t na = particle_arrays(sys, arr);
    if (get_u64(b) != na) return "particle arrays (another integrator?)";
    for (size_t k = 0; k < na; k++) get(b, arr[k], n * sizeof(double));
    get(b, sys->id, n * sizeof *sys->id);
    for (size_t i = 0; i <= n; i++) sys->nl.start[i] = (size_t)get_u64(b);
    if (b->bad || sys->nl.start[n] != len) return "neighbour list offsets";
    for (size_t i = 0; i < n; i++)
        if (sys->nl.start[i] > sys->nl.start[i + 1]) return "neighbour list offsets";
    return NULL;
}

/* The neighbour, contact and plate lists (allocated here), every index checked in range: a
 * corrupted index would be read out of bounds by the force loop (the checksum makes this a
 * second line of defence). NULL, or what is inconsistent; *rc GV_ENOMEM on allocation. */
static const char *load_lists(rbuf *b, md_system *sys, size_t n, const size_t sz[4], int *rc)
{
    const size_t len = sz[0], nlive = sz[1], nbot = sz[2], ntop = sz[3];
    if ((*rc = alloc_list(sys, len)) != GV_OK) return NULL;
    get(b, sys->nl.j, len * sizeof *sys->nl.j);
    get(b, sys->nl.i, len * sizeof *sys->nl.i);
    get(b, sys->nl.ds, len * sizeof *sys->nl.ds);
    get(b, sys->nl.rs2, len * sizeof *sys->nl.rs2);
    get(b, sys->nl.live, nlive * sizeof *sys->nl.live);
    get(b, sys->nl.bot, nbot * sizeof *sys->nl.bot);
    get(b, sys->nl.top, ntop * sizeof *sys->nl.top);
    sys->nl.n_live = nlive;
    sys->nl.n_bot = nbot;
    sys->nl.n_top = ntop;
    for (size_t k = 0; k < len; k++)
        if (sys->nl.j[k] >= n || sys->nl.i[k] >= n) return "neighbour list entries";
    for (size_t k = 0; k < nlive; k++)
        if (sys->nl.live[k] >= len) return "contact list";
    for (size_t k = 0; k < nbot; k++)
        if (sys->nl.bot[k] >= n) return "plate list";
    for (size_t k = 0; k < ntop; k++)
        if (sys->nl.top[k] >= n) return "plate list";
    for (size_t k = 0; k < n; k++)
        if (sys->id[k] >= n) return "particle ids";
    return NULL;
}

/* The observer's sums, to the end of the file. NULL, or what is inconsistent. */
static const char *load_observer(rbuf *b, md_observer *ob)
{
    size_t nc = (size_t)get_u64(b);
    if (b->bad || nc != ob->ncell) return "observer cells";
    size_t nph = (size_t)get_u64(b);
    if (b->bad || nph != (size_t)ob->nphase) return "observer phase bins";
    size_t nsp = (size_t)get_u64(b);
    if (b->bad || nsp != ob->nspecies) return "observer species classes";
    md_cells *fr[2] = {&ob->lab, &ob->plate};
    const size_t ncb = ob->ncell * (size_t)ob->nphase;
    for (int w = 0; w < 2; w++) {
        double *oa[7], *ph[6], *sp[5];
        observer_arrays(fr[w], oa, ph, sp);
        for (size_t k = 0; k < 7; k++) get(b, oa[k], ob->ncell * sizeof(double));
        for (size_t k = 0; k < 6; k++) get(b, ph[k], ncb * sizeof(double));
        for (size_t k = 0; ob->nspecies && k < 5; k++)
            get(b, sp[k], ob->nspecies * ncb * sizeof(double));
        for (size_t c = 0; c < ob->ncell; c++) fr[w]->tsnap_n[c] = get_i64(b);
        fr[w]->outside = get_i64(b);
    }
    for (size_t k = 0; k < (size_t)ob->nphase; k++) ob->bin_n[k] = get_i64(b);
    double *bins[4] = {ob->bin_yb, ob->bin_vb, ob->bin_ycm, ob->bin_ycma};
    for (size_t k = 0; k < 4; k++) get(b, bins[k], (size_t)ob->nphase * sizeof(double));
    ob->samples = get_i64(b);
    ob->sum_ycm = get_f64(b);
    ob->sum_ycenter = get_f64(b);
    ob->sum_contacts = get_f64(b);
    ob->sum_ycma = get_f64(b);
    ob->sum_power = get_f64(b);
    ob->power_steps = get_i64(b);
    if (b->bad || (b->pos != b->len && !ob->dump)) return "observer sums (length)";
    const char *why = get_dump(b, ob->dump);
    return why ? why : b->pos != b->len ? "particle frames (length)" : NULL;
}

/* See md_run.h. */
int md_checkpoint_load(const char *path, const md_params *p, uint64_t seed, md_system **out,
                       md_run_state *st, md_observer *ob)
{
    *out = NULL;
    rbuf b;
    unsigned char *owned;
    int rc = read_file_checked(path, "GVMDCKPT", p, seed, &b, &owned);
    if (rc) return rc;
    md_system *sys = md_system_alloc(p);
    if (!sys) {
        free(owned);
        return GV_ENOMEM;
    }
    size_t n = 0, sizes[4];
    const char *why = load_state(&b, sys, st, &n, sizes);
    if (!why) why = load_particles(&b, sys, n, sizes[0]);
    if (!why) why = load_lists(&b, sys, n, sizes, &rc);
    if (!why && !rc) why = load_observer(&b, ob);
    if (why) rc = GV_FAIL(GV_EINVAL, "'%s': inconsistent checkpoint (%s)", gv_esc(path), why);
    free(owned);
    if (rc) {
        md_system_free(sys);
        return rc;
    }
    *out = sys;
    return GV_OK;
}

/* ---- finished runs ---- */

/* See md.h. */
int md_run_result_save(const char *path, const md_params *p, uint64_t seed,
                       const md_run_result *r, size_t ncell)
{
    wbuf b = {0};
    put_header(&b, "GVMDRSLT", p, seed);
    const double s[] = {r->y_cm_rest,      r->y_cm_vib,     r->y_center_rest,
                        r->y_center_vib,   r->np_over_n,    r->v_rms_rest,
                        r->wall_seconds,   r->outside_fraction, r->y_cm_area_rest,
                        r->y_cm_area_vib,  r->plate_power};
    for (size_t k = 0; k < sizeof s / sizeof s[0]; k++) put_f64(&b, s[k]);
    put_i64(&b, r->relax_steps);
    put_i64(&b, r->relax_settled);
    put_i64(&b, r->steps);
    put_i64(&b, r->rebuilds);
    put_u64(&b, ncell);
    double **a[MD_RUN_NFIELD];
    md_run_result_profiles((md_run_result *)r, a);
    for (int k = 0; k < MD_RUN_NFIELD; k++) put(&b, *a[k], ncell * sizeof(double));
    put(&b, r->obs, md_obs_len(r->dims) * sizeof(double));
    put_dump(&b, r->dump);
    return write_buf(&b, path);
}

/* See md.h. */
int md_run_result_load(const char *path, const md_params *p, uint64_t seed, md_run_result *r,
                       size_t ncell, int dump)
{
    memset(r, 0, sizeof *r);
    rbuf b;
    unsigned char *owned;
    int rc = read_file_checked(path, "GVMDRSLT", p, seed, &b, &owned);
    if (rc) return rc;
    double *s[] = {&r->y_cm_rest,      &r->y_cm_vib,     &r->y_center_rest,
                   &r->y_center_vib,   &r->np_over_n,    &r->v_rms_rest,
                   &r->wall_seconds,   &r->outside_fraction, &r->y_cm_area_rest,
                   &r->y_cm_area_vib,  &r->plate_power};
    for (size_t k = 0; k < sizeof s / sizeof s[0]; k++) *s[k] = get_f64(&b);
    r->relax_steps = get_i64(&b);
    r->relax_settled = (int)get_i64(&b);
    r->steps = get_i64(&b);
    r->rebuilds = get_i64(&b);
    size_t nc = (size_t)get_u64(&b);
    if (b.bad || nc != ncell) {
        free(owned);
        return GV_FAIL(GV_EINVAL, "'%s': inconsistent run result (%zu cells, expected %zu)",
                       gv_esc(path), nc, ncell);
    }
    rc = md_run_result_alloc(r, p, ncell);
    if (rc) {
        free(owned);
        return rc;
    }
    double **a[MD_RUN_NFIELD];
    md_run_result_profiles(r, a);
    for (int k = 0; k < MD_RUN_NFIELD; k++) get(&b, *a[k], ncell * sizeof(double));
    get(&b, r->obs, md_obs_len(r->dims) * sizeof(double));
    if (!b.bad && b.pos != b.len && dump) { /* the frames of a dumping run (run 0) */
        if (!(r->dump = md_dump_new(p))) rc = GV_ENOMEM;
        else {
            const char *why = get_dump(&b, r->dump);
            if (!why && r->dump->nframes != r->dump->cap) why = "particle frames (count)";
            if (why)
                rc = GV_FAIL(GV_EINVAL, "'%s': inconsistent run result (%s)", gv_esc(path), why);
        }
    } else if (!b.bad && dump)
        rc = GV_FAIL(GV_EINVAL, "'%s': inconsistent run result (no particle frames, where "
                                "dump_every asks for them)", gv_esc(path));
    if (!rc && (b.bad || b.pos != b.len))
        rc = GV_FAIL(GV_EINVAL, "'%s': inconsistent run result (length)", gv_esc(path));
    free(owned);
    if (rc) md_run_result_free(r);
    return rc;
}
