/* test_registry.c: haff's closure registry against the shared scene schema. The `closure` key
 * of the schema that md validates with (gv_scene_keys, common/gv_keys.c; md does not link
 * haff) accepts every registered closure and auto, and refuses any other name with
 * GV_EINVAL and a message naming the key and the allowed values; the registry's closures are
 * those of GV_CLOSURES, in order and by name, and each is found by its name. (md's own command
 * line on the same key: test_md_cli, test_closure_key.)
 */
#include <stdio.h>
#include <string.h>

#include "gv_error.h"
#include "gv_keys.h"
#include "gv_scene.h"
#include "gv_test.h"
#include "gv_util.h"
#include "haff_closure.h"

#define NAME(n) #n,
static const char *const names[] = {GV_CLOSURES(NAME)};
#define NNAMES (sizeof names / sizeof names[0])

/* The schema as md allocates it (before haff installs anything). */
static gv_scene *md_scene(void)
{
    size_t n;
    const gv_key *keys = gv_scene_keys(&n);
    return gv_scene_alloc(keys, n);
}

static void test_schema_accepts_registry(void)
{
    gv_scene *sc = md_scene();
    GV_CHECK(sc != NULL, "md's schema allocated");
    if (!sc) return;
    for (size_t i = 0; i < haff_closure_count(); i++) {
        char what[160];
        snprintf(what, sizeof what, "md's schema accepts closure = %s", haff_closure_at(i)->name);
        GV_CHECK(gv_scene_set(sc, "closure", haff_closure_at(i)->name, "test") == GV_OK, what);
    }
    GV_CHECK(gv_scene_set(sc, "closure", "auto", "test") == GV_OK, "md's schema accepts auto");
    int rc = gv_scene_set(sc, "closure", "nonsense", "test");
    GV_CHECK(rc == GV_EINVAL, "md's schema refuses closure = nonsense (GV_EINVAL)");
    GV_CHECK(strstr(gv_errmsg(), "closure") && strstr(gv_errmsg(), haff_closure_choices()),
             "the message names the key and the allowed values");
    gv_scene_free(sc);
}

static void test_registry_is_the_list(void)
{
    GV_CHECK(haff_closure_count() == NNAMES, "the registry has the closures of GV_CLOSURES");
    for (size_t i = 0; i < NNAMES && i < haff_closure_count(); i++) {
        char what[160];
        snprintf(what, sizeof what, "closure %zu is called '%s' and found by that name", i, names[i]);
        GV_CHECK(!strcmp(haff_closure_at(i)->name, names[i]) &&
                     haff_closure_find(names[i]) == haff_closure_at(i),
                 what);
    }
    char all[256];
    size_t n = 0;
    for (size_t i = 0; i < haff_closure_count(); i++)
        n += (size_t)snprintf(all + n, sizeof all - n, "%s|", haff_closure_at(i)->name);
    snprintf(all + n, sizeof all - n, "auto");
    GV_CHECK(!strcmp(all, haff_closure_choices()), "the key's choices are the registry's and auto");
    gv_scene *sc = haff_scene_alloc();
    GV_CHECK(sc != NULL, "haff's scene allocated (the registry's names check)");
    gv_scene_free(sc);
}

int main(void)
{
    gv_init();
    test_schema_accepts_registry();
    test_registry_is_the_list();
    return gv_test_summary("test_registry");
}
