/* md_sweep.c: sweep files, point directories and sweep.csv (see md_sweep.h). */
#define _POSIX_C_SOURCE 200809L
#include "md_sweep.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gv_error.h"
#include "gv_mdrun.h"
#include "gv_output.h"
#include "gv_util.h"

#define MAX_POINTS 1000000
#define MAX_NAME 120

/* One `key = value[, value...]` line, or a [points] column. */
typedef struct {
    char *key;
    char **val;
    size_t nval;
    int line;
} entry;

typedef struct {
    entry *e;
    size_t n, cap;
} entries;

static void entries_free(entries *es)
{
    for (size_t i = 0; i < es->n; i++) {
        free(es->e[i].key);
        for (size_t k = 0; k < es->e[i].nval; k++) free(es->e[i].val[k]);
        free(es->e[i].val);
    }
    free(es->e);
    memset(es, 0, sizeof *es);
}

static entry *entries_add(entries *es)
{
    if (es->n == es->cap) {
        size_t nc = es->cap ? 2 * es->cap : 16;
        entry *ne = realloc(es->e, nc * sizeof *ne);
        if (!ne) return NULL;
        es->e = ne;
        es->cap = nc;
    }
    entry *e = &es->e[es->n++];
    memset(e, 0, sizeof *e);
    return e;
}

