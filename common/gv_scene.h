/* gv_scene.h: scene files and parameter sets.
 *
 * A scene is a set of named parameters described by a schema (an array of gv_key) that the
 * program owns. Values come, in increasing priority, from the schema defaults, an embedded or
 * on-disk scene file, and the command line (`--set key=value` or `--key value`). Every value is
 * validated when it is set; a bad one is rejected with a message naming the key, the value, the
 * allowed range and where the value came from (file:line or the command line).
 *
 * Scene file syntax (INI style):
 *     # comment            ; comment
 *     key = value          # trailing comment
 * Blank lines are ignored. A `[section]` header is accepted and ignored (it only groups keys for
 * the reader); key names are global. Key lookup treats '-' and '_' as the same character, so
 * `--e-wall` on the command line sets `e_wall`.
 */
#ifndef GV_SCENE_H
#define GV_SCENE_H

#include <stddef.h>
#include <stdio.h>

typedef enum { GV_KEY_REAL, GV_KEY_INT, GV_KEY_CHOICE, GV_KEY_STRING } gv_key_type;

/* flags of a gv_key */
#define GV_LO_OPEN 1u  /* lower bound excluded: value > lo */
#define GV_HI_OPEN 2u  /* upper bound excluded: value < hi */
#define GV_OPTIONAL 4u /* no default: the key may stay unset */

typedef struct {
    const char *name; /* key, e.g. "e_wall" */
    gv_key_type type;
    const char *def; /* default value as text, NULL with GV_OPTIONAL */
    double lo, hi;   /* allowed range for REAL and INT */
    unsigned flags;
    const char *choices; /* '|'-separated allowed values for CHOICE, e.g. "gear|verlet" */
    const char *help;    /* one line, with the unit */
    unsigned use;        /* programs that read the key: GV_USE_MD | GV_USE_HAFF (0: none) */
} gv_key;

/* the programs of gv_key.use */
#define GV_USE_MD 1u
#define GV_USE_HAFF 2u

typedef struct gv_scene gv_scene;

/* Allocate a scene over `keys` (not copied: must outlive the scene) with all defaults set.
 * Returns NULL (and records GV_ENOMEM or GV_EINTERNAL for a bad default) on failure. */
gv_scene *gv_scene_alloc(const gv_key *keys, size_t nkeys);
void gv_scene_free(gv_scene *sc);
/* A copy of sc: the same schema, values, origins and user marks (no read marks, no
 * warnings). NULL when out of memory (recorded). */
gv_scene *gv_scene_dup(const gv_scene *sc);

/* Parse scene text; `origin` names it in messages (a path or "embedded default scene"). */
int gv_scene_load_text(gv_scene *sc, const char *text, const char *origin);
/* Warnings of the loads so far (a key set twice in one text, a text that sets no keys), one
 * per line, or NULL. The programs print them on stderr. */
const char *gv_scene_warnings(const gv_scene *sc);
/* Read and parse a scene file. GV_EINVAL if it cannot be read (bad input from the user). */
int gv_scene_load_file(gv_scene *sc, const char *path);

/* Set one key from text, validating it. `origin` is recorded for provenance/messages. */
int gv_scene_set(gv_scene *sc, const char *key, const char *value, const char *origin);
/* Set from "key=value". */
int gv_scene_set_kv(gv_scene *sc, const char *kv, const char *origin);

/* Remove the value of a GV_OPTIONAL key (GV_EINVAL for a key with a default). */
int gv_scene_unset(gv_scene *sc, const char *key);
/* Back to the schema default (or unset for a GV_OPTIONAL key), no longer user set. */
int gv_scene_reset(gv_scene *sc, const char *key);

/* Index of a key (with '-' == '_'), or -1. */
int gv_scene_find(const gv_scene *sc, const char *key);

/* Typed getters. The key must exist in the schema (a missing key is a programming error:
 * the getter aborts with a message). Every getter, and gv_scene_has, marks the key as read:
 * a user-set key that the program never read is reported by gv_scene_unused(). */
double gv_scene_real(const gv_scene *sc, const char *key);
long gv_scene_int(const gv_scene *sc, const char *key);
const char *gv_scene_str(const gv_scene *sc, const char *key);
/* 1 if the key has a value (always true unless GV_OPTIONAL and never set). */
int gv_scene_has(const gv_scene *sc, const char *key);
/* 1 if the value was given by a file or the command line rather than the default. */
int gv_scene_is_user_set(const gv_scene *sc, const char *key);

/* Iteration, for provenance headers. */
size_t gv_scene_size(const gv_scene *sc);
const gv_key *gv_scene_key(const gv_scene *sc, size_t i);
const char *gv_scene_value(const gv_scene *sc, size_t i);  /* NULL if unset */
const char *gv_scene_origin(const gv_scene *sc, size_t i); /* "default", "file:line", "--set" */

/* Print the keys with defaults, ranges and help, one per line: those whose `use` has a bit
 * of `mask` (all keys for mask = 0). */
void gv_scene_print_keys(const gv_scene *sc, FILE *out, unsigned mask);

/* gv_scene_is_user_set by index, without marking the key as read. */
int gv_scene_user_set_at(const gv_scene *sc, size_t i);
/* 1 if key i was set by a file or the command line but never read (see the getters). */
int gv_scene_is_unused(const gv_scene *sc, size_t i);

#endif
