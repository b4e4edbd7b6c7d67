/* gvbox.h: the public C interface of gvbox, common part (library gvbox_common).
 *
 * gvbox answers what a vertically vibrated bed of grains does (J. Lee, "Scaling behavior of
 * granular particles in a vibrating box", arXiv cond-mat/9502028): the continuum theory
 * (gvbox_haff.h, library gvbox_haff) and the soft-disk molecular dynamics (gvbox_md.h, library
 * gvbox_md). This header holds what both share: the version, errors, scenes, and the two
 * result types, a profile (named columns of one length and named scalars) and a table (rows
 * with named columns).
 *
 * Conventions of the interface:
 *   - Opaque handles, each made by one function and released by its _free (NULL is allowed).
 *   - Every function that can fail returns GVBOX_OK (0) or a negative status and takes a
 *     gvbox_error * as its last argument (may be NULL), filled with the status and the
 *     library's message. There is no global state to set up or tear down: handles are
 *     independent, and different handles may be used from different threads at once.
 *   - Units are CGS; T is the granular temperature per unit mass (cm^2/s^2); heights are
 *     measured from the plate's mean position. Undefined values are NAN (never inf or a
 *     sentinel: a profile's or table's non-finite value, such as the gap where the density
 *     vanishes, is stored as NAN).
 *   - A name a result carries is documented where the function that makes it is.
 *
 * Build against it with pkg-config (`pkg-config --cflags --libs gvbox-haff`) or CMake
 * (`find_package(gvbox)`, targets gvbox::haff, gvbox::md, gvbox::common).
 */
#ifndef GVBOX_H
#define GVBOX_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(GVBOX_BUILDING) && defined(__GNUC__)
#define GVBOX_API __attribute__((visibility("default")))
#else
#define GVBOX_API
#endif

/* The version of this header (CMake checks that it is the project's version). */
#define GVBOX_VERSION_MAJOR 0
#define GVBOX_VERSION_MINOR 1
#define GVBOX_VERSION_PATCH 0
#define GVBOX_VERSION_STRING "0.1.0"

/* The version of the library linked ("0.1.0"), and its build's git hash. A program can check
 * that the header it was compiled with and the library it runs with agree. */
GVBOX_API const char *gvbox_version(void);
GVBOX_API const char *gvbox_build(void);

/* Statuses (the same values as the programs' internal codes). The programs exit with 2 for
 * GVBOX_EINVAL and 1 for the others. */
enum {
    GVBOX_OK = 0,
    GVBOX_EINVAL = -1,    /* bad input: a scene key, a value out of range, a malformed file */
    GVBOX_ENOMEM = -2,    /* allocation failed */
    GVBOX_EIO = -3,       /* a file could not be read or written */
    GVBOX_ECONV = -4,     /* a solver did not converge */
    GVBOX_ELIB = -5,      /* an external library (GSL, SUNDIALS, cJSON) failed */
    GVBOX_EINTERNAL = -6, /* a bug in gvbox */
    GVBOX_EUNSTABLE = -7, /* a simulation became unphysical */
    GVBOX_ESTOPPED = -8   /* stopped on request (a signal) */
};

/* What went wrong: the status and the library's message (truncated to fit). */
typedef struct {
    int code;
    char message[1024];
} gvbox_error;

/* Short name of a status ("invalid input"). */
GVBOX_API const char *gvbox_status_name(int code);

/* ---- scenes ----
 * A scene is the set of named parameters that describes one bed (grains, contacts, plate)
 * and how each program treats it; the keys and their defaults are those of `haff keys` and
 * `md run --help` (one schema for both). A new scene holds every default: md's and haff's
 * default bed, N = 50 disks of radius 0.1 +- 0.02 cm in a box 1 cm wide, A = 0.05 cm,
 * f = 50 Hz. Loads and sets validate each value and refuse a bad one with GVBOX_EINVAL
 * naming the key, the value and its allowed range. */
typedef struct gvbox_scene gvbox_scene;

