/* test_md_cli.c: the `md` command line: help, bad input (exit 2, a message naming the key,
 * nothing written), outputs and their keys, determinism for a seed, the rest pile of the
 * paper's N = 50, W = 1 scene, and a sweep point's checkpoint that is not a regular file.
 *
 * usage: test_md_cli PATH_TO_MD SCRATCH_DIR
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "gv_keys.h"
#include "gv_test.h"

static const char *md_bin, *scratch;
static char out_path[4096], err_path[4096];

/* Run `md ARGS` with stdout/stderr captured in the scratch directory; returns the exit status. */
static int run_md(const char *args)
{
    char cmd[16384];
    snprintf(cmd, sizeof cmd, "%s %s", md_bin, args);
    return gv_test_run(cmd, out_path, err_path);
}

/* Help texts exist and name the commands and keys; an unknown command is bad input. */
static void test_help(void)
{
    GV_CHECK(run_md("--help") == 0, "md --help exits 0");
    GV_CHECK(gv_test_file_has(out_path, "md run") && gv_test_file_has(out_path, "md bench"),
             "md --help names both commands");
    GV_CHECK(run_md("run --help") == 0, "md run --help exits 0");
    GV_CHECK(gv_test_file_has(out_path, "integrator") && gv_test_file_has(out_path, "cell_h") &&
                 gv_test_file_has(out_path, "top_gap") && gv_test_file_has(out_path, "mass"),
             "md run --help lists the scene keys");
    GV_CHECK(run_md("bench --help") == 0, "md bench --help exits 0");
    GV_CHECK(run_md("frobnicate") == 2, "unknown command exits 2");
    /* every command `md --help` lists ("md NAME" at the start of a usage line) answers -h and
     * --help: exit 0, its usage line on stdout, nothing on stderr */
    GV_CHECK(run_md("-h") == 0, "md -h exits 0");
    GV_CHECK(gv_test_every_help(md_bin, "md", out_path, err_path) >= 5,
             "md --help lists its commands (run, sweep, snapshot, bench, lammps)");
}

/* One bad-input case: exit 2, stderr names `needle`, the output directory is not created. */
static void bad_case(const char *args, const char *needle)
{
    char dir[4200], full[8600], what[9000];
    snprintf(dir, sizeof dir, "%s/bad_out", scratch);
    snprintf(full, sizeof full, "run %s -o %s", args, dir);
    int st = run_md(full);
    snprintf(what, sizeof what, "'%s' exits 2", args);
    GV_CHECK(st == 2, what);
    snprintf(what, sizeof what, "'%s': message names '%s'", args, needle);
    GV_CHECK(gv_test_file_has(err_path, needle), what);
    snprintf(what, sizeof what, "'%s': no output directory", args);
    GV_CHECK(!gv_test_exists(dir), what);
}

/* Out-of-range values, unknown keys and options, malformed and missing scene files. */
static void test_bad_input(void)
{
    bad_case("--set foo=1", "foo");
    bad_case("--set N=0", "N");
    bad_case("--set N=2.5", "N");
    bad_case("--set dt=0", "dt");
    bad_case("--set dt=-1e-6", "dt");
    bad_case("--set A=-0.1", "A");
    bad_case("--set dt=2e-5", "t_c/5"); /* t_c = 4.55e-5 for the mean pair */
    bad_case("--set dt=6e-6", "smallest pair"); /* 3.5 steps for r = 0.06, Gear needs 4.1 */
    bad_case("--set gamma_s=3e4", "gamma_s");   /* gamma_s dt = 0.15 > 0.12 (Gear) */
    bad_case("--set radius_sd=0.1", "radius_sd");
    bad_case("--set radius_sd=0.05", "radius_sd");
    bad_case("--set integrator=rk4", "integrator");
    bad_case("--set mass=cube", "mass");
    bad_case("--set W=0.3", "W");
    bad_case("--set f=0", "f");
    bad_case("--set gamma_n=1e7", "overdamped");
    bad_case("--set top_gap=1", "top_gap");
    bad_case("--set kn=abc", "kn");
    bad_case("--set relax_max_steps=5000", "relax_max_steps"); /* below relax_steps = 1e5 */
    bad_case("--set relax_tol=-1", "relax_tol");
    bad_case("--bogus", "--bogus");
    /* combinations that used to fail or mislead only at the end of the run */
    bad_case("--set relax_steps=0", "relax_steps = 0"); /* was: no relaxation, "settled" */
    bad_case("--set relax_steps=1000 --set relax_max_steps=2999", "relax_max_steps");
    bad_case("--set measure_cycles=0.002", "measure_cycles"); /* 8 steps, no sample */
    bad_case("--set measure_cycles=1 --set sample_interval=5000", "sample_interval");
    bad_case("--set A=60 --set cell_h=1e-4", "cell_h");
    char scene[4200], args[8600];
    snprintf(scene, sizeof scene, "%s/bad.scene", scratch);
    FILE *f = fopen(scene, "w");
    if (f) {
        fputs("N = 50\nW = 1\nthis line is wrong\n", f);
        fclose(f);
    }
    snprintf(args, sizeof args, "%s", scene);
    bad_case(args, "bad.scene:3");
    snprintf(args, sizeof args, "%s/no_such.scene", scratch);
    bad_case(args, "no_such.scene");
}

