/* fuzz_argv_haff.h: between fuzz_argv_haff.c and the copies of haff's command sources it
 * links (fuzz_argv_haff_bench.c, fuzz_argv_haff_compare.c, fuzz_argv_haff_fit.c). */
#ifndef FUZZ_ARGV_HAFF_H
#define FUZZ_ARGV_HAFF_H

#include <setjmp.h>
#include <stddef.h>

/* Where haff bench's stand-in for gv_project_version (its first call after the options)
 * returns to: set by fuzz_argv_haff.c around each call of main(). */
extern jmp_buf fuzz_haff_bench_jmp;
const char *fuzz_haff_bench_start(void);

/* compare's and fit's stand-in for gv_mdrun_find (their first step of work). */
int fuzz_mdrun_find(const char *path, char ***dirs, size_t *n);

#endif
