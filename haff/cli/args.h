/* args.h: the scene part of the command lines of haff solve, sweep and asymptotics: the
 * embedded default scene, every --scene FILE in order (the later wins key by key), then the
 * scene keys as options (--set key=value, --key value, --key=value) in order, with a
 * command-line x replacing A and f and a command-line A or f replacing x. */
#ifndef HAFF_ARGS_H
#define HAFF_ARGS_H

#include "gv_scene.h"

/* The origin of the embedded default scene's keys (data/haff/default.scene). */
#define HAFF_EMBEDDED_ORIGIN "embedded default scene"

/* What the command line said of the drive. */
typedef struct {
    int x;  /* --x given */
    int af; /* --A or --f given */
} haff_drive_args;

/* Load the embedded scene and every --scene FILE of argv[2..] into sc; warnings of the loads
 * go to stderr. GV_OK or the error of the file. */
int haff_args_load_scenes(int argc, char **argv, gv_scene *sc);

/* Number of argv entries a --scene argument at argv[i] takes (2 for "--scene FILE", 1 for
 * "--scene=FILE"), 0 if it is none: the option loops skip them. */
int haff_args_scene_skip(int argc, char **argv, int i);

/* The scene key option at argv[*i] set in sc (its value consumed): 1, or < 0 with a message
 * (an unknown option or unexpected argument names `cmd`, e.g. "haff solve"). */
int haff_args_scene_option(int argc, char **argv, int *i, gv_scene *sc, const char *cmd,
                           haff_drive_args *d);

/* After the options: x and A, f are exclusive on the command line; the one given replaces the
 * other's scene value. GV_OK or GV_EINVAL. */
int haff_args_drive(gv_scene *sc, const haff_drive_args *d);

#endif
