/* gv_mdrun.c: the reader of md's outputs (see gv_mdrun.h). */
#define _POSIX_C_SOURCE 200809L
#include "gv_mdrun.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "gv_error.h"
#include "gv_lammps.h"
#include "gv_output.h"
#include "gv_util.h"

/* A whole file as a NUL-terminated string (md's outputs are text): a regular file of at most
 * 1 GiB (gv_read_file). */
static int slurp(const char *path, char **out, size_t *len)
{
    return gv_read_file(path, "md output ", (size_t)1 << 30, 1, out, len);
}

/* "# run identity: fnv1a64:XXXXXXXXXXXXXXXX ..." into id; -1 when malformed. */
static int identity_line(const char *ln, char id[32])
{
    const char *v = ln + strlen("# run identity: ");
    size_t n = strspn(v + 8, "0123456789abcdef");
    if (strncmp(v, "fnv1a64:", 8) || n != 16) return -1;
    snprintf(id, 32, "%.24s", v);
    return 0;
}

/* A CSV field: empty (or "nan", written by early versions) is NaN; otherwise a number that
 * strtod consumes entirely. 0 on success, -1 on a malformed field. */
static int field_number(const char *s, size_t len, double *v)
{
    char buf[64];
    if (len == 0) {
        *v = NAN;
        return 0;
    }
    if (len >= sizeof buf) return -1;
    memcpy(buf, s, len);
    buf[len] = '\0';
    if (!strcmp(buf, "nan") || !strcmp(buf, "-nan")) {
        *v = NAN;
        return 0;
    }
    if (strspn(buf, "0123456789+-.eE") != len) return -1;
    char *end;
    errno = 0;
    *v = strtod(buf, &end);
    return (*end || errno == ERANGE || !isfinite(*v)) ? -1 : 0;
}

/* "# param KEY = VALUE  (ORIGIN)": add KEY and VALUE unless ORIGIN is "default". */
static int param_line(gv_mdrun *r, const char *ln, const char *path, int line)
{
    const char *k = ln + strlen("# param ");
    const char *eq = strstr(k, " = ");
    const char *op = eq ? strstr(eq + 3, "  (") : NULL;
    size_t ll = strlen(ln);
    if (!eq || !op || ll < 2 || ln[ll - 1] != ')')
        return GV_FAIL(GV_EINVAL, "%s:%d: malformed parameter line", path, line);
    const char *origin = op + 3;
    if ((size_t)(ln + ll - 1 - origin) == 7 && !strncmp(origin, "default", 7)) return GV_OK;
    char **nk = realloc(r->key, (r->nparam + 1) * sizeof *nk);
    if (!nk) return GV_FAIL(GV_ENOMEM, "out of memory");
    r->key = nk;
    char **nv = realloc(r->value, (r->nparam + 1) * sizeof *nv);
    if (!nv) return GV_FAIL(GV_ENOMEM, "out of memory");
    r->value = nv;
    r->key[r->nparam] = strndup(k, (size_t)(eq - k));
    r->value[r->nparam] = strndup(eq + 3, (size_t)(op - eq - 3));
    r->nparam++;
    if (!r->key[r->nparam - 1] || !r->value[r->nparam - 1])
        return GV_FAIL(GV_ENOMEM, "out of memory");
    return GV_OK;
}

/* fields.csv (or fields_plate.csv) at `file` into r; the temperature read as T is column
 * `tname`. Messages name the file escaped (`path`). */
/* Physical ranges a consumer holds md's numbers to (a foreign or damaged file is refused, not
 * compared): the area fraction counts whole disks in the cell of their centre, so a dense cell
 * exceeds 1 a little (data/md: at most 1.023); T is a temperature per unit mass, finite and
 * at most 1e12 cm^2/s^2 (speeds of 1e6 cm/s); sems are not negative. */
#define PHI_MAX 1.5
#define T_MAX 1e12

static int check_range(double v, double lo, double hi, int nan_ok, const char *path, int line,
                       const char *what)
{
    if (isnan(v) && nan_ok) return GV_OK;
    if (v >= lo && v <= hi) return GV_OK;
    if (line > 0)
        return GV_FAIL(GV_EINVAL, "%s:%d: %s = %g is outside [%g, %g]", path, line, what, v, lo, hi);
    return GV_FAIL(GV_EINVAL, "%s: %s = %g is outside [%g, %g]", path, what, v, lo, hi);
}

/* One cell's values (index i of r) in their ranges. */
static int check_cell(const gv_mdrun *r, size_t i, const char *tname, const char *path, int line)
{
    char tsem[64];
    snprintf(tsem, sizeof tsem, "%s_sem", tname);
    int rc = check_range(r->rho[i], 0, PHI_MAX, 0, path, line, "rho (area fraction)");
    if (!rc) rc = check_range(r->rho_sem[i], 0, PHI_MAX, 1, path, line, "rho_sem");
    if (!rc) rc = check_range(r->T[i], 0, T_MAX, 1, path, line, tname);
    if (!rc) rc = check_range(r->T_sem[i], 0, T_MAX, 1, path, line, tsem);
    if (!rc) rc = check_range(r->Ts[i], 0, T_MAX, 1, path, line, "T_snapshot");
    if (!rc) rc = check_range(r->Ts_sem[i], 0, T_MAX, 1, path, line, "T_snapshot_sem");
    return rc;
}

/* The state of reading one fields file: the columns wanted (by header name) and where they
 * go, and what the '#' lines told. */
typedef struct {
    const char *path, *tname, *frame_text;
    char tsem[64];
    const char *want[8];
    int col[8], ncol, have_header, nparam_lines, frame_ok;
    size_t cap;
    double **dst[8];
} fields_parse;

/* A '#' line: a scene key, the frame, the run identity. */
static int comment_line(gv_mdrun *r, fields_parse *fp, const char *cur, int line)
{
    int rc = GV_OK;
    if (!strncmp(cur, "# param ", 8)) rc = param_line(r, cur, fp->path, line), fp->nparam_lines++;
    if (!strncmp(cur, "# fields of ", 12) && strstr(cur, fp->frame_text)) fp->frame_ok = 1;
    if (!rc && !strncmp(cur, "# run identity: ", 16) && identity_line(cur, r->identity))
        rc = GV_FAIL(GV_EINVAL, "%s:%d: a malformed run identity", fp->path, line);
    return rc;
}

