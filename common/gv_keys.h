/* gv_keys.h: the one scene schema of the project, shared by `md` and `haff`.
 *
 * A scene file describes one vibrated bed (particles, contacts, plate motion) and how each
 * program should treat it. Both programs load the same schema, so one file serves both:
 * `md run --scene F` simulates it and `haff solve --scene F` derives from the same keys what a
 * continuum closure needs (diameter, mass, restitution, rest height; haff/haff_model.h). Each
 * key says which program reads it (gv_key.use); `md run --help` and `haff keys` list their
 * own, and a key that is set but not read by the program at hand is reported as unused.
 */
#ifndef GV_KEYS_H
#define GV_KEYS_H

#include <stddef.h>

#include "gv_scene.h"

/* The schema array (static storage) and its length. */
const gv_key *gv_scene_keys(size_t *nkeys);

/* The continuum closures of haff, by name: with auto, the allowed values of the `closure` key
 * for both programs, so md refuses (exit 2) the scenes haff refuses without linking haff.
 * haff's closure registry (haff/haff_registry.c) is built from this list: closure NAME is the
 * table haff_closure_NAME of haff/closures/closure_NAME.c, whose name must be "NAME" (checked
 * there). Adding a closure: its file, and its name here. */
#define GV_CLOSURES(X) X(qi) X(kinetic) X(haff)
#define GV_CLOSURE_CHOICE_(name) #name "|"
/* "qi|kinetic|haff|auto": the `closure` key's choices. */
#define GV_CLOSURE_CHOICES GV_CLOSURES(GV_CLOSURE_CHOICE_) "auto"

/* The help line of key `name` becomes `help` (static storage: it must outlive every scene):
 * haff puts its closures' descriptions on `closure`. Call before allocating scenes. GV_OK, or
 * GV_EINTERNAL for a key not in the schema. */
int gv_scene_keys_set_help(const char *name, const char *help);

/* A scene over the whole schema with every default set (NULL on failure, error recorded). */
gv_scene *gv_scene_alloc_all(void);

#endif
