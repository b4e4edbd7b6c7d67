/* md_lammps.c: `md lammps`: md's protocol on a scene as a LAMMPS input deck (GRANULAR package,
 * pair gran/hooke/history, fix wall/gran ... wiggle), the data files of md's own grains, the
 * manifest the reader (common/gv_lammps.c) checks LAMMPS's outputs against, and the driver that
 * runs lmp on the deck. What maps and where the two models differ is written into the deck
 * itself (deck_mapping) and into md/README.md ("LAMMPS in and out"). */
#define _POSIX_C_SOURCE 200809L
#include "md_lammps.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "gv_error.h"
#include "gv_lammps.h"
#include "gv_util.h"
#include "md.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* LAMMPS's wiggle moves the plate as y = lo + A - A cos(w t') from the fix's creation (t' = 0);
 * the deck puts lo = -A, so y = -A cos(w t') = A sin(2 pi (f t' - 1/4)): md's phase of the
 * plate, frac(f (t - t_0)), is frac(f t' + 3/4). */
#define LAMMPS_PHASE_OFFSET 0.75

/* The protocol's step counts as the deck runs them (md_protocol.c): the measurement window's
 * samples every sample_interval steps, and the time step at which the window starts, a
 * multiple of the averaging period so that LAMMPS's fixes (which write on multiples of Nfreq)
 * take exactly md's samples. */
typedef struct {
    long transient, measure, samples, nfreq, chunk, reset, end;
    long k_first;
    size_t ncell;
} deck_steps;

static deck_steps steps_of(const md_params *p)
{
    deck_steps s;
    s.transient = md_cycle_steps(p, p->transient_cycles);
    s.measure = md_cycle_steps(p, p->measure_cycles);
    s.samples = s.measure / p->sample_interval;
    s.nfreq = s.samples * p->sample_interval;
    s.chunk = md_relax_chunk(p);
    s.reset = (s.nfreq - s.transient % s.nfreq) % s.nfreq;
    s.end = s.reset + s.transient + s.nfreq;
    s.ncell = md_observer_ncell(p, &s.k_first);
    return s;
}

/* `text` ('#' lines) as deck comments that LAMMPS cannot join to a command: LAMMPS joins a line
 * whose last printable character is '&', or that opens a triple quote, with the next line
 * before it strips comments, so a provenance line (a command line, a path) ending in '&' or
 * holding \"\"\" would swallow the deck's next command. Such lines get " #" appended, and every
 * double quote becomes a single one (the manifest keeps the provenance as it is). */
static void put_comment_text(FILE *f, const char *text)
{
    for (const char *ln = text; *ln;) {
        const char *nl = strchr(ln, '\n');
        size_t len = nl ? (size_t)(nl - ln) : strlen(ln);
        size_t e = len;
        while (e > 0 && (ln[e - 1] == ' ' || ln[e - 1] == '\t')) e--;
        for (size_t i = 0; i < len; i++) fputc(ln[i] == '"' ? '\'' : ln[i], f);
        fputs(e > 0 && ln[e - 1] == '&' ? " #\n" : "\n", f);
        ln += len + (nl ? 1 : 0);
    }
}

/* The deck's comment block: every mapping of md's model and protocol onto LAMMPS, and where
 * the two differ. */
static void deck_mapping(FILE *f, const md_params *p, const deck_steps *s)
{
    fprintf(
        f,
        "#\n"
        "# What maps (md -> LAMMPS 29 Sep 2021, GRANULAR; md/README.md \"Model\", \"Protocol\"):\n"
        "#   units cgs, dimension 2, periodic in x over W = %.17g cm, y free (shrink-wrapped:\n"
        "#     no grain is lost), one z layer, fix enforce2d\n"
        "#   grains: data.run-K holds md's grains of run K (seed %llu -> md_run_seed) at md's\n"
        "#     start: md's random insertion, radii from md's truncated Gaussian, at rest; atom\n"
        "#     ID = md's insertion index + 1; the density column is m / (4/3 pi r^3), so that\n"
        "#     LAMMPS's sphere mass is md's mass (mass = %s: m = density %s)\n"
        "#   Eq. (fn): kn -> Kn = %.17g, gamma_n -> gamma_n = %.17g (LAMMPS multiplies by\n"
        "#     m_eff = m_i m_j/(m_i + m_j), as md's m_e; walls m_eff = m_i, as md); the\n"
        "#     attractive end of a damped contact is kept in both (no limit_damping)\n"
        "#   Eq. (fs): ks -> Kt = %.17g, gamma_s -> gamma_t = %.17g (dampflag 1), mu -> xmu = "
        "%.17g\n"
        "#   time step dt = %.17g s, gravity g = %.17g cm/s^2 along -y\n"
        "#   neighbours: skin %.17g cm, rebuilt when a grain has moved skin/2 (md's rule)\n"
        "#   no rotation: fix nve integrates positions and velocities only (omega stays 0)\n"
        "#   plates: fix wall/gran hooke/history with the same constants, bottom at y = 0 and\n"
        "#     top at top_gap = %.17g during the relaxation; vibration: the grains are moved\n"
        "#     down by A and the plates wiggle as y = -A cos(w t'), top_gap above, w = 2 pi f,\n"
        "#     so y is from the plate's mean position as in md (A = %.17g cm, f = %.17g Hz)\n"
        "#   phase: the wiggle starts at its low point; md's phase of the plate is\n"
        "#     frac(f t' + %.2f), t' from the start of the vibration\n"
        "#   relaxation: relax_steps = %ld, then while relax_tol = %.17g > 0 chunks of %ld\n"
        "#     steps until y_cm moved less than relax_tol over two consecutive chunks, at most\n"
        "#     relax_max_steps = %ld in all (md's settling test); y_cm at rest from there\n"
        "#   transient: %ld steps (%.17g cycles); measurement: %ld samples every %ld steps\n"
        "#     (md's samples of its %ld-step window, measure_cycles = %.17g)\n"
        "#   cells: md's lab cells [k h, (k+1) h), h = cell_h = %.17g, k = %ld .. %ld (fix\n"
        "#     ave/chunk on bin/1d y, norm none: per cell the per-sample sums of m, m vx, m vy,\n"
        "#     m |v|^2 and pi r^2, averaged over the samples); the reader forms md's area\n"
        "#     fraction S(pi r^2)/(W h) and md's pooled T = (1/2)(S(m v^2)/S(m) - |S(m "
        "v)/S(m)|^2)\n"
        "#   y_cm: compute com (mass-weighted), averaged over the same samples; y_exp =\n"
        "#     y_cm vibrated - y_cm at rest, as md's summary\n"
        "#   runs: one lmp invocation per run K (-var run K); mean and sem over the runs\n"
        "#\n",
        p->width, (unsigned long long)p->seed, p->mass == MD_MASS_DISK ? "disk" : "sphere",
        p->mass == MD_MASS_DISK ? "pi r^2" : "4/3 pi r^3", p->kn, p->gamma_n, p->ks, p->gamma_s,
        p->mu, p->dt, p->gravity, p->skin, p->top_gap, p->amp, p->freq, LAMMPS_PHASE_OFFSET,
        p->relax_steps, p->relax_tol, s->chunk, p->relax_max_steps, s->transient,
        p->transient_cycles, s->samples, p->sample_interval, s->measure, p->measure_cycles,
        p->cell_h, s->k_first, s->k_first + (long)s->ncell - 1);
    fprintf(
        f,
        "# Where the two models differ:\n"
        "#   integrator: LAMMPS fix nve is velocity Verlet; md's is %s%s\n"
        "#   shear history: md's shear_rule = %s; LAMMPS's gran/hooke/history rescales the\n"
        "#     stored displacement to the Coulomb cap while sliding (md's `rescale`)%s\n"
        "#   the tangential displacement: md keeps one number along the contact's tangent;\n"
        "#     LAMMPS a vector it projects onto the tangent plane at each step (its length not\n"
        "#     kept when the contact rotates)\n"
        "#   tangential damping: LAMMPS caps spring + dashpot at mu |F_n|, md caps the spring\n"
        "#     alone and adds the dashpot (the same with gamma_s = 0%s)\n"
        "#   plate motion: md's plate starts at its mean position moving up (A sin); LAMMPS's\n"
        "#     at its low point at rest (the transient absorbs the start)\n"
        "#   the wall's shear history of each grain starts afresh when the vibration starts\n"
        "#     (the wall fix is replaced); md carries it over\n"
        "#   the top plate: md's is evaluated only for grains that can reach it, LAMMPS's for\n"
        "#     all (the same forces)\n"
        "#   the plate velocity in the dashpot: md's Verlet takes it at t + dt/2, LAMMPS's\n"
        "#     wiggle at the step's time\n"
        "#   statistics: the reader gives rho, pooled T and y_exp; md's plate frame,\n"
        "#     per-snapshot and internal T, phase bins and N_p/N are not measured here\n"
        "#\n",
        p->integrator->name,
        strcmp(p->integrator->name, "verlet") ? " (integrator = verlet is LAMMPS's scheme)"
                                              : ", the same scheme",
        p->shear_rule == MD_SHEAR_RESCALE ? "rescale" : "total",
        p->shear_rule == MD_SHEAR_RESCALE
            ? ": the same rule"
            : "; md's `total` keeps the whole displacement, so a sliding contact pulls back "
              "harder",
        p->gamma_s == 0 ? ", as here" : "; here gamma_s > 0");
}

/* The deck: header comments, then the LAMMPS commands. */
static void deck_text(FILE *f, const md_params *p, const deck_steps *s, const char *prov,
                      const char *md_id, const char *ident)
{
    fprintf(f, "# in.gvbox: md's protocol on one scene for LAMMPS (%s), written by md lammps\n",
            GV_LAMMPS_FORMAT);
    fprintf(f, "# md run identity of the scene: %s; deck identity: %s\n", md_id, ident);
    fprintf(f,
            "# run K (0 .. %ld): lmp -in %s -var run K, in this directory; md lammps SCENE -o "
            "DIR --run runs every K\n",
            p->runs - 1, GV_LAMMPS_DECK);
    put_comment_text(f, prov);
    deck_mapping(f, p, s);
    const double A = p->amp, T = 1.0 / p->freq;
    char names[4][64];
    const char *const pat[4] = {GV_LAMMPS_DATA, GV_LAMMPS_REST, GV_LAMMPS_CELLS, GV_LAMMPS_COM};
    for (int q = 0; q < 4; q++) gv_lammps_name_text(names[q], pat[q], "${run}");
    char con[512];
    snprintf(con, sizeof con, "%.17g %.17g %.17g %.17g %.17g 1", p->kn, p->ks, p->gamma_n,
             p->gamma_s, p->mu);
    fprintf(f,
            "variable run index 0\n"
            "variable ident string %s\n"
            "units cgs\n"
            "dimension 2\n"
            "atom_style sphere\n"
            "boundary p m p\n"
            "comm_modify vel yes\n"
            "read_data %s\n"
            "pair_style gran/hooke/history %s\n"
            "pair_coeff * *\n"
            "neighbor %.17g bin\n"
            "neigh_modify delay 0 every 1 check yes\n"
            "fix integrate all nve\n"
            "fix grav all gravity %.17g vector 0 -1 0\n"
            "fix flat all enforce2d\n"
            "timestep %.17g\n"
            "compute com all com\n"
            "compute rad all property/atom radius\n"
            "variable m atom mass\n"
            "variable mvx atom mass*vx\n"
            "variable mvy atom mass*vy\n"
            "variable mv2 atom mass*(vx*vx+vy*vy)\n"
            "variable area atom PI*c_rad*c_rad\n"
            "thermo_style custom step c_com[2]\n"
            "thermo 1000000000\n"
            "# relaxation with fixed plates\n"
            "fix plates all wall/gran hooke/history %s yplane 0 %.17g\n"
            "run %ld\n"
            "variable taken equal %ld\n",
            ident, names[0], con, p->skin, p->gravity, p->dt, con, p->top_gap, p->relax_steps,
            p->relax_steps);
    if (p->relax_tol > 0)
        fprintf(
            f,
            "# md's settling test: chunks until y_cm moved less than relax_tol twice running\n"
            "variable settled equal 0\n"
            "variable quiet equal 0\n"
            "variable ybefore equal $(c_com[2]:%%.17g)\n"
            "label settle\n"
            "if \"$(v_taken+%ld) > %ld\" then \"jump SELF rested\"\n"
            "run %ld\n"
            "variable taken equal $(v_taken+%ld)\n"
            "variable ynow equal $(c_com[2]:%%.17g)\n"
            "if \"$(abs(v_ynow-v_ybefore)) < %.17g\" then \"variable quiet equal $(v_quiet+1)\" "
            "else \"variable quiet equal 0\"\n"
            "variable ybefore equal ${ynow}\n"
            "if \"${quiet} < 2\" then \"jump SELF settle\"\n"
            "variable settled equal 1\n"
            "label rested\n",
            s->chunk, p->relax_max_steps, s->chunk, s->chunk, p->relax_tol);
    else
        fprintf(f, "variable settled equal 1\n");
    fprintf(f,
            "print \"gvbox-lammps:rest:${ident}:run:${run} relax_steps ${taken} settled "
            "${settled} y_cm_rest $(c_com[2]:%%.17g)\" file %s\n"
            "# vibration: y from the plate's mean position; the window starts at a multiple of "
            "%ld steps\n"
            "unfix plates\n"
            "displace_atoms all move 0 %.17g 0 units box\n"
            "reset_timestep %ld\n"
            "fix plates all wall/gran hooke/history %s yplane %.17g %.17g wiggle y %.17g %.17g\n"
            "run %ld\n"
            "compute cell all chunk/atom bin/1d y 0.0 %.17g bound y %.17g %.17g discard yes "
            "units box\n"
            "fix cells all ave/chunk %ld %ld %ld cell v_m v_mvx v_mvy v_mv2 v_area norm none "
            "format \" %%.17g\" file %s title1 gvbox-lammps:cells:${ident}:run:${run}\n"
            "fix ycm all ave/time %ld %ld %ld c_com[2] format \" %%.17g\" file %s"
            " title1 gvbox-lammps:com:${ident}:run:${run}\n"
            "run %ld\n",
            names[1], s->nfreq, -A, s->reset, con, -A, p->top_gap - A, A, T, s->transient,
            p->cell_h, (double)s->k_first * p->cell_h,
            (double)(s->k_first + (long)s->ncell) * p->cell_h, p->sample_interval, s->samples,
            s->nfreq, names[2], p->sample_interval, s->samples, s->nfreq, names[3], s->nfreq);
}

/* The data file of run k: md's grains at md's start (md_system_insert with run k's seed). */
static int data_text(FILE *f, const md_params *p, long k, const char *md_id)
{
    md_system *sys = md_system_alloc(p);
    if (!sys) return GV_ENOMEM;
    uint64_t seed = md_run_seed(p->seed, k);
    int rc = md_system_insert(sys, seed);
    if (rc) {
        md_system_free(sys);
        return rc;
    }
    double ytop = 0;
    for (size_t i = 0; i < sys->n; i++) ytop = fmax(ytop, sys->y[i] + sys->r[i]);
    double rmax = md_radius_max(p);
    fprintf(f,
            "LAMMPS data file: gvbox md lammps, run %ld of the scene of md run identity %s "
            "(md's grains at md's start, seed %llu)\n\n",
            k, md_id, (unsigned long long)seed);
    fprintf(f, "%zu atoms\n1 atom types\n\n", sys->n);
    fprintf(f, "0 %.17g xlo xhi\n%.17g %.17g ylo yhi\n-0.5 0.5 zlo zhi\n\n", p->width,
            -2 * p->amp - 2 * rmax, ytop + 2 * rmax);
    fprintf(f, "Atoms # sphere\n\n");
    for (uint32_t id = 0; id < (uint32_t)sys->n; id++) {
        size_t i = md_system_find(sys, id);
        double r = sys->r[i];
        fprintf(f, "%lu 1 %.17g %.17g %.17g %.17g 0\n", (unsigned long)id + 1, 2 * r,
                sys->m[i] / (4.0 / 3.0 * M_PI * r * r * r), sys->x[i], sys->y[i]);
    }
    md_system_free(sys);
    return GV_OK;
}

/* A memory stream's text (NULL: out of memory). */
typedef struct {
    char *buf;
    size_t len;
    FILE *f;
} mtext;

static int mtext_open(mtext *m)
{
    m->buf = NULL;
    m->len = 0;
    m->f = open_memstream(&m->buf, &m->len);
    return m->f ? GV_OK : GV_FAIL(GV_ENOMEM, "out of memory");
}

static int mtext_close(mtext *m)
{
    int bad = fclose(m->f) != 0;
    m->f = NULL;
    return bad || !m->buf ? GV_FAIL(GV_ENOMEM, "out of memory") : GV_OK;
}

/* Remove what an earlier deck or LAMMPS run left in dir (every run index md allows). */
static void remove_old(const char *dir, long runs)
{
    static const char *const pat[] = {GV_LAMMPS_REST, GV_LAMMPS_CELLS, GV_LAMMPS_COM, GV_LAMMPS_LOG,
                                      GV_LAMMPS_DATA};
    char name[64], path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, GV_LAMMPS_MANIFEST);
    unlink(path);
    for (long k = 0; k < MD_RUNS_MAX; k++)
        for (size_t q = 0; q < sizeof pat / sizeof pat[0]; q++) {
            if (q == 4 && k < runs) continue; /* data files are rewritten */
            gv_lammps_name(name, pat[q], k);
            snprintf(path, sizeof path, "%s/%s", dir, name);
            unlink(path);
        }
}

