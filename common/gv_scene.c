/* gv_scene.c: schema-driven scene parameters (see gv_scene.h). */
#include "gv_scene.h"
#include "gv_error.h"
#include "gv_output.h"
#include "gv_util.h"

#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct gv_scene {
    const gv_key *keys;
    size_t n;
    char **value;  /* text of each value, NULL if unset */
    char **origin; /* where it came from */
    double *num;   /* parsed number for REAL and INT */
    int *user;     /* set by file or command line */
    int *read;     /* asked for by the program (mutable through the const getters) */
    int *line;     /* line of the text being loaded that set the key (0: not set by it) */
    char *warn;    /* warnings of the loads so far, one per line; NULL if none */
};

/* Append a warning line to sc->warn (silently dropped if out of memory). */
static void add_warning(gv_scene *sc, const char *msg)
{
    size_t old = sc->warn ? strlen(sc->warn) : 0, len = strlen(msg);
    char *w = realloc(sc->warn, old + len + 2);
    if (!w) return;
    memcpy(w + old, msg, len);
    w[old + len] = '\n';
    w[old + len + 1] = '\0';
    sc->warn = w;
}

const char *gv_scene_warnings(const gv_scene *sc)
{
    return sc->warn;
}

/* strdup() is POSIX, not C11: a malloc'd copy of s, or NULL. */
static char *dup_str(const char *s)
{
    size_t len = strlen(s) + 1;
    char *p = malloc(len);
    if (p) memcpy(p, s, len);
    return p;
}

/* Compare key names with '-' and '_' treated as equal. */
static int key_eq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        char ca = *a == '-' ? '_' : *a, cb = *b == '-' ? '_' : *b;
        if (ca != cb) return 0;
    }
    return *a == *b;
}

int gv_scene_find(const gv_scene *sc, const char *key)
{
    for (size_t i = 0; i < sc->n; i++)
        if (key_eq(sc->keys[i].name, key)) return (int)i;
    return -1;
}

/* Describe the allowed values of key k into buf. */
static void describe_range(const gv_key *k, char *buf, size_t len)
{
    if (k->type == GV_KEY_CHOICE) {
        snprintf(buf, len, "one of %s", k->choices);
    } else if (k->type == GV_KEY_STRING) {
        snprintf(buf, len, "any text");
    } else if (k->type == GV_KEY_INT) { /* integer bounds in full (up to 2^53) */
        snprintf(buf, len, "an integer in %c%.0f, %.0f%c", (k->flags & GV_LO_OPEN) ? '(' : '[',
                 k->lo, k->hi, (k->flags & GV_HI_OPEN) ? ')' : ']');
    } else {
        snprintf(buf, len, "a number in %c%.6g, %.6g%c", (k->flags & GV_LO_OPEN) ? '(' : '[', k->lo,
                 k->hi, (k->flags & GV_HI_OPEN) ? ')' : ']');
    }
}

/* Is `v` one of the '|'-separated choices? */
static int in_choices(const char *choices, const char *v)
{
    size_t vl = strlen(v);
    const char *p = choices;
    while (*p) {
        const char *bar = strchr(p, '|');
        size_t l = bar ? (size_t)(bar - p) : strlen(p);
        if (l == vl && strncmp(p, v, l) == 0) return 1;
        if (!bar) break;
        p = bar + 1;
    }
    return 0;
}

/* describe_range into buf, returned. */
static const char *range_of(const gv_key *k, char *buf, size_t len)
{
    describe_range(k, buf, len);
    return buf;
}

