/* haff_registry.c: the one list of closures (haff_closure.h), built from the closure names of
 * the shared scene schema (GV_CLOSURES in common/gv_keys.h, which are also the `closure` key's
 * choices for md and haff). Lookup, the `closure` key's help, the help text, the loops of
 * compare, bench and the fuzzers all read this list; adding a closure is its file and its name
 * in GV_CLOSURES. Also the choice closure = auto makes among them.
 */
#include "haff_closure.h"

#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "gv_error.h"
#include "gv_keys.h"

/* The closures, in the order of the `closure` key's choices: each is the table
 * haff_closure_NAME of its file closures/closure_NAME.c (haff/CMakeLists.txt compiles every
 * file there), called "NAME" (registry_check). */
#define DECLARE(n) extern const haff_closure haff_closure_##n;
GV_CLOSURES(DECLARE)
#define ENTRY(n) &haff_closure_##n,
static const haff_closure *const registry[] = {GV_CLOSURES(ENTRY)};
#define NAME(n) #n,
static const char *const registry_names[] = {GV_CLOSURES(NAME)};
#define NCLOSURES (sizeof registry / sizeof registry[0])
_Static_assert(NCLOSURES <= HAFF_MAX_CLOSURES, "HAFF_MAX_CLOSURES is too small");

/* Each table is called by its name in GV_CLOSURES (the names md and the scene schema accept):
 * GV_OK, or GV_EINTERNAL naming the one that is not. */
static int registry_check(void)
{
    for (size_t i = 0; i < NCLOSURES; i++)
        if (strcmp(registry[i]->name, registry_names[i]))
            return GV_FAIL(GV_EINTERNAL, "closure table haff_closure_%s is called '%s', not '%s' "
                                         "(GV_CLOSURES, common/gv_keys.h)",
                           registry_names[i], registry[i]->name, registry_names[i]);
    return GV_OK;
}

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

/* The `closure` key's help, built once from the registry (pthread_once: the public interface
 * may allocate scenes from several threads at once). */
static char key_help[1024];
static pthread_once_t key_help_once = PTHREAD_ONCE_INIT;
static int key_help_rc;
static char key_help_err[512]; /* the message of a failure, for every thread that asks */

const char *haff_closure_choices(void) { return GV_CLOSURE_CHOICES; }

static void key_help_build(void)
{
    if ((key_help_rc = registry_check())) {
        snprintf(key_help_err, sizeof key_help_err, "%s", gv_errmsg());
        return;
    }
    size_t n = 0;
    for (size_t i = 0; i < NCLOSURES; i++)
        n += (size_t)snprintf(key_help + n, sizeof key_help - n, "%s: %s; ", registry[i]->name,
                              registry[i]->description);
    snprintf(key_help + n, sizeof key_help - n,
             "auto: %s where Haff's constants are calibrated and its validity check passes, "
             "else %s",
             haff_auto_calibrated()->name, haff_auto_physical()->name);
    if ((key_help_rc = gv_scene_keys_set_help("closure", key_help)))
        snprintf(key_help_err, sizeof key_help_err, "%s", gv_errmsg());
}

gv_scene *haff_scene_alloc(void)
{
    pthread_once(&key_help_once, key_help_build);
    if (key_help_rc) {
        GV_FAIL(key_help_rc, "%s", key_help_err);
        return NULL;
    }
    return gv_scene_alloc_all();
}
