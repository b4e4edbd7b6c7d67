/* commands.h: the commands of the `haff` program (cli/), one file each, dispatched by main.c.
 * argv[1] is the command's name. Each returns a gv error code (< 0) with its message
 * recorded, which main reports (gv_report) and turns into the exit status, or GV_OK; haff
 * solve and haff sweep may also return 3, the exit status of a result that misses the
 * tolerance asked for (written, with converged = false). */
#ifndef HAFF_COMMANDS_H
#define HAFF_COMMANDS_H

/* haff solve, haff sweep (cmd_solve.c) */
int haff_solve_main(int argc, char **argv);
int haff_sweep_main(int argc, char **argv);
/* haff compare: every closure against md runs (cmd_compare.c) */
int haff_compare_main(int argc, char **argv);
/* haff fit: Haff's constants from md runs (cmd_fit.c) */
int haff_fit_main(int argc, char **argv);
/* haff paper: the paper's tables and figure data (cmd_paper.c; analysis/paper.c) */
int haff_paper_main(int argc, char **argv);
/* haff asymptotics: the paper's I0 asymptotics against the exact I0 (cmd_asymptotics.c) */
int haff_asymptotics_main(int argc, char **argv);
/* haff cycle: the bed over one vibration cycle, the time-dependent kinetic model (cmd_cycle.c) */
int haff_cycle_main(int argc, char **argv);
/* haff bench: the work-precision benchmark (cmd_bench.c) */
int haff_bench_main(int argc, char **argv);

#endif
