/* haff_registry.c: the one list of closures (haff_closure.h). Lookup, the `closure` key's
 * choices and help (installed into the shared scene schema, common/gv_keys.c), the help text,
 * the loops of compare, bench and the fuzzers all read this list; adding a closure is its file
 * and one line here. Also the choice closure = auto makes among them.
 */
#include "haff_closure.h"

#include <stdio.h>
#include <string.h>

#include "gv_error.h"
#include "gv_keys.h"

/* The closures, in the order of the `closure` key's choices: each is the table
 * haff_closure_NAME of its file closures/closure_NAME.c (haff/CMakeLists.txt compiles every
 * file there). Adding a closure: its file, and its name here. */
#define CLOSURES(X) X(qi) X(kinetic) X(haff)

#define DECLARE(n) extern const haff_closure haff_closure_##n;
CLOSURES(DECLARE)
#define ENTRY(n) &haff_closure_##n,
static const haff_closure *const registry[] = {CLOSURES(ENTRY)};
#define NCLOSURES (sizeof registry / sizeof registry[0])
_Static_assert(NCLOSURES <= HAFF_MAX_CLOSURES, "HAFF_MAX_CLOSURES is too small");

size_t haff_closure_count(void) { return NCLOSURES; }

const haff_closure *haff_closure_at(size_t i) { return i < NCLOSURES ? registry[i] : NULL; }

const haff_closure *haff_closure_find(const char *name)
{
    for (size_t i = 0; i < NCLOSURES; i++)
        if (!strcmp(registry[i]->name, name)) return registry[i];
    return NULL;
}

int haff_closure_has_constants(const haff_closure *cl) { return cl->needs == HAFF_NEEDS_CONSTANTS; }

const haff_closure *haff_auto_physical(void) { return &haff_closure_kinetic; }
const haff_closure *haff_auto_calibrated(void) { return &haff_closure_qi; }

const char haff_auto_help[] =
    "(the default) kinetic, whose T is in physical units with\n"
    "nothing fitted; qi only where Haff's constants t, r, gamma, a\n"
    "are calibrated (e.g. --scene data/haff/calibration_qi.scene)\n"
    "and its validity check passes (s(0)/d <= threshold and the QI\n"
    "assumption over the lower half of the pile), or for a method\n"
    "only qi has (exact, paper); the choice and its reason are\n"
    "printed and in the JSON (closure_choice)";

/* The `closure` key's choices and help, built once from the registry. */
static char choices[256], key_help[1024];

const char *haff_closure_choices(void)
{
    if (choices[0]) return choices;
    size_t n = 0;
    for (size_t i = 0; i < NCLOSURES; i++)
        n += (size_t)snprintf(choices + n, sizeof choices - n, "%s|", registry[i]->name);
    snprintf(choices + n, sizeof choices - n, "auto");
    return choices;
}

gv_scene *haff_scene_alloc(void)
{
    if (!key_help[0]) {
        size_t n = 0;
        for (size_t i = 0; i < NCLOSURES; i++)
            n += (size_t)snprintf(key_help + n, sizeof key_help - n, "%s: %s; ",
                                  registry[i]->name, registry[i]->description);
        snprintf(key_help + n, sizeof key_help - n,
                 "auto: %s where Haff's constants are calibrated and its validity check passes, "
                 "else %s",
                 haff_auto_calibrated()->name, haff_auto_physical()->name);
    }
    if (gv_scene_keys_set_choices("closure", haff_closure_choices(), key_help)) return NULL;
    return gv_scene_alloc_all();
}
