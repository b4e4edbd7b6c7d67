/* gv_lammps.c: the reader of a LAMMPS run of md's protocol (see gv_lammps.h): the manifest
 * lammps.json, the deck and data files it records, and each run's rest-K.txt, cells-K.txt and
 * com-K.txt, into the gv_mdrun an md run is read into. */
#define _POSIX_C_SOURCE 200809L
#include "gv_lammps.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "gv_error.h"
#include "gv_output.h"
#include "gv_util.h"

/* The physical ranges of gv_mdrun.c: area fraction (whole disks counted in the cell of their
 * centre) and temperature per unit mass. */
#define PHI_MAX 1.5
#define T_MAX 1e12
/* Largest file the reader takes (a manifest of 1000 runs is ~60 kB, a cells file ~0.1 MB per
 * 1000 cells). */
#define FILE_MAX ((size_t)1 << 28)

void gv_lammps_name_text(char out[64], const char *pat, const char *k)
{
    const char *at = strstr(pat, "%s");
    size_t pre = at ? (size_t)(at - pat) : strlen(pat);
    snprintf(out, 64, "%.*s%s%s", (int)pre, pat, at ? k : "", at ? at + 2 : "");
}

void gv_lammps_name(char out[64], const char *pat, long k)
{
    char ks[24];
    snprintf(ks, sizeof ks, "%ld", k);
    gv_lammps_name_text(out, pat, ks);
}

int gv_lammps_is_run(const char *dir)
{
    char p[4200];
    struct stat st;
    snprintf(p, sizeof p, "%s/%s", dir, GV_LAMMPS_MANIFEST);
    if (lstat(p, &st) != 0) return 0;
    int rc = gv_check_input_file(p, "LAMMPS manifest ");
    return rc ? rc : 1;
}

/* What the manifest told. */
typedef struct {
    const char *dir;
    char ident[32];
    long runs, k_first, samples, end_step;
    size_t ncell;
    double W, h, x;
} manifest;

/* The text of dir/name (a regular file), its escaped path in path[GV_ESC_MAX]. */
static int read_text(const char *dir, const char *name, char **text, size_t *len, char *path)
{
    char file[4200];
    snprintf(file, sizeof file, "%s/%s", dir, name);
    gv_escape(file, path, GV_ESC_MAX);
    return gv_read_file(file, "LAMMPS output ", FILE_MAX, 1, text, len);
}

/* The next line of *cur (NUL-terminated in place) into *line; 0 at the end of the text, -1 for
 * a last line without its newline (a file LAMMPS did not finish). */
static int next_line(char **cur, char **line, int *lineno)
{
    if (!*cur || !**cur) return 0;
    char *nl = strchr(*cur, '\n');
    (*lineno)++;
    *line = *cur;
    if (!nl) return -1;
    *nl = '\0';
    *cur = nl + 1;
    return 1;
}

/* A token that strtod consumes whole, finite. 0, or -1 when malformed. */
static int strict_number(const char *tok, double *v)
{
    if (!*tok || strspn(tok, "0123456789+-.eE") != strlen(tok)) return -1;
    char *end;
    errno = 0;
    *v = strtod(tok, &end);
    return *end || errno == ERANGE || !isfinite(*v) ? -1 : 0;
}

/* The whitespace-separated numbers of a line, strictly (strict_number); the number of them,
 * or -1 on a malformed token or more than max. */
