/* test_fit_cli.c: `haff fit --closure haff` as a user meets it: the fit on stored md runs (the
 * N = 50 bed) with --json, its constants written by --save as a scene fragment that
 * `haff solve --scene` solves (same y_exp as the fit's theory) and that `haff compare` turns
 * into the same bottom-cell values (like for like, to compare's trapezoid error); a run on
 * which the closure has no solution named with the reason and left out; bad input refused with
 * exit status 2, a message naming the problem and no --save file left behind.
 *
 * Usage: test_fit_cli PATH_TO_HAFF SCRATCH_DIR SOURCE_DIR
 */
#include "gv_test.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *haff, *dir, *src;
static char out_path[4096], err_path[4096], save_path[4096], cmd[26000];
static char runs_dir[4200]; /* SOURCE_DIR/data/md/runs/figs1-4 */

static int run(const char *args)
{
    snprintf(cmd, sizeof cmd, "%s %s", haff, args);
    return gv_test_run(cmd, out_path, err_path);
}

static cJSON *run_json(const char *args, int *status)
{
    *status = run(args);
    return gv_test_json_file(out_path);
}

static double num(const cJSON *j, const char *k)
{
    return gv_test_num(j, k);
}

/* `haff fit ARGS --save FILE` is bad input: exit 2, the message names `needle`, no FILE. */
static void fit_bad(const char *args, const char *needle)
{
    char full[24500], what[24800];
    remove(save_path);
    snprintf(full, sizeof full, "fit %s --save %s", args, save_path);
    int st = run(full);
    snprintf(what, sizeof what, "'haff fit %s' exits 2", args);
    GV_CHECK(st == 2, what);
    snprintf(what, sizeof what, "'haff fit %s' names '%s'", args, needle);
    GV_CHECK(gv_test_file_has(err_path, needle), what);
    snprintf(what, sizeof what, "'haff fit %s' leaves no --save file", args);
    GV_CHECK(!gv_test_exists(save_path), what);
}

/* A copy of stored run `name` (fields.csv, summary.json) under dir/fake, with the scene key
 * D = 1 added to both files' records of the scene (and fields.csv's new digest to
 * summary.json's): a bed the haff closure refuses (it needs D > 1), which qi accepts. */
static int fake_run(const char *name, char *out, size_t len)
{
    snprintf(out, len, "%s/fake_D1_%s", dir, name);
    char c[12000];
    /* in parentheses: gv_test_run redirects the command's output */
    snprintf(c, sizeof c, "(rm -rf %s && mkdir -p %s && "
                          "sed 's/\"parameters\":\t{/\"parameters\":\t{\"D\": 1,/' "
                          "%s/%s/summary.json > %s/summary.json && "
                          "sed '0,/^# param /s//# param D = 1  (test_fit_cli)\\n# param /' "
                          "%s/%s/fields.csv > %s/fields.csv)",
             out, out, runs_dir, name, out, runs_dir, name, out);
    /* the changed fields.csv's digest recorded in summary.json, as if md had written it */
    return gv_test_run(c, NULL, NULL) == 0 && gv_test_md_reseal(out) == 0;
}

/* Honest statistics: a run given twice, copied or hard-linked counts once; a parameter the
 * data cannot resolve has no standard error (null, a warning), never +- 0; a run without sems
 * is refused unless --allow-missing-sem, and the weighting is stated. */
