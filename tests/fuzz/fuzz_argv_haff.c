/* fuzz_argv_haff.c: libFuzzer target for haff's command line (haff/cli/). The input is split
 * into arguments at NUL and newline bytes (at most 32, fuzz_argv_split): "solve\n--x\n2\n"
 * is `haff solve --x 2`. Then, in a scratch directory that holds a few files to name (below),
 * the command named by the first argument has its parse step called, the function its
 * haff_*_main starts with (cli/cmd_*.h: everything the command checks before any work):
 *   solve, sweep   haff_solve_parse, haff_sweep_parse: options into the scene, the request,
 *                  the output paths; then the closure's setup on that model
 *                  (haff_solver_new), no solve;
 *   compare, fit   haff_compare_parse, haff_fit_parse: options, closures, output paths (no
 *                  md run is read);
 *   paper          haff_paper_parse: options, --md a directory, --qi-fit read and checked
 *                  as a scene, -o;
 *   asymptotics    haff_asymptotics_parse: options, the scene's QI bed, output paths;
 *   bench          haff_bench_parse;
 *   cycle          haff_cycle_check_args: options and scene keys, nothing read or solved;
 *   anything else  main() itself (cli/main.c, compiled in with main renamed): --help,
 *                  --version, keys, unknown commands.
 * The command sources are compiled into this target with gv_check_output_path replaced by
 * fuzz_check_output_path (tests/fuzz/CMakeLists.txt), which probes only inside the scratch
 * directory; nothing is solved and nothing is written outside it. A rejected command line
 * must be GV_EINVAL (or GV_ENOMEM) with a message (exit 2); any crash, leak, undefined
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
#include "main.c"
#undef main

#include <stdint.h>

#include "cmd_asymptotics.h"
#include "cmd_bench.h"
#include "cmd_compare.h"
#include "cmd_cycle.h"
#include "cmd_fit.h"
#include "cmd_paper.h"
#include "cmd_solve.h"
#include "fuzz_argv.h"

extern const char haff_default_scene[];
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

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

/* solve or sweep: the parse, then the closure's setup on the validated request (what the
 * solve starts with). */
static void solve_or_sweep(int sweep, int ac, char **av)
{
    haff_solve_args a;
    int help, rc = sweep ? haff_sweep_parse(ac, av, &a, &help) : haff_solve_parse(ac, av, &a, &help);
    fuzz_argv_check(sweep ? "haff_sweep_parse" : "haff_solve_parse", rc);
    if (!rc && !help) {
        haff_solver *s = haff_solver_new(&a.rq, &rc);
        haff_solver_free(s);
    }
    haff_solve_args_free(&a);
}

/* The parse step of command av[1]; 0 if it is not one of those (main() then). */
static int parse_command(int ac, char **av)
{
    const char *c = av[1];
    int help;
    if (!strcmp(c, "solve") || !strcmp(c, "sweep")) {
        solve_or_sweep(!strcmp(c, "sweep"), ac, av);
    } else if (!strcmp(c, "compare")) {
        haff_compare_args a;
        fuzz_argv_check("haff_compare_parse", haff_compare_parse(ac, av, &a, &help));
        haff_compare_args_free(&a);
    } else if (!strcmp(c, "fit")) {
        haff_fit_args a;
        fuzz_argv_check("haff_fit_parse", haff_fit_parse(ac, av, &a, &help));
        haff_fit_args_free(&a);
    } else if (!strcmp(c, "paper")) {
        haff_paper_args a;
        fuzz_argv_check("haff_paper_parse", haff_paper_parse(ac, av, &a, &help));
        haff_paper_args_free(&a);
    } else if (!strcmp(c, "asymptotics")) {
        haff_asymptotics_args a;
        fuzz_argv_check("haff_asymptotics_parse", haff_asymptotics_parse(ac, av, &a, &help));
        haff_asymptotics_args_free(&a);
    } else if (!strcmp(c, "bench")) {
        haff_bench_args a;
        fuzz_argv_check("haff_bench_parse", haff_bench_parse(ac, av, &a, &help));
    } else if (!strcmp(c, "cycle")) {
        fuzz_argv_check("haff_cycle_check_args", haff_cycle_check_args(ac, av, &help));
    } else {
        return 0;
    }
    return 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char **av;
    int ac = fuzz_argv_begin(data, size, "haff", &av);
    if (ac < 0) return 0;
    if (ac < 2 || !parse_command(ac, av)) (void)fuzz_argv_call_main(haff_cli_main, ac, av);
    fuzz_argv_end(ac, av);
    return 0;
}