static char *trim(char *s)
{
    while (*s && isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = '\0';
    return s;
}

/* Split s at commas into trimmed, non-empty items. GV_EINVAL for an empty item. */
static int split(char *s, const char *where, char ***out, size_t *nout)
{
    size_t n = 1;
    for (const char *c = s; *c; c++) n += *c == ',';
    char **v = calloc(n, sizeof *v);
    if (!v) return GV_FAIL(GV_ENOMEM, "out of memory");
    size_t k = 0;
    for (char *tok = s;; k++) {
        char *comma = strchr(tok, ',');
        if (comma) *comma = '\0';
        char *t = trim(tok);
        if (!*t) {
            for (size_t j = 0; j < k; j++) free(v[j]);
            free(v);
            return GV_FAIL(GV_EINVAL, "%s: empty item in a comma-separated list", where);
        }
        v[k] = strdup(t);
        if (!v[k]) {
            for (size_t j = 0; j < k; j++) free(v[j]);
            free(v);
            return GV_FAIL(GV_ENOMEM, "out of memory");
        }
        if (!comma) break;
        tok = comma + 1;
    }
    *out = v;
    *nout = k + 1;
    return GV_OK;
}

/* The text of a whole file (NUL-terminated; `what` names it in messages): a regular file of
 * at most 256 MiB (gv_read_file). GV_EINVAL if it cannot be read. */
static int read_text(const char *path, const char *what, char **out)
{
    return gv_read_file(path, what, (size_t)1 << 28, 1, out, NULL);
}

/* One line of the [points] table: the header (the column keys, and optionally `name`), or a
 * row of values, one per column. */
static int points_line(char *s, const char *where, int line, const gv_scene *schema,
                       entries *cols, size_t *nrows, int *have_header)
{
    char **v;
    size_t nv;
    int rc = split(s, where, &v, &nv);
    if (rc) return rc;
    if (!*have_header) {
        for (size_t k = 0; k < nv; k++)
            for (size_t j = 0; !rc && j < k; j++)
                if (!strcmp(v[j], v[k])) rc = GV_FAIL(GV_EINVAL, "%s: column '%s' twice", where, v[k]);
        for (size_t k = 0; !rc && k < nv; k++) {
            if (strcmp(v[k], "name") && gv_scene_find(schema, v[k]) < 0)
                rc = GV_FAIL(GV_EINVAL, "%s: unknown key '%s' in the [points] header", where,
                             v[k]);
            entry *e = rc ? NULL : entries_add(cols);
            if (!rc && !e) rc = GV_FAIL(GV_ENOMEM, "out of memory");
            if (!rc) {
                e->key = v[k];
                v[k] = NULL;
                e->line = line;
            }
        }
        for (size_t k = 0; k < nv; k++) free(v[k]);
        free(v);
        *have_header = !rc;
        return rc;
    }
    if (nv != cols->n) {
        for (size_t k = 0; k < nv; k++) free(v[k]);
        free(v);
        return GV_FAIL(GV_EINVAL, "%s: %zu values for the %zu columns of [points]", where, nv,
                       cols->n);
    }
    for (size_t k = 0; k < nv; k++) {
        entry *e = &cols->e[k];
        char **nvv = realloc(e->val, (e->nval + 1) * sizeof *nvv);
        if (!nvv) {
            for (size_t j = k; j < nv; j++) free(v[j]);
            free(v);
            return GV_FAIL(GV_ENOMEM, "out of memory");
        }
        e->val = nvv;
        e->val[e->nval++] = v[k];
    }
    free(v);
    if (++*nrows > MAX_POINTS)
        return GV_FAIL(GV_EINVAL, "%s: more than %d points", where, MAX_POINTS);
    return GV_OK;
}

/* A `key = value[, value...]` line (a single value or an axis), or the name template. */
static int key_line(char *s, const char *where, int line, const gv_scene *schema, entries *keys,
                    char **tmpl)
{
    char *eq = strchr(s, '=');
    if (!eq) return GV_FAIL(GV_EINVAL, "%s: expected 'key = value', got '%s'", where, s);
    *eq = '\0';
    char *key = trim(s), *val = trim(eq + 1);
    if (!strcmp(key, "name")) {
        if (*tmpl) return GV_FAIL(GV_EINVAL, "%s: a second name template", where);
        if (!*val) return GV_FAIL(GV_EINVAL, "%s: empty name template", where);
        *tmpl = strdup(val);
        return *tmpl ? GV_OK : GV_FAIL(GV_ENOMEM, "out of memory");
    }
    if (gv_scene_find(schema, key) < 0)
        return GV_FAIL(GV_EINVAL, "%s: unknown key '%s' (see md run --help)", where, key);
    if (!*val) return GV_FAIL(GV_EINVAL, "%s: key '%s' has no value", where, key);
    for (size_t k = 0; k < keys->n; k++)
        if (gv_scene_find(schema, keys->e[k].key) == gv_scene_find(schema, key))
            return GV_FAIL(GV_EINVAL, "%s: key '%s' already set on line %d", where, key,
                           keys->e[k].line);
    entry *e = entries_add(keys);
    if (!e) return GV_FAIL(GV_ENOMEM, "out of memory");
    e->key = strdup(key);
    e->line = line;
    if (!e->key) return GV_FAIL(GV_ENOMEM, "out of memory");
    return split(val, where, &e->val, &e->nval);
}

/* A section header: only [points], once and last. */
static int section_line(char *s, const char *where, int *in_points)
{
    char *close = strchr(s, ']');
    if (!close || trim(close + 1)[0])
        return GV_FAIL(GV_EINVAL, "%s: malformed section header '%s'", where, s);
    *close = '\0';
    char *name = trim(s + 1);
    if (!strcmp(name, "points")) {
        if (*in_points) return GV_FAIL(GV_EINVAL, "%s: a second [points] section", where);
        *in_points = 1;
    } else if (*in_points) {
        return GV_FAIL(GV_EINVAL, "%s: [%s] after [points]: the points table must come last",
                       where, name);
    }
    return GV_OK;
}

/* Parse the sweep text into the single values and axes (`keys`) and the [points] table
 * (`cols`: one entry per column, its values the rows). */
static int parse(char *text, const char *path, const gv_scene *schema, entries *keys,
                 entries *cols, size_t *nrows, char **tmpl)
{
    int in_points = 0, have_header = 0, line = 0, rc = GV_OK;
    *nrows = 0;
    char where[4200];
    for (char *ln = text; ln && !rc;) {
        char *nl = strchr(ln, '\n');
        if (nl) *nl = '\0';
        line++;
        char *s = ln;
        ln = nl ? nl + 1 : NULL;
        char *hash = strchr(s, '#');
        if (hash) *hash = '\0';
        s = trim(s);
        if (!*s || *s == ';') continue;
        snprintf(where, sizeof where, "%s:%d", path, line);
        if (*s == '[')
            rc = section_line(s, where, &in_points);
        else if (in_points)
            rc = points_line(s, where, line, schema, cols, nrows, &have_header);
        else
            rc = key_line(s, where, line, schema, keys, tmpl);
    }
    if (rc) return rc;
    if (in_points && (!have_header || *nrows == 0))
        return GV_FAIL(GV_EINVAL, "%s: [points] needs a header line and at least one row", path);
    for (size_t c = 0; c < cols->n; c++)
        for (size_t k = 0; k < keys->n; k++)
            if (strcmp(cols->e[c].key, "name") &&
                gv_scene_find(schema, keys->e[k].key) == gv_scene_find(schema, cols->e[c].key))
                return GV_FAIL(GV_EINVAL,
                               "%s: key '%s' is set on line %d and is a [points] column",
                               path, cols->e[c].key, keys->e[k].line);
    return GV_OK;
}

/* A name made of characters that are safe in a path, and not one of the sweep's own files in
 * DIR (sweep.csv and its temporary files sweep.csv.tmp.XXXXXX; .sweep.lock starts with '.'). */
static int check_name(const char *name, const char *where)
{
    size_t n = strlen(name);
    if (n == 0 || n > MAX_NAME || name[0] == '.' || name[0] == '-')
        return GV_FAIL(GV_EINVAL, "%s: point name '%s': 1 to %d characters, not starting with "
                                  "'.' or '-'", where, name, MAX_NAME);
    if (!strncmp(name, "sweep.csv", 9) && (name[9] == '\0' || name[9] == '.'))
        return GV_FAIL(GV_EINVAL, "%s: point name '%s' is the sweep's own file DIR/sweep.csv "
                                  "(or its temporary file): choose another name", where, name);
    for (size_t i = 0; i < n; i++)
        if (!isalnum((unsigned char)name[i]) && !strchr("._+-", name[i]))
            return GV_FAIL(GV_EINVAL, "%s: point name '%s': only letters, digits and ._+- "
                                      "are allowed", where, name);
    return GV_OK;
}

/* Append KEYVALUE (value characters outside [A-Za-z0-9.+-] become '_') to name. */
static void name_append(char *name, size_t cap, const char *key, const char *val)
{
    size_t len = strlen(name);
    if (len && len + 1 < cap) name[len++] = '_';
    for (const char *c = key; *c && len + 1 < cap; c++) name[len++] = *c;
    for (const char *c = val; *c && len + 1 < cap; c++)
        name[len++] = (isalnum((unsigned char)*c) || strchr(".+-", *c)) ? *c : '_';
    name[len] = '\0';
}

/* Expand a name template: {key} becomes the point's value of key (characters outside
 * [A-Za-z0-9.+-] as '_'; {A} of a point given x is the amplitude it runs, x / f); other
 * characters are kept. */
static int expand_name(const char *tmpl, const gv_scene *sc, const char *path, char *out,
                       size_t cap)
{
    size_t len = 0;
    out[0] = '\0';
    for (const char *c = tmpl; *c;) {
        if (*c != '{') {
            if (len + 1 < cap) out[len++] = *c;
            out[len] = '\0';
            c++;
            continue;
        }
        const char *close = strchr(c, '}');
        char key[64];
        size_t kl = close ? (size_t)(close - c - 1) : 0;
        if (!close || kl == 0 || kl >= sizeof key)
            return GV_FAIL(GV_EINVAL, "%s: name template '%s': unbalanced or empty {}", path,
                           tmpl);
        memcpy(key, c + 1, kl);
        key[kl] = '\0';
        int i = gv_scene_find(sc, key);
        const char *v = i >= 0 ? gv_scene_value(sc, (size_t)i) : NULL;
        char derived[40];
        if (v && !strcmp(gv_scene_key(sc, (size_t)i)->name, "A") && gv_scene_has(sc, "x") &&
            !gv_scene_is_user_set(sc, "A")) { /* the amplitude the run uses: A = x / f */
            snprintf(derived, sizeof derived, "%.10g",
                     gv_scene_real(sc, "x") / gv_scene_real(sc, "f"));
            v = derived;
        }
        if (!v)
            return GV_FAIL(GV_EINVAL, "%s: name template '%s': '%s' is not a key with a value",
                           path, tmpl, key);
        for (const char *q = v; *q && len + 1 < cap; q++)
            out[len++] = (isalnum((unsigned char)*q) || strchr(".+-", *q)) ? *q : '_';
        out[len] = '\0';
        c = close + 1;
    }
    return GV_OK;
}

/* The text after the first line (the comment). */
static const char *body(const char *t)
{
    const char *nl = strchr(t, '\n');
    return nl ? nl + 1 : "";
}

/* The data line of a summary.csv with its last field (timing) removed, and the header the
 * same way; malloc'd. GV_EIO if the file is not as md writes it. */
static int read_summary_row(const char *path, char **header, char **row)
{
    char *text;
    *header = *row = NULL;
    int rc = read_text(path, "md output ", &text);
    if (rc) return GV_FAIL(GV_EIO, "%s", gv_errmsg());
    char *lines[2] = {NULL, NULL};
    int got = 0;
    for (char *ln = text; ln && got < 2;) {
        char *nl = strchr(ln, '\n');
        if (nl) *nl = '\0';
        if (*ln && *ln != '#') lines[got++] = ln;
        ln = nl ? nl + 1 : NULL;
    }
    if (got < 2) {
        free(text);
        return GV_FAIL(GV_EIO, "'%s': no header and data line", gv_esc(path));
    }
    for (int k = 0; k < 2; k++) {
        char *comma = strrchr(lines[k], ',');
        if (comma) *comma = '\0';
    }
    *header = strdup(lines[0]);
    *row = strdup(lines[1]);
    free(text);
    if (!*header || !*row) {
        free(*header);
        free(*row);
        *header = *row = NULL;
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    return GV_OK;
}

/* Note the sweep.csv row of point i (built in pt) from its summary.csv. */
static int load_row(md_sweep *sw, size_t i, const md_point *pt)
{
    char path[4200], *header, *row;
    snprintf(path, sizeof path, "%s/summary.csv", pt->dir);
    int rc = read_summary_row(path, &header, &row);
    if (rc) return rc;
    size_t need = strlen(pt->name) + strlen(row) + 32;
    char *full = malloc(need);
    if (!full) {
        free(header);
        free(row);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    snprintf(full, need, "%s,%llu,%s", pt->name, (unsigned long long)sw->seeds[i], row);
    free(row);
    free(sw->rows[i]);
    sw->rows[i] = full;
    if (!sw->header) {
        size_t hn = strlen(header) + 16;
        sw->header = malloc(hn);
        if (sw->header) snprintf(sw->header, hn, "name,seed,%s", header);
    }
    free(header);
    return sw->header ? GV_OK : GV_FAIL(GV_ENOMEM, "out of memory");
}

/* Two recorded values of a scene key: equal as numbers (to 1e-12: cJSON and %g round) or as
 * text. */
static int same_value(const char *a, const char *b)
{
    char *ea, *eb;
    double x = strtod(a, &ea), y = strtod(b, &eb);
    if (ea != a && eb != b && !*ea && !*eb) return fabs(x - y) <= 1e-12 * fabs(x);
    return !strcmp(a, b);
}

/* The outputs in `dir` are a run of point pt: they read as one run (gv_mdrun_read: its files
 * agree with each other, values in range), are of its run identity (md_run_identity: the
 * parameters as run) and record the scene pt has, key by key (every key
 * the run set, and every key the point sets, with the same value). A point rerun by hand with
 * another setting, a summary.json of another point or a missing fields.csv is refused,
 * naming the directory and the key. */
static int outputs_of_point(const md_point *pt, const char *dir)
{
    gv_mdrun r;
    int rc = gv_mdrun_read(dir, &r);
    if (rc) return rc;
    for (size_t i = 0; !rc && i < r.nparam; i++) {
        int k = gv_scene_find(pt->scene, r.key[i]);
        const char *v = k >= 0 ? gv_scene_value(pt->scene, (size_t)k) : NULL;
        if (!v || !same_value(v, r.value[i]))
            rc = GV_FAIL(GV_EINVAL, "%s: its outputs record %s = %s, point %s has %s", gv_esc(dir),
                         gv_esc(r.key[i]), gv_esc(r.value[i]), pt->name, v ? gv_esc(v) : "its default");
    }
    for (size_t k = 0; !rc && k < gv_scene_size(pt->scene); k++) {
        if (!gv_scene_user_set_at(pt->scene, k) || !(gv_scene_key(pt->scene, k)->use & GV_USE_MD))
            continue;
        const char *name = gv_scene_key(pt->scene, k)->name;
        size_t i = 0;
        while (i < r.nparam && strcmp(r.key[i], name)) i++;
        if (i == r.nparam)
            rc = GV_FAIL(GV_EINVAL, "%s: point %s sets %s = %s, its outputs do not record it",
                         gv_esc(dir), pt->name, name, gv_esc(gv_scene_value(pt->scene, k)));
    }
    /* last: what the keys do not show (a default of another md version, say) */
    char id[32];
    gv_digest_text(md_run_identity(&pt->p), id);
    if (!rc && strcmp(id, r.identity))
        rc = GV_FAIL(GV_EINVAL, "%s: its outputs are of run %s, point %s is run %s (other "
                                "parameters as run)", gv_esc(dir), r.identity, pt->name, id);
    gv_mdrun_free(&r);
    return rc;
}

/* What DIR/NAME of point i (built in pt, its scene file's text in `text`) already holds
 * (`path`: the sweep file, escaped, for messages): nothing; or its scene, which must be this
 * point's, its checkpoints (files that can be read: gv_check_input_dir), and when complete
 * its summary row (the point is skipped: sw->skip[i] = 1). */
static int existing_point(md_sweep *sw, size_t i, const md_point *pt, const char *text,
                          const char *path)
{
    char path2[4200];
    struct stat st;
    if (stat(pt->dir, &st) != 0) return GV_OK;
    if (!S_ISDIR(st.st_mode))
        return GV_FAIL(GV_EINVAL, "%s: exists and is not a directory", gv_esc(pt->dir));
    snprintf(path2, sizeof path2, "%s/scene", pt->dir);
    char *old = NULL;
    if (lstat(path2, &st) != 0) {
        snprintf(path2, sizeof path2, "%s/summary.json", pt->dir);
        if (stat(path2, &st) == 0)
            return GV_FAIL(GV_EINVAL, "%s: has outputs but no scene file: not a point of this "
                                      "sweep (use another -o DIR)", gv_esc(pt->dir));
        return GV_OK;
    }
    int rc = read_text(path2, "scene file ", &old);
    if (rc) return rc;
    int same = !strcmp(body(old), body(text));
    free(old);
    if (!same)
        return GV_FAIL(GV_EINVAL,
                       "%s/scene differs from point %s of %s (the sweep file changed since %s "
                       "was written?): use another -o DIR, or remove %s",
                       gv_esc(pt->dir), pt->name, path, gv_esc(sw->dir), gv_esc(pt->dir));
    snprintf(path2, sizeof path2, "%s/checkpoint", pt->dir);
    rc = gv_check_input_dir(path2, "checkpoint file ");
    if (rc) return rc;
    snprintf(path2, sizeof path2, "%s/summary.json", pt->dir);
    if (stat(path2, &st) != 0) return GV_OK;
    rc = outputs_of_point(pt, pt->dir);
    if (!rc) rc = load_row(sw, i, pt);
    if (rc) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", gv_errmsg());
        return GV_FAIL(GV_EINVAL, "%s: complete but unreadable: %s (remove it to redo the point)",
                       gv_esc(pt->dir), msg);
    }
    sw->skip[i] = 1;
    sw->nskipped++;
    return GV_OK;
}

/* The parsed sweep file: what every point is built from (build_point), so that a grid of a
 * million points is validated and listed one point at a time, never held whole. */
struct md_sweep_spec {
    entries keys, cols; /* single values and axes; the [points] columns */
    size_t nrows;       /* rows of [points] (0: none) */
    char *tmpl;         /* the name template, or NULL */
    int name_col;       /* the column `name`, or -1 */
    char path[4000];    /* the sweep file, escaped, for messages and origins */
    const gv_key *schema_keys;
    size_t nkeys;
};

static void spec_free(struct md_sweep_spec *sp)
{
    if (!sp) return;
    entries_free(&sp->keys);
    entries_free(&sp->cols);
    free(sp->tmpl);
    free(sp);
}

/* The scene keys of point i: the axis values (mixed radix, the last axis fastest) and the
 * row's columns, with the automatic name (KEYVALUE_...) in name[MAX_NAME + 8]. */
static int point_keys(const struct md_sweep_spec *sp, size_t i, gv_scene *sc, char *name,
                      size_t *row)
{
    char where[4200];
    size_t rest = i / (sp->nrows ? sp->nrows : 1);
    *row = sp->nrows ? i % sp->nrows : 0;
    int rc = GV_OK;
    name[0] = '\0';
    size_t pick[64], nk = sp->keys.n;
    size_t *pk = nk <= 64 ? pick : malloc(nk * sizeof *pk);
    if (!pk) return GV_FAIL(GV_ENOMEM, "out of memory");
    for (size_t k = nk; k-- > 0;) {
        pk[k] = rest % sp->keys.e[k].nval;
        rest /= sp->keys.e[k].nval;
    }
    for (size_t k = 0; !rc && k < nk; k++) {
        const entry *e = &sp->keys.e[k];
        snprintf(where, sizeof where, "%s:%d", sp->path, e->line);
        rc = gv_scene_set(sc, e->key, e->val[pk[k]], where);
        if (e->nval > 1) name_append(name, MAX_NAME + 8, e->key, e->val[pk[k]]);
    }
    if (pk != pick) free(pk);
    for (size_t c = 0; !rc && c < sp->cols.n; c++) {
        if ((int)c == sp->name_col) continue;
        snprintf(where, sizeof where, "%s [points] row %zu", sp->path, *row + 1);
        rc = gv_scene_set(sc, sp->cols.e[c].key, sp->cols.e[c].val[*row], where);
        if (sp->name_col < 0) name_append(name, MAX_NAME + 8, sp->cols.e[c].key, sp->cols.e[c].val[*row]);
    }
    return rc;
}

/* The name of point i (name[MAX_NAME + 8]: the automatic name on entry): the template, or the
 * name column (with the axis part), or the automatic name, or "point"; checked. */
static int point_name(const struct md_sweep_spec *sp, size_t i, size_t row, const gv_scene *sc,
                      char *name)
{
    char where[4200];
    if (sp->tmpl) {
        if (sp->name_col >= 0)
            return GV_FAIL(GV_EINVAL, "%s: a name template and a name column: give one", sp->path);
        int rc = expand_name(sp->tmpl, sc, sp->path, name, MAX_NAME + 8);
        if (rc) return rc;
    } else if (sp->name_col >= 0) {
        char both[2 * MAX_NAME + 16] = "";
        /* with axes as well, the axis part keeps the names of a row's points apart */
        snprintf(both, sizeof both, "%s%s%s", sp->cols.e[sp->name_col].val[row],
                 sp->keys.n && name[0] ? "_" : "", name);
        size_t bl = strlen(both);
        if (bl > MAX_NAME)
            return GV_FAIL(GV_EINVAL, "%s [points] row %zu: name '%s' too long", sp->path,
                           row + 1, both);
        memcpy(name, both, bl + 1); /* bl <= MAX_NAME < MAX_NAME + 8 */
    } else if (!name[0]) {
        snprintf(name, MAX_NAME + 8, "point");
    }
    snprintf(where, sizeof where, "%s (point %zu)", sp->path, i);
    return check_name(name, where);
}

/* Free what build_point put into pt (its scene, name and dir) and zero it. */
static void point_clear(md_point *pt)
{
    gv_scene_free(pt->scene);
    free(pt->name);
    free(pt->dir);
    memset(pt, 0, sizeof *pt);
}

/* The text of DIR/NAME/scene of point i, built in pt (malloc'd). */
static int point_text(const md_point *pt, size_t i, char **text)
{
    char comment[600];
    snprintf(comment, sizeof comment, "point %s (index %zu) of an md sweep; md run SCENE reruns it",
             pt->name, i);
    *text = md_scene_text(pt->scene, comment);
    return *text ? GV_OK : GV_FAIL(GV_ENOMEM, "out of memory");
}

/* Build point i of the sweep into pt (zeroed first): its scene with the per-point seed
 * (md_point_seed), validated parameters, name and directory; with `text`, also the text of
 * its DIR/NAME/scene file (malloc'd). On failure pt holds nothing. */
static int build_point(const md_sweep *sw, size_t i, md_point *pt, char **text)
{
    const struct md_sweep_spec *sp = sw->spec;
    memset(pt, 0, sizeof *pt);
    if (text) *text = NULL;
    char name[MAX_NAME + 8];
    size_t row;
    gv_scene *sc = gv_scene_alloc(sp->schema_keys, sp->nkeys);
    if (!sc) return GV_FAIL(GV_ENOMEM, "out of memory");
    pt->scene = sc;
    int rc = point_keys(sp, i, sc, name, &row);
    if (!rc) rc = point_name(sp, i, row, sc, name);
    uint64_t seed = rc ? 0 : md_point_seed((uint64_t)gv_scene_int(sc, "seed"), (long)i);
    char seedtxt[32];
    snprintf(seedtxt, sizeof seedtxt, "%llu", (unsigned long long)seed);
    if (!rc) rc = gv_scene_set(sc, "seed", seedtxt, "md sweep: md_point_seed(seed, index)");
    if (!rc && (rc = md_params_from_scene(sc, &pt->p)) != GV_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", gv_errmsg());
        rc = GV_FAIL(rc, "%s, point %s: %s", sp->path, name, msg);
    }
    size_t dn = strlen(sw->dir) + strlen(name) + 2;
    if (!rc && (!(pt->name = strdup(name)) || !(pt->dir = malloc(dn))))
        rc = GV_FAIL(GV_ENOMEM, "out of memory");
    if (!rc) snprintf(pt->dir, dn, "%s/%s", sw->dir, name);
    if (!rc && text) rc = point_text(pt, i, text);
    if (rc) point_clear(pt);
    return rc;
}

/* A point's name hashed, with its index: the names are checked unique by sorting these. */
typedef struct {
    uint64_t h;
    size_t i;
} name_hash;

static int cmp_name_hash(const void *a, const void *b)
{
    const name_hash *x = a, *y = b;
    return x->h < y->h ? -1 : x->h > y->h ? 1 : x->i < y->i ? -1 : x->i > y->i;
}

/* The names of the points are unique (a [points] table may repeat one): equal hashes are
 * told apart by building both points again. */
static int unique_names(md_sweep *sw, name_hash *nh)
{
    qsort(nh, sw->npoints, sizeof *nh, cmp_name_hash);
    int rc = GV_OK;
    for (size_t k = 1; !rc && k < sw->npoints; k++) {
        if (nh[k].h != nh[k - 1].h) continue;
        md_point a, b;
        rc = build_point(sw, nh[k - 1].i, &a, NULL);
        if (rc) return rc;
        rc = build_point(sw, nh[k].i, &b, NULL);
        if (!rc && !strcmp(a.name, b.name))
            rc = GV_FAIL(GV_EINVAL, "%s: two points are named '%s' (give each row its own name)",
                         sw->spec->path, a.name);
        point_clear(&a);
        point_clear(&b);
    }
    return rc;
}

/* The number of points: the product of the axes, times the rows (at most MAX_POINTS). */
static int count_points(const struct md_sweep_spec *sp, size_t *total)
{
    *total = sp->nrows ? sp->nrows : 1;
    for (size_t k = 0; k < sp->keys.n; k++) {
        if (sp->keys.e[k].nval > 1 && *total > MAX_POINTS / sp->keys.e[k].nval)
            return GV_FAIL(GV_EINVAL, "%s: more than %d points", sp->path, MAX_POINTS);
        *total *= sp->keys.e[k].nval;
    }
    return GV_OK;
}

/* -o DIR: a directory (or nothing yet) that can be written. */
static int check_outdir(const char *dir)
{
    if (!*dir || strlen(dir) > 3000)
        return GV_FAIL(GV_EINVAL, "-o '%s': empty or too long", gv_esc(dir));
    char probe[4200];
    snprintf(probe, sizeof probe, "%s/sweep.csv", dir);
    struct stat st;
    if (stat(dir, &st) == 0 && !S_ISDIR(st.st_mode))
        return GV_FAIL(GV_EINVAL, "-o %s: exists and is not a directory", gv_esc(dir));
    return stat(dir, &st) == 0 ? gv_check_output_path(probe, "-o") : gv_check_output_path(dir, "-o");
}

/* Every point built once, validated, its name hashed, and what DIR already holds of it
 * looked at (existing_point), one point at a time. */
static int check_points(md_sweep *sw)
{
    name_hash *nh = malloc((sw->npoints ? sw->npoints : 1) * sizeof *nh);
    if (!nh) return GV_FAIL(GV_ENOMEM, "out of memory for %zu points", sw->npoints);
    int rc = GV_OK;
    for (size_t i = 0; !rc && i < sw->npoints; i++) {
        md_point pt;
        char *text = NULL;
        struct stat st;
        rc = build_point(sw, i, &pt, NULL);
        if (rc) break;
        nh[i].h = gv_fnv1a64(pt.name, strlen(pt.name), GV_FNV1A64_INIT);
        nh[i].i = i;
        sw->seeds[i] = pt.p.seed;
        if (stat(pt.dir, &st) == 0) { /* only then is the scene text needed */
            rc = point_text(&pt, i, &text);
            if (!rc) rc = existing_point(sw, i, &pt, text, sw->spec->path);
            free(text);
        }
        point_clear(&pt);
    }
    if (!rc) rc = unique_names(sw, nh);
    free(nh);
    return rc;
}

/* See md_sweep.h. The sweep file is read from `file`; messages and the origins of the values
 * name it escaped (gv_escape). */
int md_sweep_load(md_sweep *sw, const char *file, const char *dir)
{
    memset(sw, 0, sizeof *sw);
    struct md_sweep_spec *sp = calloc(1, sizeof *sp);
    if (!sp) return GV_FAIL(GV_ENOMEM, "out of memory");
    sw->spec = sp;
    gv_escape(file, sp->path, sizeof sp->path);
    sp->name_col = -1;
    sp->schema_keys = md_scene_keys(&sp->nkeys);
    gv_scene *schema = gv_scene_alloc(sp->schema_keys, sp->nkeys);
    char *text = NULL;
    int rc = schema ? GV_OK : GV_FAIL(GV_ENOMEM, "out of memory");
    if (!rc) rc = read_text(file, "sweep file ", &text);
    if (!rc) rc = parse(text, sp->path, schema, &sp->keys, &sp->cols, &sp->nrows, &sp->tmpl);
    free(text);
    gv_scene_free(schema);
    for (size_t c = 0; c < sp->cols.n; c++)
        if (!strcmp(sp->cols.e[c].key, "name")) sp->name_col = (int)c;
    if (!rc) rc = count_points(sp, &sw->npoints);
    if (!rc) rc = check_outdir(dir);
    if (!rc) {
        size_t n = sw->npoints;
        sw->dir = strdup(dir);
        sw->seeds = calloc(n, sizeof *sw->seeds);
        sw->rows = calloc(n, sizeof *sw->rows);
        sw->skip = calloc(n, 1);
        if (!sw->dir || !sw->seeds || !sw->rows || !sw->skip)
            rc = GV_FAIL(GV_ENOMEM, "out of memory for %zu points", n);
    }
    if (!rc) rc = check_points(sw);
    if (rc) md_sweep_free(sw);
    return rc;
}

/* See md_sweep.h. */
int md_sweep_get(const md_sweep *sw, size_t i, md_point *pt, char **text)
{
    return build_point(sw, i, pt, text);
}

/* See md_sweep.h. */
void md_sweep_put(md_point *pt, char *text)
{
    point_clear(pt);
    free(text);
}

/* See md_sweep.h. */
int md_sweep_materialize(md_sweep *sw)
{
    if (sw->points) return GV_OK;
    sw->points = calloc(sw->npoints ? sw->npoints : 1, sizeof *sw->points);
    sw->scene_text = calloc(sw->npoints ? sw->npoints : 1, sizeof *sw->scene_text);
    if (!sw->points || !sw->scene_text)
        return GV_FAIL(GV_ENOMEM, "out of memory for %zu points", sw->npoints);
    for (size_t i = 0; i < sw->npoints; i++) {
        int rc = build_point(sw, i, &sw->points[i], &sw->scene_text[i]);
        if (rc) return rc;
        sw->points[i].skip = sw->skip[i];
    }
    return GV_OK;
}

/* See md_sweep.h. */
void md_sweep_free(md_sweep *sw)
{
    if (sw->scene_text)
        for (size_t i = 0; i < sw->npoints; i++) free(sw->scene_text[i]);
    if (sw->rows)
        for (size_t i = 0; i < sw->npoints; i++) free(sw->rows[i]);
    free(sw->scene_text);
    if (sw->lock_fd)
        for (size_t i = 0; i < sw->npoints; i++)
            md_unlock_dir(sw->points[i].dir, &sw->lock_fd[i]); /* locks: materialized */
    free(sw->lock_fd);
    free(sw->rows);
    free(sw->seeds);
    free(sw->skip);
    free(sw->header);
    free(sw->dir);
    spec_free(sw->spec);
    /* the points array may hold fewer initialised entries than npoints after a failure:
     * calloc made the rest zero, which md_batch_free_points accepts */
    md_batch_free_points(sw->points, sw->points ? sw->npoints : 0);
    memset(sw, 0, sizeof *sw);
}

/* The files of a complete point, in the order they are copied: summary.json last, since it
 * marks the point complete. All but fields.csv, summary.csv and summary.json are optional
 * (outputs of md before 0.2 lack fields_plate.csv, before 0.4 the phase-resolved tables;
 * fields_species.csv exists only with species_classes > 1, dump.xyz with dump_every > 0). */
static const char *const point_files[] = {"fields.csv",       "fields_plate.csv", "summary.csv",
                                          "fields_phase.csv", "phase.csv",
                                          "fields_species.csv", "dump.xyz", "summary.json"};
#define POINT_REQUIRED(k) ((k) == 0 || (k) == 2 || (k) == 7)

/* The files FROM/NAME/FILE of a point to reuse that exist must be regular files (not a
 * FIFO, a device: gv_check_input_file), checked before any is read or copied. */
static int check_reusable(const char *from, const char *name)
{
    for (size_t k = 0; k < sizeof point_files / sizeof point_files[0]; k++) {
        char src[4200];
        struct stat st;
        snprintf(src, sizeof src, "%s/%s/%s", from, name, point_files[k]);
        int rc = lstat(src, &st) == 0 ? gv_check_input_file(src, "reused md output ") : GV_OK;
        if (rc) return rc;
    }
    return GV_OK;
}

/* Copy the complete point pt (its scene file's text `text`) from FROM/NAME into DIR/NAME. */
static int copy_point(md_sweep *sw, const md_point *pt, const char *text, const char *from)
{
    char src[4200], dst[4200];
    struct stat st;
    int rc = gv_mkdir(sw->dir);
    if (!rc) rc = gv_mkdir(pt->dir);
    snprintf(dst, sizeof dst, "%s/scene", pt->dir);
    if (!rc) rc = gv_write_text_atomic(dst, text);
    for (size_t k = 0; !rc && k < sizeof point_files / sizeof point_files[0]; k++) {
        char *t = NULL;
        snprintf(src, sizeof src, "%s/%s/%s", from, pt->name, point_files[k]);
        if (!POINT_REQUIRED(k) && stat(src, &st) != 0) continue;
        snprintf(dst, sizeof dst, "%s/%s", pt->dir, point_files[k]);
        rc = gv_read_file(src, "reused md output ", (size_t)1 << 30, 1, &t, NULL);
        if (!rc) rc = gv_write_text_atomic(dst, t);
        free(t);
    }
    return rc;
}

/* Point i (built in pt, scene text `text`) is complete in FROM with the same scene: 1; not
 * there or of another scene: 0; a file there that cannot be trusted: the error (< 0 never:
 * GV_* codes are positive). */
static int reusable(const md_point *pt, const char *text, const char *from, int *yes)
{
    char src[4200];
    struct stat st;
    *yes = 0;
    snprintf(src, sizeof src, "%s/%s/summary.json", from, pt->name);
    if (stat(src, &st) != 0) return GV_OK;
    snprintf(src, sizeof src, "%s/%s/scene", from, pt->name);
    if (lstat(src, &st) != 0) return GV_OK;
    int rc = gv_check_input_file(src, "reused scene file ");
    if (rc) return rc;
    char *old = NULL;
    if (read_text(src, "reused scene file ", &old) != GV_OK) return GV_OK;
    int same = !strcmp(body(old), body(text));
    free(old);
    if (!same) return GV_OK; /* another scene: the point runs */
    rc = check_reusable(from, pt->name);
    if (!rc) {
        snprintf(src, sizeof src, "%s/%s", from, pt->name);
        rc = outputs_of_point(pt, src);
    }
    *yes = !rc;
    return rc;
}

/* See md_sweep.h. A scene or output of `from` that is not a regular file is an error. The
 * points are built one at a time (the sweep need not be materialized). */
int md_sweep_reuse(md_sweep *sw, const char *from, int dry, size_t *nreused)
{
    *nreused = 0;
    int rc = GV_OK;
    for (size_t i = 0; !rc && i < sw->npoints; i++) {
        if (sw->skip[i]) continue;
        md_point pt;
        char *text = NULL;
        int yes = 0;
        rc = build_point(sw, i, &pt, &text);
        if (rc) break;
        rc = reusable(&pt, text, from, &yes);
        if (!rc && yes) {
            (*nreused)++;
            if (!dry) rc = copy_point(sw, &pt, text, from);
            if (!dry && !rc) rc = load_row(sw, i, &pt);
            if (!dry && !rc) {
                sw->skip[i] = 1;
                sw->nskipped++;
                if (sw->points) sw->points[i].skip = 1;
            }
        }
        md_sweep_put(&pt, text);
    }
    return rc;
}

/* See md_sweep.h. */
int md_sweep_prepare(md_sweep *sw)
{
    int rc = gv_mkdir(sw->dir);
    if (!rc && !sw->lock_fd) {
        sw->lock_fd = malloc((sw->npoints ? sw->npoints : 1) * sizeof *sw->lock_fd);
        if (!sw->lock_fd) return GV_FAIL(GV_ENOMEM, "out of memory");
        for (size_t i = 0; i < sw->npoints; i++) sw->lock_fd[i] = -1;
    }
    for (size_t i = 0; !rc && i < sw->npoints; i++) {
        md_point *pt = &sw->points[i];
        if (pt->skip) continue;
        rc = gv_mkdir(pt->dir);
        if (!rc && sw->lock_fd[i] < 0) rc = md_lock_dir(pt->dir, &sw->lock_fd[i]);
        if (!rc) { /* the point is this process's now: what a killed writer left goes */
            char ck[4200];
            snprintf(ck, sizeof ck, "%s/checkpoint", pt->dir);
            gv_remove_stale_tmp(pt->dir);
            gv_remove_stale_tmp(ck);
        }
        char path[4200];
        snprintf(path, sizeof path, "%s/scene", pt->dir);
        if (!rc) rc = gv_write_text_atomic(path, sw->scene_text[i]);
    }
    return rc;
}

/* See md_sweep.h. */
int md_sweep_write_table(md_sweep *sw)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/.sweep.lock", sw->dir);
    int fd = open(path, O_RDWR | O_CREAT, 0666);
    struct flock fl;
    memset(&fl, 0, sizeof fl);
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    if (fd >= 0)
        while (fcntl(fd, F_SETLKW, &fl) != 0 && errno == EINTR) {
        }
    /* points completed by other processes since the last look */
    for (size_t i = 0; i < sw->npoints; i++) {
        if (sw->rows[i]) continue;
        struct stat st;
        snprintf(path, sizeof path, "%s/summary.json", sw->points[i].dir);
        if (stat(path, &st) == 0) load_row(sw, i, &sw->points[i]);
    }
    int rc = GV_OK;
    snprintf(path, sizeof path, "%s/sweep.csv", sw->dir);
    gv_afile *af = gv_afile_open(path);
    if (!af) rc = GV_EIO;
    if (!rc) {
        FILE *f = gv_afile_stream(af);
        fprintf(f, "# md sweep (gvbox %s, git %s): one row per completed point, in point "
                   "order;\n# provenance of each point in NAME/summary.csv; no timing columns\n",
                gv_project_version(), gv_git_hash());
        if (sw->header) fprintf(f, "%s\n", sw->header);
        for (size_t i = 0; i < sw->npoints; i++)
            if (sw->rows[i]) fprintf(f, "%s\n", sw->rows[i]);
        rc = gv_afile_commit(af);
    }
    if (fd >= 0) {
        fl.l_type = F_UNLCK;
        fcntl(fd, F_SETLK, &fl);
        close(fd);
    }
    return rc;
}

/* See md_sweep.h. */
int md_sweep_point_done(md_batch *b, size_t i)
{
    md_sweep *sw = b->user;
    int rc = load_row(sw, i, &sw->points[i]);
    if (rc) return rc;
    return md_sweep_write_table(sw);
}