/* The haff-only key `closure` is validated by md too, against the schema's closure names
 * (GV_CLOSURES, the list haff's registry is built from; test_registry checks that side): an
 * unknown name is refused, exit 2, with a message naming the key and the allowed values, from
 * a scene file and from --set; every closure and auto is accepted (md sweep --list validates
 * every point and runs nothing). */
static void test_closure_key(void)
{
    char scene[4200], args[8600], needle[256];
    snprintf(needle, sizeof needle, "closure = 'nonsense' is not allowed: expected one of %s",
             GV_CLOSURE_CHOICES);
    bad_case("--set closure=nonsense", needle);
    snprintf(scene, sizeof scene, "%s/bad_closure.scene", scratch);
    FILE *f = fopen(scene, "w");
    if (f) {
        fputs("N = 50\nclosure = nonsense\n", f);
        fclose(f);
    }
    bad_case(scene, "bad_closure.scene:2");
    bad_case(scene, needle);
#define LIST_ITEM(n) #n ", "
    const char *all = GV_CLOSURES(LIST_ITEM) "auto";
#undef LIST_ITEM
    snprintf(scene, sizeof scene, "%s/closures.sweep", scratch);
    if ((f = fopen(scene, "w"))) {
        fprintf(f, "N = 50\nclosure = %s\n", all);
        fclose(f);
    }
    snprintf(args, sizeof args, "sweep %s --list -o %s/closures_out", scene, scratch);
    int st = run_md(args);
    GV_CHECK(st == 0, "md sweep --list accepts closure = every closure and auto");
#define LISTED(n) GV_CHECK(gv_test_file_has(out_path, "closure" #n), "md lists closure = " #n);
    GV_CLOSURES(LISTED)
#undef LISTED
    GV_CHECK(gv_test_file_has(out_path, "closureauto"), "md lists closure = auto");
}

/* An output directory that cannot be written is bad input, found before the run (it used to
 * fail with exit 1 after all the work): empty, under /proc, or with an output file name taken
 * by a directory. */
static void test_bad_outdir(void)
{
    char dir[4200], args[8600];
    const char *quick = "run --set relax_tol=0 --set relax_steps=10 --set transient_cycles=0 "
                        "--set measure_cycles=0.01 --set runs=1 --quiet";
    snprintf(args, sizeof args, "%s -o ''", quick);
    GV_CHECK(run_md(args) == 2 && gv_test_file_has(err_path, "-o"), "-o '': exit 2 naming -o");
    snprintf(args, sizeof args, "%s -o /proc/md_test_out", quick);
    GV_CHECK(run_md(args) == 2 && gv_test_file_has(err_path, "/proc"), "-o /proc/...: exit 2");
    snprintf(dir, sizeof dir, "%s/taken", scratch);
    snprintf(args, sizeof args, "mkdir -p '%s/summary.json'", dir);
    GV_CHECK(gv_test_run(args, NULL, NULL) == 0, "scratch directory made");
    snprintf(args, sizeof args, "%s -o %s", quick, dir);
    GV_CHECK(run_md(args) == 2 && gv_test_file_has(err_path, "summary.json") &&
                 gv_test_file_has(err_path, "directory"),
             "-o DIR with DIR/summary.json a directory: exit 2 naming it");
    snprintf(dir, sizeof dir, "%s/fresh/", scratch);
    snprintf(args, sizeof args, "%s -o %s", quick, dir);
    GV_CHECK(run_md(args) == 0, "-o a new directory (trailing slash) is accepted");
}

/* `md bench` options: each value parsed strictly (decimal only, whole text, in range), exit 2
 * with a message naming the option; combinations checked before any case runs, naming the
 * options; a tiny run gives finite timings for all three cases (--particle-steps below 5000
 * used to give 0 steps for N = 5000 and a division by zero). */
