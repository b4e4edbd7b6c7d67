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

/* Parse the sweep text into the single values and axes (`keys`) and the [points] table
 * (`cols`: one entry per column, its values the rows). */
static int parse(char *text, const char *path, const gv_scene *schema, entries *keys,
                 entries *cols, size_t *nrows, char **tmpl)
{
    int in_points = 0, have_header = 0, line = 0;
    *nrows = 0;
    char where[4200];
    for (char *ln = text; ln;) {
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
        if (*s == '[') {
            char *close = strchr(s, ']');
            if (!close || trim(close + 1)[0])
                return GV_FAIL(GV_EINVAL, "%s: malformed section header '%s'", where, s);
            *close = '\0';
            char *name = trim(s + 1);
            if (!strcmp(name, "points")) {
                if (in_points)
                    return GV_FAIL(GV_EINVAL, "%s: a second [points] section", where);
                in_points = 1;
            } else if (in_points) {
                return GV_FAIL(GV_EINVAL, "%s: [%s] after [points]: the points table must "
                                          "come last", where, name);
            }
            continue;
        }
        if (in_points) {
            char **v;
            size_t nv;
            int rc = split(s, where, &v, &nv);
            if (rc) return rc;
            if (!have_header) {
                for (size_t k = 0; k < nv; k++)
                    for (size_t j = 0; !rc && j < k; j++)
                        if (!strcmp(v[j], v[k]))
                            rc = GV_FAIL(GV_EINVAL, "%s: column '%s' twice", where, v[k]);
                for (size_t k = 0; !rc && k < nv; k++) {
                    if (!rc && strcmp(v[k], "name") && gv_scene_find(schema, v[k]) < 0)
                        rc = GV_FAIL(GV_EINVAL, "%s: unknown key '%s' in the [points] header",
                                     where, v[k]);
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
                if (rc) return rc;
                have_header = 1;
                continue;
            }
            if (nv != cols->n) {
                for (size_t k = 0; k < nv; k++) free(v[k]);
                free(v);
                return GV_FAIL(GV_EINVAL, "%s: %zu values for the %zu columns of [points]",
                               where, nv, cols->n);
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
            (*nrows)++;
            if (*nrows > MAX_POINTS)
                return GV_FAIL(GV_EINVAL, "%s: more than %d points", where, MAX_POINTS);
            continue;
        }
        char *eq = strchr(s, '=');
        if (!eq) return GV_FAIL(GV_EINVAL, "%s: expected 'key = value', got '%s'", where, s);
        *eq = '\0';
        char *key = trim(s), *val = trim(eq + 1);
        if (!strcmp(key, "name")) {
            if (*tmpl) return GV_FAIL(GV_EINVAL, "%s: a second name template", where);
            if (!*val) return GV_FAIL(GV_EINVAL, "%s: empty name template", where);
            *tmpl = strdup(val);
            if (!*tmpl) return GV_FAIL(GV_ENOMEM, "out of memory");
            continue;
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
        int rc = split(val, where, &e->val, &e->nval);
        if (rc) return rc;
    }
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

/* A name made of characters that are safe in a path. */
static int check_name(const char *name, const char *where)
{
    size_t n = strlen(name);
    if (n == 0 || n > MAX_NAME || name[0] == '.' || name[0] == '-')
        return GV_FAIL(GV_EINVAL, "%s: point name '%s': 1 to %d characters, not starting with "
                                  "'.' or '-'", where, name, MAX_NAME);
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

/* Note the sweep.csv row of point i from its summary.csv. */
static int load_row(md_sweep *sw, size_t i)
{
    char path[4200], *header, *row;
    snprintf(path, sizeof path, "%s/summary.csv", sw->points[i].dir);
    int rc = read_summary_row(path, &header, &row);
    if (rc) return rc;
    size_t need = strlen(sw->points[i].name) + strlen(row) + 32;
    char *full = malloc(need);
    if (!full) {
        free(header);
        free(row);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    snprintf(full, need, "%s,%llu,%s", sw->points[i].name, (unsigned long long)sw->seeds[i], row);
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

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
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
 * agree with each other, values in range) and record the scene pt has, key by key (every key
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
    gv_mdrun_free(&r);
    return rc;
}

/* What DIR/NAME of point i already holds (`path`: the sweep file, escaped, for messages):
 * nothing; or its scene, which must be this point's, its checkpoints (files that can be
 * read: gv_check_input_dir), and when complete its summary row (the point is skipped). */
static int existing_point(md_sweep *sw, size_t i, const char *path, const char *dir)
{
    md_point *pt = &sw->points[i];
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
    int same = !strcmp(body(old), body(sw->scene_text[i]));
    free(old);
    if (!same)
        return GV_FAIL(GV_EINVAL,
                       "%s/scene differs from point %s of %s (the sweep file changed since %s "
                       "was written?): use another -o DIR, or remove %s",
                       gv_esc(pt->dir), pt->name, path, gv_esc(dir), gv_esc(pt->dir));
    snprintf(path2, sizeof path2, "%s/checkpoint", pt->dir);
    rc = gv_check_input_dir(path2, "checkpoint file ");
    if (rc) return rc;
    snprintf(path2, sizeof path2, "%s/summary.json", pt->dir);
    if (stat(path2, &st) != 0) return GV_OK;
    rc = outputs_of_point(pt, pt->dir);
    if (!rc) rc = load_row(sw, i);
    if (rc) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", gv_errmsg());
        return GV_FAIL(GV_EINVAL, "%s: complete but unreadable: %s (remove it to redo the point)",
                       gv_esc(pt->dir), msg);
    }
    pt->skip = 1;
    sw->nskipped++;
    return GV_OK;
}

/* See md_sweep.h. The sweep file is read from `file`; messages and the origins of the values
 * name it escaped (gv_escape). */
int md_sweep_load(md_sweep *sw, const char *file, const char *dir)
{
    char path[4000]; /* room for ":LINE" and more in the 4200 bytes of `where` */
    gv_escape(file, path, sizeof path);
    memset(sw, 0, sizeof *sw);
    size_t nkeys;
    const gv_key *schema_keys = md_scene_keys(&nkeys);
    gv_scene *schema = gv_scene_alloc(schema_keys, nkeys);
    entries keys = {0}, cols = {0};
    char *text = NULL, *tmpl = NULL;
    size_t nrows = 0;
    int rc = schema ? GV_OK : GV_ENOMEM;
    if (!rc) rc = read_text(file, "sweep file ", &text);
    if (!rc) rc = parse(text, path, schema, &keys, &cols, &nrows, &tmpl);
    if (rc) goto done;
    /* the number of points: the product of the axes, times the rows */
    size_t total = nrows ? nrows : 1;
    for (size_t k = 0; k < keys.n; k++) {
        if (keys.e[k].nval > 1 && total > MAX_POINTS / keys.e[k].nval) {
            rc = GV_FAIL(GV_EINVAL, "%s: more than %d points", path, MAX_POINTS);
            goto done;
        }
        total *= keys.e[k].nval;
    }
    if (!*dir || strlen(dir) > 3000) {
        rc = GV_FAIL(GV_EINVAL, "-o '%s': empty or too long", gv_esc(dir));
        goto done;
    }
    sw->dir = strdup(dir);
    sw->points = calloc(total, sizeof *sw->points);
    sw->seeds = calloc(total, sizeof *sw->seeds);
    sw->scene_text = calloc(total, sizeof *sw->scene_text);
    sw->rows = calloc(total, sizeof *sw->rows);
    if (!sw->dir || !sw->points || !sw->seeds || !sw->scene_text || !sw->rows) {
        rc = GV_FAIL(GV_ENOMEM, "out of memory for %zu points", total);
        goto done;
    }
    sw->npoints = total;
    int name_col = -1;
    for (size_t c = 0; c < cols.n; c++)
        if (!strcmp(cols.e[c].key, "name")) name_col = (int)c;
    for (size_t i = 0; i < total; i++) {
        md_point *pt = &sw->points[i];
        gv_scene *sc = gv_scene_alloc(schema_keys, nkeys);
        if (!sc) {
            rc = GV_ENOMEM;
            goto done;
        }
        pt->scene = sc;
        char name[MAX_NAME + 8] = "", where[4200];
        size_t rest = i / (nrows ? nrows : 1), row = nrows ? i % nrows : 0;
        /* mixed radix over the axes, the last axis fastest */
        size_t *pick = calloc(keys.n ? keys.n : 1, sizeof *pick);
        if (!pick) {
            rc = GV_FAIL(GV_ENOMEM, "out of memory");
            goto done;
        }
        for (size_t k = keys.n; k-- > 0;) {
            pick[k] = rest % keys.e[k].nval;
            rest /= keys.e[k].nval;
        }
        for (size_t k = 0; !rc && k < keys.n; k++) {
            snprintf(where, sizeof where, "%s:%d", path, keys.e[k].line);
            rc = gv_scene_set(sc, keys.e[k].key, keys.e[k].val[pick[k]], where);
            if (keys.e[k].nval > 1) name_append(name, sizeof name, keys.e[k].key, keys.e[k].val[pick[k]]);
        }
        free(pick);
        for (size_t c = 0; !rc && c < cols.n; c++) {
            if ((int)c == name_col) continue;
            snprintf(where, sizeof where, "%s [points] row %zu", path, row + 1);
            rc = gv_scene_set(sc, cols.e[c].key, cols.e[c].val[row], where);
            if (name_col < 0) name_append(name, sizeof name, cols.e[c].key, cols.e[c].val[row]);
        }
        if (rc) goto done;
        if (tmpl) {
            if (name_col >= 0) {
                rc = GV_FAIL(GV_EINVAL, "%s: a name template and a name column: give one", path);
                goto done;
            }
            rc = expand_name(tmpl, sc, path, name, sizeof name);
            if (rc) goto done;
        } else if (name_col >= 0) {
            char both[2 * MAX_NAME + 16] = "";
            /* with axes as well, the axis part keeps the names of a row's points apart */
            snprintf(both, sizeof both, "%s%s%s", cols.e[name_col].val[row],
                     keys.n && name[0] ? "_" : "", name);
            size_t bl = strlen(both);
            if (bl > MAX_NAME) {
                rc = GV_FAIL(GV_EINVAL, "%s [points] row %zu: name '%s' too long", path,
                             row + 1, both);
                goto done;
            }
            memcpy(name, both, bl + 1); /* bl <= MAX_NAME < sizeof name */
        } else if (!name[0]) {
            snprintf(name, sizeof name, "point");
        }
        snprintf(where, sizeof where, "%s (point %zu)", path, i);
        rc = check_name(name, where);
        if (rc) goto done;
        uint64_t seed = md_point_seed((uint64_t)gv_scene_int(sc, "seed"), (long)i);
        char seedtxt[32];
        snprintf(seedtxt, sizeof seedtxt, "%llu", (unsigned long long)seed);
        rc = gv_scene_set(sc, "seed", seedtxt, "md sweep: md_point_seed(seed, index)");
        if (rc) goto done;
        sw->seeds[i] = seed;
        rc = md_params_from_scene(sc, &pt->p);
        if (rc) {
            char msg[1024];
            snprintf(msg, sizeof msg, "%s", gv_errmsg());
            rc = GV_FAIL(rc, "%s, point %s: %s", path, name, msg);
            goto done;
        }
        pt->name = strdup(name);
        size_t dn = strlen(dir) + strlen(name) + 2;
        pt->dir = malloc(dn);
        if (!pt->name || !pt->dir) {
            rc = GV_FAIL(GV_ENOMEM, "out of memory");
            goto done;
        }
        snprintf(pt->dir, dn, "%s/%s", dir, name);
        char comment[600];
        snprintf(comment, sizeof comment, "point %s (index %zu) of an md sweep; md run SCENE reruns it",
                 name, i);
        sw->scene_text[i] = md_scene_text(sc, comment);
        if (!sw->scene_text[i]) {
            rc = GV_FAIL(GV_ENOMEM, "out of memory");
            goto done;
        }
    }
    /* names are unique (a [points] table may repeat one) */
    {
        char **sorted = malloc(total * sizeof *sorted);
        if (!sorted) {
            rc = GV_FAIL(GV_ENOMEM, "out of memory");
            goto done;
        }
        for (size_t i = 0; i < total; i++) sorted[i] = sw->points[i].name;
        qsort(sorted, total, sizeof *sorted, cmp_str);
        for (size_t i = 1; !rc && i < total; i++)
            if (!strcmp(sorted[i - 1], sorted[i]))
                rc = GV_FAIL(GV_EINVAL, "%s: two points are named '%s' (give each row its own "
                                        "name)", path, sorted[i]);
        free(sorted);
        if (rc) goto done;
    }
    /* the output directory and what is already in it */
    {
        char probe[4200];
        snprintf(probe, sizeof probe, "%s/sweep.csv", dir);
        struct stat st;
        if (stat(dir, &st) == 0 && !S_ISDIR(st.st_mode)) {
            rc = GV_FAIL(GV_EINVAL, "-o %s: exists and is not a directory", gv_esc(dir));
            goto done;
        }
        rc = stat(dir, &st) == 0 ? gv_check_output_path(probe, "-o") : gv_check_output_path(dir, "-o");
        if (rc) goto done;
    }
    for (size_t i = 0; !rc && i < total; i++) rc = existing_point(sw, i, path, dir);
done:
    entries_free(&keys);
    entries_free(&cols);
    free(text);
    free(tmpl);
    gv_scene_free(schema);
    if (rc) md_sweep_free(sw);
    return rc;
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
            if (sw->lock_fd[i] >= 0) close(sw->lock_fd[i]);
    free(sw->lock_fd);
    free(sw->rows);
    free(sw->seeds);
    free(sw->header);
    free(sw->dir);
    /* the points array may hold fewer initialised entries than npoints after a failure:
     * calloc made the rest zero, which md_batch_free_points accepts */
    md_batch_free_points(sw->points, sw->points ? sw->npoints : 0);
    memset(sw, 0, sizeof *sw);
}

/* The files of a complete point, in the order they are copied: summary.json last, since it
 * marks the point complete. fields_plate.csv is optional (outputs of md before 0.2 lack it). */
static const char *const point_files[] = {"fields.csv", "fields_plate.csv", "summary.csv",
                                          "summary.json"};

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

/* See md_sweep.h. A scene or output of `from` that is not a regular file is an error. */
int md_sweep_reuse(md_sweep *sw, const char *from, int dry, size_t *nreused)
{
    *nreused = 0;
    for (size_t i = 0; i < sw->npoints; i++) {
        md_point *pt = &sw->points[i];
        if (pt->skip) continue;
        char src[4200], dst[4200];
        struct stat st;
        snprintf(src, sizeof src, "%s/%s/summary.json", from, pt->name);
        if (stat(src, &st) != 0) continue;
        snprintf(src, sizeof src, "%s/%s/scene", from, pt->name);
        char *old = NULL;
        if (lstat(src, &st) != 0) continue;
        int rc = gv_check_input_file(src, "reused scene file ");
        if (rc) return rc;
        if (read_text(src, "reused scene file ", &old) != GV_OK) continue;
        int same = !strcmp(body(old), body(sw->scene_text[i]));
        free(old);
        if (!same) continue; /* another scene: the point runs */
        rc = check_reusable(from, pt->name);
        if (!rc) {
            snprintf(src, sizeof src, "%s/%s", from, pt->name);
            rc = outputs_of_point(pt, src);
        }
        if (rc) return rc;
        (*nreused)++;
        if (dry) continue;
        rc = gv_mkdir(sw->dir);
        if (!rc) rc = gv_mkdir(pt->dir);
        snprintf(dst, sizeof dst, "%s/scene", pt->dir);
        if (!rc) rc = gv_write_text_atomic(dst, sw->scene_text[i]);
        for (size_t k = 0; !rc && k < sizeof point_files / sizeof point_files[0]; k++) {
            char *text = NULL;
            snprintf(src, sizeof src, "%s/%s/%s", from, pt->name, point_files[k]);
            if (k == 1 && stat(src, &st) != 0) continue;
            snprintf(dst, sizeof dst, "%s/%s", pt->dir, point_files[k]);
            rc = gv_read_file(src, "reused md output ", (size_t)1 << 30, 1, &text, NULL);
            if (!rc) rc = gv_write_text_atomic(dst, text);
            free(text);
        }
        if (!rc) rc = load_row(sw, i);
        if (rc) return rc;
        pt->skip = 1;
        sw->nskipped++;
    }
    return GV_OK;
}

/* See md_sweep.h. */
/* The exclusive lock on DIR/.lock of a point directory, or GV_EINVAL when another process
 * holds it (a lock is the process's: the threads of this one share it). */
static int lock_point(const char *dir, int *fd)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/.lock", dir);
    *fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (*fd < 0) return GV_FAIL(GV_EIO, "cannot create %s: %s", gv_esc(path), strerror(errno));
    struct flock fl;
    memset(&fl, 0, sizeof fl);
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    if (fcntl(*fd, F_SETLK, &fl) == 0) return GV_OK;
    close(*fd);
    *fd = -1;
    return GV_FAIL(GV_EINVAL, "%s: another md process is writing this point (it holds %s): "
                              "wait for it to finish, or use another -o DIR",
                   gv_esc(dir), gv_esc(path));
}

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
        if (!rc && sw->lock_fd[i] < 0) rc = lock_point(pt->dir, &sw->lock_fd[i]);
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
        if (stat(path, &st) == 0) load_row(sw, i);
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
    int rc = load_row(sw, i);
    if (rc) return rc;
    return md_sweep_write_table(sw);
}
