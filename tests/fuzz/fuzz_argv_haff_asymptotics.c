/* fuzz_argv_haff_asymptotics.c: haff/cli/cmd_asymptotics.c for fuzz_argv_haff: its output paths
 * are probed only in the scratch directory, gnuplot counts as present and is never started
 * (popen fails, so a --plot stops at its first step of drawing); the tables themselves are
 * computed (a few milliseconds). */
#define gv_check_output_path fuzz_check_output_path
#define system fuzz_system
#define popen fuzz_popen
#include "cmd_asymptotics.c"

int fuzz_system(const char *cmd)
{
    (void)cmd;
    return 0;
}

FILE *fuzz_popen(const char *cmd, const char *mode)
{
    (void)cmd, (void)mode;
    return NULL;
}
