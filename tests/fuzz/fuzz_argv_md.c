/* fuzz_argv_md.c: libFuzzer target for md's command line (md/cli/md_main.c). The input is split
 * into arguments at NUL and newline bytes (at most 32, fuzz_argv_split): "run\n-o\nd\n" is
 * `md run -o d`. Then, in a scratch directory that holds a few files to name (below):
 *   md run ...    md_run_parse: options, scene file or default scene, --set, parameters,
 *                 --resume DIR's checkpoint, -o (everything `md run` checks before a run);
 *   md bench ...  md_bench_parse: options and the validation of every case;
 *   anything else main() itself: --help, usage, unknown commands, and `md sweep`, whose
 *                 options cmd_sweep parses before md_sweep_load, which is a stand-in here
 *                 that stops it (the sweep file's parser is fuzz_sweep's), and `md snapshot`,
 *                 which reads and checks the named dump (none of the scratch files is one)
 *                 before it probes -o or looks for gnuplot.
 * Nothing is simulated and nothing is written outside the scratch directory, where
 * gv_check_output_path probes (fuzz_check_output_path refuses other paths) and the output
 * directory check below makes and removes the directory. A rejected `md run` or `md bench`
 * command line must be GV_EINVAL with a message (exit 2), and an accepted `md run` must have
 * an output directory that exists or can be made; any crash, leak, undefined behaviour or
 * abort is a finding.
 *
 * Build (clang): cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DGV_FUZZ=ON
 * Run:           mkdir -p NEW && build-fuzz/bin/fuzz_argv_md NEW tests/fuzz/corpus_argv_md \
 *                  -max_len=8192 -dict=tests/fuzz/argv_md.dict -close_fd_mask=3 \
 *                  -artifact_prefix=$PWD/ -max_total_time=600
 * (new inputs go to NEW, the seed corpus is only read; -artifact_prefix absolute, since the
 * inputs run in the scratch directory; FUZZ_ARGV_VERBOSE=1 fuzz_argv_md FILE shows what
 * one input does.)
 */
int md_cli_main(int argc, char **argv);
#define main md_cli_main
#define gv_check_output_path fuzz_check_output_path
#define md_sweep_load fuzz_md_sweep_load
#include "md_main.c"
#undef main

#include <stdint.h>

#include "fuzz_argv.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

/* md sweep's first step of work, after its arguments are parsed: stop there. */
int fuzz_md_sweep_load(md_sweep *sw, const char *path, const char *dir)
{
    memset(sw, 0, sizeof *sw);
    return GV_FAIL(GV_EINVAL, "fuzz: sweep file '%s' not loaded (-o %s)", path, dir);
}

/* What md_run_parse accepted can be used: a scene, and an output directory that exists or
 * that mkdir can create (md creates it at the end or at the first checkpoint; one it cannot
 * would fail the command after the whole run). Accepted directories are inside the scratch
 * directory (fuzz_check_output_path); one made here is removed at once. */
static void check_outdir_made(const md_run_args *a)
{
    struct stat st;
    if (!a->sc || !a->outdir) {
        fprintf(stderr, "fuzz_argv: md_run_parse accepted no scene or no output directory\n");
        abort();
    }
    if (stat(a->outdir, &st) == 0) return;
    if (mkdir(a->outdir, 0777) != 0) {
        fprintf(stderr, "fuzz_argv: md_run_parse accepted -o %s, which mkdir refuses: %s\n",
                a->outdir, strerror(errno));
        abort();
    }
    rmdir(a->outdir);
}

/* The scratch directory: a scene and a sweep file, a directory, a plain file, a run with a
 * checkpoint to resume and a complete one. */
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    gv_init();
    static const fuzz_argv_file files[] = {
        {"scene", md_default_scene},
        {"sweep", "N = 50\nf = 20, 50\nx = 1\n"},
        {"d", NULL},
        {"f", "not a directory\n"},
        {"ck", NULL},
        {"ck/checkpoint", NULL},
        {"ck/checkpoint/scene", md_default_scene},
        {"done", NULL},
        {"done/summary.json", "{}\n"},
    };
    fuzz_argv_scratch("md", files, sizeof files / sizeof files[0]);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char **av;
    int ac = fuzz_argv_begin(data, size, "md", &av);
    if (ac < 0) return 0;
    if (ac > 1 && !strcmp(av[1], "run")) {
        md_run_args a;
        int rc = md_run_parse(ac, av, &a);
        fuzz_argv_check("md_run_parse", rc);
        if (!rc && !a.help && !a.complete) check_outdir_made(&a);
        gv_scene_free(a.sc);
    } else if (ac > 1 && !strcmp(av[1], "sweep")) {
        md_sweep_args w;
        fuzz_argv_check("md_sweep_parse", md_sweep_parse(ac, av, &w));
    } else if (ac > 1 && !strcmp(av[1], "bench")) {
        md_bench_args b;
        fuzz_argv_check("md_bench_parse", md_bench_parse(ac, av, &b));
    } else {
        (void)fuzz_argv_call_main(md_cli_main, ac, av);
    }
    fuzz_argv_end(ac, av);
    return 0;
}
