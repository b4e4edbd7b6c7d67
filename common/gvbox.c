/* gvbox.c: the common part of the public interface (gvbox.h): version, errors, scenes over
 * the project's one schema (gv_keys.h), profiles and tables. */
#define _POSIX_C_SOURCE 200809L
#include "gvbox.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gv_build_info.h"
#include "gv_error.h"
#include "gv_keys.h"
#include "gvbox_impl.h"

_Static_assert((int)GVBOX_OK == (int)GV_OK && (int)GVBOX_EINVAL == (int)GV_EINVAL &&
                   (int)GVBOX_ENOMEM == (int)GV_ENOMEM && (int)GVBOX_EIO == (int)GV_EIO &&
                   (int)GVBOX_ECONV == (int)GV_ECONV && (int)GVBOX_ELIB == (int)GV_ELIB &&
                   (int)GVBOX_EINTERNAL == (int)GV_EINTERNAL &&
                   (int)GVBOX_EUNSTABLE == (int)GV_EUNSTABLE &&
                   (int)GVBOX_ESTOPPED == (int)GV_ESTOPPED,
               "gvbox.h's statuses are gv_error.h's");

const char *gvbox_version(void) { return GV_PROJECT_VERSION; }
const char *gvbox_build(void) { return gv_build_git_hash; }
const char *gvbox_status_name(int code) { return gv_status_name(code); }

int gvbox_error_set(gvbox_error *err, int code)
{
    if (!err) return code;
    err->code = code;
    if (code == GV_OK)
        err->message[0] = '\0';
    else
        snprintf(err->message, sizeof err->message, "%s",
                 gv_errmsg()[0] ? gv_errmsg() : gv_status_name(code));
    return code;
}

/* ---- scenes ---- */

int gvbox_scene_alloc(gvbox_scene **out, gvbox_error *err)
{
    *out = NULL;
    gvbox_scene *s = calloc(1, sizeof *s);
    if (!s) return gvbox_error_set(err, GV_FAIL(GV_ENOMEM, "out of memory"));
    if (!(s->sc = gv_scene_alloc_all())) {
        free(s);
        return gvbox_error_set(err, GV_ENOMEM);
    }
    *out = s;
    return gvbox_error_set(err, GV_OK);
}

void gvbox_scene_free(gvbox_scene *s)
{
    if (!s) return;
    gv_scene_free(s->sc);
    free(s);
}

static int no_scene(gvbox_error *err)
{
    return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "no scene (NULL handle)"));
}

int gvbox_scene_load_file(gvbox_scene *s, const char *path, gvbox_error *err)
{
    if (!s) return no_scene(err);
    if (!path) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "no scene file (NULL path)"));
    return gvbox_error_set(err, gv_scene_load_file(s->sc, path));
}

int gvbox_scene_load_text(gvbox_scene *s, const char *text, const char *origin,
                          gvbox_error *err)
{
    if (!s) return no_scene(err);
    if (!text) return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "no scene text (NULL)"));
    return gvbox_error_set(err, gv_scene_load_text(s->sc, text, origin ? origin : "text"));
}

int gvbox_scene_set(gvbox_scene *s, const char *key, const char *value, gvbox_error *err)
{
    if (!s) return no_scene(err);
    if (!key || !value)
        return gvbox_error_set(err, GV_FAIL(GV_EINVAL, "gvbox_scene_set: NULL key or value"));
    return gvbox_error_set(err, gv_scene_set(s->sc, key, value, "gvbox_scene_set"));
}

const char *gvbox_scene_get(const gvbox_scene *s, const char *key)
{
    if (!s || !key) return NULL;
    int i = gv_scene_find(s->sc, key);
    return i < 0 ? NULL : gv_scene_value(s->sc, (size_t)i);
}

size_t gvbox_scene_nkeys(const gvbox_scene *s) { return s ? gv_scene_size(s->sc) : 0; }

const char *gvbox_scene_key_name(const gvbox_scene *s, size_t i)
{
    return s && i < gv_scene_size(s->sc) ? gv_scene_key(s->sc, i)->name : NULL;
}

/* ---- profiles ---- */

typedef struct {
    char *name;
    double *v;
} named_col;

typedef struct {
    char *name;
    double v;
} named_num;

typedef struct {
    char *name, *v;
} named_text;

struct gvbox_profile {
    size_t n;
    size_t ncol, nnum, ntext, nwarn;
    named_col *col;
    named_num *num;
    named_text *text;
    char **warn;
};