static void test_bench_options(void)
{
    static const char *const bad[][2] = {
        {"--repeats 0x10", "--repeats"},        {"--repeats ' 5'", "--repeats"},
        {"--repeats 5x", "--repeats"},          {"--repeats 1.5", "--repeats"},
        {"--repeats 0", "--repeats"},           {"--repeats 1001", "--repeats"},
        {"--repeats", "--repeats"},             {"--particle-steps 999", "--particle-steps"},
        {"--particle-steps inf", "--particle-steps"}, {"--particle-steps 1e400", "--particle-steps"},
        {"--relax-steps -1", "--relax-steps"},  {"--relax-steps 1e9", "--relax-steps"},
        {"--n 0 --width 1", "--n"},             {"--n 2.5 --width 1", "--n"},
        {"--n 50 --width inf", "--width"},      {"--n 50 --width 1e6", "--width"},
        {"--n 50 --width 0", "--width"},        {"--n 50 --width 1,5", "--width"},
        {"--skin nan", "--skin"},               {"--skin 0x0.1", "--skin"},
        {"--skin 1", "--skin"},                 {"--skin 0.5", "--skin"}, /* W = 1 too narrow */
        {"--n 50 --width 0.3", "--width"},      {"--n 1000000 --width 1", "--n"},
        {"--n 50", "--width"},                  {"--integrator gear", "--integrator"},
        {"--n 50 --width 1 --integrator rk4", "--integrator"}, {"--bogus", "--bogus"},
        {"--threads 0", "--threads"},           {"--threads 65", "--threads"},
        {"--n 50 --width 1 --threads 1,", "--threads"}, {"--n 50 --width 1 --threads 1,x", "--threads"},
        {"--n 50 --width 1 --threads 1.5", "--threads"}, {"--threads 1,2", "--threads"}};
    char args[8600], what[9000];
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        snprintf(args, sizeof args, "bench --relax-steps 0 --particle-steps 1000 --repeats 1 %s",
                 bad[k][0]);
        int st = run_md(args);
        snprintf(what, sizeof what, "md bench %s: exit 2 naming %s", bad[k][0], bad[k][1]);
        GV_CHECK(st == 2 && gv_test_file_has(err_path, bad[k][1]), what);
    }
    GV_CHECK(run_md("bench --relax-steps 0 --particle-steps 1000 --repeats 1") == 0,
             "md bench with the smallest budget runs");
    char *o = gv_test_slurp(out_path);
    GV_CHECK(o && strstr(o, "5000") && !strstr(o, "nan") && !strstr(o, "inf"),
             "md bench: finite timings for all three cases");
    free(o);
    GV_CHECK(run_md("bench --n 50 --width 1 --integrator verlet --relax-steps 0 "
                    "--particle-steps 2e3 --repeats 1") == 0 &&
                 gv_test_file_has(out_path, "integrator=verlet") && gv_test_file_has(out_path, "steps=40 "),
             "md bench single case with exponent notation (2e3 particle-steps: 40 steps)");
    GV_CHECK(run_md("bench --n 50 --width 1 --integrator verlet --relax-steps 0 "
                    "--particle-steps 2e3 --repeats 1 --threads 2,1") == 0 &&
                 gv_test_file_has(out_path, "threads=2 ") && gv_test_file_has(out_path, "threads=1 "),
             "md bench --threads 2,1: a line for each count");
    /* the roofline: every phase's row with a finite fraction of its bound */
    GV_CHECK(run_md("bench --n 50 --width 1 --integrator gear --relax-steps 0 "
                    "--particle-steps 2e3 --repeats 1 --roofline") == 0,
             "md bench --roofline runs");
    o = gv_test_slurp(out_path);
    static const char *const rows[] = {"# roofline N=50 integrator=gear", "of_bound", "force ",
                                       "gear corrector + disp. test ", "displacement test ",
                                       "rebuild: cells, reorder ", "rebuild: pair search ",
                                       "rebuild: history, plates ", "step (phases) ",
                                       "# machine: triad GB/s"};
    int all = o != NULL && !strstr(o, "nan") && !strstr(o, "inf");
    for (size_t k = 0; all && k < sizeof rows / sizeof rows[0]; k++) all = strstr(o, rows[k]) != NULL;
    GV_CHECK(all, "md bench --roofline: the phase rows, the bound and the machine, all finite");
    free(o);
    GV_CHECK(run_md("bench --n 50 --width 1 --checkpoint --roofline") == 2 &&
                 gv_test_file_has(err_path, "--roofline"),
             "md bench --roofline --checkpoint: exit 2 naming --roofline");
}

/* A sweep resumes from the checkpoints in its point directories: one that is a FIFO (which
 * would block the run that opens it) or a link to /dev/zero (which would never end) is
 * refused when the sweep file is loaded, exit 2 naming it, under `timeout -k 5 10` (124 or
 * 137: a hang; SIGTERM alone does not end an md whose run thread is blocked in open()). */
