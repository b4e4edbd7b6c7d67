/* cmd_bench.h: the parse step of `haff bench` (cmd_bench.c). haff_bench_main (commands.h)
 * parses with this, then times and prints; tests/fuzz/fuzz_argv_haff.c calls it directly. */
#ifndef HAFF_CMD_BENCH_H
#define HAFF_CMD_BENCH_H

/* The options of `haff bench`. */
typedef struct {
    long repeats, stages;
    int no_scipy;
} haff_bench_args;

/* ARGV into *a (its defaults first: 9 repeats, 6 stages). *help: -h/--help seen, nothing
 * else done. GV_OK or GV_EINVAL with the message recorded; nothing to free. */
int haff_bench_parse(int argc, char **argv, haff_bench_args *a, int *help);

#endif