/* The manifest (lammps.json). */
static cJSON *manifest(const md_params *p, const gv_provenance *pv, const deck_steps *s,
                       const char *md_id, const char *ident, const char *deck_digest,
                       char data_digest[][32])
{
    cJSON *o = cJSON_CreateObject(), *id, *files, *sc, *cells, *pr, *seeds, *lm;
    if (!o) return NULL;
    cJSON_AddStringToObject(o, "format", GV_LAMMPS_FORMAT);
    cJSON_AddItemToObject(o, "provenance", gv_provenance_json(pv));
    id = cJSON_AddObjectToObject(o, "identity");
    files = id ? cJSON_AddObjectToObject(id, "files") : NULL;
    sc = cJSON_AddObjectToObject(o, "scene");
    cells = cJSON_AddObjectToObject(o, "cells");
    pr = cJSON_AddObjectToObject(o, "protocol");
    lm = cJSON_AddObjectToObject(o, "lammps");
    seeds = cJSON_AddArrayToObject(o, "seeds");
    if (!id || !files || !sc || !cells || !pr || !lm || !seeds) {
        cJSON_Delete(o);
        return NULL;
    }
    cJSON_AddStringToObject(id, "md_run", md_id);
    cJSON_AddStringToObject(id, "deck", ident);
    cJSON_AddStringToObject(files, GV_LAMMPS_DECK, deck_digest);
    char name[64];
    for (long k = 0; k < p->runs; k++) {
        gv_lammps_name(name, GV_LAMMPS_DATA, k);
        cJSON_AddStringToObject(files, name, data_digest[k]);
        char sd[32];
        snprintf(sd, sizeof sd, "%llu", (unsigned long long)md_run_seed(p->seed, k));
        cJSON_AddItemToArray(seeds, cJSON_CreateString(sd));
    }
    /* the keys the scene set, as text (the reader's r->key, r->value, like fields.csv's
     * '# param' lines that are not "default") */
    for (size_t i = 0; pv->scene && i < gv_scene_size(pv->scene); i++)
        if (gv_provenance_lists(pv, i) && strcmp(gv_scene_origin(pv->scene, i), "default") &&
            gv_scene_value(pv->scene, i))
            cJSON_AddStringToObject(sc, gv_scene_key(pv->scene, i)->name,
                                    gv_scene_value(pv->scene, i));
    cJSON_AddNumberToObject(o, "runs", (double)p->runs);
    cJSON_AddNumberToObject(o, "N", (double)p->n);
    cJSON_AddNumberToObject(o, "W", p->width);
    cJSON_AddNumberToObject(o, "A", p->amp);
    cJSON_AddNumberToObject(o, "f", p->freq);
    cJSON_AddNumberToObject(o, "x_Af", p->amp * p->freq);
    cJSON_AddNumberToObject(cells, "h", p->cell_h);
    cJSON_AddNumberToObject(cells, "k_first", (double)s->k_first);
    cJSON_AddNumberToObject(cells, "n", (double)s->ncell);
    cJSON_AddNumberToObject(pr, "relax_steps", (double)p->relax_steps);
    cJSON_AddNumberToObject(pr, "relax_tol", p->relax_tol);
    cJSON_AddNumberToObject(pr, "relax_max_steps", (double)p->relax_max_steps);
    cJSON_AddNumberToObject(pr, "transient_steps", (double)s->transient);
    cJSON_AddNumberToObject(pr, "sample_interval", (double)p->sample_interval);
    cJSON_AddNumberToObject(pr, "samples", (double)s->samples);
    cJSON_AddNumberToObject(pr, "end_step", (double)s->end);
    cJSON_AddNumberToObject(lm, "phase_offset", LAMMPS_PHASE_OFFSET);
    cJSON_AddStringToObject(lm, "plate", "y = -A cos(2 pi f t'), t' from the vibration's start");
    return o;
}