static void test_sweep_checkpoint_input(void)
{
    char sweep[4200], dir[3000], ck[3100], cmd[16384];
    snprintf(sweep, sizeof sweep, "%s/ck.sweep", scratch);
    snprintf(dir, sizeof dir, "%s/ck_sweep", scratch);
    snprintf(ck, sizeof ck, "%s/p1/checkpoint/run-0000.ckpt", dir);
    FILE *f = fopen(sweep, "w");
    GV_CHECK(f && fputs("relax_tol = 0\nrelax_steps = 10\ntransient_cycles = 0\n"
                        "measure_cycles = 0.01\nruns = 1\n[points]\nname, N\np1, 30\n", f) >= 0,
             "sweep file written");
    if (f) fclose(f);
    snprintf(cmd, sizeof cmd, "timeout -k 5 10 %s sweep %s -o %s --quiet", md_bin, sweep, dir);
    GV_CHECK(gv_test_run(cmd, out_path, err_path) == 0, "a one-point sweep runs");
    static const char *const make[2] = {"mkfifo", "ln -s /dev/zero"};
    for (int k = 0; k < 2; k++) {
        snprintf(cmd, sizeof cmd, "rm -rf %s/p1/summary.json %s/p1/checkpoint && "
                                  "mkdir %s/p1/checkpoint && %s %s", dir, dir, dir, make[k], ck);
        GV_CHECK(gv_test_run(cmd, NULL, NULL) == 0, "checkpoint replaced");
        snprintf(cmd, sizeof cmd, "timeout -k 5 10 %s sweep %s -o %s --quiet", md_bin, sweep, dir);
        int st = gv_test_run(cmd, out_path, err_path);
        char what[200];
        snprintf(what, sizeof what, "sweep with a checkpoint made by '%s': exit 2 (got %d)",
                 make[k], st);
        GV_CHECK(st == 2, what);
        GV_CHECK(gv_test_file_has(err_path, "run-0000.ckpt' is ") &&
                     gv_test_file_has(err_path, ", not a regular file"),
                 "the message names the checkpoint and what it is");
    }
}

/* A short protocol (N = 30, W = 1) so the determinism test is fast. */
#define SHORT                                                                                      \
    "--set N=30 --set relax_steps=20000 --set transient_cycles=2 "                                 \
    "--set measure_cycles=10 --set runs=2 --set A=0.04"

