/* fuzz_argv_haff_paper.c: haff/analysis/paper.c for fuzz_argv_haff: gv_mkdir (of -o OUTDIR), its
 * first step of work once the options are parsed and checked (and --qi-fit's file read), is
 * a stand-in that stops there; output paths are probed only in the scratch directory. */
#define gv_check_output_path fuzz_check_output_path
#define gv_mkdir fuzz_haff_paper_mkdir
#include "paper.c"

int fuzz_haff_paper_mkdir(const char *dir)
{
    return GV_FAIL(GV_EINVAL, "fuzz: -o %s: not created", dir);
}
