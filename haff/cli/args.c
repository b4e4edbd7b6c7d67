/* args.c: the scene part of haff's command lines (args.h). */
#include "args.h"

#include <stdio.h>
#include <string.h>

#include "gv_error.h"
#include "gv_util.h"

extern const char haff_default_scene[]; /* data/haff/default.scene, embedded */

int haff_args_load_scenes(int argc, char **argv, gv_scene *sc)
{
    int rc = gv_scene_load_text(sc, haff_default_scene, HAFF_EMBEDDED_ORIGIN);
    for (int i = 2; i < argc && !rc; i++) {
        if (!strcmp(argv[i], "--scene")) {
            if (i + 1 >= argc) return GV_FAIL(GV_EINVAL, "--scene needs a file name");
            rc = gv_scene_load_file(sc, argv[++i]);
        } else if (!strncmp(argv[i], "--scene=", 8)) {
            rc = gv_scene_load_file(sc, argv[i] + 8);
        }
    }
    if (!rc && gv_scene_warnings(sc)) gv_print_warnings(stderr, "haff", gv_scene_warnings(sc));
    return rc;
}

int haff_args_scene_skip(int argc, char **argv, int i)
{
    (void)argc;
    if (!strcmp(argv[i], "--scene")) return 2;
    return !strncmp(argv[i], "--scene=", 8);
}

/* The key and value of a scene option at argv[*i] into key[n] and *val. */
static int key_value(int argc, char **argv, int *i, const gv_scene *sc, const char *cmd,
                     char *key, size_t n, const char **val)
{
    const char *arg = argv[*i];
    if (!strcmp(arg, "--set")) {
        if (*i + 1 >= argc) return GV_FAIL(GV_EINVAL, "--set needs key=value");
        const char *kv = argv[++*i], *eq = strchr(kv, '=');
        if (!eq || eq == kv || (size_t)(eq - kv) >= n)
            return GV_FAIL(GV_EINVAL, "--set '%s': expected key=value", kv);
        snprintf(key, n, "%.*s", (int)(eq - kv), kv);
        *val = eq + 1;
        return GV_OK;
    }
    if (strncmp(arg, "--", 2) || !arg[2])
        return GV_FAIL(GV_EINVAL, "unexpected argument '%s' (see %s --help)", arg, cmd);
    const char *name = arg + 2, *eq = strchr(name, '=');
    size_t len = eq ? (size_t)(eq - name) : strlen(name);
    if (len >= n) return GV_FAIL(GV_EINVAL, "unknown option '%s'", arg);
    snprintf(key, n, "%.*s", (int)len, name);
    if (gv_scene_find(sc, key) < 0)
        return GV_FAIL(GV_EINVAL, "unknown option '%s' (see %s --help)", arg, cmd);
    if (eq) {
        *val = eq + 1;
    } else {
        if (*i + 1 >= argc) return GV_FAIL(GV_EINVAL, "option '%s' needs a value", arg);
        *val = argv[++*i];
    }
    return GV_OK;
}

int haff_args_scene_option(int argc, char **argv, int *i, gv_scene *sc, const char *cmd,
                           haff_drive_args *d)
{
    const char *arg = argv[*i], *val = NULL;
    char key[128], origin[160];
    int rc = key_value(argc, argv, i, sc, cmd, key, sizeof key, &val);
    if (rc) return rc;
    snprintf(origin, sizeof origin, "command line (%s)", gv_esc(arg));
    if ((rc = gv_scene_set(sc, key, val, origin))) return rc;
    const char *kname = gv_scene_key(sc, (size_t)gv_scene_find(sc, key))->name;
    if (!strcmp(kname, "x")) d->x = 1;
    if (!strcmp(kname, "A") || !strcmp(kname, "f")) d->af = 1;
    return 1;
}

int haff_args_drive(gv_scene *sc, const haff_drive_args *d)
{
    if (d->x && d->af) return GV_FAIL(GV_EINVAL, "give either --x or --A and --f, not both");
    if (d->x) {
        gv_scene_reset(sc, "A");
        gv_scene_reset(sc, "f");
    } else if (d->af) {
        gv_scene_unset(sc, "x");
    }
    return GV_OK;
}