/* Same seed: byte-identical fields; other seed: different; the JSON summary keys. */
static void test_determinism_and_outputs(void)
{
    char args[8600], f1[4300], f2[4300], f3[4300];
    for (int k = 0; k < 3; k++) {
        snprintf(args, sizeof args, "run " SHORT " --set seed=%d -o %s/det%d --quiet",
                 k < 2 ? 17 : 18, scratch, k);
        GV_CHECK(run_md(args) == 0, "short run succeeds");
    }
    snprintf(f1, sizeof f1, "%s/det0/fields.csv", scratch);
    snprintf(f2, sizeof f2, "%s/det1/fields.csv", scratch);
    snprintf(f3, sizeof f3, "%s/det2/fields.csv", scratch);
    char *a = gv_test_data_lines(f1), *b = gv_test_data_lines(f2), *c = gv_test_data_lines(f3);
    GV_CHECK(a && b && c && strlen(a) > 200, "fields.csv written with data");
    GV_CHECK(a && b && strcmp(a, b) == 0, "same seed: byte-identical fields");
    GV_CHECK(a && c && strcmp(a, c) != 0, "different seed: different fields");
    free(a);
    free(b);
    free(c);
    GV_CHECK(gv_test_file_has(f1, "# param seed = 17") && gv_test_file_has(f1, "# version:"),
             "fields.csv header carries seed and version");
    GV_CHECK(gv_test_file_has(f1, "k,y_lo,y,rho,rho_sem"), "fields.csv column header");

    /* one scene for both programs: haff's keys are accepted, change nothing, and are marked
     * as not used in the provenance */
    snprintf(args, sizeof args,
             "run " SHORT " --set seed=17 --set closure=kinetic --set phi_rest=0.8 -o %s/shared --quiet",
             scratch);
    GV_CHECK(run_md(args) == 0, "md accepts haff's keys of a shared scene");
    char f4[4300];
    snprintf(f4, sizeof f4, "%s/shared/fields.csv", scratch);
    char *d = gv_test_data_lines(f4), *a0 = gv_test_data_lines(f1);
    GV_CHECK(a0 && d && strcmp(a0, d) == 0, "haff's keys do not change md's fields");
    GV_CHECK(gv_test_file_has(f4, "# param closure = kinetic") && gv_test_file_has(f4, "not used"),
             "haff's keys marked as not used by md");
    free(a0);
    free(d);

    /* --json: the summary on stdout, with the documented keys */
    snprintf(args, sizeof args, "run " SHORT " --set seed=17 -o %s/det3 --json", scratch);
    GV_CHECK(run_md(args) == 0, "--json run succeeds");
    char *js = gv_test_slurp(out_path);
    cJSON *o = js ? cJSON_Parse(js) : NULL;
    GV_CHECK(o != NULL, "stdout is JSON");
    const char *scalars[] = {"y_exp", "y_cm_rest", "y_center_exp", "np_over_n"};
    for (int k = 0; o && k < 4; k++) {
        cJSON *x = cJSON_GetObjectItem(o, scalars[k]);
        GV_CHECK(x && cJSON_IsNumber(cJSON_GetObjectItem(x, "mean")) &&
                     cJSON_IsNumber(cJSON_GetObjectItem(x, "sem")),
                 scalars[k]);
    }
    cJSON *bot = o ? cJSON_GetObjectItem(o, "bottom") : NULL;
    GV_CHECK(bot && cJSON_GetObjectItem(bot, "rho") && cJSON_GetObjectItem(bot, "T") &&
                 cJSON_GetObjectItem(bot, "T_snapshot"),
             "bottom {rho, T, T_snapshot}");
    cJSON *prof = o ? cJSON_GetObjectItem(o, "profile") : NULL;
    const char *cols[] = {"y", "rho", "rho_sem", "T", "T_sem", "T_snapshot", "vx", "vy"};
    for (int k = 0; prof && k < 8; k++)
        GV_CHECK(cJSON_IsArray(cJSON_GetObjectItem(prof, cols[k])), cols[k]);
    GV_CHECK(o && cJSON_IsNumber(cJSON_GetObjectItem(o, "steps")) &&
                 cJSON_IsNumber(cJSON_GetObjectItem(o, "wall_seconds")) &&
                 cJSON_IsNumber(cJSON_GetObjectItem(o, "ns_per_particle_step")),
             "steps, wall_seconds, ns_per_particle_step");
    cJSON *pv = o ? cJSON_GetObjectItem(o, "provenance") : NULL;
    GV_CHECK(pv && cJSON_IsString(cJSON_GetObjectItem(pv, "seed")) &&
                 cJSON_IsString(cJSON_GetObjectItem(pv, "version")) &&
                 cJSON_IsObject(cJSON_GetObjectItem(pv, "parameters")),
             "provenance {seed, version, parameters}");
    /* steps = runs x (relaxation taken + (transient + measure) cycles x 4000 steps per cycle
     * at f = 50); the relaxation is relax_steps = 20000 plus chunks of 2000 until settled */
    cJSON *rx = o ? cJSON_GetObjectItem(cJSON_GetObjectItem(o, "relax_steps"), "mean") : NULL;
    GV_CHECK(cJSON_IsNumber(rx), "relax_steps {mean, sem}");
    GV_CHECK(o && cJSON_IsTrue(cJSON_GetObjectItem(o, "relax_settled")), "relax_settled true");
    if (o && cJSON_IsNumber(rx)) {
        double relax = rx->valuedouble;
        GV_CHECK(relax >= 20000 + 2 * 2000 && fmod(2 * relax - 2 * 20000, 2000) == 0,
                 "relaxation: relax_steps plus at least two chunks of relax_steps/10");
        gv_check_close(cJSON_GetObjectItem(o, "steps")->valuedouble,
                       2.0 * (relax + 12 * 4000), 0, 0.5, "steps counted");
    }
    cJSON_Delete(o);
    free(js);
    char sj[4300];
    snprintf(sj, sizeof sj, "%s/det3/summary.json", scratch);
    GV_CHECK(gv_test_exists(sj), "summary.json written");
}

/* Field `col` (0-based) of a CSV line into buf (empty fields stay empty); 0 if absent. */
static int csv_field(const char *line, int col, char *buf, size_t cap)
{
    const char *p = line;
    for (int k = 0; k < col; k++) {
        p = strchr(p, ',');
        if (!p) return 0;
        p++;
    }
    size_t len = strcspn(p, ",\n");
    if (len >= cap) return 0;
    memcpy(buf, p, len);
    buf[len] = '\0';
    return 1;
}

/* Column index of `name` in a CSV header line, -1 if absent. */
static int csv_col(const char *header, const char *name)
{
    char buf[256];
    for (int k = 0; csv_field(header, k, buf, sizeof buf); k++)
        if (!strcmp(buf, name)) return k;
    return -1;
}

/* 1 if some field of the CSV text is exactly nan, -nan, inf or -inf. */
static int has_nonfinite_field(const char *text)
{
    static const char *const bad[4] = {"nan", "-nan", "inf", "-inf"};
    for (const char *p = text; *p;) {
        size_t len = strcspn(p, ",\n");
        for (int k = 0; k < 4; k++)
            if (len == strlen(bad[k]) && !strncmp(p, bad[k], len)) return 1;
        p += len;
        if (*p) p++;
    }
    return 0;
}