/* The header line: the columns of the wanted names. */
static int header_line(fields_parse *fp, const char *cur, int line)
{
    int c = 0;
    for (const char *tok = cur;; c++) {
        const char *comma = strchr(tok, ',');
        size_t len = comma ? (size_t)(comma - tok) : strlen(tok);
        for (int w = 0; w < 8; w++)
            if (strlen(fp->want[w]) == len && !strncmp(tok, fp->want[w], len)) fp->col[w] = c;
        if (!comma) break;
        tok = comma + 1;
    }
    fp->ncol = c + 1;
    if (fp->col[0] < 0 || fp->col[1] < 0 || fp->col[2] < 0 || fp->col[4] < 0)
        return GV_FAIL(GV_EINVAL, "%s:%d: header without the columns y_lo, y, rho and %s "
                                  "(not an md fields.csv, or one older than md 0.2%s?)",
                       fp->path, line, fp->tname,
                       strcmp(fp->tname, "T") ? ", which has no T_internal" : "");
    fp->have_header = 1;
    return GV_OK;
}

/* A data line: one cell, its numbers parsed strictly and checked. */
static int data_line(gv_mdrun *r, fields_parse *fp, const char *cur, int line)
{
    if (r->ncell == fp->cap) {
        fp->cap = fp->cap ? 2 * fp->cap : 64;
        for (int w = 0; w < 8; w++) {
            double *nv = realloc(*fp->dst[w], fp->cap * sizeof **fp->dst[w]);
            if (!nv) return GV_FAIL(GV_ENOMEM, "out of memory");
            *fp->dst[w] = nv;
        }
    }
    for (int w = 0; w < 8; w++) (*fp->dst[w])[r->ncell] = NAN;
    int c = 0, rc = GV_OK;
    for (const char *tok = cur;; c++) {
        const char *comma = strchr(tok, ',');
        size_t len = comma ? (size_t)(comma - tok) : strlen(tok);
        for (int w = 0; w < 8; w++)
            if (fp->col[w] == c && field_number(tok, len, &(*fp->dst[w])[r->ncell]) != 0) {
                char raw[41]; /* the field, escaped in the message: a CR, an ESC */
                snprintf(raw, sizeof raw, "%.*s", (int)(len > 40 ? 40 : len), tok);
                return GV_FAIL(GV_EINVAL, "%s:%d: column %s: '%s' is not a number", fp->path,
                               line, fp->want[w], gv_esc(raw));
            }
        if (!comma) break;
        tok = comma + 1;
    }
    const size_t k = r->ncell;
    if (c + 1 != fp->ncol)
        rc = GV_FAIL(GV_EINVAL, "%s:%d: %d fields, the header has %d", fp->path, line, c + 1,
                     fp->ncol);
    if (!rc && (isnan(r->y_lo[k]) || isnan(r->y[k]) || isnan(r->rho[k])))
        rc = GV_FAIL(GV_EINVAL, "%s:%d: y_lo, y and rho must be numbers", fp->path, line);
    if (!rc && k > 0 && !(r->y_lo[k] > r->y_lo[k - 1]))
        rc = GV_FAIL(GV_EINVAL, "%s:%d: cells not in increasing y", fp->path, line);
    if (!rc) rc = check_cell(r, k, fp->tname, fp->path, line);
    r->ncell++;
    return rc;
}

/* What a whole fields file must have told. */
static int fields_complete(gv_mdrun *r, const fields_parse *fp)
{
    const char *path = fp->path;
    if (!fp->have_header) return GV_FAIL(GV_EINVAL, "%s: no header line", path);
    if (!fp->nparam_lines)
        return GV_FAIL(GV_EINVAL, "%s: no '# param' lines: the run's scene is not recorded (not "
                                  "an md output, or its provenance removed)", path);
    if (!fp->frame_ok)
        return GV_FAIL(GV_EINVAL, "%s: no '# fields of ...' line naming the %s: not this "
                                  "frame's md output (a file of the other frame copied in?)",
                       path, fp->frame_text);
    if (!r->identity[0])
        return GV_FAIL(GV_EINVAL, "%s: no '# run identity' line: not an md output, or one "
                                  "written before md recorded run identities (rerun it)", path);
    if (r->ncell < 1) return GV_FAIL(GV_EINVAL, "%s: no cells", path);
    r->cell_h = r->ncell > 1 ? r->y_lo[1] - r->y_lo[0] : 2 * (r->y[0] - r->y_lo[0]);
    return GV_OK;
}

static int read_fields(gv_mdrun *r, const char *file, const char *tname)
{
    char *text, path[GV_ESC_MAX];
    gv_escape(file, path, sizeof path);
    size_t tlen = 0;
    int rc = slurp(file, &text, &tlen);
    if (rc) return rc;
    gv_digest_text(gv_fnv1a64(text, tlen, GV_FNV1A64_INIT), r->fields_digest);
    fields_parse fp = {path, tname, !strcmp(r->frame, "plate") ? "plate frame" : "lab frame",
                       "", {NULL}, {-1, -1, -1, -1, -1, -1, -1, -1}, 0, 0, 0, 0, 0,
                       {&r->y_lo, &r->y, &r->rho, &r->rho_sem, &r->T, &r->T_sem, &r->Ts,
                        &r->Ts_sem}};
    snprintf(fp.tsem, sizeof fp.tsem, "%s_sem", tname);
    const char *const want[8] = {"y_lo", "y",     "rho",        "rho_sem",
                                 tname,  fp.tsem, "T_snapshot", "T_snapshot_sem"};
    memcpy(fp.want, want, sizeof want);
    int line = 0;
    for (char *ln = text; ln && !rc;) {
        char *nl = strchr(ln, '\n');
        if (nl) *nl = '\0';
        line++;
        char *cur = ln;
        ln = nl ? nl + 1 : NULL;
        if (!nl && !*cur) break; /* the end of the file */
        if (!nl)
            rc = GV_FAIL(GV_EINVAL, "%s:%d: the last line has no newline (truncated file?)",
                         path, line);
        else if (cur[0] == '#')
            rc = comment_line(r, &fp, cur, line);
        else if (!fp.have_header)
            rc = header_line(&fp, cur, line);
        else
            rc = data_line(r, &fp, cur, line);
    }
    free(text);
    return rc ? rc : fields_complete(r, &fp);
}