/* See md_lammps.h. */
int md_lammps_write(const md_params *p, const gv_provenance *pv, const char *dir)
{
    char md_id[32], ident[32], deck_digest[32], path[4200];
    gv_digest_text(md_run_identity(p), md_id);
    deck_steps s = steps_of(p);
    char(*dd)[32] = calloc((size_t)p->runs, sizeof *dd);
    char **data = calloc((size_t)p->runs, sizeof *data);
    mtext pm = {NULL, 0, NULL}, dm = {NULL, 0, NULL};
    int rc = dd && data ? GV_OK : GV_FAIL(GV_ENOMEM, "out of memory");
    /* the provenance as '#' lines, for the deck's header */
    if (!rc && !(rc = mtext_open(&pm))) {
        gv_provenance_write_csv(pm.f, pv);
        rc = mtext_close(&pm);
    }
    /* the deck's identity: md's identity of the scene, the format and every data file */
    uint64_t h = gv_fnv1a64(GV_LAMMPS_FORMAT, strlen(GV_LAMMPS_FORMAT), GV_FNV1A64_INIT);
    h = gv_fnv1a64(md_id, strlen(md_id), h);
    for (long k = 0; !rc && k < p->runs; k++) {
        mtext m;
        if ((rc = mtext_open(&m))) break;
        int drc = data_text(m.f, p, k, md_id);
        rc = mtext_close(&m);
        data[k] = m.buf;
        if (!rc) rc = drc;
        if (rc) break;
        gv_digest_text(gv_fnv1a64(m.buf, m.len, GV_FNV1A64_INIT), dd[k]);
        h = gv_fnv1a64(m.buf, m.len, h);
    }
    gv_digest_text(h, ident);
    if (!rc && !(rc = mtext_open(&dm))) {
        deck_text(dm.f, p, &s, pm.buf, md_id, ident);
        rc = mtext_close(&dm);
    }
    if (!rc) {
        gv_digest_text(gv_fnv1a64(dm.buf, dm.len, GV_FNV1A64_INIT), deck_digest);
        rc = gv_mkdir(dir);
    }
    if (!rc) remove_old(dir, p->runs);
    /* data files and deck first, the manifest (which records their digests) last */
    for (long k = 0; !rc && k < p->runs; k++) {
        char name[64];
        gv_lammps_name(name, GV_LAMMPS_DATA, k);
        snprintf(path, sizeof path, "%s/%s", dir, name);
        rc = gv_write_text_atomic(path, data[k]);
    }
    if (!rc) {
        snprintf(path, sizeof path, "%s/%s", dir, GV_LAMMPS_DECK);
        rc = gv_write_text_atomic(path, dm.buf);
    }
    if (!rc) {
        cJSON *j = manifest(p, pv, &s, md_id, ident, deck_digest, dd);
        char *text = j ? gv_json_print(j) : NULL;
        cJSON_Delete(j);
        snprintf(path, sizeof path, "%s/%s", dir, GV_LAMMPS_MANIFEST);
        rc = text ? gv_write_line_atomic(path, text) : GV_FAIL(GV_ENOMEM, "out of memory");
        free(text);
    }
    for (long k = 0; data && k < p->runs; k++) free(data[k]);
    free(data);
    free(dd);
    free(pm.buf);
    free(dm.buf);
    return rc;
}

