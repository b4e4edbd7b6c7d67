/* example.c: a program built against an installed gvbox (tests/install/test_install.sh builds
 * it with pkg-config and with find_package(gvbox)). It solves md's default bed with the
 * kinetic closure and reads a stored md run of the same bed, as a user would:
 *
 *     example RUN_DIR
 *
 * prints "version V", then "T_wall <value>", "y_exp <value>", "profile_points <n>" for the
 * theory and "md_T_cell0 <value>", "md_y_exp <value>" for the run; exits 2 with the library's
 * message for bad input (e.g. a directory that holds no run), 1 for other failures. */
#include <stdio.h>
#include <string.h>

#include <gvbox/gvbox_haff.h>
#include <gvbox/gvbox_md.h>

static int fail(const gvbox_error *err)
{
    fprintf(stderr, "example: %s: %s\n", gvbox_status_name(err->code), err->message);
    return err->code == GVBOX_EINVAL ? 2 : 1;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: example RUN_DIR\n");
        return 2;
    }
    if (strcmp(gvbox_version(), GVBOX_VERSION_STRING)) {
        fprintf(stderr, "example: header %s, library %s\n", GVBOX_VERSION_STRING, gvbox_version());
        return 1;
    }
    printf("version %s\n", gvbox_version());
    gvbox_error err;
    gvbox_scene *sc = NULL;
    gvbox_profile *th = NULL, *md = NULL;
    int rc = gvbox_scene_alloc(&sc, &err);
    if (!rc) rc = gvbox_scene_set(sc, "closure", "kinetic", &err);
    if (!rc) rc = gvbox_haff_solve(sc, 0, &th, &err);
    if (!rc) {
        printf("T_wall %.10g\n", gvbox_profile_scalar(th, "T_wall"));
        printf("y_exp %.10g\n", gvbox_profile_scalar(th, "y_exp"));
        printf("profile_points %zu\n", gvbox_profile_size(th));
        rc = gvbox_md_read(argv[1], "lab", "pooled", &md, &err);
    }
    if (!rc) {
        printf("md_T_cell0 %.10g\n", gvbox_profile_scalar(md, "T_cell0"));
        printf("md_y_exp %.10g\n", gvbox_profile_scalar(md, "y_exp"));
    }
    gvbox_profile_free(md);
    gvbox_profile_free(th);
    gvbox_scene_free(sc);
    return rc ? fail(&err) : 0;
}