/* runs = 1: every sem is undefined. The CSV files write it as an empty field (not the text nan),
 * as they do the fields of cells no run occupied; the JSON summary writes null. */
static void test_undefined_fields(void)
{
    char args[8600], path[4300];
    snprintf(args, sizeof args,
             "run --set N=30 --set relax_steps=20000 --set transient_cycles=2 "
             "--set measure_cycles=10 --set runs=1 --set A=0.04 -o %s/one --json",
             scratch);
    GV_CHECK(run_md(args) == 0, "runs = 1 succeeds");
    char *js = gv_test_slurp(out_path);
    cJSON *o = js ? cJSON_Parse(js) : NULL;
    cJSON *ye = o ? cJSON_GetObjectItem(o, "y_exp") : NULL;
    GV_CHECK(ye && cJSON_IsNumber(cJSON_GetObjectItem(ye, "mean")) &&
                 cJSON_IsNull(cJSON_GetObjectItem(ye, "sem")),
             "runs = 1: JSON y_exp.sem is null");
    cJSON_Delete(o);
    free(js);
    const char *files[2] = {"fields.csv", "summary.csv"};
    for (int f = 0; f < 2; f++) {
        snprintf(path, sizeof path, "%s/one/%s", scratch, files[f]);
        char *d = gv_test_data_lines(path);
        GV_CHECK(d && strchr(d, '\n'), files[f]);
        GV_CHECK(d && !has_nonfinite_field(d), "runs = 1: no nan or inf field in the CSV");
        if (!d) continue;
        const char *row = strchr(d, '\n') + 1;
        const char *semcol = f == 0 ? "rho_sem" : "y_exp_sem";
        const char *meancol = f == 0 ? "rho" : "y_exp";
        int cs = csv_col(d, semcol), cm = csv_col(d, meancol), rows = 0, ok = cs >= 0 && cm >= 0;
        for (; ok && *row; row = strchr(row, '\n') ? strchr(row, '\n') + 1 : "") {
            char a[64], b[64];
            ok = csv_field(row, cs, a, sizeof a) && a[0] == '\0' &&
                 csv_field(row, cm, b, sizeof b) && b[0] != '\0';
            rows++;
        }
        char what[128];
        snprintf(what, sizeof what, "runs = 1: %s: %s empty and %s set in all %d rows", files[f],
                 semcol, meancol, rows);
        GV_CHECK(ok && rows >= 1, what);
        free(d);
    }
    /* several runs: the stored-format rows with a cell no run occupied are empty too */
    snprintf(path, sizeof path, "%s/det0/fields.csv", scratch);
    char *d = gv_test_data_lines(path);
    GV_CHECK(d && !has_nonfinite_field(d), "runs = 2: no nan or inf field in fields.csv");
    free(d);
}

/* The rest pile of N = 50 disks in W = 1: the paper says its height is "little smaller than 2".
 * Height of the equivalent uniform slab: H = 2 y_cm_rest (y_cm of a slab [0, H] is H/2). */
static void test_rest_pile(void)
{
    char args[8600];
    snprintf(args, sizeof args,
             "run --set transient_cycles=0 --set measure_cycles=1 -o %s/rest --json", scratch);
    GV_CHECK(run_md(args) == 0, "rest-pile run succeeds");
    char *js = gv_test_slurp(out_path);
    cJSON *o = js ? cJSON_Parse(js) : NULL;
    cJSON *y = o ? cJSON_GetObjectItem(cJSON_GetObjectItem(o, "y_cm_rest"), "mean") : NULL;
    double h = y ? 2 * y->valuedouble : -1;
    printf("# rest pile N = 50, W = 1: H = 2 y_cm_rest = %.4f\n", h);
    GV_CHECK(h > 1.6 && h < 2.0, "rest pile height a little under 2 (paper Sec. 2.2)");
    cJSON_Delete(o);
    free(js);
}

/* The settling criterion. relax_tol = 0 gives exactly relax_steps (the paper's protocol);
 * the default relaxes on until y_cm is still, and then the rest height agrees with a long
 * fixed relaxation (6e5 steps, 3 s: y_cm changes by < 1e-5 cm from 2e5 steps on), while
 * 1e5 steps alone leave it high by ~0.01 cm, the bias this criterion removes; a cap too small
 * to settle is reported (relax_settled = false, a warning, exit 0). */