/* See md_lammps.h. */
int md_lammps_find(const char *lmp, char *out, size_t n)
{
    struct stat st;
    if (!*lmp) return GV_FAIL(GV_EINVAL, "--lmp: empty name");
    if (strchr(lmp, '/')) {
        if (stat(lmp, &st) != 0 || !S_ISREG(st.st_mode) || access(lmp, X_OK) != 0)
            return GV_FAIL(GV_EINVAL, "--lmp %s: not an executable file", gv_esc(lmp));
        snprintf(out, n, "%s", lmp);
        return GV_OK;
    }
    const char *path = getenv("PATH");
    for (const char *d = path ? path : ""; *d;) {
        size_t len = strcspn(d, ":");
        char cand[4200];
        snprintf(cand, sizeof cand, "%.*s/%s", (int)(len ? len : 1), len ? d : ".", lmp);
        if (stat(cand, &st) == 0 && S_ISREG(st.st_mode) && access(cand, X_OK) == 0) {
            snprintf(out, n, "%s", cand);
            return GV_OK;
        }
        d += len + (d[len] == ':');
    }
    return GV_FAIL(GV_EINVAL, "--lmp %s: not found in PATH (Debian: apt-get install lammps)",
                   gv_esc(lmp));
}

/* Start lmp on run k in dir; its pid (-1 on failure). */
static pid_t start_run(const char *dir, const char *lmp, long k)
{
    char var[32], log[64];
    snprintf(var, sizeof var, "%ld", k);
    gv_lammps_name(log, GV_LAMMPS_LOG, k);
    pid_t pid = fork();
    if (pid != 0) return pid;
    int nul = open("/dev/null", O_RDWR);
    if (nul < 0 || chdir(dir) != 0) _exit(127);
    dup2(nul, 0);
    dup2(nul, 1);
    char *const argv[] = {(char *)lmp, "-in", GV_LAMMPS_DECK, "-var", "run",     var,
                          "-log",      log,   "-screen",      "none", "-nocite", NULL};
    execv(lmp, argv);
    _exit(127);
}