/* Parse and range-check `text` for key k; store the number in *out. */
static int check_value(const gv_key *k, const char *text, const char *origin, double *out)
{
    char range[160]; /* described only for a message: formatting it costs more than the check */
    if (k->type == GV_KEY_STRING) {
        *out = 0;
        return GV_OK;
    }
    if (k->type == GV_KEY_CHOICE) {
        if (!in_choices(k->choices, text))
            return GV_FAIL(GV_EINVAL, "%s: %s = '%s' is not allowed: expected %s", origin, k->name,
                           text, range_of(k, range, sizeof range));
        *out = 0;
        return GV_OK;
    }
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0')
        return GV_FAIL(GV_EINVAL, "%s: %s = '%s' is not a number: expected %s", origin, k->name,
                       text, range_of(k, range, sizeof range));
    if (errno == ERANGE && fabs(v) < 1) /* underflow: 0 or a subnormal */
        return GV_FAIL(GV_EINVAL,
                       "%s: %s = '%s' is below the smallest normal number (%g): expected %s",
                       origin, k->name, text, DBL_MIN, range_of(k, range, sizeof range));
    if (errno == ERANGE || !isfinite(v))
        return GV_FAIL(GV_EINVAL, "%s: %s = '%s' is not a finite number: expected %s", origin,
                       k->name, text, range_of(k, range, sizeof range));
    if (k->type == GV_KEY_INT && fabs(v) > 9007199254740992.0)
        return GV_FAIL(GV_EINVAL,
                       "%s: %s = '%s' is beyond 2^53, where doubles no longer hold every integer: "
                       "expected %s",
                       origin, k->name, text, range_of(k, range, sizeof range));
    if (k->type == GV_KEY_INT && v != floor(v))
        return GV_FAIL(GV_EINVAL, "%s: %s = '%s' is not an integer: expected %s", origin, k->name,
                       text, range_of(k, range, sizeof range));
    int lo_bad = (k->flags & GV_LO_OPEN) ? !(v > k->lo) : !(v >= k->lo);
    int hi_bad = (k->flags & GV_HI_OPEN) ? !(v < k->hi) : !(v <= k->hi);
    if (lo_bad || hi_bad)
        return GV_FAIL(GV_EINVAL, "%s: %s = %s is out of range: expected %s", origin, k->name, text,
                       range_of(k, range, sizeof range));
    *out = v;
    return GV_OK;
}

/* Validate value for key i and store it with its origin; the old value stays on error. */
static int store(gv_scene *sc, size_t i, const char *value, const char *origin, int user)
{
    double num = 0;
    int rc = check_value(&sc->keys[i], value, origin, &num);
    if (rc) return rc;
    char *v = dup_str(value), *o = dup_str(origin);
    if (!v || !o) {
        free(v);
        free(o);
        return GV_FAIL(GV_ENOMEM, "out of memory storing scene key %s", sc->keys[i].name);
    }
    free(sc->value[i]);
    free(sc->origin[i]);
    sc->value[i] = v;
    sc->origin[i] = o;
    sc->num[i] = num;
    sc->user[i] = user;
    return GV_OK;
}

gv_scene *gv_scene_alloc(const gv_key *keys, size_t nkeys)
{
    gv_scene *sc = calloc(1, sizeof *sc);
    if (!sc) goto nomem;
    sc->keys = keys;
    sc->n = nkeys;
    sc->value = calloc(nkeys, sizeof *sc->value);
    sc->origin = calloc(nkeys, sizeof *sc->origin);
    sc->num = calloc(nkeys, sizeof *sc->num);
    sc->user = calloc(nkeys, sizeof *sc->user);
    sc->read = calloc(nkeys, sizeof *sc->read);
    sc->line = calloc(nkeys, sizeof *sc->line);
    if (!sc->value || !sc->origin || !sc->num || !sc->user || !sc->read || !sc->line) goto nomem;
    for (size_t i = 0; i < nkeys; i++) {
        if (!keys[i].def) {
            if (!(keys[i].flags & GV_OPTIONAL)) {
                GV_FAIL(GV_EINTERNAL, "schema key %s has no default", keys[i].name);
                gv_scene_free(sc);
                return NULL;
            }
            continue;
        }
        if (store(sc, i, keys[i].def, "default", 0)) {
            gv_scene_free(sc);
            return NULL;
        }
    }
    return sc;
nomem:
    GV_FAIL(GV_ENOMEM, "out of memory allocating a scene");
    gv_scene_free(sc);
    return NULL;
}