static void test_settling(void)
{
    char args[8600];
    const char *keys = "--set transient_cycles=0 --set measure_cycles=1 --set runs=2";
    double y[3] = {NAN, NAN, NAN}, relax[3] = {NAN, NAN, NAN};
    const char *how[3] = {"--set relax_tol=0", "", "--set relax_tol=0 --set relax_steps=600000"};
    for (int k = 0; k < 3; k++) {
        snprintf(args, sizeof args, "run %s %s -o %s/settle%d --json", keys, how[k], scratch, k);
        GV_CHECK(run_md(args) == 0, "settling run succeeds");
        char *js = gv_test_slurp(out_path);
        cJSON *o = js ? cJSON_Parse(js) : NULL;
        cJSON *a = o ? cJSON_GetObjectItem(cJSON_GetObjectItem(o, "y_cm_rest"), "mean") : NULL;
        cJSON *b = o ? cJSON_GetObjectItem(cJSON_GetObjectItem(o, "relax_steps"), "mean") : NULL;
        if (cJSON_IsNumber(a)) y[k] = a->valuedouble;
        if (cJSON_IsNumber(b)) relax[k] = b->valuedouble;
        GV_CHECK(o && cJSON_IsTrue(cJSON_GetObjectItem(o, "relax_settled")), "settled");
        cJSON_Delete(o);
        free(js);
    }
    printf("# settling N = 50: y_cm_rest %.6f (1e5 steps), %.6f (default, %.0f steps), %.6f "
           "(6e5 steps)\n",
           y[0], y[1], relax[1], y[2]);
    gv_check_close(relax[0], 100000, 0, 0, "relax_tol = 0: exactly relax_steps");
    GV_CHECK(relax[1] >= 120000, "default: relaxes on past relax_steps (two chunks at least)");
    gv_check_close(y[1], y[2], 0, 1e-4, "default: rest height of the long relaxation");
    GV_CHECK(y[0] - y[2] > 1e-3, "1e5 steps alone leave the pile measurably high (the bias)");
    /* relax_steps = 0 is the literal "no relaxation" only with relax_tol = 0 (with relax_tol >
     * 0 it is rejected, test_bad_input) */
    snprintf(args, sizeof args, "run %s --set relax_steps=0 --set relax_tol=0 -o %s/norelax --json",
             keys, scratch);
    GV_CHECK(run_md(args) == 0, "relax_steps = 0, relax_tol = 0 runs");
    {
        char *j0 = gv_test_slurp(out_path);
        cJSON *o0 = j0 ? cJSON_Parse(j0) : NULL;
        cJSON *b0 = o0 ? cJSON_GetObjectItem(cJSON_GetObjectItem(o0, "relax_steps"), "mean") : NULL;
        GV_CHECK(cJSON_IsNumber(b0) && b0->valuedouble == 0, "relax_tol = 0: exactly 0 steps");
        cJSON_Delete(o0);
        free(j0);
    }
    snprintf(args, sizeof args,
             "run %s --set relax_steps=1000 --set relax_max_steps=3000 -o %s/unsettled --json",
             keys, scratch);
    GV_CHECK(run_md(args) == 0, "an unsettled relaxation still exits 0");
    char *js = gv_test_slurp(out_path), *err = gv_test_slurp(err_path);
    cJSON *o = js ? cJSON_Parse(js) : NULL;
    GV_CHECK(o && cJSON_IsFalse(cJSON_GetObjectItem(o, "relax_settled")), "relax_settled false");
    GV_CHECK(err && strstr(err, "had not settled") && strstr(err, "relax_max_steps"),
             "warning names relax_max_steps");
    cJSON_Delete(o);
    free(js);
    free(err);
}

/* Runs all CLI checks in a fresh scratch directory. */
/* md run's outputs are one set, and a run whose outputs cannot be written keeps its results:
 * (a) a rerun whose fields_phase.csv cannot be written in full (a file-size limit of 12 kB
 * standing in for a full disk: the three files before it in the set are smaller) fails and
 * leaves the previous run's seven files as they were, none replaced;
 * (b) a fresh run with checkpoints whose outputs fail to be written (too few file descriptors
 * for the set) keeps its .done records and says so; md run --resume then writes the outputs,
 * with the data of an uninterrupted run. */