static int line_numbers(char *ln, double *v, int max)
{
    int n = 0;
    char *save = NULL;
    for (char *tok = strtok_r(ln, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
        if (n == max || strict_number(tok, &v[n])) return -1;
        n++;
    }
    return n;
}

/* A whole-number JSON field of obj in [lo, hi]. */
static int json_long(const cJSON *obj, const char *key, long lo, long hi, long *out,
                     const char *path)
{
    const cJSON *v = obj ? cJSON_GetObjectItemCaseSensitive(obj, key) : NULL;
    if (!cJSON_IsNumber(v) || v->valuedouble != floor(v->valuedouble) || v->valuedouble < lo ||
        v->valuedouble > hi)
        return GV_FAIL(GV_EINVAL, "%s: %s missing or not a whole number in [%ld, %ld]", path, key,
                       lo, hi);
    *out = (long)v->valuedouble;
    return GV_OK;
}

static int json_pos(const cJSON *obj, const char *key, double *out, const char *path)
{
    const cJSON *v = obj ? cJSON_GetObjectItemCaseSensitive(obj, key) : NULL;
    if (!cJSON_IsNumber(v) || !(v->valuedouble > 0) || !isfinite(v->valuedouble))
        return GV_FAIL(GV_EINVAL, "%s: %s missing or not a positive number", path, key);
    *out = v->valuedouble;
    return GV_OK;
}

/* The files the manifest records (identity.files) have its digests: the deck must be there
 * (the outputs are checked against its identity), a data file may be left out of a copy. */
static int files_match(const manifest *m, const cJSON *files, const char *path)
{
    if (!cJSON_IsObject(files) || !cJSON_GetObjectItemCaseSensitive(files, GV_LAMMPS_DECK))
        return GV_FAIL(GV_EINVAL, "%s: no identity.files.%s", path, GV_LAMMPS_DECK);
    for (const cJSON *f = files->child; f; f = f->next) {
        const char *name = f->string ? f->string : "";
        char p[4200], fp[GV_ESC_MAX], d[32], *text = NULL;
        struct stat st;
        if (!cJSON_IsString(f) || !*name || strchr(name, '/') || !strcmp(name, ".."))
            return GV_FAIL(GV_EINVAL, "%s: identity.files holds a malformed entry", path);
        snprintf(p, sizeof p, "%s/%s", m->dir, name);
        if (strcmp(name, GV_LAMMPS_DECK) && lstat(p, &st) != 0 && errno == ENOENT) continue;
        size_t len = 0;
        int rc = read_text(m->dir, name, &text, &len, fp);
        if (rc) return rc;
        gv_digest_text(gv_fnv1a64(text, len, GV_FNV1A64_INIT), d);
        char want[64];
        snprintf(want, sizeof want, "variable ident string %s\n", m->ident);
        int deck_ok = strcmp(name, GV_LAMMPS_DECK) || strstr(text, want);
        free(text);
        if (strcmp(d, f->valuestring))
            return GV_FAIL(GV_EINVAL,
                           "%s has digest %s, not the %s that %s records: it was "
                           "changed, or is of another deck",
                           fp, d, gv_esc(f->valuestring), path);
        if (!deck_ok)
            return GV_FAIL(GV_EINVAL, "%s does not set the deck identity %s", fp, m->ident);
    }
    return GV_OK;
}

/* The scene keys the run set (manifest "scene": key -> value text) into r. */
static int scene_keys(gv_mdrun *r, const cJSON *sc, const char *path)
{
    if (!cJSON_IsObject(sc)) return GV_FAIL(GV_EINVAL, "%s: no \"scene\" object", path);
    size_t n = (size_t)cJSON_GetArraySize(sc);
    r->key = calloc(n ? n : 1, sizeof *r->key);
    r->value = calloc(n ? n : 1, sizeof *r->value);
    if (!r->key || !r->value) return GV_FAIL(GV_ENOMEM, "out of memory");
    for (const cJSON *e = sc->child; e; e = e->next) {
        if (!cJSON_IsString(e) || !e->string)
            return GV_FAIL(GV_EINVAL, "%s: scene.%s is not a text value", path,
                           gv_esc(e->string ? e->string : ""));
        r->key[r->nparam] = strdup(e->string);
        r->value[r->nparam] = strdup(e->valuestring);
        r->nparam++;
        if (!r->key[r->nparam - 1] || !r->value[r->nparam - 1])
            return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    return GV_OK;
}

/* lammps.json into m and r's scene; the files it records checked. */
static int read_manifest(gv_mdrun *r, manifest *m)
{
    char path[GV_ESC_MAX], *text = NULL;
    size_t len = 0;
    int rc = read_text(r->dir, GV_LAMMPS_MANIFEST, &text, &len, path);
    if (rc) return rc;
    gv_digest_text(gv_fnv1a64(text, len, GV_FNV1A64_INIT), r->fields_digest);
    cJSON *j = cJSON_Parse(text);
    free(text);
    if (!j) return GV_FAIL(GV_EINVAL, "%s: not valid JSON (truncated?)", path);
    const cJSON *fmt = cJSON_GetObjectItemCaseSensitive(j, "format");
    const cJSON *id = cJSON_GetObjectItemCaseSensitive(j, "identity");
    const cJSON *deck = id ? cJSON_GetObjectItemCaseSensitive(id, "deck") : NULL;
    const cJSON *cells = cJSON_GetObjectItemCaseSensitive(j, "cells");
    const cJSON *pr = cJSON_GetObjectItemCaseSensitive(j, "protocol");
    if (!cJSON_IsString(fmt) || strcmp(fmt->valuestring, GV_LAMMPS_FORMAT))
        rc = GV_FAIL(GV_EINVAL,
                     "%s: format is not \"%s\": not a manifest of md lammps (or of "
                     "another version of it)",
                     path, GV_LAMMPS_FORMAT);
    if (!rc && (!cJSON_IsString(deck) || strncmp(deck->valuestring, "fnv1a64:", 8) ||
                strlen(deck->valuestring) != 24 ||
                strspn(deck->valuestring + 8, "0123456789abcdef") != 16))
        rc = GV_FAIL(GV_EINVAL, "%s: identity.deck missing or malformed", path);
    if (!rc) snprintf(m->ident, sizeof m->ident, "%s", deck->valuestring);
    long nc = 0;
    if (!rc) rc = json_long(j, "runs", 1, 1000, &m->runs, path);
    if (!rc) rc = json_pos(j, "W", &m->W, path);
    if (!rc) rc = json_pos(cells, "h", &m->h, path);
    if (!rc) rc = json_long(cells, "k_first", -1000000, 0, &m->k_first, path);
    if (!rc) rc = json_long(cells, "n", 1, 1000000, &nc, path);
    if (!rc) rc = json_long(pr, "samples", 1, 1L << 50, &m->samples, path);
    if (!rc) rc = json_long(pr, "end_step", 1, 1L << 50, &m->end_step, path);
    const cJSON *x = cJSON_GetObjectItemCaseSensitive(j, "x_Af");
    if (!rc && !cJSON_IsNumber(x)) rc = GV_FAIL(GV_EINVAL, "%s: no x_Af", path);
    if (!rc && (-m->k_first >= nc))
        rc = GV_FAIL(GV_EINVAL, "%s: the cells do not reach the bottom cell [0, h)", path);
    if (!rc) {
        m->x = x->valuedouble;
        m->ncell = (size_t)nc;
        rc = scene_keys(r, cJSON_GetObjectItemCaseSensitive(j, "scene"), path);
    }
    if (!rc) rc = files_match(m, cJSON_GetObjectItemCaseSensitive(id, "files"), path);
    cJSON_Delete(j);
    return rc;
}

/* The title line LAMMPS wrote for run k's output `what` (cells, com, rest). */
/* (LAMMPS substitutes variables only outside quotes, so the deck writes these titles as one
 * word: "gvbox-lammps:WHAT:IDENT:run:K".) */
static int title_ok(const manifest *m, const char *line, const char *what, long k)
{
    char want[128];
    snprintf(want, sizeof want, "gvbox-lammps:%s:%s:run:%ld", what, m->ident, k);
    return !strcmp(line, want);
}

static int bad_title(const char *path, int lineno, const char *what, const manifest *m, long k)
{
    return GV_FAIL(GV_EINVAL,
                   "%s:%d: not the %s of run %ld of deck %s (an output of another "
                   "deck or run, or not LAMMPS's)",
                   path, lineno, what, k, m->ident);
}

/* rest-K.txt: "gvbox-lammps:rest:IDENT:run:K relax_steps S settled B y_cm_rest Y". */
static int read_rest(const manifest *m, long k, double *ycm_rest)
{
    char name[64], path[GV_ESC_MAX], *text = NULL, *cur, *ln = NULL;
    gv_lammps_name(name, GV_LAMMPS_REST, k);
    int rc = read_text(m->dir, name, &text, NULL, path), lineno = 0;
    if (rc) return rc;
    cur = text;
    int got = next_line(&cur, &ln, &lineno);
    char *sp = got == 1 ? strchr(ln, ' ') : NULL;
    if (got != 1)
        rc = GV_FAIL(GV_EINVAL, "%s:%d: %s", path, lineno ? lineno : 1,
                     got ? "the line has no newline (truncated?)" : "empty");
    else if (!sp || (*sp = '\0', !title_ok(m, ln, "rest", k)))
        rc = bad_title(path, lineno, "rest state", m, k);
    double v[3] = {NAN, NAN, NAN};
    static const char *const words[3] = {"relax_steps", "settled", "y_cm_rest"};
    if (!rc) {
        char *save = NULL;
        int n = 0, bad = 0;
        for (char *tok = strtok_r(sp + 1, " ", &save); tok; tok = strtok_r(NULL, " ", &save), n++)
            bad |= n >= 6 || (n % 2 == 0 ? strcmp(tok, words[n / 2]) != 0
                                         : strict_number(tok, &v[n / 2]) != 0);
        if (bad || n != 6 || !(v[0] >= 0) || !(v[1] == 0 || v[1] == 1) || fabs(v[2]) > 1e6)
            rc = GV_FAIL(GV_EINVAL,
                         "%s:%d: expected 'relax_steps S settled 0|1 y_cm_rest Y' "
                         "after the title",
                         path, lineno);
    }
    if (!rc && next_line(&cur, &ln, &lineno) != 0)
        rc = GV_FAIL(GV_EINVAL, "%s:%d: a line after the rest state", path, lineno);
    if (!rc) *ycm_rest = v[2];
    free(text);
    return rc;
}

/* The header lines of an averaging fix's file: its title, then LAMMPS's own header. */
static int fix_header(const manifest *m, char **cur, long k, const char *what, const char *hdr,
                      const char *path, int *lineno)
{
    char *ln = NULL;
    if (next_line(cur, &ln, lineno) != 1 || !title_ok(m, ln, what, k))
        return bad_title(path, *lineno, what, m, k);
    for (const char *h = hdr; *h;) {
        size_t hl = strcspn(h, "\n");
        if (next_line(cur, &ln, lineno) != 1 || strlen(ln) != hl || strncmp(ln, h, hl))
            return GV_FAIL(GV_EINVAL, "%s:%d: not the header of the deck's fix (expected '%.*s')",
                           path, *lineno, (int)hl, h);
        h += hl + (h[hl] == '\n');
    }
    return GV_OK;
}

/* The block's first line: "STEP [NROWS TOTAL]" at the window's end. */
static int block_step(const manifest *m, char **cur, int nwant, double *v, const char *path,
                      int *lineno)
{
    char *ln = NULL;
    int got = next_line(cur, &ln, lineno);
    if (got != 1)
        return GV_FAIL(GV_EINVAL, "%s:%d: %s", path, *lineno,
                       got ? "the last line has no newline (truncated?)"
                           : "no data: LAMMPS did not reach the end of the window");
    if (line_numbers(ln, v, nwant) != nwant || v[0] != (double)m->end_step)
        return GV_FAIL(GV_EINVAL,
                       "%s:%d: expected the block of time step %ld (the end of the "
                       "measurement window)",
                       path, *lineno, m->end_step);
    return GV_OK;
}

/* Run k's file of an averaging fix (pattern pat): read (*text, the caller frees it), its
 * title and header checked, the block's first line (nwant numbers, the window's end) in v;
 * *cur at the block's rows. */
static int fix_block(const manifest *m, long k, const char *pat, const char *what, const char *hdr,
                     int nwant, double *v, char **text, char **cur, char *path, int *lineno)
{
    char name[64];
    gv_lammps_name(name, pat, k);
    int rc = read_text(m->dir, name, text, NULL, path);
    if (rc) return rc;
    *cur = *text;
    rc = fix_header(m, cur, k, what, hdr, path, lineno);
    return rc ? rc : block_step(m, cur, nwant, v, path, lineno);
}

/* cells-K.txt: one block of md's cells into rho[c] and T[c] (NaN where no mass). */
static int read_cells(const manifest *m, long k, double *rho, double *T)
{
    char path[GV_ESC_MAX], *text = NULL, *cur = NULL, *ln = NULL;
    double v[8];
    int lineno = 0, rc = fix_block(m, k, GV_LAMMPS_CELLS, "cells", GV_LAMMPS_CELLS_HEADER, 3, v,
                                   &text, &cur, path, &lineno);
    if (!rc && v[1] != (double)m->ncell)
        rc =
            GV_FAIL(GV_EINVAL, "%s:%d: %g cells, md's cells are %zu", path, lineno, v[1], m->ncell);
    for (size_t c = 0; !rc && c < m->ncell; c++) {
        int got = next_line(&cur, &ln, &lineno);
        double want = ((double)m->k_first + (double)c + 0.5) * m->h;
        if (got != 1) {
            rc = GV_FAIL(GV_EINVAL, "%s:%d: %s", path, lineno,
                         got ? "the last line has no newline (truncated?)"
                             : "fewer cells than the block announces (truncated?)");
            break;
        }
        if (line_numbers(ln, v, 8) != 8 || v[0] != (double)(c + 1) ||
            fabs(v[1] - want) > 1e-5 * (fabs(want) + m->h)) {
            rc = GV_FAIL(GV_EINVAL,
                         "%s:%d: expected cell %zu at y = %g: 8 numbers 'chunk "
                         "coord count m m_vx m_vy m_v2 area'",
                         path, lineno, c + 1, want);
            break;
        }
        /* v: chunk, coord, count, S(m), S(m vx), S(m vy), S(m v^2), S(pi r^2) per sample */
        double sm = v[3], e = sm > 0 ? v[6] / sm : 0;
        rho[c] = v[7] / (m->W * m->h);
        T[c] = sm > 0 ? 0.5 * (e - (v[4] / sm) * (v[4] / sm) - (v[5] / sm) * (v[5] / sm)) : NAN;
        if (T[c] < 0 && T[c] > -1e-12 * e) T[c] = 0; /* one grain: the rounding of v^2 - v^2 */
        if (!(v[2] >= 0 && sm >= 0 && v[6] >= 0 && rho[c] >= 0 && rho[c] <= PHI_MAX) ||
            (sm > 0 && !(T[c] >= 0 && T[c] <= T_MAX)) || (sm == 0 && (v[2] > 0 || v[7] > 0)))
            rc = GV_FAIL(GV_EINVAL,
                         "%s:%d: values out of range (area fraction %g, T %g: not a "
                         "physical cell)",
                         path, lineno, rho[c], T[c]);
    }
    if (!rc && next_line(&cur, &ln, &lineno) != 0)
        rc = GV_FAIL(GV_EINVAL,
                     "%s:%d: a line after md's cells (a second block: a window of "
                     "another length?)",
                     path, lineno);
    free(text);
    return rc;
}

/* com-K.txt: y_cm averaged over the window. */
static int read_com(const manifest *m, long k, double *ycm)
{
    char path[GV_ESC_MAX], *text = NULL, *cur = NULL, *ln = NULL;
    double v[2];
    int lineno = 0, rc = fix_block(m, k, GV_LAMMPS_COM, "com", GV_LAMMPS_COM_HEADER, 2, v, &text,
                                   &cur, path, &lineno);
    if (!rc && fabs(v[1]) > 1e6)
        rc = GV_FAIL(GV_EINVAL, "%s:%d: y_cm = %g is out of range", path, lineno, v[1]);
    if (!rc && next_line(&cur, &ln, &lineno) != 0)
        rc = GV_FAIL(GV_EINVAL, "%s:%d: a line after the window's average", path, lineno);
    if (!rc) *ycm = v[1];
    free(text);
    return rc;
}

/* Allocate r's profile arrays for n cells. */
static int profile_alloc(gv_mdrun *r, size_t n)
{
    double **a[8] = {&r->y_lo, &r->y, &r->rho, &r->rho_sem, &r->T, &r->T_sem, &r->Ts, &r->Ts_sem};
    for (int q = 0; q < 8; q++)
        if (!(*a[q] = calloc(n, sizeof(double)))) return GV_FAIL(GV_ENOMEM, "out of memory");
    r->ncell = n;
    return GV_OK;
}

/* Every run's outputs, combined as md combines its runs (mean and sem over runs). */
static int read_runs(gv_mdrun *r, const manifest *m)
{
    size_t nc = m->ncell, nr = (size_t)m->runs;
    double *rho = malloc(nr * nc * sizeof *rho), *T = malloc(nr * nc * sizeof *T);
    double *yexp = malloc(nr * sizeof *yexp), *yrest = malloc(nr * sizeof *yrest);
    double *col = malloc(nr * sizeof *col);
    int rc = rho && T && yexp && yrest && col ? profile_alloc(r, nc)
                                              : GV_FAIL(GV_ENOMEM, "out of memory");
    for (long k = 0; !rc && k < m->runs; k++) {
        double ycm = 0;
        rc = read_rest(m, k, &yrest[k]);
        if (!rc) rc = read_cells(m, k, rho + (size_t)k * nc, T + (size_t)k * nc);
        if (!rc) rc = read_com(m, k, &ycm);
        if (!rc) yexp[k] = ycm - yrest[k];
    }
    for (size_t c = 0; !rc && c < nc; c++) {
        r->y_lo[c] = ((double)m->k_first + (double)c) * m->h;
        r->y[c] = r->y_lo[c] + 0.5 * m->h;
        for (size_t k = 0; k < nr; k++) col[k] = rho[k * nc + c];
        gv_mean_sem(col, nr, &r->rho[c], &r->rho_sem[c]);
        for (size_t k = 0; k < nr; k++) col[k] = T[k * nc + c];
        gv_mean_sem_finite(col, nr, &r->T[c], &r->T_sem[c]);
        r->Ts[c] = r->Ts_sem[c] = NAN;
    }
    if (!rc) {
        size_t c0 = (size_t)(-m->k_first);
        r->rho0 = (gv_ms){r->rho[c0], r->rho_sem[c0]};
        r->T0 = (gv_ms){r->T[c0], r->T_sem[c0]};
        r->T0_snapshot = (gv_ms){NAN, NAN};
        r->np_over_n = (gv_ms){NAN, NAN};
        gv_mean_sem(yexp, nr, &r->y_exp.mean, &r->y_exp.sem);
        gv_mean_sem(yrest, nr, &r->y_cm_rest.mean, &r->y_cm_rest.sem);
        r->bottom_lo = 0;
        r->bottom_hi = m->h;
    }
    free(rho);
    free(T);
    free(yexp);
    free(yrest);
    free(col);
    return rc;
}

/* See gv_lammps.h; called by gv_mdrun_read_view with r->dir and r->name set. */
int gv_lammps_read_into(gv_mdrun *r, const char *frame, const char *temperature)
{
    if (strcmp(frame, "lab") || strcmp(temperature, "pooled"))
        return GV_FAIL(GV_EINVAL,
                       "%s is a LAMMPS run (%s): it has md's lab frame and pooled T "
                       "only (the deck measures no plate frame, per-snapshot or "
                       "internal T), not frame %s with temperature %s",
                       gv_esc(r->dir), GV_LAMMPS_MANIFEST, frame, temperature);
    manifest m;
    memset(&m, 0, sizeof m);
    m.dir = r->dir;
    int rc = read_manifest(r, &m);
    if (!rc) rc = read_runs(r, &m);
    if (!rc) {
        r->cell_h = m.h;
        r->x = m.x;
        r->runs = m.runs;
        snprintf(r->identity, sizeof r->identity, "%s", m.ident);
        snprintf(r->source, sizeof r->source, "lammps");
    }
    return rc;
}

/* See gv_lammps.h. */
int gv_lammps_read_view(const char *dir, const char *frame, const char *temperature, gv_mdrun *r)
{
    int rc = gv_lammps_is_run(dir);
    if (rc == 0) {
        memset(r, 0, sizeof *r);
        return GV_FAIL(GV_EINVAL, "%s: no %s: not a deck directory of md lammps", gv_esc(dir),
                       GV_LAMMPS_MANIFEST);
    }
    if (rc < 0) {
        memset(r, 0, sizeof *r);
        return rc;
    }
    return gv_mdrun_read_view(dir, frame, temperature, r);
}