gvbox_profile *gvbox_profile_new(size_t n)
{
    gvbox_profile *p = calloc(1, sizeof *p);
    if (!p) GV_FAIL(GV_ENOMEM, "out of memory");
    if (p) p->n = n;
    return p;
}

/* Grow the array *a of *count elements of size sz by one; the new element zeroed. */
static void *grow(void *a, size_t *count, size_t sz)
{
    char *b = realloc(a, (*count + 1) * sz);
    if (!b) return NULL;
    memset(b + *count * sz, 0, sz);
    (*count)++;
    return b;
}

int gvbox_profile_add_column(gvbox_profile *p, const char *name, const double *v)
{
    double *d = malloc((p->n ? p->n : 1) * sizeof *d);
    char *nm = strdup(name);
    named_col *c = d && nm ? grow(p->col, &p->ncol, sizeof *c) : NULL;
    if (!c) {
        free(d);
        free(nm);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    p->col = c;
    for (size_t i = 0; i < p->n; i++) d[i] = v && isfinite(v[i]) ? v[i] : NAN;
    c[p->ncol - 1] = (named_col){nm, d};
    return GV_OK;
}

int gvbox_profile_add_scalar(gvbox_profile *p, const char *name, double v)
{
    char *nm = strdup(name);
    named_num *s = nm ? grow(p->num, &p->nnum, sizeof *s) : NULL;
    if (!s) {
        free(nm);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    p->num = s;
    s[p->nnum - 1] = (named_num){nm, isfinite(v) ? v : NAN};
    return GV_OK;
}

int gvbox_profile_add_text(gvbox_profile *p, const char *name, const char *v)
{
    char *nm = strdup(name), *vv = strdup(v ? v : "");
    named_text *t = nm && vv ? grow(p->text, &p->ntext, sizeof *t) : NULL;
    if (!t) {
        free(nm);
        free(vv);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    p->text = t;
    t[p->ntext - 1] = (named_text){nm, vv};
    return GV_OK;
}

int gvbox_profile_add_warning(gvbox_profile *p, const char *w)
{
    char *ww = strdup(w);
    char **a = ww ? grow(p->warn, &p->nwarn, sizeof *a) : NULL;
    if (!a) {
        free(ww);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    p->warn = a;
    a[p->nwarn - 1] = ww;
    return GV_OK;
}

size_t gvbox_profile_size(const gvbox_profile *p) { return p ? p->n : 0; }

const double *gvbox_profile_column(const gvbox_profile *p, const char *name)
{
    for (size_t i = 0; p && name && i < p->ncol; i++)
        if (!strcmp(p->col[i].name, name)) return p->col[i].v;
    return NULL;
}

size_t gvbox_profile_ncolumns(const gvbox_profile *p) { return p ? p->ncol : 0; }

const char *gvbox_profile_column_name(const gvbox_profile *p, size_t i)
{
    return p && i < p->ncol ? p->col[i].name : NULL;
}

static const named_num *find_scalar(const gvbox_profile *p, const char *name)
{
    for (size_t i = 0; p && name && i < p->nnum; i++)
        if (!strcmp(p->num[i].name, name)) return &p->num[i];
    return NULL;
}

double gvbox_profile_scalar(const gvbox_profile *p, const char *name)
{
    const named_num *s = find_scalar(p, name);
    return s ? s->v : NAN;
}

int gvbox_profile_has_scalar(const gvbox_profile *p, const char *name)
{
    return find_scalar(p, name) != NULL;
}

size_t gvbox_profile_nscalars(const gvbox_profile *p) { return p ? p->nnum : 0; }

const char *gvbox_profile_scalar_name(const gvbox_profile *p, size_t i)
{
    return p && i < p->nnum ? p->num[i].name : NULL;
}

const char *gvbox_profile_text(const gvbox_profile *p, const char *name)
{
    for (size_t i = 0; p && name && i < p->ntext; i++)
        if (!strcmp(p->text[i].name, name)) return p->text[i].v;
    return NULL;
}

size_t gvbox_profile_ntexts(const gvbox_profile *p) { return p ? p->ntext : 0; }

const char *gvbox_profile_text_name(const gvbox_profile *p, size_t i)
{
    return p && i < p->ntext ? p->text[i].name : NULL;
}

size_t gvbox_profile_nwarnings(const gvbox_profile *p) { return p ? p->nwarn : 0; }

const char *gvbox_profile_warning(const gvbox_profile *p, size_t i)
{
    return p && i < p->nwarn ? p->warn[i] : NULL;
}

void gvbox_profile_free(gvbox_profile *p)
{
    if (!p) return;
    for (size_t i = 0; i < p->ncol; i++) {
        free(p->col[i].name);
        free(p->col[i].v);
    }
    for (size_t i = 0; i < p->nnum; i++) free(p->num[i].name);
    for (size_t i = 0; i < p->ntext; i++) {
        free(p->text[i].name);
        free(p->text[i].v);
    }
    for (size_t i = 0; i < p->nwarn; i++) free(p->warn[i]);
    free(p->col);
    free(p->num);
    free(p->text);
    free(p->warn);
    free(p);
}

/* ---- tables ---- */

struct gvbox_table {
    size_t ncol, nrow, cap;
    char **name;
    int *is_text;
    double *num; /* nrow x ncol, NAN in text columns */
    char **text; /* nrow x ncol, NULL in number columns */
};

gvbox_table *gvbox_table_new(size_t ncol, const char *const *names, const int *is_text)
{
    gvbox_table *t = calloc(1, sizeof *t);
    if (t) {
        t->ncol = ncol;
        t->name = calloc(ncol ? ncol : 1, sizeof *t->name);
        t->is_text = calloc(ncol ? ncol : 1, sizeof *t->is_text);
    }
    int ok = t && t->name && t->is_text;
    for (size_t j = 0; ok && j < ncol; j++) {
        ok = (t->name[j] = strdup(names[j])) != NULL;
        t->is_text[j] = is_text ? is_text[j] : 0;
    }
    if (!ok) {
        gvbox_table_free(t);
        GV_FAIL(GV_ENOMEM, "out of memory");
        return NULL;
    }
    return t;
}

int gvbox_table_add_row(gvbox_table *t, const double *num, const char *const *text)
{
    if (t->nrow == t->cap) {
        size_t cap = t->cap ? 2 * t->cap : 16;
        double *n2 = realloc(t->num, cap * (t->ncol ? t->ncol : 1) * sizeof *n2);
        if (!n2) return GV_FAIL(GV_ENOMEM, "out of memory");
        t->num = n2;
        char **t2 = realloc(t->text, cap * (t->ncol ? t->ncol : 1) * sizeof *t2);
        if (!t2) return GV_FAIL(GV_ENOMEM, "out of memory");
        t->text = t2;
        t->cap = cap;
    }
    size_t base = t->nrow * t->ncol;
    for (size_t j = 0; j < t->ncol; j++) {
        t->num[base + j] = NAN;
        t->text[base + j] = NULL;
    }
    t->nrow++; /* counted now so that a failure below frees what was copied */
    for (size_t j = 0; j < t->ncol; j++) {
        if (!t->is_text[j]) {
            t->num[base + j] = num && isfinite(num[j]) ? num[j] : NAN;
        } else if (!(t->text[base + j] = strdup(text && text[j] ? text[j] : ""))) {
            return GV_FAIL(GV_ENOMEM, "out of memory");
        }
    }
    return GV_OK;
}

size_t gvbox_table_rows(const gvbox_table *t) { return t ? t->nrow : 0; }
size_t gvbox_table_columns(const gvbox_table *t) { return t ? t->ncol : 0; }

const char *gvbox_table_column_name(const gvbox_table *t, size_t j)
{
    return t && j < t->ncol ? t->name[j] : NULL;
}

long gvbox_table_column_index(const gvbox_table *t, const char *name)
{
    for (size_t j = 0; t && name && j < t->ncol; j++)
        if (!strcmp(t->name[j], name)) return (long)j;
    return -1;
}

int gvbox_table_is_text(const gvbox_table *t, size_t j)
{
    return t && j < t->ncol ? t->is_text[j] : 0;
}

double gvbox_table_number(const gvbox_table *t, size_t i, size_t j)
{
    return t && i < t->nrow && j < t->ncol ? t->num[i * t->ncol + j] : NAN;
}

const char *gvbox_table_text(const gvbox_table *t, size_t i, size_t j)
{
    return t && i < t->nrow && j < t->ncol ? t->text[i * t->ncol + j] : NULL;
}

void gvbox_table_free(gvbox_table *t)
{
    if (!t) return;
    for (size_t k = 0; t->text && k < t->nrow * t->ncol; k++) free(t->text[k]);
    for (size_t j = 0; t->name && j < t->ncol; j++) free(t->name[j]);
    free(t->name);
    free(t->is_text);
    free(t->num);
    free(t->text);
    free(t);
}