static void test_output_set(void)
{
    const char *F = "--set relax_steps=20000 --set transient_cycles=5 --set measure_cycles=10 "
                    "--set runs=2";
    char d[4200], args[12000], path[4400], ref[4400];
    snprintf(d, sizeof d, "%s/set", scratch);
    snprintf(args, sizeof args, "run %s --set checkpoint_seconds=0 -o %s --quiet", F, d);
    GV_CHECK(run_md(args) == 0, "a complete run (the previous set)");
    static const char *names[7] = {"fields.csv",       "fields_plate.csv", "summary.csv",
                                   "fields_phase.csv", "phase.csv",        "fields_species.csv",
                                   "summary.json"};
    char *before[7];
    for (int k = 0; k < 7; k++) {
        snprintf(path, sizeof path, "%s/%s", d, names[k]);
        before[k] = gv_test_slurp(path);
    }
    snprintf(args, sizeof args, "sh -c \"trap '' XFSZ; ulimit -f 24; exec %s run %s "
                                "--set checkpoint_seconds=0 --set seed=2 -o %s --quiet\"",
             md_bin, F, d);
    GV_CHECK(gv_test_run(args, out_path, err_path) == 1 &&
                 gv_test_file_has(err_path, "fields_phase.csv"),
             "a rerun whose fields_phase.csv cannot be written: exit 1, naming it");
    int same = 1;
    for (int k = 0; k < 7; k++) {
        snprintf(path, sizeof path, "%s/%s", d, names[k]);
        char *now = gv_test_slurp(path);
        same &= before[k] && now && !strcmp(before[k], now);
        free(now);
        free(before[k]);
    }
    GV_CHECK(same, "the previous run's seven files are all as they were (none replaced)");
    /* (b) */
    char e[4250];
    snprintf(e, sizeof e, "%s/set_done", scratch);
    snprintf(args, sizeof args, "rm -rf %s", e);
    GV_CHECK(gv_test_run(args, NULL, NULL) == 0, "a fresh directory");
    /* three free descriptors: each checkpoint and .done record (one file at a time) is
     * written, the output set (seven files open at once) is not; --jobs 1, so that the two
     * runs do not write their .done records at the same moment (two at once need more
     * descriptors than there are: that made this check fail now and then) */
    snprintf(args, sizeof args, "sh -c \"ulimit -n 6; exec %s run %s --set checkpoint_seconds=1e6 "
                                "--jobs 1 -o %s --quiet\"", md_bin, F, e);
    GV_CHECK(gv_test_run(args, out_path, err_path) == 1 && gv_test_file_has(err_path, "--resume"),
             "outputs that cannot be written: exit 1, the message says the results are kept");
    snprintf(path, sizeof path, "%s/checkpoint/run-0001.done", e);
    GV_CHECK(gv_test_exists(path), "the runs' .done records survive the failed write");
    snprintf(args, sizeof args, "run --resume %s --quiet", e);
    GV_CHECK(run_md(args) == 0, "md run --resume writes the outputs from the .done records");
    snprintf(path, sizeof path, "%s/fields.csv", e);
    snprintf(ref, sizeof ref, "%s/fields.csv", d);
    char *a = gv_test_data_lines(path), *b = gv_test_data_lines(ref);
    GV_CHECK(a && b && !strcmp(a, b), "with the data of the uninterrupted run");
    free(a);
    free(b);
    /* the drive as run beside the scene's keys: with x = 1 at f = 50, A = 0.02, not the
     * scene's default 0.05 */
    snprintf(e, sizeof e, "%s/set_x", scratch);
    snprintf(args, sizeof args, "run %s --set x=1 --set checkpoint_seconds=0 -o %s --quiet", F, e);
    snprintf(path, sizeof path, "%s/fields.csv", e);
    GV_CHECK(run_md(args) == 0 && gv_test_file_has(path, "# drive as run: A = 0.02 cm, f = 50 Hz"),
             "fields.csv records the amplitude the runs used (x / f)");
    /* (c) periodic checkpoints that cannot be written (a file-size limit of 1.15 MB, under
     * their 1.33 MB, above the .done records' 0.92 MB and the outputs) are reported; the run
     * finishes */
    snprintf(e, sizeof e, "%s/set_ckpt", scratch);
    snprintf(args, sizeof args, "rm -rf %s; sh -c \"trap '' XFSZ; ulimit -f 2250; exec %s run %s "
                                "--set checkpoint_seconds=0.02 -o %s --quiet\"", e, md_bin, F, e);
    GV_CHECK(gv_test_run(args, out_path, err_path) == 0 &&
                 gv_test_file_has(err_path, "periodic checkpoint not written"),
             "failed periodic checkpoints: reported, and the run finishes (exit 0)");
    snprintf(path, sizeof path, "%s/fields.csv", e);
    a = gv_test_data_lines(path);
    b = gv_test_data_lines(ref);
    GV_CHECK(a && b && !strcmp(a, b), "with the data of the uninterrupted run");
    free(a);
    free(b);
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: test_md_cli PATH_TO_MD SCRATCH_DIR\n");
        return 2;
    }
    md_bin = argv[1];
    scratch = argv[2];
    if (gv_test_fresh_dir(scratch, out_path, err_path, sizeof out_path)) return 2;
    test_help();
    test_bad_input();
    test_closure_key();
    test_bad_outdir();
    test_bench_options();
    test_determinism_and_outputs();
    test_undefined_fields();
    test_rest_pile();
    test_settling();
    test_sweep_checkpoint_input();
    test_output_set();
    return gv_test_summary("test_md_cli");
}
