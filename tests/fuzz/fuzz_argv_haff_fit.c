/* fuzz_argv_haff_fit.c: haff/cli/cmd_fit.c for fuzz_argv_haff: its output path is probed
 * only in the scratch directory; the md runs are read by fuzz_argv_haff_compare.c's
 * haff_read_mdruns, which stops at gv_mdrun_find. */
#define gv_check_output_path fuzz_check_output_path
#include "cmd_fit.c"