/* obj[name] as {mean, sem} (sem may be null). */
static int ms_of(const cJSON *obj, const char *name, gv_ms *out, const char *path,
                 const char *where)
{
    const cJSON *o = cJSON_GetObjectItemCaseSensitive(obj, name);
    const cJSON *m = o ? cJSON_GetObjectItemCaseSensitive(o, "mean") : NULL;
    const cJSON *s = o ? cJSON_GetObjectItemCaseSensitive(o, "sem") : NULL;
    if (!cJSON_IsNumber(m) || !(cJSON_IsNumber(s) || cJSON_IsNull(s)))
        return GV_FAIL(GV_EINVAL, "%s: %s%s is missing or not {mean, sem}", path, where, name);
    out->mean = m->valuedouble;
    out->sem = cJSON_IsNumber(s) ? s->valuedouble : NAN;
    return GV_OK;
}

/* The bottom cell's scalars and y_exp in their ranges (check_range). */
static int summary_ranges(const gv_mdrun *r, const char *path, const char *where, const char *tname)
{
    char w[3][96];
    snprintf(w[0], sizeof w[0], "%srho.mean", where);
    snprintf(w[1], sizeof w[1], "%s%s.mean", where, tname);
    snprintf(w[2], sizeof w[2], "%s%s.sem", where, tname);
    int rc = check_range(r->rho0.mean, 0, PHI_MAX, 0, path, 0, w[0]);
    if (!rc) rc = check_range(r->T0.mean, 0, T_MAX, 0, path, 0, w[1]);
    if (!rc) rc = check_range(r->T0.sem, 0, T_MAX, 1, path, 0, w[2]);
    if (!rc) rc = check_range(r->rho0.sem, 0, PHI_MAX, 1, path, 0, "rho.sem");
    if (!rc) rc = check_range(r->y_exp.mean, -1e6, 1e6, 0, path, 0, "y_exp.mean");
    if (!rc) rc = check_range(r->y_exp.sem, 0, 1e6, 1, path, 0, "y_exp.sem");
    return rc;
}

/* The files of one run: every key fields.csv records as set (not default) has the value that
 * summary.json's provenance records (numbers compared as numbers: 5e6 = 5000000, to 1e-12). A
 * summary.json of another run is refused, naming the key. */
static int same_scene(const gv_mdrun *r, const cJSON *j, const char *path)
{
    const cJSON *pv = cJSON_GetObjectItemCaseSensitive(j, "provenance");
    const cJSON *par = pv ? cJSON_GetObjectItemCaseSensitive(pv, "parameters") : NULL;
    if (!cJSON_IsObject(par))
        return GV_FAIL(GV_EINVAL, "%s: no provenance.parameters: the run's scene is not recorded",
                       path);
    for (size_t i = 0; i < r->nparam; i++) {
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(par, r->key[i]);
        char *end;
        double fv = strtod(r->value[i], &end);
        /* cJSON writes numbers with about 15 digits (a 16-digit seed loses its last one) */
        int same = cJSON_IsNumber(v)   ? (*end == '\0' && end != r->value[i] &&
                                        fabs(fv - v->valuedouble) <= 1e-12 * fabs(fv))
                   : cJSON_IsString(v) ? !strcmp(v->valuestring, r->value[i])
                                       : 0;
        if (!same)
            return GV_FAIL(GV_EINVAL, "%s: %s = %s in fields.csv but not in summary.json's "
                                      "provenance: the files are of different runs",
                           path, gv_esc(r->key[i]), gv_esc(r->value[i]));
    }
    return GV_OK;
}

/* The digest of DIR/NAME as md writes it, into d; GV_EINVAL if it cannot be read. */
static int file_digest(const char *dir, const char *name, char d[32])
{
    char p[4200], *t = NULL;
    size_t n = 0;
    snprintf(p, sizeof p, "%s/%s", dir, name);
    int rc = slurp(p, &t, &n);
    if (!rc) gv_digest_text(gv_fnv1a64(t, n, GV_FNV1A64_INIT), d);
    free(t);
    return rc;
}

/* The files of one set: summary.json's identity names the run fields.csv names, and records
 * for the fields file read (`fname`, its base name) the digest of its bytes, and for every
 * other file of the set that is present (in r->dir; a copy may leave out files this reader
 * does not need) the digest that file has. A file of another run, one changed afterwards or
 * a set renamed only in part is refused. */
static int same_set(const gv_mdrun *r, const cJSON *j, const char *path, const char *fname)
{
    const cJSON *id = cJSON_GetObjectItemCaseSensitive(j, "identity");
    const cJSON *run = id ? cJSON_GetObjectItemCaseSensitive(id, "run") : NULL;
    const cJSON *files = id ? cJSON_GetObjectItemCaseSensitive(id, "files") : NULL;
    const cJSON *fd = files ? cJSON_GetObjectItemCaseSensitive(files, fname) : NULL;
    if (!cJSON_IsString(run) || !cJSON_IsString(fd))
        return GV_FAIL(GV_EINVAL, "%s: no identity.run and identity.files.%s: not an md output, "
                                  "or one written before md recorded run identities (rerun it)",
                       path, fname);
    if (strcmp(run->valuestring, r->identity))
        return GV_FAIL(GV_EINVAL, "%s is of run %s, %s of run %s: the files are of different "
                                  "runs", path, gv_esc(run->valuestring), fname, r->identity);
    for (const cJSON *f = files->child; f; f = f->next) {
        char d[32], name[64];
        snprintf(name, sizeof name, "%s", f->string ? f->string : "");
        if (!cJSON_IsString(f) || strchr(name, '/') || !strcmp(name, "..") || !*name)
            return GV_FAIL(GV_EINVAL, "%s: identity.files holds a malformed entry", path);
        char p[4200];
        struct stat st;
        snprintf(p, sizeof p, "%s/%s", r->dir, name);
        if (strcmp(name, fname) && lstat(p, &st) != 0 && errno == ENOENT)
            continue; /* a file this reader does not need may be left out of a copy */
        if (!strcmp(name, fname))
            snprintf(d, sizeof d, "%s", r->fields_digest);
        else if (file_digest(r->dir, name, d) != GV_OK) {
            char msg[1024];
            snprintf(msg, sizeof msg, "%s", gv_errmsg());
            return GV_FAIL(GV_EINVAL, "%s records %s, which cannot be read: %s", path, name, msg);
        }
        if (strcmp(f->valuestring, d))
            return GV_FAIL(GV_EINVAL, "%s: %s has digest %s, not the %s recorded here: it was "
                                      "changed, or is of another output set of the same run",
                           path, gv_esc(name), d, gv_esc(f->valuestring));
    }
    return GV_OK;
}