GVBOX_API int gvbox_scene_alloc(gvbox_scene **out, gvbox_error *err);
GVBOX_API void gvbox_scene_free(gvbox_scene *sc);
/* Keys from a scene file (INI style: key = value, '#' comments). */
GVBOX_API int gvbox_scene_load_file(gvbox_scene *sc, const char *path, gvbox_error *err);
/* Keys from scene text (the same syntax); origin names it in messages (NULL: "text"). */
GVBOX_API int gvbox_scene_load_text(gvbox_scene *sc, const char *text, const char *origin,
                                    gvbox_error *err);
/* One key ('-' and '_' are the same in names), e.g. ("x", "3.5") or ("closure", "kinetic"). */
GVBOX_API int gvbox_scene_set(gvbox_scene *sc, const char *key, const char *value,
                              gvbox_error *err);
/* The value of a key as text (NULL for an unknown key or an optional one not set); valid
 * until the key is set again or the scene freed. */
GVBOX_API const char *gvbox_scene_get(const gvbox_scene *sc, const char *key);
/* The keys, for listing: their number and the i-th name. */
GVBOX_API size_t gvbox_scene_nkeys(const gvbox_scene *sc);
GVBOX_API const char *gvbox_scene_key_name(const gvbox_scene *sc, size_t i);

/* ---- profiles ----
 * Columns of one length n (heights and fields), scalars and text attributes, each by name;
 * and the warnings of the computation that made it. Pointers stay valid until the profile is
 * freed. */
typedef struct gvbox_profile gvbox_profile;

GVBOX_API size_t gvbox_profile_size(const gvbox_profile *p);
/* The column `name` (n values), or NULL when the profile has none of that name. */
GVBOX_API const double *gvbox_profile_column(const gvbox_profile *p, const char *name);
GVBOX_API size_t gvbox_profile_ncolumns(const gvbox_profile *p);
GVBOX_API const char *gvbox_profile_column_name(const gvbox_profile *p, size_t i);
/* The scalar `name` (NAN when absent or undefined; gvbox_profile_has_scalar tells which). */
GVBOX_API double gvbox_profile_scalar(const gvbox_profile *p, const char *name);
GVBOX_API int gvbox_profile_has_scalar(const gvbox_profile *p, const char *name);
GVBOX_API size_t gvbox_profile_nscalars(const gvbox_profile *p);
GVBOX_API const char *gvbox_profile_scalar_name(const gvbox_profile *p, size_t i);
/* The text attribute `name` (NULL when absent): conventions, the closure, the method. */
GVBOX_API const char *gvbox_profile_text(const gvbox_profile *p, const char *name);
GVBOX_API size_t gvbox_profile_ntexts(const gvbox_profile *p);
GVBOX_API const char *gvbox_profile_text_name(const gvbox_profile *p, size_t i);
GVBOX_API size_t gvbox_profile_nwarnings(const gvbox_profile *p);
GVBOX_API const char *gvbox_profile_warning(const gvbox_profile *p, size_t i);
GVBOX_API void gvbox_profile_free(gvbox_profile *p);

/* ---- tables ----
 * Rows of named columns; a column holds numbers or text. */
typedef struct gvbox_table gvbox_table;

GVBOX_API size_t gvbox_table_rows(const gvbox_table *t);
GVBOX_API size_t gvbox_table_columns(const gvbox_table *t);
GVBOX_API const char *gvbox_table_column_name(const gvbox_table *t, size_t j);
/* Index of the column `name`, or -1. */
GVBOX_API long gvbox_table_column_index(const gvbox_table *t, const char *name);
/* 1 if column j holds text, 0 if numbers. */
GVBOX_API int gvbox_table_is_text(const gvbox_table *t, size_t j);
/* Row i of column j: a number (NAN when undefined or a text column), or text (NULL for a
 * number column). */
GVBOX_API double gvbox_table_number(const gvbox_table *t, size_t i, size_t j);
GVBOX_API const char *gvbox_table_text(const gvbox_table *t, size_t i, size_t j);
GVBOX_API void gvbox_table_free(gvbox_table *t);

#ifdef __cplusplus
}
#endif

#endif