gv_scene *gv_scene_dup(const gv_scene *src)
{
    gv_scene *sc = gv_scene_alloc(src->keys, src->n);
    for (size_t i = 0; sc && i < src->n; i++) {
        if (!src->value[i]) { /* an optional key unset in src */
            free(sc->value[i]);
            free(sc->origin[i]);
            sc->value[i] = sc->origin[i] = NULL;
        } else if (store(sc, i, src->value[i], src->origin[i], src->user[i])) {
            gv_scene_free(sc);
            return NULL;
        }
    }
    return sc;
}

void gv_scene_free(gv_scene *sc)
{
    if (!sc) return;
    for (size_t i = 0; sc->value && i < sc->n; i++) free(sc->value[i]);
    for (size_t i = 0; sc->origin && i < sc->n; i++) free(sc->origin[i]);
    free(sc->value);
    free(sc->origin);
    free(sc->num);
    free(sc->user);
    free(sc->read);
    free(sc->line);
    free(sc->warn);
    free(sc);
}

int gv_scene_set(gv_scene *sc, const char *key, const char *value, const char *origin)
{
    int i = gv_scene_find(sc, key);
    if (i < 0) return GV_FAIL(GV_EINVAL, "%s: unknown key '%s'", origin, key);
    return store(sc, (size_t)i, value, origin, 1);
}

int gv_scene_unset(gv_scene *sc, const char *key)
{
    int i = gv_scene_find(sc, key);
    if (i < 0) return GV_FAIL(GV_EINVAL, "unknown key '%s'", key);
    if (!(sc->keys[i].flags & GV_OPTIONAL))
        return GV_FAIL(GV_EINVAL, "key '%s' cannot be unset", key);
    free(sc->value[i]);
    free(sc->origin[i]);
    sc->value[i] = NULL;
    sc->origin[i] = NULL;
    sc->user[i] = 0;
    return GV_OK;
}

int gv_scene_reset(gv_scene *sc, const char *key)
{
    int i = gv_scene_find(sc, key);
    if (i < 0) return GV_FAIL(GV_EINVAL, "unknown key '%s'", key);
    if (!sc->keys[i].def) return gv_scene_unset(sc, key);
    int rc = store(sc, (size_t)i, sc->keys[i].def, "default", 0);
    return rc;
}

int gv_scene_set_kv(gv_scene *sc, const char *kv, const char *origin)
{
    const char *eq = strchr(kv, '=');
    if (!eq || eq == kv)
        return GV_FAIL(GV_EINVAL, "%s: '%s' is not of the form key=value", origin, kv);
    size_t kl = (size_t)(eq - kv);
    char key[128];
    if (kl >= sizeof key) return GV_FAIL(GV_EINVAL, "%s: key too long in '%s'", origin, kv);
    memcpy(key, kv, kl);
    key[kl] = '\0';
    return gv_scene_set(sc, key, eq + 1, origin);
}

/* Trim leading and trailing white space in place; returns the start. */
static char *trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = '\0';
    return s;
}

int gv_scene_load_text(gv_scene *sc, const char *text, const char *origin)
{
    char *copy = dup_str(text);
    if (!copy) return GV_FAIL(GV_ENOMEM, "out of memory reading %s", origin);
    int rc = GV_OK, lineno = 0, nset = 0;
    /* split by hand: strtok would skip empty lines and lose the line numbers */
    char *p = copy;
    while (p && *p != '\0' && rc == GV_OK) {
        char *nl = strchr(p, '\n');
        if (nl) *nl = '\0';
        lineno++;
        char *line = p;
        p = nl ? nl + 1 : NULL;
        for (char *c = line; *c; c++)
            if (*c == '#' || *c == ';') {
                *c = '\0';
                break;
            }
        line = trim(line);
        if (*line == '\0') continue;
        char where[512];
        snprintf(where, sizeof where, "%s:%d", origin, lineno);
        if (*line == '[') {
            if (line[strlen(line) - 1] != ']')
                rc = GV_FAIL(GV_EINVAL, "%s: malformed section header '%s'", where, line);
            continue;
        }
        char *eq = strchr(line, '=');
        if (!eq) {
            rc = GV_FAIL(GV_EINVAL, "%s: expected 'key = value', found '%s'", where, line);
            break;
        }
        *eq = '\0';
        char *key = trim(line), *val = trim(eq + 1);
        if (*key == '\0') {
            rc = GV_FAIL(GV_EINVAL, "%s: missing key before '='", where);
            break;
        }
        if (*val == '\0') {
            rc = GV_FAIL(GV_EINVAL, "%s: key '%s' has no value", where, key);
            break;
        }
        rc = gv_scene_set(sc, key, val, where);
        int ki = gv_scene_find(sc, key);
        if (rc == GV_OK && ki >= 0) {
            if (sc->line[ki]) { /* the later value wins, as on the command line, but say so */
                char msg[640];
                snprintf(msg, sizeof msg, "%s: key '%s' set again (first at line %d); this value is used",
                         where, sc->keys[ki].name, sc->line[ki]);
                add_warning(sc, msg);
            }
            sc->line[ki] = lineno;
            nset++;
        }
    }
    if (rc == GV_OK && nset == 0) {
        char msg[600];
        snprintf(msg, sizeof msg, "%s: the scene sets no keys (every value is a default)", origin);
        add_warning(sc, msg);
    }
    for (size_t i = 0; i < sc->n; i++) sc->line[i] = 0;
    free(copy);
    return rc;
}

