/* cmd_cycle.h: the parse step of `haff cycle` (cmd_cycle.c): the command line and the scene
 * keys validated before anything is read or solved. haff_cycle_main (commands.h) parses with
 * the same function; tests/fuzz/fuzz_argv_haff.c calls this one directly. */
#ifndef HAFF_CMD_CYCLE_H
#define HAFF_CMD_CYCLE_H

/* Parse argv (argv[1] = "cycle") into a scratch job and release it. *help: -h/--help seen,
 * nothing else done. GV_OK, or GV_EINVAL / GV_ENOMEM with the message recorded. */
int haff_cycle_check_args(int argc, char **argv, int *help);

#endif
