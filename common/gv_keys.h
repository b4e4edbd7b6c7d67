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

/* A key whose allowed values a program owns (haff: `closure`, from its closure registry)
 * becomes a choice of `choices` ('|'-separated) with the help line `help`; both must outlive
 * every scene (static storage). Call before allocating scenes. Until then such a key takes
 * any text, so md, which never reads it, accepts every scene haff accepts. GV_OK, or
 * GV_EINTERNAL for a key not in the schema. */
int gv_scene_keys_set_choices(const char *name, const char *choices, const char *help);

/* A scene over the whole schema with every default set (NULL on failure, error recorded). */
gv_scene *gv_scene_alloc_all(void);

#endif
