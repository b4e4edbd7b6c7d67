/* test_haff_cli.c: the `haff` command line as a user meets it: the default run, JSON output,
 * files written atomically, bad input rejected with exit status 2, a message naming the
 * problem and no file left behind, and exit status 3 for a solve that misses its tolerance.
 *
 * Usage: test_haff_cli PATH_TO_HAFF SCRATCH_DIR SOURCE_DIR
 */
#include "gv_test.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *haff, *dir, *src;
static char out_path[4096], err_path[4096], file_path[4096], cmd[17000];

/* Run `haff ARGS`; stdout and stderr go to files in dir. Returns the exit status. */
static int run(const char *args)
{
    snprintf(cmd, sizeof cmd, "%s %s", haff, args);
    return gv_test_run(cmd, out_path, err_path);
}

/* Bad input: exit 2, the message names `needle`, and -o FILE is not created. */
static void expect_bad(const char *args, const char *needle)
{
    remove(file_path);
    char full[8400];
    snprintf(full, sizeof full, "solve -o %s %s", file_path, args);
    int st = run(full);
    char what[512];
    snprintf(what, sizeof what, "'haff solve %s' exits 2", args);
    GV_CHECK(st == 2, what);
    snprintf(what, sizeof what, "'haff solve %s' names '%s'", args, needle);
    GV_CHECK(gv_test_file_has(err_path, needle), what);
    snprintf(what, sizeof what, "'haff solve %s' leaves no output file", args);
    GV_CHECK(!gv_test_exists(file_path), what);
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

/* j[k] as a string, or "" */
static const char *str(const cJSON *j, const char *k)
{
    const cJSON *v = cJSON_GetObjectItem(j, k);
    return cJSON_IsString(v) ? v->valuestring : "";
}

/* Mean of phi and mass-weighted mean of T over [lo, hi) on a profile (trapezoids, with the
 * profile linearly interpolated at lo and hi): this test's own average, to check haff
 * compare's. */
static void cell_average(const cJSON *prof, double lo, double hi, double *phi_m, double *T_m)
{
    const cJSON *y = cJSON_GetObjectItem(prof, "y"), *phi = cJSON_GetObjectItem(prof, "phi"),
                *T = cJSON_GetObjectItem(prof, "T");
    int n = cJSON_GetArraySize(y);
    double m = 0, mt = 0;
    for (int i = 0; i + 1 < n; i++) {
        double y0 = cJSON_GetArrayItem(y, i)->valuedouble, y1 = cJSON_GetArrayItem(y, i + 1)->valuedouble;
        double p0 = cJSON_GetArrayItem(phi, i)->valuedouble, p1 = cJSON_GetArrayItem(phi, i + 1)->valuedouble;
        double t0 = cJSON_GetArrayItem(T, i)->valuedouble, t1 = cJSON_GetArrayItem(T, i + 1)->valuedouble;
        double a = y0 > lo ? y0 : lo, b = y1 < hi ? y1 : hi;
        if (!(b > a)) continue;
        /* phi and phi T linear in y on [y0, y1]: the integral over [a, b] is exact */
        double pa = p0 + (p1 - p0) * (a - y0) / (y1 - y0), pb = p0 + (p1 - p0) * (b - y0) / (y1 - y0);
        double qa = p0 * t0 + (p1 * t1 - p0 * t0) * (a - y0) / (y1 - y0);
        double qb = p0 * t0 + (p1 * t1 - p0 * t0) * (b - y0) / (y1 - y0);
        m += 0.5 * (pa + pb) * (b - a);
        mt += 0.5 * (qa + qb) * (b - a);
    }
    *phi_m = m / (hi - lo);
    *T_m = mt / m;
}

/* `haff ARGS` is bad input: exit 2, the message names `needle`. */
static void compare_bad(const char *args, const char *needle)
{
    char what[9200];
    int st = run(args);
    snprintf(what, sizeof what, "'haff %s' exits 2", args);
    GV_CHECK(st == 2, what);
    snprintf(what, sizeof what, "'haff %s' names '%s'", args, needle);
    GV_CHECK(gv_test_file_has(err_path, needle), what);
}

/* The closure entry NAME of run 0 in haff compare's JSON. */
static cJSON *compare_entry(cJSON *j, const char *name)
{
    cJSON *r0 = j ? cJSON_GetArrayItem(cJSON_GetObjectItem(j, "runs"), 0) : NULL;
    return r0 ? cJSON_GetObjectItem(cJSON_GetObjectItem(r0, "closures"), name) : NULL;
}

/* haff compare's calibration (default), --uncalibrated, --uncertainty and --plot. */
static void test_compare_band(void)
{
    char args[9000], run_dir[4400], png[4400];
    int st;
    snprintf(run_dir, sizeof run_dir, "%s/data/md/runs/figs1-4/n50_f50_x1", src);
    snprintf(args, sizeof args, "compare --md %s --closure qi,kinetic --uncertainty --json", run_dir);
    cJSON *j = run_json(args, &st);
    snprintf(args, sizeof args, "compare --md %s --closure qi --uncalibrated --json", run_dir);
    cJSON *ju = run_json(args, &st);
    snprintf(args, sizeof args, "compare --md %s --closure kinetic --set spring_loss=off --json",
             run_dir);
    cJSON *js = run_json(args, &st);
    cJSON *q = compare_entry(j, "qi"), *k = compare_entry(j, "kinetic");
    cJSON *qu = compare_entry(ju, "qi"), *ks = compare_entry(js, "kinetic");
    GV_CHECK(q && qu && !strcmp(str(q, "constants"), "calibrated") &&
                 !strcmp(str(qu, "constants"), "uncalibrated") && num(q, "T_cell0") > 10 * num(qu, "T_cell0"),
             "compare: qi calibrated by default (T_cell0 in md's units), --uncalibrated marks it");
    cJSON *ys = k ? cJSON_GetObjectItem(cJSON_GetObjectItem(k, "variants_spread"), "y_exp") : NULL;
    double rel = num(ks, "y_exp") / num(k, "y_exp") - 1;
    GV_CHECK(ys && rel > 0.01 && num(ys, "rel_hi") >= rel - 1e-12 && num(ys, "rel_lo") <= 0,
             "compare --uncertainty: the spring_loss=off variant's y_exp inside the spread");
    cJSON_Delete(j), cJSON_Delete(ju), cJSON_Delete(js);
    /* a run without sems (a single md run: "sem": null): the tables print no nan */
    char one[4500], sh[24000];
    snprintf(one, sizeof one, "%s/one_run", dir);
    snprintf(sh, sizeof sh, "rm -rf '%s' && mkdir -p '%s' && cp '%s'/* '%s'/ && "
             "sed -i 's/\"sem\":\t[-0-9.e+]*/\"sem\":\tnull/' '%s/summary.json'",
             one, one, run_dir, one, one);
    GV_CHECK(system(sh) == 0, "a copy of the run without sems");
    snprintf(args, sizeof args, "compare --md %s --closure qi,kinetic --uncertainty", one);
    char *o = run(args) == 0 ? gv_test_slurp(out_path) : NULL;
    GV_CHECK(o && !strstr(o, "nan") && !strstr(o, "inf") && strstr(o, "phi_cell0"),
             "compare's table of a run without sems shows no nan");
    free(o);
    /* one_run first: it is the same md run as figs1-4/n50_f50_x1 (its identity), which is
     * then the one counted once */
    snprintf(args, sizeof args, "fit --closure qi --md %s --md %s/data/md/runs/figs1-4 "
                                "--allow-missing-sem", one, src);
    o = run(args) == 0 ? gv_test_slurp(out_path) : NULL;
    GV_CHECK(o && !strstr(o, "nan") && strstr(o, "one_run"),
             "fit's table with a run without sems shows no nan");
    free(o);
    if (system("command -v gnuplot >/dev/null 2>&1") != 0) return;
    snprintf(png, sizeof png, "%s/compare.png", dir);
    remove(png);
    snprintf(args, sizeof args, "compare --md %s --closure kinetic --plot %s", run_dir, png);
    char *p = run(args) == 0 ? gv_test_slurp(png) : NULL;
    GV_CHECK(p && !memcmp(p, "\x89PNG", 4), "compare --plot writes a PNG");
    free(p);
}

/* haff compare: md's values as stored; the kinetic closure's bottom cell against this test's
 * own average of `haff solve`'s profile; closures chosen; discovery of runs; bad input. */
static void test_compare(void)
{
    char args[9000], run_dir[4400];
    int st;
    snprintf(run_dir, sizeof run_dir, "%s/data/md/runs/figs1-4/n50_f50_x3", src);
    snprintf(args, sizeof args, "compare --md %s --json", run_dir);
    cJSON *j = run_json(args, &st);
    GV_CHECK(st == 0 && j, "haff compare --json on a stored run");
    cJSON *runs = j ? cJSON_GetObjectItem(j, "runs") : NULL;
    cJSON *r0 = cJSON_GetArrayItem(runs, 0);
    GV_CHECK(cJSON_GetArraySize(runs) == 1 && r0, "one run");
    char sp[4600];
    snprintf(sp, sizeof sp, "%s/summary.json", run_dir);
    char *stext = gv_test_slurp(sp);
    cJSON *sum = stext ? cJSON_Parse(stext) : NULL;
    free(stext);
    if (r0 && sum) {
        cJSON *md = cJSON_GetObjectItem(r0, "md"), *bot = cJSON_GetObjectItem(sum, "bottom");
        GV_CHECK(num(cJSON_GetObjectItem(md, "phi_cell0"), "mean") ==
                         num(cJSON_GetObjectItem(bot, "rho"), "mean") &&
                     num(cJSON_GetObjectItem(md, "T_cell0"), "sem") ==
                         num(cJSON_GetObjectItem(bot, "T"), "sem") &&
                     num(cJSON_GetObjectItem(md, "y_exp"), "mean") ==
                         num(cJSON_GetObjectItem(sum, "y_exp"), "mean"),
                 "md's bottom values and y_exp as stored in summary.json");
        cJSON *cl = cJSON_GetObjectItem(r0, "closures");
        GV_CHECK(cJSON_GetObjectItem(cl, "qi") && cJSON_GetObjectItem(cl, "haff") &&
                     cJSON_GetObjectItem(cl, "kinetic"),
                 "every closure by default");
        cJSON *kin = cJSON_GetObjectItem(cl, "kinetic");
        snprintf(args, sizeof args,
                 "solve --closure kinetic --scene %s/scene --out-points 4001 --json", run_dir);
        cJSON *sol = run_json(args, &st);
        GV_CHECK(sol != NULL, "the same scene solved by haff solve");
        if (sol && kin) {
            double pm, tm;
            cell_average(cJSON_GetObjectItem(sol, "profile"), 0, 0.2, &pm, &tm);
            gv_check_close(num(kin, "phi_cell0"), pm, 1e-9, 0, "kinetic phi_cell0 = mean phi over [0, 0.2)");
            gv_check_close(num(kin, "T_cell0"), tm, 1e-9, 0, "kinetic T_cell0 = mass-weighted T there");
            GV_CHECK(num(kin, "y_exp") == num(sol, "y_exp"), "kinetic y_exp as haff solve's");
            GV_CHECK(num(kin, "profile_distance") > 0 && num(kin, "profile_distance") < 1 &&
                         num(kin, "bulk_cells") >= 5,
                     "a profile distance over the bulk cells");
        }
        cJSON_Delete(sol);
    }
    /* the plate frame's bottom cell with the internal temperature, as stored */
    snprintf(args, sizeof args, "compare --md %s --closure kinetic --frame plate "
                                "--temperature internal --json", run_dir);
    cJSON *jp = run_json(args, &st);
    cJSON *rp = jp ? cJSON_GetArrayItem(cJSON_GetObjectItem(jp, "runs"), 0) : NULL;
    cJSON *bp = sum ? cJSON_GetObjectItem(sum, "bottom_plate") : NULL;
    GV_CHECK(st == 0 && rp && bp, "haff compare --frame plate --temperature internal");
    if (rp && bp) {
        cJSON *md = cJSON_GetObjectItem(rp, "md");
        GV_CHECK(num(cJSON_GetObjectItem(md, "phi_cell0"), "mean") ==
                         num(cJSON_GetObjectItem(bp, "rho"), "mean") &&
                     num(cJSON_GetObjectItem(md, "T_cell0"), "mean") ==
                         num(cJSON_GetObjectItem(bp, "T_internal"), "mean") &&
                     num(cJSON_GetObjectItem(md, "T_cell0"), "sem") ==
                         num(cJSON_GetObjectItem(bp, "T_internal"), "sem"),
                 "plate frame: md's bottom rho and internal T as stored (bottom_plate)");
        cJSON *fr = cJSON_GetObjectItem(jp, "frame"), *te = cJSON_GetObjectItem(jp, "temperature");
        GV_CHECK(cJSON_IsString(fr) && !strcmp(fr->valuestring, "plate") && cJSON_IsString(te) &&
                     !strcmp(te->valuestring, "internal"),
                 "the JSON names the frame and the temperature");
    }
    cJSON_Delete(jp);
    snprintf(args, sizeof args, "compare --md %s --frame moving", run_dir);
    compare_bad(args, "moving");
    snprintf(args, sizeof args, "compare --md %s --temperature kinetic", run_dir);
    compare_bad(args, "kinetic");
    /* --name=value for every option (gv_opt); compare has no number options */
    snprintf(args, sizeof args, "compare --md=%s --closure=qi --frame=plate --temperature=snapshot",
             run_dir);
    GV_CHECK(run(args) == 0 && gv_test_file_has(out_path, "closures qi; md cells in the plate frame"),
             "compare: --md=DIR --closure=qi --frame=plate --temperature=snapshot accepted");
    snprintf(args, sizeof args, "compare --md %s --closure qi --scene=/nonexistent.scene", run_dir);
    compare_bad(args, "cannot open scene file '/nonexistent.scene'");
    /* a name the file system takes, but not with the atomic writer's ".tmp.XXXXXX" suffix:
     * refused up front (exit 2), not after the work */
    {
        char longname[300];
        memset(longname, 'b', 246);
        memcpy(longname + 246, ".csv", 5);
        snprintf(args, sizeof args, "solve --x 2 -o %s/%s", dir, longname);
        compare_bad(args, "File name too long");
    }
    /* haff paper: bad input named before any work, nothing written */
    compare_bad("paper -o /tmp", "--md");
    compare_bad("paper --md /nonexistent-dir -o /tmp/x", "/nonexistent-dir");
    snprintf(args, sizeof args, "paper --md %s/data/md/runs --qi-fit /nonexistent.scene -o %s/p", src, dir);
    compare_bad(args, "/nonexistent.scene");
    snprintf(args, sizeof args, "paper --md %s/data/md/runs -o /proc/paper", src);
    compare_bad(args, "/proc/paper");
    /* --name=value for every option (gv_opt); paper has no number options */
    snprintf(args, sizeof args, "paper --md=%s/data/md/runs --qi-fit=/nonexistent.scene -o %s/p",
             src, dir);
    compare_bad(args, "cannot open scene file '/nonexistent.scene'");
    cJSON_Delete(sum);
    cJSON_Delete(j);
    /* one closure, every run of a sweep directory, and the CSV */
    char csv[4200];
    snprintf(csv, sizeof csv, "%s/compare.csv", dir);
    remove(csv);
    snprintf(args, sizeof args, "compare --md %s/data/md/runs/figs1-4 --closure kinetic --json -o %s",
             src, csv);
    j = run_json(args, &st);
    runs = j ? cJSON_GetObjectItem(j, "runs") : NULL;
    GV_CHECK(st == 0 && cJSON_GetArraySize(runs) == 30, "a sweep directory: its 30 runs");
    r0 = cJSON_GetArrayItem(runs, 0);
    cJSON *cl0 = r0 ? cJSON_GetObjectItem(r0, "closures") : NULL;
    GV_CHECK(cl0 && cJSON_GetObjectItem(cl0, "kinetic") && !cJSON_GetObjectItem(cl0, "qi"),
             "--closure kinetic: only kinetic");
    cJSON_Delete(j);
    char *c = gv_test_slurp(csv);
    int rows = 0;
    for (const char *q = c; q && (q = strstr(q, ",kinetic,")); q++) rows++;
    GV_CHECK(c && strstr(c, "# version:") && rows == 30, "-o: a CSV row per run, provenance");
    free(c);
    /* bad input, refused before any solve */
    compare_bad("compare --md /nonexistent-dir", "/nonexistent-dir");
    compare_bad("compare", "--md");
    snprintf(args, sizeof args, "compare --md %s --closure magic", run_dir);
    compare_bad(args, "magic");
    snprintf(args, sizeof args, "compare --md %s --set nosuch=1", run_dir);
    compare_bad(args, "nosuch");
    char norun[4300];
    snprintf(norun, sizeof norun, "mkdir -p %s/norun/a/b", dir);
    gv_test_run(norun, NULL, NULL);
    snprintf(args, sizeof args, "compare --md %s/norun", dir); /* no run in it */
    compare_bad(args, "no md run");
    /* a truncated fields.csv: exit 2 naming the file and its line */
    char bad[4200], sh[32000];
    snprintf(bad, sizeof bad, "%s/badrun", dir);
    snprintf(sh, sizeof sh, "rm -rf %s && cp -r %s %s && head -c 3000 %s/fields.csv > %s/f && mv %s/f %s/fields.csv",
             bad, run_dir, bad, run_dir, bad, bad, bad);
    GV_CHECK(gv_test_run(sh, NULL, NULL) == 0, "a damaged copy of a run");
    snprintf(args, sizeof args, "compare --md %s", bad);
    compare_bad(args, "fields.csv:");
    snprintf(sh, sizeof sh, "rm -rf %s", bad);
    gv_test_run(sh, NULL, NULL);
}

/* haff solve --uncertainty: the spread over the closure's variants (each one key changed,
 * checked against its own solve) and the measured error against md at the nearest md run of
 * data/haff/md_error.csv (checked against md's own summary.json and the solve). */
static void test_uncertainty(void)
{
    int st;
    char args[9000], sp[4400];
    snprintf(args, sizeof args, "solve --scene %s/data/md/runs/default/md_default/scene "
                                "--uncertainty --json", src);
    cJSON *j = run_json(args, &st);
    cJSON *u = j ? cJSON_GetObjectItem(j, "uncertainty") : NULL;
    cJSON *vars = u ? cJSON_GetObjectItem(u, "variants") : NULL;
    GV_CHECK(st == 0 && u && cJSON_GetArraySize(vars) == 5, "--uncertainty: five kinetic variants");
    snprintf(args, sizeof args, "solve --scene %s/data/md/runs/default/md_default/scene "
                                "--set wall=contact --json", src);
    cJSON *w = run_json(args, &st);
    double ye = num(j, "y_exp"), yw = num(w, "y_exp");
    cJSON *ys = u ? cJSON_GetObjectItem(cJSON_GetObjectItem(u, "spread"), "y_exp") : NULL;
    int found = 0, inside = 1, moved = 0;
    for (int k = 0; k < cJSON_GetArraySize(vars); k++) {
        cJSON *v = cJSON_GetArrayItem(vars, k);
        double rel = num(v, "y_exp") / ye - 1;
        inside &= num(ys, "rel_lo") <= rel && rel <= num(ys, "rel_hi");
        moved |= fabs(rel) > 1e-3;
        if (!strcmp(str(v, "variant"), "wall=contact"))
            found = cJSON_IsTrue(cJSON_GetObjectItem(v, "solved")) && num(v, "y_exp") == yw;
    }
    GV_CHECK(found && inside && moved && num(ys, "rel_lo") <= 0 && num(ys, "rel_hi") >= 0,
             "the wall=contact variant is its own solve; every variant inside the spread");
    cJSON *pv = cJSON_GetObjectItem(cJSON_GetObjectItem(j, "provenance"), "parameters");
    GV_CHECK(!strcmp(str(pv, "wall"), "plate") && !strcmp(str(pv, "closure"), "auto"),
             "the variants leave the scene as it was (provenance: wall = plate, closure = auto)");
    cJSON *me = u ? cJSON_GetObjectItem(u, "md_error") : NULL;
    snprintf(sp, sizeof sp, "%s/data/md/runs/default/md_default/summary.json", src);
    char *text = gv_test_slurp(sp);
    cJSON *sum = text ? cJSON_Parse(text) : NULL;
    free(text);
    double md_ye = num(cJSON_GetObjectItem(sum, "y_exp"), "mean");
    GV_CHECK(me && !strcmp(str(me, "run"), "data/md/runs/default/md_default") && num(me, "x") == 2.5,
             "the nearest md run to md's default bed is its own run");
    gv_check_close(num(me, "y_exp"), ye / md_ye - 1, 1e-8, 0,
                   "md_error.y_exp = haff solve's y_exp / md's y_exp - 1 (regenerate md_error.csv)");
    cJSON_Delete(sum), cJSON_Delete(w), cJSON_Delete(j);
    remove(file_path);
    snprintf(args, sizeof args, "solve --uncertainty --closure qi -o %s", file_path);
    char *csv = run(args) == 0 ? gv_test_slurp(file_path) : NULL;
    GV_CHECK(csv && strstr(csv, "# uncertainty: y_exp") && strstr(csv, "D=2") == NULL &&
                 !strstr(csv, "nan") && !strstr(csv, "inf,") && strstr(csv, "# uncalibrated"),
             "-o with --uncertainty: the band in the header, marked uncalibrated, no nan/inf");
    free(csv);
}

/* The defaults a new user meets: closure auto answers a physical bed in physical units
 * (kinetic, or qi only with calibrated constants, falling back to kinetic where qi's validity
 * check fails); qi and haff at Haff's constants of 1 say so; the embedded scene is md's
 * default bed, from which every closure derives its H; unused-key notes name only keys the
 * user set; several --scene files layer. */
static void test_auto(void)
{
    int st;
    char args[9000], cal[4200], sa[4300], sb[4300];
    snprintf(cal, sizeof cal, "%s/data/haff/calibration_qi.scene", src);
    cJSON *d = run_json("solve --x 2 --json", &st);
    cJSON *a = run_json("solve --closure auto --x 2 --json", &st);
    cJSON *k = run_json("solve --closure kinetic --x 2 --json", &st);
    cJSON *c = a ? cJSON_GetObjectItem(a, "closure_choice") : NULL;
    GV_CHECK(d && a && k && c && !strcmp(str(d, "closure"), "kinetic") &&
                 !strcmp(str(c, "chosen"), "kinetic") && num(a, "T_wall") == num(k, "T_wall") &&
                 num(d, "T_wall") == num(k, "T_wall") && strstr(str(c, "reason"), "defaults of 1") &&
                 !strcmp(str(k, "constants"), "none"),
             "no --closure and --closure auto: kinetic (qi uncalibrated), its solution, the reason");
    cJSON *der = k ? cJSON_GetObjectItem(k, "derived") : NULL;
    GV_CHECK(der && num(der, "d") == 0.2 &&
                 fabs(num(k, "s_wall_over_d") - num(k, "s_wall") / 0.2) < 1e-12 * num(k, "s_wall_over_d"),
             "kinetic s_wall_over_d divides by d = 2 radius_mean (not sigma)");
    cJSON_Delete(d), cJSON_Delete(a), cJSON_Delete(k);
    snprintf(args, sizeof args, "solve --scene %s --x 1 --json", cal);
    a = run_json(args, &st);
    snprintf(args, sizeof args, "solve --scene %s --closure qi --x 1 --json", cal);
    cJSON *q = run_json(args, &st);
    c = a ? cJSON_GetObjectItem(a, "closure_choice") : NULL;
    GV_CHECK(a && q && c && !strcmp(str(c, "chosen"), "qi") &&
                 !strcmp(str(a, "constants"), "calibrated") && num(a, "T_wall") == num(q, "T_wall") &&
                 num(a, "T_wall") > 10,
             "calibrated qi at x = 1 (valid): auto takes qi, in md's units (T_wall > 10)");
    cJSON_Delete(a), cJSON_Delete(q);
    snprintf(args, sizeof args, "solve --scene %s --x 10 --json", cal);
    a = run_json(args, &st);
    k = run_json("solve --closure kinetic --x 10 --json", &st);
    c = a ? cJSON_GetObjectItem(a, "closure_choice") : NULL;
    GV_CHECK(a && k && c && !strcmp(str(c, "chosen"), "kinetic") &&
                 num(a, "T_wall") == num(k, "T_wall") && strstr(str(c, "reason"), "not valid"),
             "calibrated qi at x = 10 (s(0)/d > 0.1): kinetic, its solution, the reason");
    cJSON_Delete(a), cJSON_Delete(k);
    a = run_json("solve --closure auto --x 2 --method exact --json", &st);
    GV_CHECK(st == 0 && a && !strcmp(str(a, "closure"), "qi") &&
                 !strcmp(str(a, "constants"), "uncalibrated"),
             "auto with qi's own method: qi, marked uncalibrated");
    cJSON_Delete(a);
    char *o = NULL;
    GV_CHECK(run("solve --closure qi --x 2") == 0 && (o = gv_test_slurp(out_path)) &&
                 strstr(o, "UNCALIBRATED") && !strstr(o, "nan") && !strstr(o, "inf"),
             "qi at Haff's constants says so in its summary; no nan or inf printed");
    free(o);
    GV_CHECK(run("sweep --closure qi --x-from 1 --x-to 20 --n 2") == 0 &&
                 (o = gv_test_slurp(out_path)) && strstr(o, "UNCALIBRATED") && strstr(o, "FALSE"),
             "haff sweep of qi at Haff's constants says so, and marks x = 20 as not valid");
    free(o);
    /* any one of Haff's four constants set away from 1 is a calibration */
    const char *consts[4] = {"t", "r", "gamma", "a"};
    int each = 1;
    for (int kc = 0; kc < 4; kc++) {
        snprintf(args, sizeof args, "solve --closure qi --x 1 --set %s=2 --json", consts[kc]);
        cJSON *jc = run_json(args, &st);
        each &= jc && !strcmp(str(jc, "constants"), "calibrated");
        cJSON_Delete(jc);
    }
    GV_CHECK(each, "qi with t, r, gamma or a (each alone) away from 1: calibrated");
    /* one physical bed for every closure: --set N=80 --set W=2 gives each its H */
    q = run_json("solve --closure qi --set N=80 --set W=2 --x 2 --json", &st);
    k = run_json("solve --closure kinetic --set N=80 --set W=2 --x 2 --json", &st);
    GV_CHECK(q && k && fabs(num(q, "H") - num(k, "H")) < 1e-12 && fabs(num(q, "H") - 1.5609) < 1e-3,
             "N = 80, W = 2: qi and kinetic solve the same H (N pi <r^2> / (W phi_rest) = 1.561)");
    cJSON_Delete(q), cJSON_Delete(k);
    GV_CHECK(run("solve --closure kinetic --set N=80 --x 2") == 0 &&
                 (o = gv_test_slurp(out_path)) && !strstr(o, "note: key"),
             "no unused-key note for keys the user did not set");
    free(o);
    GV_CHECK(run("solve --closure kinetic --x 2 --H 1.8") == 0 && (o = gv_test_slurp(out_path)) &&
                 strstr(o, "note: key H is set but not used"),
             "a key the user set and the closure ignores is noted");
    free(o);
    /* --scene twice: the later wins key by key, the earlier's other keys stay */
    snprintf(sa, sizeof sa, "%s/layer_a.scene", dir);
    snprintf(sb, sizeof sb, "%s/layer_b.scene", dir);
    FILE *f = fopen(sa, "w");
    if (f) fputs("x = 1\nN = 80\n", f), fclose(f);
    f = fopen(sb, "w");
    if (f) fputs("x = 3\n", f), fclose(f);
    snprintf(args, sizeof args, "solve --closure kinetic --scene %s --scene %s --json", sa, sb);
    a = run_json(args, &st);
    k = run_json("solve --closure kinetic --x 3 --set N=80 --json", &st);
    GV_CHECK(a && k && num(a, "x") == 3 && num(a, "H") == num(k, "H"),
             "--scene A --scene B layers: B's x, A's N");
    cJSON_Delete(a), cJSON_Delete(k);
}

/* Every command answers -h and --help: exit 0 and its own usage line on stdout, nothing on
 * stderr. The commands are those `haff --help` lists ("haff NAME" at the start of a usage
 * line), so a command added there is checked too. */
static void test_every_help(void)
{
    GV_CHECK(run("-h") == 0, "haff -h exits 0");
    GV_CHECK(gv_test_every_help(haff, "haff", out_path, err_path) >= 8,
             "haff --help lists the commands (solve ... keys)");
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: test_haff_cli HAFF DIR SOURCE_DIR\n");
        return 2;
    }
    haff = argv[1];
    dir = argv[2];
    src = argv[3];
    snprintf(out_path, sizeof out_path, "%s/cli.out", dir);
    snprintf(err_path, sizeof err_path, "%s/cli.err", dir);
    snprintf(file_path, sizeof file_path, "%s/profile.csv", dir);

    /* the default run works and prints the summary */
    GV_CHECK(run("solve") == 0, "haff solve on the embedded scene exits 0");
    char *o = gv_test_slurp(out_path);
    GV_CHECK(o && strstr(o, "converged") && strstr(o, "T_wall") && strstr(o, "closure kinetic"),
             "the default: md's default bed answered by the kinetic closure, summary printed");
    free(o);
    GV_CHECK(run("--help") == 0 && run("solve --help") == 0, "--help exits 0");
    o = gv_test_slurp(out_path);
    const char *flags[] = {"--closure", "--method", "--x",     "--A",      "--f",    "--H", "--t",
                           "--r",       "--gamma",  "--a",     "--e-wall", "--d",    "--D", "--g",
                           "--points",  "--tol",    "--scene", "--set",    "--json", "-o",
                           "--out-points", "--closure kinetic", "--closure haff",
                           "--method relax"};
    for (size_t i = 0; i < sizeof flags / sizeof flags[0]; i++)
        GV_CHECK(o && strstr(o, flags[i]), "solve --help documents every flag");
    free(o);

    /* JSON: the fields the issue lists, and consistent values */
    int st;
    cJSON *j = run_json("solve --closure qi --x 2 --H 1.8 --json", &st);
    GV_CHECK(st == 0 && j, "--json prints one JSON object");
    const char *fields[] = {"T_wall",    "s_wall",    "rho_wall", "y_exp", "phi_wall",
                            "s_wall_over_d", "constants", "wall_plane", "discretisation",
                            "y0",        "l",         "profile",  "error_estimate",
                            "converged", "valid",     "warnings", "solve_seconds",
                            "method",    "provenance"};
    for (size_t i = 0; j && i < sizeof fields / sizeof fields[0]; i++)
        GV_CHECK(cJSON_GetObjectItem(j, fields[i]) != NULL, fields[i]);
    if (j) {
        GV_CHECK(num(j, "y0") == 1.8 && num(j, "x") == 2, "x and y0 = H echoed");
        GV_CHECK(cJSON_IsTrue(cJSON_GetObjectItem(j, "converged")), "converged");
        GV_CHECK(num(j, "error_estimate") <= 1e-10, "estimate within tol");
        cJSON *prof = cJSON_GetObjectItem(j, "profile");
        const char *cols[] = {"y", "T", "s", "rho"};
        for (int i = 0; i < 4; i++)
            GV_CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(prof, cols[i])) > 2, cols[i]);
        cJSON *pv = cJSON_GetObjectItem(j, "provenance");
        GV_CHECK(cJSON_GetObjectItem(pv, "git") && cJSON_GetObjectItem(pv, "sundials") &&
                     cJSON_GetObjectItem(cJSON_GetObjectItem(pv, "parameters"), "kn") &&
                     cJSON_GetObjectItem(cJSON_GetObjectItem(pv, "parameters"), "N"),
                 "provenance has versions and parameters");
    }
    /* exact and bvp agree through the CLI; x = A f */
    cJSON *je = run_json("solve --closure qi --A 0.04 --f 50 --H 1.8 --method exact --json", &st);
    GV_CHECK(st == 0 && je, "exact method");
    if (j && je) gv_check_close(num(je, "T_wall"), num(j, "T_wall"), 1e-10, 0, "exact T_wall = bvp T_wall");
    cJSON_Delete(j);
    cJSON_Delete(je);

    /* -o writes a CSV with provenance; --summary writes JSON */
    char sum_path[4096], args[8400];
    snprintf(sum_path, sizeof sum_path, "%s/summary.json", dir);
    remove(file_path);
    remove(sum_path);
    snprintf(args, sizeof args, "solve --closure qi --x 1.5 -o %s --summary %s", file_path, sum_path);
    GV_CHECK(run(args) == 0, "writes -o and --summary");
    char *csv = gv_test_slurp(file_path), *sj = gv_test_slurp(sum_path);
    GV_CHECK(csv && strstr(csv, "# version:") && strstr(csv, "# param kn = ") &&
                 strstr(csv, "y,T,sqrtT,s,rho,lnT"),
             "CSV has provenance and columns");
    cJSON *js = sj ? cJSON_Parse(sj) : NULL;
    GV_CHECK(js && num(js, "x") == 1.5, "summary JSON parses");
    cJSON_Delete(js);
    free(csv);
    free(sj);

    /* a scene file, with --set overriding it */
    char scene_path[4096];
    snprintf(scene_path, sizeof scene_path, "%s/test.scene", dir);
    FILE *f = fopen(scene_path, "w");
    GV_CHECK(f != NULL, "scene file created");
    if (f) {
        fprintf(f, "# test scene\n[haff]\nx = 2.5\nH = 3.0 ; comment\nmethod = exact\n");
        fclose(f);
    }
    snprintf(args, sizeof args, "solve --scene %s --set H=2.0 --json", scene_path);
    j = run_json(args, &st);
    GV_CHECK(st == 0 && j && num(j, "H") == 2.0 && num(j, "x") == 2.5, "--scene then --set");
    cJSON_Delete(j);

    /* bad input */
    expect_bad("--H -1", "H");
    expect_bad("--e-wall 1", "e_wall");
    expect_bad("--e-wall 1.5", "e_wall");
    expect_bad("--gamma 0", "gamma");
    expect_bad("--gamma -2", "gamma");
    expect_bad("--x abc", "x");
    expect_bad("--x 1 --A 0.1", "either");
    expect_bad("--H", "needs a value");
    expect_bad("--frobnicate 3", "--frobnicate");
    expect_bad("--set nosuchkey=1", "nosuchkey");
    expect_bad("--method magic", "method");
    expect_bad("--points 2.5", "points");
    /* one number grammar (gv_opt): no hex; --name=value for every option */
    GV_CHECK(run("sweep --x-from 0x1p0 --x-to 2") == 2 &&
                 gv_test_file_has(err_path, "--x-from = '0x1p0': not a decimal number"),
             "sweep: a hex --x-from is refused as not decimal");
    GV_CHECK(run("sweep --x-from=1 --x-to=2 --n=2 --spacing=lin --closure=qi") == 0 &&
                 gv_test_file_has(out_path, "2 points, x from 1 to 2 (lin spacing)"),
             "sweep: --x-from=1 --x-to=2 --n=2 --spacing=lin accepted");
    remove(file_path);
    snprintf(args, sizeof args, "solve --closure=qi --out-points=5 --summary=%s", file_path);
    GV_CHECK(run(args) == 0 && gv_test_exists(file_path), "solve: --summary=FILE accepted");
    expect_bad("--scene /nonexistent/file.scene", "/nonexistent/file.scene");
    expect_bad("stray", "stray");
    f = fopen(scene_path, "w");
    if (f) {
        fprintf(f, "x = 1\nbogus_key = 3\n");
        fclose(f);
    }
    snprintf(args, sizeof args, "--scene %s", scene_path);
    expect_bad(args, "bogus_key");
    GV_CHECK(gv_test_file_has(err_path, ":2"), "scene error names the line");
    GV_CHECK(run("frobnicate") == 2, "unknown command exits 2");

    /* not converged: exit 3, results still written and marked */
    remove(file_path);
    snprintf(args, sizeof args, "solve --H 8 --points 3 --tol 1e-12 --json -o %s", file_path);
    j = run_json(args, &st);
    GV_CHECK(st == 3, "missed tolerance exits 3");
    GV_CHECK(j && cJSON_IsFalse(cJSON_GetObjectItem(j, "converged")), "converged = false");
    GV_CHECK(gv_test_exists(file_path), "results written anyway");
    cJSON_Delete(j);

    /* outputs that cannot be written: exit 2 before any work, naming the path and the cause */
    GV_CHECK(run("solve -o /nonexistent-dir/p.csv") == 2, "-o in a missing directory exits 2");
    GV_CHECK(gv_test_file_has(err_path, "/nonexistent-dir/p.csv") && gv_test_file_has(err_path, "does not exist"), "names the path");
    GV_CHECK(run("solve --summary /proc/haff.json") == 2 && gv_test_file_has(err_path, "/proc"), "--summary under /proc");
    GV_CHECK(run("solve -o ''") == 2 && gv_test_file_has(err_path, "empty"), "empty -o");
    /* the output set is all or nothing: a bad --summary leaves no -o file either */
    remove(file_path);
    snprintf(args, sizeof args, "solve -o %s --summary /nonexistent-dir/s.json", file_path);
    GV_CHECK(run(args) == 2 && !gv_test_exists(file_path), "bad --summary: no -o file left");
    snprintf(args, sizeof args, "solve -o %s", dir);
    GV_CHECK(run(args) == 2 && gv_test_file_has(err_path, "directory"), "-o naming a directory");
    {
        char longp[4200];
        memset(longp, 'a', 4100);
        longp[4100] = '\0';
        snprintf(args, sizeof args, "solve -o %s", longp);
        GV_CHECK(run(args) == 2 && gv_test_file_has(err_path, "too long"), "overlong -o");
    }
    /* the check happens before the solve: a slow solve is not wasted (the relax method on
     * 4000 cells would take seconds) */
    GV_CHECK(run("solve --closure kinetic --x 1 --method relax --points 4000 -o /nonexistent-dir/p.csv") == 2,
             "bad -o refused before a long solve");

    GV_CHECK(run("bench --repeats 0") == 2, "bench rejects --repeats 0");
    GV_CHECK(run("bench --repeats 2x") == 2 && gv_test_file_has(err_path, "2x"), "bench rejects --repeats 2x");
    GV_CHECK(run("bench --repeats") == 2 && gv_test_file_has(err_path, "needs a value"), "bench: --repeats needs a value");
    /* one number grammar (gv_opt): no hex; --name=value for every option */
    GV_CHECK(run("bench --repeats 0x10") == 2 && gv_test_file_has(err_path, "not a decimal number"),
             "bench: a hex --repeats is refused as not decimal");
    GV_CHECK(run("bench --repeats=3 --stages=2 --bogus") == 2 && gv_test_file_has(err_path, "'--bogus'"),
             "bench: --repeats=3 and --stages=2 accepted (the error is the unknown option)");
    GV_CHECK(run("bench --stages 7") == 2 && gv_test_file_has(err_path, "--stages"), "bench rejects --stages 7");
    GV_CHECK(run("bench --stages 1.5") == 2, "bench rejects --stages 1.5");

    /* one scene for both programs: an md scene file drives the kinetic closure */
    snprintf(args, sizeof args, "solve --closure kinetic --scene %s/data/md/runs/figs1-4/n50_f50_x3/scene --json",
             src);
    j = run_json(args, &st);
    GV_CHECK(st == 0 && j, "an md scene solves with the kinetic closure");
    if (j) {
        GV_CHECK(num(j, "x") == 0.06 * 50, "x = A f from the md scene");
        cJSON *der = cJSON_GetObjectItem(j, "derived");
        GV_CHECK(fabs(num(der, "e_pp") - 0.9775) < 0.003 && fabs(num(der, "e_wall") - 0.9684) < 0.003,
                 "restitutions derived from md's contact law");
        cJSON *un = cJSON_GetObjectItem(j, "unused_keys");
        int has_seed = 0, has_runs = 0;
        for (int i = 0; un && i < cJSON_GetArraySize(un); i++) {
            const char *k = cJSON_GetArrayItem(un, i)->valuestring;
            has_seed |= k && !strcmp(k, "seed");
            has_runs |= k && !strcmp(k, "runs");
        }
        GV_CHECK(has_seed && has_runs, "md-only keys of the scene reported as unused");
        cJSON *prof = cJSON_GetObjectItem(j, "profile");
        GV_CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(prof, "phi")) > 2 &&
                     cJSON_GetArraySize(cJSON_GetObjectItem(prof, "q")) > 2,
                 "kinetic profile has phi and q");
    }
    cJSON_Delete(j);
    /* a Haff constant set with the kinetic closure is unused, and says so */
    j = run_json("solve --closure kinetic --x 2 --t 3 --json", &st);
    GV_CHECK(st == 0 && j, "kinetic with --t");
    if (j) {
        cJSON *un = cJSON_GetObjectItem(j, "unused_keys");
        int has_t = 0;
        for (int i = 0; un && i < cJSON_GetArraySize(un); i++)
            has_t |= !strcmp(cJSON_GetArrayItem(un, i)->valuestring, "t");
        GV_CHECK(has_t, "t reported unused by the kinetic closure");
    }
    cJSON_Delete(j);
    /* --out-points samples the profile uniformly */
    j = run_json("solve --x 1.5 --out-points 11 --json", &st);
    if (j) {
        cJSON *y = cJSON_GetObjectItem(cJSON_GetObjectItem(j, "profile"), "y");
        GV_CHECK(cJSON_GetArraySize(y) == 11, "--out-points 11 gives 11 points");
        double y1 = cJSON_GetArrayItem(y, 1)->valuedouble, y2 = cJSON_GetArrayItem(y, 2)->valuedouble;
        gv_check_close(y2 - y1, y1 - cJSON_GetArrayItem(y, 0)->valuedouble, 1e-12, 1e-15,
                       "uniform in y");
    }
    cJSON_Delete(j);
    /* sweep: --json points, every one converged */
    j = run_json("sweep --closure kinetic --x-from 0.5 --x-to 20 --n 12 --tol 1e-8 --json", &st);
    GV_CHECK(st == 0 && j, "sweep --json");
    if (j) {
        cJSON *pts = cJSON_GetObjectItem(j, "points");
        GV_CHECK(cJSON_GetArraySize(pts) == 12, "12 sweep points");
        int ok = 1;
        for (int i = 0; i < cJSON_GetArraySize(pts); i++) {
            cJSON *p = cJSON_GetArrayItem(pts, i);
            ok &= cJSON_IsTrue(cJSON_GetObjectItem(p, "converged")) && num(p, "T_wall") > 0 &&
                  cJSON_GetObjectItem(p, "rho_wall") && cJSON_GetObjectItem(p, "y_exp");
        }
        GV_CHECK(ok, "every sweep point converged with T_wall, rho_wall, y_exp");
        GV_CHECK(cJSON_GetObjectItem(j, "provenance") != NULL, "sweep provenance");
    }
    cJSON_Delete(j);
    GV_CHECK(run("sweep --closure kinetic --x-from 1") == 2 && gv_test_file_has(err_path, "--x-to"), "sweep needs --x-to");
    GV_CHECK(run("sweep --x-from 0 --x-to 2") == 2 && gv_test_file_has(err_path, "log"), "log sweep from 0 rejected");
    /* --method relax runs IDA; exact and paper exist only for qi */
    j = run_json("solve --closure kinetic --x 2 --method relax --points 60 --tol 0.5 --json", &st);
    GV_CHECK(st == 0 && j && num(j, "T_wall") > 0, "--method relax");
    cJSON_Delete(j);
    expect_bad("--closure kinetic --method exact --x 2", "closed form");
    expect_bad("--closure qi --method relax", "relax");
    expect_bad("--closure kinetic --x 2 --phi-rest 0.6", "phi_rest");
    expect_bad("--closure kinetic --x 0", "x");
    expect_bad("--closure kinetic --x 2 --e-pp 0", "e_pp");
    expect_bad("--closure magic", "closure");
    GV_CHECK(run("keys") == 0, "haff keys");
    o = gv_test_slurp(out_path);
    GV_CHECK(o && strstr(o, "radius_mean") && strstr(o, "phi_rest") && !strstr(o, "relax_steps"),
             "haff keys lists haff's keys from the shared table, not md-only ones");
    free(o);
    test_every_help();
    test_auto();
    /* a control character in a value reaches no message raw: one line, escaped */
    GV_CHECK(run("solve --closure \"$(printf 'q\\ni\\033x')\"") == 2, "a closure with control characters: exit 2");
    char *e = gv_test_slurp(err_path);
    GV_CHECK(e && !strchr(e, '\033') && strstr(e, "q\\ni\\x1bx") && strchr(e, '\n') == e + strlen(e) - 1,
             "its message is one line with the control characters escaped");
    free(e);
    test_uncertainty();
    test_compare();
    test_compare_band();
    /* haff fit: QI constants from the stored N = 50 runs, saved as a scene fragment that
     * haff solve reads */
    {
        char sv[4300], fa[9000];
        snprintf(sv, sizeof sv, "%s/fit.scene", dir);
        remove(sv);
        snprintf(fa, sizeof fa, "fit --closure qi --md %s/data/md/runs/figs1-4 --x-max 3 --json --save %s",
                 src, sv);
        cJSON *jf = run_json(fa, &st);
        GV_CHECK(st == 0 && jf && num(jf, "t") > 0 && num(jf, "lambda") > 0 &&
                     isfinite(num(jf, "chi2_dof")) && num(jf, "fitted_runs") >= 10,
                 "haff fit --json: constants, chi^2/dof, the runs fitted");
        cJSON_Delete(jf);
        snprintf(fa, sizeof fa, "solve --scene %s --x 1 --json", sv);
        jf = run_json(fa, &st);
        GV_CHECK(st == 0 && jf && num(jf, "T_wall") > 0 &&
                     !strcmp(cJSON_GetObjectItem(jf, "constants")->valuestring, "calibrated") &&
                     !strcmp(cJSON_GetObjectItem(jf, "closure")->valuestring, "qi"),
                 "the saved constants are a scene for haff solve: auto takes qi, calibrated");
        cJSON_Delete(jf);
        snprintf(fa, sizeof fa, "fit --closure kinetic --md %s/data/md/runs/figs1-4", src);
        compare_bad(fa, "kinetic");
        compare_bad("fit --closure qi", "--md");
        snprintf(fa, sizeof fa, "fit --closure qi --md %s/data/md/runs/figs1-4 --x-max 0.1", src);
        compare_bad(fa, "at least 2");
    }
    return gv_test_summary("test_haff_cli");
}