/* The file is read as any input (gv_read_file: a regular file of at most 16 MiB); the path,
 * escaped (gv_escape), is the origin of its values, so that a control character in it cannot
 * split a provenance line, a warning or a message. */
int gv_scene_load_file(gv_scene *sc, const char *path)
{
    char *buf;
    int rc = gv_read_file(path, "scene file ", (size_t)1 << 24, 1, &buf, NULL);
    if (rc) return rc;
    char origin[GV_ESC_MAX];
    gv_escape(path, origin, sizeof origin);
    rc = gv_scene_load_text(sc, buf, origin);
    free(buf);
    return rc;
}

/* Index of a key the program's own code asks for, marked as read; a missing one is a bug:
 * abort. */
static int must_find(const gv_scene *sc, const char *key)
{
    int i = gv_scene_find(sc, key);
    if (i < 0) {
        fprintf(stderr, "internal error: scene key '%s' is not in the schema\n", key);
        abort();
    }
    sc->read[i] = 1;
    return i;
}

double gv_scene_real(const gv_scene *sc, const char *key)
{
    int i = must_find(sc, key);
    return sc->value[i] ? sc->num[i] : NAN;
}

long gv_scene_int(const gv_scene *sc, const char *key)
{
    int i = must_find(sc, key);
    return sc->value[i] ? (long)sc->num[i] : 0;
}

const char *gv_scene_str(const gv_scene *sc, const char *key)
{
    int i = must_find(sc, key);
    return sc->value[i];
}

int gv_scene_has(const gv_scene *sc, const char *key)
{
    return sc->value[must_find(sc, key)] != NULL;
}

int gv_scene_is_user_set(const gv_scene *sc, const char *key)
{
    return sc->user[must_find(sc, key)];
}

size_t gv_scene_size(const gv_scene *sc)
{
    return sc->n;
}

const gv_key *gv_scene_key(const gv_scene *sc, size_t i)
{
    return &sc->keys[i];
}

const char *gv_scene_value(const gv_scene *sc, size_t i)
{
    return sc->value[i];
}

const char *gv_scene_origin(const gv_scene *sc, size_t i)
{
    return sc->origin[i] ? sc->origin[i] : "unset";
}

int gv_scene_user_set_at(const gv_scene *sc, size_t i)
{
    return i < sc->n && sc->user[i];
}

int gv_scene_is_unused(const gv_scene *sc, size_t i)
{
    return i < sc->n && sc->user[i] && !sc->read[i];
}

void gv_scene_print_keys(const gv_scene *sc, FILE *out, unsigned mask)
{
    for (size_t i = 0; i < sc->n; i++) {
        const gv_key *k = &sc->keys[i];
        if (mask && !(k->use & mask)) continue;
        char range[160];
        describe_range(k, range, sizeof range);
        fprintf(out, "  %-18s %-12s %s; %s\n", k->name, k->def ? k->def : "(unset)", k->help,
                range);
    }
}
