/* args.h: the scene part of the command lines of haff solve, sweep and asymptotics, as entries
 * of the command's gv_opt table: the embedded default scene, every --scene FILE in order (the
 * later wins key by key), then the scene keys as options (--set key=value, --key value,
 * --key=value) in order, with a command-line x replacing A and f and a command-line A or f
 * replacing x. */
#ifndef HAFF_ARGS_H
#define HAFF_ARGS_H

#include <stdio.h>

#include "gv_opt.h"
#include "gv_scene.h"

/* The origin of the embedded default scene's keys (data/haff/default.scene). */
#define HAFF_EMBEDDED_ORIGIN "embedded default scene"

/* What the command line said of the drive. */
typedef struct {
    int x;  /* --x given */
    int af; /* --A or --f given */
} haff_drive_args;

/* A command's table with the scene part appended (haff_args_table), and the state of its two
 * passes over argv. */
typedef struct {
    gv_scene *sc;
    int argc;
    char **argv;
    int apply; /* 0: the pass that loads the --scene files; 1: the one that sets the keys */
    haff_drive_args drive;
    gv_opt *opts; /* the command's own options, then --scene, --set and every scene key */
    size_t n, nown;
    char (*names)[64]; /* the scene key options' names */
} haff_scene_opts;

/* The number of entries the scene part adds after the command's own (--scene and --set). */
#define HAFF_ARGS_NSCENE 2

/* s->opts: own[0..nown-1], then --scene, --set and an option for every key of sc (`--e-wall`
 * and `--e_wall` alike); an own option wins over a key of the same name. GV_OK or GV_ENOMEM;
 * free with haff_args_free. */
int haff_args_table(haff_scene_opts *s, gv_scene *sc, const gv_opt *own, size_t nown);
void haff_args_free(haff_scene_opts *s);

/* The option lines of a command's --help (gv_opt_help): own[0..nown-1], --scene and --set
 * (the scene keys are gv_scene_print_keys's). */
void haff_args_help(FILE *f, const gv_opt *own, size_t nown);

/* argv[2..] against s->opts into s->sc: the embedded scene, every --scene FILE (warnings of the
 * loads to stderr), then the options in order; then x against A and f (haff_args_drive). `cmd`
 * ("haff solve") names the command. *help: -h/--help seen, nothing else done. */
int haff_args_parse(int argc, char **argv, haff_scene_opts *s, const char *cmd, int *help);

/* After the options: x and A, f are exclusive on the command line; the one given replaces the
 * other's scene value. GV_OK or GV_EINVAL. */
int haff_args_drive(gv_scene *sc, const haff_drive_args *d);

#endif