/* See md_lammps.h. */
int md_lammps_run(const md_params *p, const char *dir, const char *lmp, int jobs, int quiet)
{
    pid_t *pid = calloc((size_t)p->runs, sizeof *pid);
    if (!pid) return GV_FAIL(GV_ENOMEM, "out of memory");
    long next = 0, done = 0, running = 0;
    int rc = GV_OK;
    double t0 = gv_now();
    while (done < p->runs) {
        while (!rc && running < jobs && next < p->runs) {
            pid[next] = start_run(dir, lmp, next);
            if (pid[next] < 0) {
                rc = GV_FAIL(GV_EIO, "cannot start %s: %s", gv_esc(lmp), strerror(errno));
                break;
            }
            next++, running++;
        }
        if (running == 0) break;
        int st;
        pid_t w = waitpid(-1, &st, 0);
        if (w < 0) {
            if (errno == EINTR) continue;
            rc = GV_FAIL(GV_EIO, "waiting for LAMMPS: %s", strerror(errno));
            break;
        }
        long k = 0;
        while (k < next && pid[k] != w) k++;
        if (k == next) continue;
        running--, done++;
        pid[k] = 0;
        if (!rc && !(WIFEXITED(st) && WEXITSTATUS(st) == 0)) {
            char log[64];
            gv_lammps_name(log, GV_LAMMPS_LOG, k);
            rc = GV_FAIL(GV_EIO, "LAMMPS (%s) failed on run %ld (%s %d): see %s/%s", gv_esc(lmp), k,
                         WIFEXITED(st) ? "exit status" : "signal",
                         WIFEXITED(st) ? WEXITSTATUS(st) : WTERMSIG(st), gv_esc(dir), log);
        }
        if (!quiet)
            fprintf(stderr, "md lammps: run %ld of %ld done (%.1f s)\n", done, p->runs,
                    gv_now() - t0);
    }
    free(pid);
    return rc;
}