/* summary.json at `file` into r; messages name it escaped (`path`). */
static int read_summary(gv_mdrun *r, const char *file, const char *bname, const char *tname,
                        const char *fname)
{
    char *text, path[GV_ESC_MAX];
    gv_escape(file, path, sizeof path);
    int rc = slurp(file, &text, NULL);
    if (rc) return rc;
    cJSON *j = cJSON_Parse(text);
    if (!j) {
        /* the position of the parse error, as a line number */
        const char *e = cJSON_GetErrorPtr();
        int line = 1;
        for (const char *c = text; e && c < e && *c; c++) line += *c == '\n';
        free(text);
        return GV_FAIL(GV_EINVAL, "%s:%d: not valid JSON (truncated?)", path, line);
    }
    free(text);
    const cJSON *b = cJSON_GetObjectItemCaseSensitive(j, bname);
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(j, "derived");
    const cJSON *runs = cJSON_GetObjectItemCaseSensitive(j, "runs");
    rc = ms_of(j, "y_exp", &r->y_exp, path, "");
    if (!rc) rc = ms_of(j, "y_cm_rest", &r->y_cm_rest, path, "");
    if (!rc) rc = ms_of(j, "np_over_n", &r->np_over_n, path, "");
    if (!rc && cJSON_GetObjectItemCaseSensitive(j, "plate_power")) { /* md since it has it */
        rc = ms_of(j, "plate_power", &r->plate_power, path, "");
        if (!rc) rc = check_range(r->plate_power.mean, -1e12, 1e12, 0, path, 0, "plate_power.mean");
        if (!rc) rc = check_range(r->plate_power.sem, 0, 1e12, 1, path, 0, "plate_power.sem");
    }
    char where[64];
    snprintf(where, sizeof where, "%s.", bname);
    if (!rc && !cJSON_IsObject(b))
        rc = GV_FAIL(GV_EINVAL, "%s: no \"%s\" object", path, bname);
    if (!rc) rc = ms_of(b, "rho", &r->rho0, path, where);
    if (!rc) rc = ms_of(b, tname, &r->T0, path, where);
    if (!rc) rc = ms_of(b, "T_snapshot", &r->T0_snapshot, path, where);
    const cJSON *lo = b ? cJSON_GetObjectItemCaseSensitive(b, "y_lo") : NULL;
    const cJSON *hi = b ? cJSON_GetObjectItemCaseSensitive(b, "y_hi") : NULL;
    const cJSON *x = d ? cJSON_GetObjectItemCaseSensitive(d, "x_Af") : NULL;
    if (!rc && (!cJSON_IsNumber(lo) || !cJSON_IsNumber(hi) || !(hi->valuedouble > lo->valuedouble)))
        rc = GV_FAIL(GV_EINVAL, "%s: %sy_lo and %sy_hi missing or not increasing", path, where,
                     where);
    if (!rc && !cJSON_IsNumber(x)) rc = GV_FAIL(GV_EINVAL, "%s: no derived.x_Af", path);
    if (!rc && (!cJSON_IsNumber(runs) || runs->valuedouble < 1))
        rc = GV_FAIL(GV_EINVAL, "%s: no \"runs\" count", path);
    if (!rc) rc = summary_ranges(r, path, where, tname);
    if (!rc) rc = same_scene(r, j, path);
    if (!rc) rc = same_set(r, j, path, fname);
    if (!rc) {
        r->bottom_lo = lo->valuedouble;
        r->bottom_hi = hi->valuedouble;
        r->x = x->valuedouble;
        r->runs = (long)runs->valuedouble;
    }
    cJSON_Delete(j);
    return rc;
}

/* See gv_mdrun.h. */
int gv_mdrun_read(const char *dir, gv_mdrun *r)
{
    return gv_mdrun_read_view(dir, "lab", "pooled", r);
}

/* See gv_mdrun.h. */
int gv_mdrun_read_view(const char *dir, const char *frame, const char *temperature, gv_mdrun *r)
{
    memset(r, 0, sizeof *r);
    r->plate_power.mean = r->plate_power.sem = NAN;
    int plate = !strcmp(frame, "plate");
    if (!plate && strcmp(frame, "lab"))
        return GV_FAIL(GV_EINVAL, "frame '%s': expected lab or plate", frame);
    const char *tname = !strcmp(temperature, "pooled")     ? "T"
                        : !strcmp(temperature, "snapshot") ? "T_snapshot"
                        : !strcmp(temperature, "internal") ? "T_internal"
                                                           : NULL;
    if (!tname)
        return GV_FAIL(GV_EINVAL, "temperature '%s': expected pooled, snapshot or internal",
                       temperature);
    size_t n = strlen(dir);
    if (n == 0 || n > 4000)
        return GV_FAIL(GV_EINVAL, "md run directory '%s': empty or too long", gv_esc(dir));
    r->dir = strdup(dir);
    while (n > 1 && dir[n - 1] == '/') n--;
    const char *base = dir + n;
    while (base > dir && base[-1] != '/') base--;
    r->name = strndup(base, (size_t)(dir + n - base));
    if (!r->dir || !r->name) return GV_FAIL(GV_ENOMEM, "out of memory");
    char path[4200];
    snprintf(r->frame, sizeof r->frame, "%s", frame);
    snprintf(r->temperature, sizeof r->temperature, "%s", temperature);
    snprintf(r->source, sizeof r->source, "md");
    int lammps = gv_lammps_is_run(dir), rc = lammps < 0 ? lammps : GV_OK;
    struct stat st;
    snprintf(path, sizeof path, "%s/summary.json", dir);
    if (!rc && lammps && lstat(path, &st) == 0)
        rc = GV_FAIL(GV_EINVAL, "%s holds both an md run (summary.json) and a LAMMPS deck (%s): "
                                "not one run", gv_esc(dir), GV_LAMMPS_MANIFEST);
    else if (!rc && lammps)
        rc = gv_lammps_read_into(r, frame, temperature);
    if (rc || lammps) {
        if (rc) gv_mdrun_free(r);
        return rc;
    }
    snprintf(path, sizeof path, "%s/%s", dir, plate ? "fields_plate.csv" : "fields.csv");
    rc = read_fields(r, path, tname);
    if (!rc) {
        snprintf(path, sizeof path, "%s/summary.json", dir);
        rc = read_summary(r, path, plate ? "bottom_plate" : "bottom", tname,
                          plate ? "fields_plate.csv" : "fields.csv");
    }
    if (rc) gv_mdrun_free(r);
    return rc;
}