static void test_honest_stats(void)
{
    char args[20000], c[40000], one[4300], link[4300];
    int st;
    snprintf(args, sizeof args, "fit --closure qi --md %s --x-max 3 --json", runs_dir);
    cJSON *a = run_json(args, &st);
    snprintf(link, sizeof link, "%s/linked", dir);
    snprintf(c, sizeof c, "(rm -rf %s && mkdir -p %s && (ln %s/n50_f50_x2/fields.csv "
                          "%s/n50_f50_x2/summary.json %s/ 2>/dev/null || cp %s/n50_f50_x2/fields.csv "
                          "%s/n50_f50_x2/summary.json %s/))",
             link, link, runs_dir, runs_dir, link, runs_dir, runs_dir, link);
    GV_CHECK(gv_test_run(c, NULL, NULL) == 0, "a hard-linked (or copied) run");
    snprintf(args, sizeof args, "fit --closure qi --md %s --md %s --md %s --x-max 3 --json",
             runs_dir, runs_dir, link);
    cJSON *b = run_json(args, &st);
    GV_CHECK(st == 0 && a && b && num(b, "fitted_runs") == num(a, "fitted_runs") &&
                 num(b, "t") == num(a, "t") && num(b, "duplicates") == num(a, "runs_read") + 1 &&
                 gv_test_file_has(err_path, "counted once"),
             "the same runs given twice and a linked copy: counted once, the same fit");
    /* the same run written again by md (another date: other bytes, the same identity) */
    char again[4300];
    snprintf(again, sizeof again, "%s/again", dir);
    snprintf(c, sizeof c, "(rm -rf %s && mkdir -p %s && cp %s/n50_f50_x2/* %s/ && "
                          "sed -i 's/^# date: .*/# date: 2030-01-01T00:00:00Z/' %s/fields.csv)",
             again, again, runs_dir, again, again);
    GV_CHECK(gv_test_run(c, NULL, NULL) == 0 && gv_test_md_reseal(again) == 0,
             "the run as md would write it again on another day");
    snprintf(args, sizeof args, "fit --closure qi --md %s --md %s --x-max 3 --json", runs_dir,
             again);
    cJSON *g = run_json(args, &st);
    GV_CHECK(st == 0 && a && g && num(g, "fitted_runs") == num(a, "fitted_runs") &&
                 num(g, "duplicates") == 1 && gv_test_file_has(err_path, "same run identity"),
             "a run written again (other bytes, the same run identity) is counted once");
    cJSON_Delete(g);
    const cJSON *u = a ? cJSON_GetObjectItem(a, "unresolved") : NULL;
    GV_CHECK(cJSON_GetArraySize(u) == 1 && !strcmp(cJSON_GetArrayItem(u, 0)->valuestring, "c") &&
                 cJSON_IsNull(cJSON_GetObjectItem(a, "c_se")) && num(a, "t_se") > 0 &&
                 cJSON_IsString(cJSON_GetObjectItem(a, "weights")),
             "qi on data/md: r d/a unresolved (c_se null), t resolved, the weighting stated");
    cJSON_Delete(a), cJSON_Delete(b);
    /* a run without sems (its summary.json's sems null) */
    snprintf(one, sizeof one, "%s/no_sem", dir);
    snprintf(c, sizeof c, "(rm -rf %s && mkdir -p %s && cp %s/n50_f50_x2/* %s/ && "
                          "sed -i 's/\"sem\":\t[-0-9.e+]*/\"sem\":\tnull/' %s/summary.json)",
             one, one, runs_dir, one, one);
    GV_CHECK(gv_test_run(c, NULL, NULL) == 0, "a run without sems");
    snprintf(args, sizeof args, "--closure qi --md %s --md %s/n50_f50_x1 --md %s/n50_f100_x1",
             one, runs_dir, runs_dir);
    fit_bad(args, "no sem");
    snprintf(args, sizeof args, "fit --closure qi --md %s --md %s/n50_f50_x1 --md %s/n50_f100_x1 "
                                "--allow-missing-sem --json", one, runs_dir, runs_dir);
    a = run_json(args, &st);
    GV_CHECK(st == 0 && a && num(a, "fitted_runs") == 3 &&
                 strstr(cJSON_GetObjectItem(a, "weights")->valuestring, "where a run has none"),
             "--allow-missing-sem: fitted, the weighting says so");
    cJSON_Delete(a);
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: test_fit_cli HAFF DIR SOURCE_DIR\n");
        return 2;
    }
    haff = argv[1];
    dir = argv[2];
    src = argv[3];
    snprintf(out_path, sizeof out_path, "%s/fit.out", dir);
    snprintf(err_path, sizeof err_path, "%s/fit.err", dir);
    snprintf(save_path, sizeof save_path, "%s/haff_fit.scene", dir);
    snprintf(runs_dir, sizeof runs_dir, "%s/data/md/runs/figs1-4", src);
    char args[20000];
    int st;

    test_honest_stats();
    GV_CHECK(run("fit --help") == 0 && gv_test_file_has(out_path, "--closure qi|haff") &&
                 gv_test_file_has(out_path, "--closure haff"),
             "haff fit --help exits 0 and describes --closure haff");

    /* the fit on three stored runs of the N = 50 bed (x = 1, 1.5, 2) */
    static const char *names[3] = {"n50_f50_x1", "n50_f100_x1.5", "n50_f50_x2"};
    remove(save_path);
    snprintf(args, sizeof args, "fit --closure haff --md %s/%s --md %s/%s --md %s/%s --json --save %s",
             runs_dir, names[0], runs_dir, names[1], runs_dir, names[2], save_path);
    cJSON *j = run_json(args, &st);
    GV_CHECK(st == 0 && j, "haff fit --closure haff --json exits 0 with JSON");
    const cJSON *cl = cJSON_GetObjectItem(j, "closure");
    GV_CHECK(cJSON_IsString(cl) && !strcmp(cl->valuestring, "haff"), "closure: haff");
    double t = num(j, "t"), lam = num(j, "lambda"), c = num(j, "c");
    GV_CHECK(t > 0 && lam > 0 && c > 0 && isfinite(num(j, "chi2_dof")) &&
                 num(j, "fitted_runs") == 3,
             "the constants, chi^2/dof and the 3 runs fitted");
    int edge = cJSON_IsTrue(cJSON_GetObjectItem(j, "at_edge"));
    /* at the edge of the closure's solutions r d/a is held (2 parameters fitted, no standard
     * error for it); otherwise all three have standard errors */
    GV_CHECK(edge ? (num(j, "dof") == 7 && cJSON_IsNull(cJSON_GetObjectItem(j, "c_se")) &&
                     num(j, "c_edge") > 0 && num(j, "t_se") > 0)
                  : (num(j, "dof") == 6 && num(j, "c_se") > 0 && num(j, "t_se") > 0 &&
                     num(j, "lambda_se") > 0),
             "dof and standard errors consistent with at_edge");
    const cJSON *k = cJSON_GetObjectItem(j, "constants");
    double kt = num(k, "t"), kr = num(k, "r"), kg = num(k, "gamma"), ka = num(k, "a");
    /* d = 2 radius_mean = 0.2 cm on this bed */
    GV_CHECK(kt == t && fabs(kr * 0.2 / ka / c - 1) < 1e-12 && fabs(sqrt(kr / kg) / lam - 1) < 1e-12 &&
                 fmax(ka, fmax(kr, kg)) == 1,
             "constants: t, r d/a = c, sqrt(r/gamma) = l/d, the largest of r, gamma, a = 1");
    const cJSON *ex = cJSON_GetObjectItem(j, "excluded");
    GV_CHECK(cJSON_IsArray(ex) && cJSON_GetArraySize(ex) == 0, "no run left out");
    const cJSON *runs = cJSON_GetObjectItem(j, "runs");
    double ye2 = NAN, p2 = NAN, T2 = NAN;
    int all_ok = cJSON_GetArraySize(runs) == 3;
    for (int i = 0; i < cJSON_GetArraySize(runs); i++) {
        const cJSON *r = cJSON_GetArrayItem(runs, i);
        all_ok = all_ok && cJSON_IsTrue(cJSON_GetObjectItem(r, "fitted")) &&
                 num(r, "phi_cell0") > 0 && num(r, "T_cell0") > 0 && num(r, "y_exp") > 0;
        const cJSON *nm = cJSON_GetObjectItem(r, "name");
        if (cJSON_IsString(nm) && !strcmp(nm->valuestring, "n50_f50_x2"))
            ye2 = num(r, "y_exp"), p2 = num(r, "phi_cell0"), T2 = num(r, "T_cell0");
    }
    GV_CHECK(all_ok, "every run against the fitted theory");
    GV_CHECK(cJSON_IsNumber(cJSON_GetObjectItem(j, "x_leaves_md")) ||
                 cJSON_IsNull(cJSON_GetObjectItem(j, "x_leaves_md")),
             "x_leaves_md reported");
    cJSON_Delete(j);
    GV_CHECK(gv_test_file_has(save_path, "closure = haff") && gv_test_file_has(save_path, "gamma = "),
             "--save writes the fragment");

    /* the fragment is a scene for haff solve: at x = 2 (the default bed is this N = 50 bed)
     * the same y_exp as the fit's theory for the x = 2 run (the constants round-trip at
     * %.17g, so the solves are the same) */
    snprintf(args, sizeof args, "solve --closure haff --scene %s --x 2 --json", save_path);
    j = run_json(args, &st);
    GV_CHECK(st == 0 && j, "haff solve --closure haff --scene FRAGMENT exits 0");
    gv_check_close(num(j, "y_exp"), ye2, 1e-12, 0, "the fragment's y_exp at x = 2 = the fit's");
    cJSON_Delete(j);
    snprintf(args, sizeof args, "solve --scene %s --x 2 --json", save_path);
    j = run_json(args, &st);
    cl = j ? cJSON_GetObjectItem(j, "closure") : NULL;
    GV_CHECK(st == 0 && cJSON_IsString(cl) && !strcmp(cl->valuestring, "haff"),
             "the fragment selects the haff closure");
    cJSON_Delete(j);

    /* like for like: haff compare with the same constants on the x = 2 run. compare averages
     * its 4001-point dense output by trapezoids (tests/haff/test_fit_haff.c: ~3e-7 from the
     * exact cell average for T0, ~4e-8 for phi0), the fit by Hermite on the nodes (~1e-8) */
    snprintf(args, sizeof args,
             "compare --md %s/n50_f50_x2 --closure haff --set t=%.17g --set r=%.17g "
             "--set gamma=%.17g --set a=%.17g --json",
             runs_dir, kt, kr, kg, ka);
    j = run_json(args, &st);
    const cJSON *hc = j ? cJSON_GetObjectItem(
                              cJSON_GetObjectItem(cJSON_GetArrayItem(cJSON_GetObjectItem(j, "runs"),
                                                                     0),
                                                  "closures"),
                              "haff")
                        : NULL;
    GV_CHECK(st == 0 && hc, "haff compare with the fitted constants");
    gv_check_close(num(hc, "phi_cell0"), p2, 1e-6, 0, "compare's phi_cell0 = the fit's");
    gv_check_close(num(hc, "T_cell0"), T2, 1e-6, 0, "compare's T_cell0 = the fit's");
    gv_check_close(num(hc, "y_exp"), ye2, 1e-12, 0, "compare's y_exp = the fit's");
    cJSON_Delete(j);

    /* a run without a haff solution (D = 1) among two: named with the reason, left out */
    char fake1[4400], fake2[4400];
    GV_CHECK(fake_run("n50_f50_x1", fake1, sizeof fake1) &&
                 fake_run("n50_f100_x1.5", fake2, sizeof fake2),
             "fake runs with D = 1 written");
    snprintf(args, sizeof args, "fit --closure haff --md %s/%s --md %s/%s --md %s", runs_dir,
             names[0], runs_dir, names[2], fake2);
    st = run(args);
    GV_CHECK(st == 0 && gv_test_file_has(out_path, "left out: fake_D1_n50_f100_x1.5") &&
                 gv_test_file_has(out_path, "D = 1") && gv_test_file_has(out_path, "from 2 md runs"),
             "a run without a solution is named with the reason and left out of the fit");

    /* bad input */
    fit_bad("--closure haff", "--md");
    snprintf(args, sizeof args, "--md %s/%s --md %s/%s", runs_dir, names[0], runs_dir, names[2]);
    fit_bad(args, "--closure");
    snprintf(args, sizeof args, "--closure kinetic --md %s", runs_dir);
    fit_bad(args, "kinetic");
    snprintf(args, sizeof args, "--closure haff --md %s --x-max abc", runs_dir);
    fit_bad(args, "--x-max");
    snprintf(args, sizeof args, "--closure haff --md %s --x-max 0.1", runs_dir);
    fit_bad(args, "at least 2");
    snprintf(args, sizeof args, "--closure haff --md %s/no_such_run", dir);
    fit_bad(args, "no_such_run");
    snprintf(args, sizeof args, "--closure haff --md %s --bogus", runs_dir);
    fit_bad(args, "unknown option");
    /* one number grammar (gv_opt): no hex; --name=value for every option */
    snprintf(args, sizeof args, "--closure qi --md %s --x-max 0x1p1", runs_dir);
    fit_bad(args, "not a decimal number");
    snprintf(args, sizeof args, "fit --closure=qi --md=%s --x-max=2 --x-min=0.5", runs_dir);
    GV_CHECK(run(args) == 0 && gv_test_file_has(out_path, "x in [0.5, 2]"),
             "--closure=qi --md=DIR --x-max=2 --x-min=0.5 accepted");
    snprintf(args, sizeof args, "--closure haff --md %s --md %s", fake1, fake2);
    fit_bad(args, "D = 1");
    snprintf(args, sizeof args, "fit --closure haff --md %s --save %s/no_such_dir/f.scene",
             runs_dir, dir);
    GV_CHECK(run(args) == 2 && gv_test_file_has(err_path, "--save"), "an unwritable --save: exit 2");
    return gv_test_summary("test_fit_cli");
}
