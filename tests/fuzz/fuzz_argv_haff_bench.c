/* fuzz_argv_haff_bench.c: haff/cli/cmd_bench.c for fuzz_argv_haff, with its first call after
 * the options (gv_project_version, in the header it prints) a stand-in that jumps back to
 * the fuzz target: the options are parsed and checked, no benchmark runs. */
#define gv_project_version fuzz_haff_bench_start
#include "cmd_bench.c"

#include "fuzz_argv_haff.h"

const char *fuzz_haff_bench_start(void)
{
    longjmp(fuzz_haff_bench_jmp, 1);
}