void gv_mdrun_free(gv_mdrun *r)
{
    for (size_t i = 0; i < r->nparam; i++) {
        free(r->key[i]);
        free(r->value[i]);
    }
    free(r->key);
    free(r->value);
    double *a[8] = {r->y_lo, r->y, r->rho, r->rho_sem, r->T, r->T_sem, r->Ts, r->Ts_sem};
    for (int k = 0; k < 8; k++) free(a[k]);
    free(r->dir);
    free(r->name);
    memset(r, 0, sizeof *r);
}

/* See gv_mdrun.h. */
int gv_mdrun_apply_scene(const gv_mdrun *r, gv_scene *sc)
{
    char origin[GV_ESC_MAX + 16]; /* escaped: it goes into provenance and messages */
    snprintf(origin, sizeof origin, "%s/fields.csv", gv_esc(r->dir));
    for (size_t i = 0; i < r->nparam; i++) {
        if (gv_scene_find(sc, r->key[i]) < 0) continue;
        int rc = gv_scene_set(sc, r->key[i], r->value[i], origin);
        if (rc) return rc;
    }
    return GV_OK;
}

/* ---- finding run directories ---- */

typedef struct {
    char **v;
    size_t n, cap;
} strlist;

static int push(strlist *l, const char *s)
{
    if (l->n == l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 64;
        char **nv = realloc(l->v, nc * sizeof *nv);
        if (!nv) return GV_FAIL(GV_ENOMEM, "out of memory");
        l->v = nv;
        l->cap = nc;
    }
    l->v[l->n] = strdup(s);
    if (!l->v[l->n]) return GV_FAIL(GV_ENOMEM, "out of memory");
    l->n++;
    return GV_OK;
}

/* 1 if dir holds an md run (its summary.json exists) or a LAMMPS run of md lammps (its
 * lammps.json), 0 if not; GV_EINVAL when that file is not a regular file (a FIFO, a device:
 * gv_check_input_file). */
static int is_run(const char *dir)
{
    char p[4200];
    struct stat st;
    snprintf(p, sizeof p, "%s/summary.json", dir);
    if (lstat(p, &st) != 0) return gv_lammps_is_run(dir);
    int rc = gv_check_input_file(p, "md output ");
    return rc ? rc : 1;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int scan(const char *dir, int depth, strlist *out)
{
    int run = is_run(dir);
    if (run < 0) return run;
    if (run) return push(out, dir);
    if (depth == 0) return GV_OK;
    DIR *d = opendir(dir);
    if (!d) return GV_OK;
    strlist sub = {0};
    int rc = GV_OK;
    struct dirent *e;
    while (!rc && (e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        char p[4200];
        if (snprintf(p, sizeof p, "%s/%s", dir, e->d_name) >= (int)sizeof p) continue;
        struct stat st;
        if (stat(p, &st) == 0 && S_ISDIR(st.st_mode)) rc = push(&sub, p);
    }
    closedir(d);
    if (sub.n > 1) qsort(sub.v, sub.n, sizeof *sub.v, cmp_str);
    for (size_t i = 0; !rc && i < sub.n; i++) rc = scan(sub.v[i], depth - 1, out);
    gv_mdrun_free_list(sub.v, sub.n);
    return rc;
}

/* See gv_mdrun.h. */
int gv_mdrun_find(const char *path, char ***dirs, size_t *n)
{
    strlist l = {0};
    *dirs = NULL;
    *n = 0;
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode))
        return GV_FAIL(GV_EINVAL, "--md %s: not a directory", gv_esc(path));
    int rc = scan(path, 2, &l);
    if (!rc && l.n == 0)
        rc = GV_FAIL(GV_EINVAL, "--md %s: no md run (a directory with summary.json, or a LAMMPS "
                                "run of md lammps with lammps.json) in it or two levels below", gv_esc(path));
    if (rc) {
        gv_mdrun_free_list(l.v, l.n);
        return rc;
    }
    *dirs = l.v;
    *n = l.n;
    return GV_OK;
}

void gv_mdrun_free_list(char **dirs, size_t n)
{
    for (size_t i = 0; i < n; i++) free(dirs[i]);
    free(dirs);
}

/* ---- the phase-resolved tables (fields_phase.csv, phase.csv) ---- */

/* A table as md writes it: '#' lines (the run identity among them), the header line (exactly
 * `header`), then rows whose first field is the frame ("lab" or "plate", stored as 0 or 1)
 * and whose other fields are numbers or empty (NaN). rows * ncol values in *v. */
typedef struct {
    size_t rows, ncol, cap;
    double *v;
    char identity[32], digest[32];
} csv_table;

/* One data line into t (strictly: the header's field count, numbers only). */
static int table_row(csv_table *t, const char *cur, const char *path, int line)
{
    if (t->rows == t->cap) {
        size_t nc = t->cap ? 2 * t->cap : 256;
        double *nv = realloc(t->v, nc * t->ncol * sizeof *nv);
        if (!nv) return GV_FAIL(GV_ENOMEM, "out of memory");
        t->v = nv;
        t->cap = nc;
    }
    double *row = t->v + t->rows * t->ncol;
    size_t c = 0;
    for (const char *tok = cur;; c++) {
        const char *comma = strchr(tok, ',');
        size_t len = comma ? (size_t)(comma - tok) : strlen(tok);
        if (c >= t->ncol) break;
        int bad;
        if (c == 0) {
            bad = !(len == 3 && !strncmp(tok, "lab", 3)) && !(len == 5 && !strncmp(tok, "plate", 5));
            row[0] = len == 5;
        } else {
            bad = field_number(tok, len, &row[c]) != 0;
        }
        if (bad) {
            char raw[41];
            snprintf(raw, sizeof raw, "%.*s", (int)(len > 40 ? 40 : len), tok);
            return GV_FAIL(GV_EINVAL, "%s:%d: field %zu: '%s' is not %s", path, line, c + 1,
                           gv_esc(raw), c ? "a number" : "a frame (lab or plate)");
        }
        if (!comma) break;
        tok = comma + 1;
    }
    if (c + 1 != t->ncol)
        return GV_FAIL(GV_EINVAL, "%s:%d: %zu fields, the header has %zu", path, line, c + 1,
                       t->ncol);
    t->rows++;
    return GV_OK;
}

