/* fuzz_argv_haff.c: libFuzzer target for haff's command line (haff/cli/main.c, cmd_solve.c, and the
 * option parsing of haff/cli/cmd_bench.c, compare.c, cmd_fit.c and paper.c). The
 * input is split into arguments at NUL and newline bytes (at most 32, fuzz_argv_split):
 * "solve\n--x\n2\n" is `haff solve --x 2`. Then, in a scratch directory that holds a few
 * files to name (below):
 *   haff solve ...  solve_parse: options into the scene, the request, the output paths;
 *                   then the closure's setup on that model (haff_solver_new), no solve;
 *   haff sweep ...  sweep_parse: the same for a sweep, with its range of x;
 *   anything else   main() itself: --help, --version, keys, unknown commands, and bench,
 *                   compare, fit and paper, which parse and validate their options and are
 *                   then stopped at their first step of work by stand-ins compiled into
 *                   their own copies (fuzz_argv_haff_bench.c, _compare.c, _fit.c,
 *                   _paper.c): bench before its first timing, compare and fit before
 *                   reading md runs (gv_mdrun_find), paper before creating -o (gv_mkdir).
 * Nothing is solved and nothing is written outside the scratch directory, where
 * gv_check_output_path probes (fuzz_check_output_path refuses other paths). A rejected solve
 * or sweep command line must be GV_EINVAL with a message (exit 2); any crash, leak, undefined
 * behaviour or abort is a finding.
 *
 * Build (clang): cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DGV_FUZZ=ON
 * Run:           mkdir -p NEW && build-fuzz/bin/fuzz_argv_haff NEW tests/fuzz/corpus_argv_haff \
 *                  -max_len=8192 -dict=tests/fuzz/argv_haff.dict -close_fd_mask=3 \
 *                  -artifact_prefix=$PWD/ -max_total_time=600
 * (new inputs go to NEW, the seed corpus is only read; -artifact_prefix absolute, since the
 * inputs run in the scratch directory; FUZZ_ARGV_VERBOSE=1 fuzz_argv_haff FILE shows what
 * one input does.)
 */
int haff_cli_main(int argc, char **argv);
#define main haff_cli_main
#define gv_check_output_path fuzz_check_output_path
#include "main.c"
#include "cmd_solve.c"
#undef main

#include <setjmp.h>
#include <stdint.h>

#include "fuzz_argv.h"
#include "fuzz_argv_haff.h"

extern const char haff_default_scene[];
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

jmp_buf fuzz_haff_bench_jmp;

/* main(), from which haff bench comes back here by longjmp once its options are parsed. */
static int guarded_main(int argc, char **argv)
{
    if (setjmp(fuzz_haff_bench_jmp)) return 0;
    return haff_cli_main(argc, argv);
}

/* The scratch directory: a scene file, a directory, a plain file and an md run directory. */
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    gv_init();
    static const fuzz_argv_file files[] = {
        {"scene", haff_default_scene},
        {"fit.scene", "t = 0.5\nr = 1\ngamma = 2\na = 3\n"},
        {"d", NULL},
        {"f", "not a directory\n"},
        {"run", NULL},
        {"run/summary.json", "{}\n"},
    };
    fuzz_argv_scratch("haff", files, sizeof files / sizeof files[0]);
    return 0;
}

/* The closure's setup on the validated request (what the solve starts with). */
static void setup(const haff_request *rq)
{
    int rc;
    haff_solver *s = haff_solver_new(rq, &rc);
    haff_solver_free(s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char **av;
    int ac = fuzz_argv_begin(data, size, "haff", &av);
    if (ac < 0) return 0;
    int solve = ac > 1 && !strcmp(av[1], "solve"), sweep = ac > 1 && !strcmp(av[1], "sweep");
    if (solve || sweep) {
        gv_scene *sc = haff_scene_alloc();
        if (sc) {
            cli_opts o = {0};
            int help = 0, auto_closure = 0, rc;
            haff_request rq;
            rc = solve ? solve_parse(ac, av, sc, &o, &help, &auto_closure, &rq)
                       : sweep_parse(ac, av, sc, &o, &help, &rq);
            fuzz_argv_check(solve ? "solve_parse" : "sweep_parse", rc);
            if (!rc && !help) setup(&rq);
            gv_scene_free(sc);
        }
    } else {
        (void)fuzz_argv_call_main(guarded_main, ac, av);
    }
    fuzz_argv_end(ac, av);
    return 0;
}
