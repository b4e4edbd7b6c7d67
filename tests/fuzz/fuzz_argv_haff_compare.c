/* fuzz_argv_haff_compare.c: haff/cli/cmd_compare.c and analysis/bed.c for fuzz_argv_haff
 * (haff compare, and haff_read_mdruns for haff fit too): gv_mdrun_find, the first step of work once the options
 * are parsed and checked, is a stand-in that stops there; output paths are probed only in
 * the scratch directory. */
#define gv_check_output_path fuzz_check_output_path
#define gv_mdrun_find fuzz_mdrun_find
#include "bed.c"
#include "cmd_compare.c"

int fuzz_mdrun_find(const char *path, char ***dirs, size_t *n)
{
    *dirs = NULL;
    *n = 0;
    return GV_FAIL(GV_EINVAL, "fuzz: --md %s: not read", path);
}