static int read_table(const char *file, const char *header, csv_table *t)
{
    memset(t, 0, sizeof *t);
    char *text, path[GV_ESC_MAX];
    gv_escape(file, path, sizeof path);
    size_t tlen = 0;
    int rc = slurp(file, &text, &tlen);
    if (rc) return rc;
    gv_digest_text(gv_fnv1a64(text, tlen, GV_FNV1A64_INIT), t->digest);
    t->ncol = 1;
    for (const char *c = header; *c; c++) t->ncol += *c == ',';
    int line = 0, have_header = 0;
    for (char *ln = text; ln && !rc;) {
        char *nl = strchr(ln, '\n');
        if (nl) *nl = '\0';
        line++;
        char *cur = ln;
        ln = nl ? nl + 1 : NULL;
        if (!nl && !*cur) break;
        if (!nl)
            rc = GV_FAIL(GV_EINVAL, "%s:%d: the last line has no newline (truncated file?)", path,
                         line);
        else if (cur[0] == '#') {
            if (!strncmp(cur, "# run identity: ", 16) && identity_line(cur, t->identity))
                rc = GV_FAIL(GV_EINVAL, "%s:%d: a malformed run identity", path, line);
        } else if (!have_header) {
            if (strcmp(cur, header))
                rc = GV_FAIL(GV_EINVAL, "%s:%d: not the header of md's %s (other columns: "
                                        "another version of md, or not this table)",
                             path, line, strrchr(path, '/') ? strrchr(path, '/') + 1 : path);
            have_header = 1;
        } else {
            rc = table_row(t, cur, path, line);
        }
    }
    free(text);
    if (!rc && !have_header) rc = GV_FAIL(GV_EINVAL, "%s: no header line", path);
    if (!rc && !t->identity[0])
        rc = GV_FAIL(GV_EINVAL, "%s: no '# run identity' line: not an md output", path);
    if (!rc && t->rows == 0) rc = GV_FAIL(GV_EINVAL, "%s: no rows", path);
    if (rc) {
        free(t->v);
        t->v = NULL;
    }
    return rc;
}

/* The table `fname` (its identity and digest in t) belongs to the set summary.json records. */
static int table_in_set(const char *dir, const char *fname, const csv_table *t)
{
    char p[4200], *text, path[GV_ESC_MAX];
    snprintf(p, sizeof p, "%s/summary.json", dir);
    gv_escape(p, path, sizeof path);
    int rc = slurp(p, &text, NULL);
    if (rc) return rc;
    cJSON *j = cJSON_Parse(text);
    free(text);
    if (!j) return GV_FAIL(GV_EINVAL, "%s: not valid JSON (truncated?)", path);
    gv_mdrun r;
    memset(&r, 0, sizeof r);
    r.dir = (char *)dir;
    snprintf(r.identity, sizeof r.identity, "%s", t->identity);
    snprintf(r.fields_digest, sizeof r.fields_digest, "%s", t->digest);
    rc = same_set(&r, j, path, fname);
    cJSON_Delete(j);
    return rc;
}

/* Range of a {mean, sem} pair at row `row` (1-based data row; line unknown: the row). */
static int ms_range(gv_ms v, double lo, double hi, const char *path, size_t row, const char *what)
{
    char w[96];
    snprintf(w, sizeof w, "row %zu: %s", row, what);
    int rc = check_range(v.mean, lo, hi, 1, path, 0, w);
    snprintf(w, sizeof w, "row %zu: %s_sem", row, what);
    if (!rc) rc = check_range(v.sem, 0, hi > 0 ? hi : 1e6, 1, path, 0, w);
    return rc;
}

#define FP_HEADER                                                                             \
    "frame,bin,phase_lo,phase_hi,k,y_lo,y,samples,n,n_sem,m_share,m_share_sem,rho,rho_sem,vx," \
    "vx_sem,vy,vy_sem,T,T_sem,T_internal,T_internal_sem,runs_occupied"
#define PH_HEADER                                                                             \
    "frame,bin,phase_lo,phase_hi,samples,y_b,v_b,rho0,rho0_sem,vx0,vx0_sem,vy0,vy0_sem,T0,"    \
    "T0_sem,T0_internal,T0_internal_sem,y_cm,y_cm_sem,y_cm_area,y_cm_area_sem"

/* Allocate the arrays of frame f (ncell[f] cells, nbin bins). */
static int phase_alloc(gv_mdphase *ph, int f)
{
    size_t n = ph->ncell[f] * ph->nbin, nb = ph->nbin;
    gv_ms **cb[] = {&ph->rho[f], &ph->vx[f], &ph->vy[f], &ph->T[f], &ph->T_internal[f],
                    &ph->m_share[f], &ph->n[f]};
    gv_ms **bb[] = {&ph->rho0[f], &ph->vx0[f], &ph->vy0[f], &ph->T0[f], &ph->T0_internal[f],
                    &ph->y_cm[f], &ph->y_cm_area[f]};
    int bad = !(ph->y_lo[f] = calloc(ph->ncell[f], sizeof(double)));
    bad |= !(ph->y[f] = calloc(ph->ncell[f], sizeof(double)));
    for (size_t k = 0; k < 7; k++) bad |= !(*cb[k] = calloc(n, sizeof(gv_ms)));
    for (size_t k = 0; k < 7; k++) bad |= !(*bb[k] = calloc(nb, sizeof(gv_ms)));
    return bad ? GV_FAIL(GV_ENOMEM, "out of memory") : GV_OK;
}

/* The shape of fields_phase.csv: per frame, bins 0 .. nb-1 in order, each the same cells of
 * consecutive k. Sets ph->nbin and ph->ncell. */
static int phase_shape(gv_mdphase *ph, const csv_table *t, const char *path)
{
    size_t r = 0;
    for (int f = 0; f < 2; f++) {
        size_t r0 = r, nc = 0;
        while (r < t->rows && t->v[r * t->ncol] == f && t->v[r * t->ncol + 1] == 0) r++, nc++;
        size_t nb = 0;
        for (size_t q = r0; q < t->rows && t->v[q * t->ncol] == f; q += nc ? nc : 1) nb++;
        if (nc == 0 || (f == 1 && nb != ph->nbin))
            return GV_FAIL(GV_EINVAL, "%s: the %s frame's rows are missing or not a full grid of "
                                      "the lab frame's phase bins", path, f ? "plate" : "lab");
        ph->nbin = nb;
        ph->ncell[f] = nc;
        r = r0 + nb * nc;
        if (r > t->rows)
            return GV_FAIL(GV_EINVAL, "%s: the %s frame's last phase bin has fewer than %zu cells "
                                      "(truncated?)", path, f ? "plate" : "lab", nc);
        for (size_t q = r0; q < r; q++) {
            const double *row = t->v + q * t->ncol, *first = t->v + (r0 + (q - r0) % nc) * t->ncol;
            size_t b = (q - r0) / nc;
            int next_k = (q - r0) % nc == 0 || row[4] == row[4 - (long)t->ncol] + 1;
            if (row[0] != f || row[1] != (double)b || row[4] != first[4] || !next_k ||
                fabs(row[2] - (double)b / (double)nb) > 1e-9)
                return GV_FAIL(GV_EINVAL, "%s: data row %zu: not in md's order (frame, bin "
                                          "0..%zu with phase_lo = bin/%zu, consecutive k)",
                               path, q + 1, nb - 1, nb);
        }
    }
    if (r != t->rows) return GV_FAIL(GV_EINVAL, "%s: data row %zu: after both frames", path, r + 1);
    return GV_OK;
}

