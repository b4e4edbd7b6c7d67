/* args.c: the scene part of haff's command lines (args.h). */
#include "args.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"
#include "gv_util.h"
#include "haff_closure.h"

extern const char haff_default_scene[]; /* data/haff/default.scene, embedded */

/* The argument that gave `value` (of option `name`): "--H=3", or "--H" of "--H 3". */
static const char *typed_arg(const haff_scene_opts *s, const char *name, const char *value)
{
    for (int j = 2; j < s->argc; j++) {
        const char *eq = !strncmp(s->argv[j], "--", 2) ? strchr(s->argv[j], '=') : NULL;
        if (s->argv[j] == value && j > 2) return s->argv[j - 1];
        if (eq && eq + 1 == value) return s->argv[j];
    }
    return name;
}

/* Key `key` = val in the scene, with the origin of the argument that gave it. */
static int set_key(haff_scene_opts *s, const char *key, const char *val, const char *typed)
{
    char origin[160];
    snprintf(origin, sizeof origin, "command line (%s)", gv_esc(typed));
    int rc = gv_scene_set(s->sc, key, val, origin);
    if (rc) return rc;
    const char *kname = gv_scene_key(s->sc, (size_t)gv_scene_find(s->sc, key))->name;
    if (!strcmp(kname, "x")) s->drive.x = 1;
    if (!strcmp(kname, "A") || !strcmp(kname, "f")) s->drive.af = 1;
    return GV_OK;
}

/* --scene FILE: loaded on the first pass. */
static int scene_file(void *dest, const char *name, const char *v)
{
    (void)name;
    haff_scene_opts *s = dest;
    return s->apply ? GV_OK : gv_scene_load_file(s->sc, v);
}

/* --set key=value: applied on the second pass. */
static int scene_set(void *dest, const char *name, const char *kv)
{
    haff_scene_opts *s = dest;
    if (!s->apply) return GV_OK;
    char key[128];
    const char *eq = strchr(kv, '=');
    if (!eq || eq == kv || (size_t)(eq - kv) >= sizeof key)
        return GV_FAIL(GV_EINVAL, "--set '%s': expected key=value", kv);
    snprintf(key, sizeof key, "%.*s", (int)(eq - kv), kv);
    return set_key(s, key, eq + 1, typed_arg(s, name, kv));
}

/* --KEY value: applied on the second pass. */
static int scene_key(void *dest, const char *name, const char *v)
{
    haff_scene_opts *s = dest;
    return s->apply ? set_key(s, name + 2, v, typed_arg(s, name, v)) : GV_OK;
}

/* A no-op: the first pass's stand-in for the options it does not take. */
static int skip(void *dest, const char *name, const char *v)
{
    (void)dest, (void)name, (void)v;
    return GV_OK;
}

/* Name `name` in the table already? */
static int named(const haff_scene_opts *s, const char *name)
{
    for (size_t k = 0; k < s->n; k++)
        if (!strcmp(s->opts[k].name, name)) return 1;
    return 0;
}

/* The option --name (for a scene key) appended, unless the table has it. */
static void add_key(haff_scene_opts *s, const char *name)
{
    char *buf = s->names[s->n - s->nown - HAFF_ARGS_NSCENE];
    snprintf(buf, sizeof s->names[0], "--%s", name);
    if (named(s, buf)) return;
    s->opts[s->n++] = (gv_opt){buf, NULL, GV_OPT_CALL, s, 0, 0, 0, scene_key, "VALUE", NULL};
}

int haff_args_table(haff_scene_opts *s, gv_scene *sc, const gv_opt *own, size_t nown)
{
    size_t nk = gv_scene_size(sc);
    memset(s, 0, sizeof *s);
    s->sc = sc;
    s->opts = malloc((nown + HAFF_ARGS_NSCENE + 2 * nk) * sizeof *s->opts);
    s->names = malloc((2 * nk + 1) * sizeof *s->names);
    if (!s->opts || !s->names) {
        haff_args_free(s);
        return GV_FAIL(GV_ENOMEM, "out of memory");
    }
    memcpy(s->opts, own, nown * sizeof *own);
    s->nown = s->n = nown;
    s->opts[s->n++] = (gv_opt){"--scene", NULL, GV_OPT_CALL, s, 0, 0, 0, scene_file, "FILE",
                               "a scene over the embedded default (repeatable: read in order, "
                               "the later wins key by key)"};
    s->opts[s->n++] = (gv_opt){"--set", NULL, GV_OPT_CALL, s, 0, 0, 0, scene_set, "key=value",
                               "any scene key (haff keys), after the scenes, in order; so are "
                               "--key VALUE and --key=VALUE ('-' and '_' alike in names)"};
    for (size_t i = 0; i < nk; i++) {
        char alt[64];
        const char *name = gv_scene_key(sc, i)->name;
        add_key(s, name);
        snprintf(alt, sizeof alt, "%s", name);
        for (char *c = alt; *c; c++) *c = *c == '_' ? '-' : *c;
        if (strcmp(alt, name)) add_key(s, alt);
    }
    return GV_OK;
}

void haff_args_free(haff_scene_opts *s)
{
    free(s->opts);
    free(s->names);
    s->opts = NULL;
    s->names = NULL;
}

void haff_args_help(FILE *f, const gv_opt *own, size_t nown)
{
    haff_scene_opts s;
    gv_scene *sc = haff_scene_alloc();
    if (sc && !haff_args_table(&s, sc, own, nown)) {
        gv_opt_help(f, s.opts, nown + HAFF_ARGS_NSCENE);
        haff_args_free(&s);
    }
    gv_scene_free(sc);
}

/* The first pass: the embedded scene and every --scene FILE; the other options are skipped
 * (their values taken, not read). */
static int load_scenes(int argc, char **argv, haff_scene_opts *s, const char *cmd, int *help)
{
    gv_opt *first = malloc(s->n * sizeof *first);
    if (!first) return GV_FAIL(GV_ENOMEM, "out of memory");
    memcpy(first, s->opts, s->n * sizeof *first);
    for (size_t k = 0; k < s->n; k++)
        if (first[k].type != GV_OPT_FLAG && first[k].call != scene_file) {
            first[k].type = GV_OPT_CALL;
            first[k].call = skip;
        }
    int rc = gv_scene_load_text(s->sc, haff_default_scene, HAFF_EMBEDDED_ORIGIN);
    if (!rc) rc = gv_opt_parse(argc, argv, 2, first, s->n, cmd, NULL, NULL, help);
    free(first);
    if (!rc && !*help && gv_scene_warnings(s->sc))
        gv_print_warnings(stderr, "haff", gv_scene_warnings(s->sc));
    return rc;
}

int haff_args_parse(int argc, char **argv, haff_scene_opts *s, const char *cmd, int *help)
{
    s->argc = argc;
    s->argv = argv;
    s->apply = 0;
    int rc = load_scenes(argc, argv, s, cmd, help);
    if (rc || *help) return rc;
    s->apply = 1;
    if ((rc = gv_opt_parse(argc, argv, 2, s->opts, s->n, cmd, NULL, NULL, help))) return rc;
    return haff_args_drive(s->sc, &s->drive);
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