/* fields_phase.csv's rows into ph (after phase_shape), ranges checked. */
static int phase_fields(gv_mdphase *ph, const csv_table *t, const char *path)
{
    size_t r = 0;
    for (int f = 0; f < 2; f++) {
        int rc = phase_alloc(ph, f);
        if (rc) return rc;
        gv_ms *dst[7] = {ph->n[f], ph->m_share[f], ph->rho[f], ph->vx[f], ph->vy[f], ph->T[f],
                         ph->T_internal[f]};
        static const char *const what[7] = {"n", "m_share", "rho", "vx", "vy", "T", "T_internal"};
        static const double hi[7] = {1e18, 1 + 1e-6, PHI_MAX, 1e6, 1e6, T_MAX, T_MAX};
        static const double lo[7] = {0, 0, 0, -1e6, -1e6, 0, 0};
        for (size_t b = 0; b < ph->nbin; b++)
            for (size_t c = 0; c < ph->ncell[f]; c++, r++) {
                const double *row = t->v + r * t->ncol;
                if (b == 0) {
                    ph->y_lo[f][c] = row[5];
                    ph->y[f][c] = row[6];
                }
                size_t i = b * ph->ncell[f] + c;
                for (int q = 0; q < 7; q++) {
                    dst[q][i] = (gv_ms){row[8 + 2 * q], row[9 + 2 * q]};
                    rc = ms_range(dst[q][i], lo[q], hi[q], path, r + 1, what[q]);
                    if (rc) return rc;
                }
            }
    }
    return GV_OK;
}

/* phase.csv's rows into ph: per frame the bins 0 .. nbin-1 of fields_phase.csv. */
static int phase_bins_read(gv_mdphase *ph, const csv_table *t, const char *path)
{
    if (t->rows != 2 * ph->nbin)
        return GV_FAIL(GV_EINVAL, "%s: %zu rows, expected 2 x %zu phase bins (as fields_phase.csv)",
                       path, t->rows, ph->nbin);
    int bad = !(ph->samples = calloc(ph->nbin, sizeof(double)));
    bad |= !(ph->y_b = calloc(ph->nbin, sizeof(double)));
    bad |= !(ph->v_b = calloc(ph->nbin, sizeof(double)));
    if (bad) return GV_FAIL(GV_ENOMEM, "out of memory");
    static const char *const what[7] = {"rho0", "vx0", "vy0", "T0", "T0_internal", "y_cm",
                                        "y_cm_area"};
    static const double hi[7] = {PHI_MAX, 1e6, 1e6, T_MAX, T_MAX, 1e6, 1e6};
    static const double lo[7] = {0, -1e6, -1e6, 0, 0, -1e6, -1e6};
    for (size_t r = 0; r < t->rows; r++) {
        const double *row = t->v + r * t->ncol;
        int f = r >= ph->nbin;
        size_t b = r - (size_t)f * ph->nbin;
        if (row[0] != f || row[1] != (double)b)
            return GV_FAIL(GV_EINVAL, "%s: data row %zu: expected frame %s, bin %zu", path, r + 1,
                           f ? "plate" : "lab", b);
        if (!f) {
            ph->samples[b] = row[4];
            ph->y_b[b] = row[5];
            ph->v_b[b] = row[6];
        }
        gv_ms *dst[7] = {&ph->rho0[f][b], &ph->vx0[f][b], &ph->vy0[f][b], &ph->T0[f][b],
                         &ph->T0_internal[f][b], &ph->y_cm[f][b], &ph->y_cm_area[f][b]};
        for (int q = 0; q < 7; q++) {
            *dst[q] = (gv_ms){row[7 + 2 * q], row[8 + 2 * q]};
            int rc = ms_range(*dst[q], lo[q], hi[q], path, r + 1, what[q]);
            if (rc) return rc;
        }
    }
    return GV_OK;
}

/* DIR/NAME read as a table of md's (read_table) and checked to be of the run's set
 * (table_in_set); its escaped path for messages in path[GV_ESC_MAX]. */
static int run_table(const char *dir, const char *name, const char *header, csv_table *t,
                     char *path)
{
    memset(t, 0, sizeof *t);
    if (strlen(dir) == 0 || strlen(dir) > 4000)
        return GV_FAIL(GV_EINVAL, "md run directory '%s': empty or too long", gv_esc(dir));
    char file[4200];
    snprintf(file, sizeof file, "%s/%s", dir, name);
    gv_escape(file, path, GV_ESC_MAX);
    if (gv_lammps_is_run(dir) == 1)
        return GV_FAIL(GV_EINVAL, "%s is a LAMMPS run (%s): it has no %s (the deck measures md's "
                                  "lab cells over the whole window only)",
                       gv_esc(dir), GV_LAMMPS_MANIFEST, name);
    int rc = read_table(file, header, t);
    if (!rc && (rc = table_in_set(dir, name, t))) {
        free(t->v);
        t->v = NULL;
    }
    return rc;
}

/* See gv_mdrun.h. */
int gv_mdrun_phase(const char *dir, gv_mdphase *ph)
{
    memset(ph, 0, sizeof *ph);
    char path[GV_ESC_MAX];
    csv_table fp, pt;
    memset(&pt, 0, sizeof pt);
    int rc = run_table(dir, "fields_phase.csv", FP_HEADER, &fp, path);
    if (rc) return rc;
    rc = phase_shape(ph, &fp, path);
    if (!rc) rc = phase_fields(ph, &fp, path);
    snprintf(ph->identity, sizeof ph->identity, "%s", fp.identity);
    free(fp.v);
    if (!rc) rc = run_table(dir, "phase.csv", PH_HEADER, &pt, path);
    if (!rc) rc = phase_bins_read(ph, &pt, path);
    free(pt.v);
    if (rc) gv_mdphase_free(ph);
    return rc;
}

void gv_mdphase_free(gv_mdphase *ph)
{
    for (int f = 0; f < 2; f++) {
        void *a[] = {ph->y_lo[f], ph->y[f],    ph->rho[f],  ph->vx[f],  ph->vy[f],
                     ph->T[f],    ph->T_internal[f], ph->m_share[f], ph->n[f], ph->rho0[f],
                     ph->vx0[f],  ph->vy0[f],  ph->T0[f],   ph->T0_internal[f], ph->y_cm[f],
                     ph->y_cm_area[f]};
        for (size_t k = 0; k < sizeof a / sizeof a[0]; k++) free(a[k]);
    }
    free(ph->samples);
    free(ph->y_b);
    free(ph->v_b);
    memset(ph, 0, sizeof *ph);
}

/* ---- the per-species table (fields_species.csv) ---- */

#define SP_HEADER "frame,class,bin,phase_lo,phase_hi,k,y_lo,y,rho,rho_sem,T,T_sem,runs_occupied"

/* The '# class S: N grains per run, radii in [A, B] cm' lines of the file into sp. */
static int species_classes(gv_mdspecies *sp, const char *file, const char *path)
{
    char *text;
    int rc = slurp(file, &text, NULL);
    if (rc) return rc;
    int bad = !(sp->count = calloc(sp->nclass, sizeof(double)));
    bad |= !(sp->r_min = calloc(sp->nclass, sizeof(double)));
    bad |= !(sp->r_max = calloc(sp->nclass, sizeof(double)));
    for (size_t s = 0; !bad && s < sp->nclass; s++) {
        char key[48];
        snprintf(key, sizeof key, "\n# class %zu: ", s);
        const char *l = strstr(text, key);
        if (!l || sscanf(l + strlen(key), "%lf grains per run, radii in [%lf, %lf] cm",
                         &sp->count[s], &sp->r_min[s], &sp->r_max[s]) != 3 ||
            !(sp->r_min[s] <= sp->r_max[s]))
            rc = GV_FAIL(GV_EINVAL, "%s: no well-formed '# class %zu: ...' line", path, s);
        if (rc) break;
    }
    free(text);
    return bad ? GV_FAIL(GV_ENOMEM, "out of memory") : rc;
}

/* The rows of frame f from row *r on: classes, bins -1 .. nbin-1, the same consecutive cells;
 * into sp (the lab frame sets nclass and nbin, the plate frame must agree). */
static int species_frame(gv_mdspecies *sp, const csv_table *t, int f, size_t *r,
                         const char *path)
{
    const size_t r0 = *r, w = t->ncol;
    size_t nc = 0, nblk = 0;
    while (r0 + nc < t->rows && t->v[(r0 + nc) * w] == f && t->v[(r0 + nc) * w + 1] == 0 &&
           t->v[(r0 + nc) * w + 2] == -1)
        nc++;
    for (size_t q = r0; nc && q < t->rows && t->v[q * w] == f; q += nc) nblk++;
    size_t nb1 = 0; /* blocks of class 0: nbin + 1 */
    for (size_t q = r0; nc && q < t->rows && t->v[q * w] == f && t->v[q * w + 1] == 0; q += nc)
        nb1++;
    if (nc == 0 || nb1 < 2 || nblk % nb1 || (f == 1 && (nb1 != sp->nbin + 1 || nblk / nb1 != sp->nclass)))
        return GV_FAIL(GV_EINVAL, "%s: the %s frame's rows are missing or not a full grid of "
                                  "classes, bins and cells", path, f ? "plate" : "lab");
    sp->nbin = nb1 - 1;
    sp->nclass = nblk / nb1;
    sp->ncell[f] = nc;
    if (r0 + nblk * nc > t->rows)
        return GV_FAIL(GV_EINVAL, "%s: the %s frame's last block is short (truncated?)", path,
                       f ? "plate" : "lab");
    int bad = !(sp->y_lo[f] = calloc(nc, sizeof(double)));
    bad |= !(sp->rho[f] = calloc(nblk * nc, sizeof(gv_ms)));
    bad |= !(sp->T[f] = calloc(nblk * nc, sizeof(gv_ms)));
    if (bad) return GV_FAIL(GV_ENOMEM, "out of memory");
    for (size_t q = r0; q < r0 + nblk * nc; q++) {
        const double *row = t->v + q * w, *first = t->v + (r0 + (q - r0) % nc) * w;
        size_t j = (q - r0) / nc, i = q - r0;
        int next_k = (q - r0) % nc == 0 || row[5] == row[5 - (long)w] + 1;
        if (row[0] != f || row[1] != (double)(j / nb1) || row[2] != (double)(j % nb1) - 1 ||
            row[5] != first[5] || !next_k)
            return GV_FAIL(GV_EINVAL, "%s: data row %zu: not in md's order (frame, class, bin "
                                      "-1..%zu, consecutive k)", path, q + 1, nb1 - 2);
        if (j == 0) sp->y_lo[f][i] = row[6];
        sp->rho[f][i] = (gv_ms){row[8], row[9]};
        sp->T[f][i] = (gv_ms){row[10], row[11]};
        int rc = ms_range(sp->rho[f][i], 0, PHI_MAX, path, q + 1, "rho");
        if (!rc) rc = ms_range(sp->T[f][i], 0, T_MAX, path, q + 1, "T");
        if (rc) return rc;
    }
    *r = r0 + nblk * nc;
    return GV_OK;
}

/* See gv_mdrun.h. */
int gv_mdrun_species(const char *dir, gv_mdspecies *sp)
{
    memset(sp, 0, sizeof *sp);
    char path[GV_ESC_MAX], file[4200];
    csv_table t;
    int rc = run_table(dir, "fields_species.csv", SP_HEADER, &t, path);
    snprintf(file, sizeof file, "%s/fields_species.csv", dir);
    size_t r = 0;
    for (int f = 0; f < 2 && !rc; f++) rc = species_frame(sp, &t, f, &r, path);
    if (!rc && r != t.rows)
        rc = GV_FAIL(GV_EINVAL, "%s: data row %zu: after both frames", path, r + 1);
    if (!rc) rc = species_classes(sp, file, path);
    snprintf(sp->identity, sizeof sp->identity, "%s", t.identity);
    free(t.v);
    if (rc) gv_mdspecies_free(sp);
    return rc;
}

void gv_mdspecies_free(gv_mdspecies *sp)
{
    for (int f = 0; f < 2; f++) {
        free(sp->y_lo[f]);
        free(sp->rho[f]);
        free(sp->T[f]);
    }
    free(sp->count);
    free(sp->r_min);
    free(sp->r_max);
    memset(sp, 0, sizeof *sp);
}
