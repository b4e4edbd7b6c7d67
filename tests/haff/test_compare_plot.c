/* test_compare_plot.c: the figure of `haff compare --plot` (compare_plot.h) on md's stored
 * default run: the checks before any work (a missing gnuplot, an unwritable path), a PNG
 * written for closures kinetic and qi, one figure per run for several runs with a name that
 * would break a gnuplot string, a scene text for each closure, the uncalibrated test, and no
 * temporary directory or file left behind on success or failure.
 *
 * Usage: test_compare_plot SOURCE_DIR SCRATCH_DIR (exit status 77, a skip, without gnuplot)
 */
#define _POSIX_C_SOURCE 200809L
#include "gv_test.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gv_error.h"
#include "gv_mdrun.h"
#include "compare.h"
#include "compare_plot.h"

static char scratch[4096], tmp[4200];

/* Entries of a directory other than . and .. (-1 if it cannot be read). */
static int entries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

/* Does the file start with the 8 bytes of the PNG signature? */
static int is_png(const char *path)
{
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    unsigned char b[8];
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    size_t n = fread(b, 1, sizeof b, f);
    fclose(f);
    return n == sizeof b && !memcmp(b, sig, sizeof sig);
}

/* A file under scratch whose name holds ".tmp." (an atomic writer's leftover). */
static int tmp_leftover(void)
{
    DIR *d = opendir(scratch);
    if (!d) return 1;
    int found = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".tmp.")) found = 1;
    closedir(d);
    return found;
}

static void check_refusals(const char *gnuplot_path)
{
    char p[4400];
    snprintf(p, sizeof p, "%s/no/such/dir/fig.png", scratch);
    GV_CHECK(haff_compare_plot_check(p) == GV_EINVAL, "a directory that does not exist");
    GV_CHECK(strstr(gv_errmsg(), "--plot") != NULL, "the message names --plot");
    GV_CHECK(haff_compare_plot_check(scratch) == GV_EINVAL, "a directory as the output");
    snprintf(p, sizeof p, "%s/fig.png", scratch);
    GV_CHECK(haff_compare_plot_check(p) == GV_OK, "a writable path passes");
    char nobin[4400];
    snprintf(nobin, sizeof nobin, "%s/nobin", scratch);
    mkdir(nobin, 0700);
    setenv("PATH", nobin, 1);
    GV_CHECK(haff_compare_plot_check(p) == GV_EINVAL, "no gnuplot on PATH");
    GV_CHECK(strstr(gv_errmsg(), "gnuplot-nox") != NULL, "the message says how to install it");
    setenv("PATH", gnuplot_path, 1);
    rmdir(nobin);
}

/* The uncalibrated mark the figure's legend uses: the solve's own (haff_result). */
static int uncal_of(const gv_mdrun *run, const char *cname, const char *frag, char **sets,
                    int nsets)
{
    haff_result res = {0};
    double *phi = NULL;
    int rc = haff_solve_on_run(run, cname, frag, "frag", sets, nsets, "11", &res, &phi);
    int u = rc ? -1 : res.uncalibrated;
    haff_result_free(&res);
    free(phi);
    return u;
}

static void check_uncalibrated(const gv_mdrun *run)
{
    char set_t[] = "t=2", *sets[] = {set_t};
    GV_CHECK(uncal_of(run, "qi", NULL, NULL, 0) == 1, "qi on md's scene: constants at 1");
    GV_CHECK(uncal_of(run, "haff", NULL, sets, 1) == 0, "haff with --set t=2: calibrated");
    GV_CHECK(uncal_of(run, "qi", "r = 0.5\n", NULL, 0) == 0, "qi with a fragment setting r: calibrated");
    GV_CHECK(uncal_of(run, "kinetic", NULL, NULL, 0) == 0, "kinetic has nothing to calibrate");
}

static void check_one_run(const gv_mdrun *run)
{
    const char *clos[] = {"kinetic", "qi"};
    char png[4400];
    snprintf(png, sizeof png, "%s/fig.png", scratch);
    remove(png);
    int rc = haff_compare_plot(png, run, 1, clos, 2, NULL, NULL, NULL, 0);
    if (rc) fprintf(stderr, "haff_compare_plot: %s\n", gv_errmsg());
    GV_CHECK(rc == GV_OK, "the figure of one run, kinetic and qi");
    GV_CHECK(is_png(png), "a PNG file");
    GV_CHECK(entries(tmp) == 0, "no temporary directory left in TMPDIR");
    GV_CHECK(!tmp_leftover(), "no temporary output file left");
    /* a scene text of its own for each closure (haff compare layers each one's calibration) */
    const char *frags[] = {NULL, "t = 2\nr = 0.5\n"}, *origins[] = {NULL, "qi's layer"};
    snprintf(png, sizeof png, "%s/layers.png", scratch);
    rc = haff_compare_plot_layers(png, run, 1, clos, 2, frags, origins, NULL, 0);
    if (rc) fprintf(stderr, "haff_compare_plot_layers: %s\n", gv_errmsg());
    GV_CHECK(rc == GV_OK && is_png(png), "the figure with a scene text for each closure");
    char bad[] = "no_such_key=1", *sets[] = {bad};
    GV_CHECK(haff_compare_plot(png, run, 1, clos, 2, NULL, NULL, sets, 1) == GV_EINVAL,
             "a bad --set is an error of the scene");
    GV_CHECK(entries(tmp) == 0 && !tmp_leftover(), "nothing left after it");
    /* the destination vanishes between the check and the plot: an error, nothing left */
    snprintf(png, sizeof png, "%s/gone/fig.png", scratch);
    GV_CHECK(haff_compare_plot(png, run, 1, clos, 2, NULL, NULL, NULL, 0) == GV_EIO,
             "an unwritable destination is an I/O error");
    GV_CHECK(entries(tmp) == 0, "no temporary directory left after a failure");
}

static void check_several_runs(const gv_mdrun *run)
{
    gv_mdrun two[3] = {*run, *run, *run};
    char odd[] = "it's a\nrun \"x\"\x1b";
    two[2].name = odd; /* a name that would break a gnuplot string unescaped */
    const char *clos[] = {"qi"};
    char png[4400];
    snprintf(png, sizeof png, "%s/many.png", scratch);
    char **paths = haff_compare_plot_paths(png, two, 3);
    GV_CHECK(paths && !strcmp(paths[0], png), "the first run's figure is FILE.png");
    char want[4500];
    snprintf(want, sizeof want, "%s/many-%s.png", scratch, run->name);
    GV_CHECK(paths && !strcmp(paths[1], want), "the second is FILE-NAME.png");
    snprintf(want, sizeof want, "%s/many-it_s_a_run__x__.png", scratch);
    GV_CHECK(paths && !strcmp(paths[2], want), "a name's odd bytes become _ in its file name");
    int rc = haff_compare_plot(png, two, 3, clos, 1, NULL, NULL, NULL, 0);
    if (rc) fprintf(stderr, "haff_compare_plot: %s\n", gv_errmsg());
    GV_CHECK(rc == GV_OK, "three runs, one a name with a quote, a newline and ESC");
    for (int i = 0; paths && i < 3; i++) GV_CHECK(is_png(paths[i]), "each run's figure");
    GV_CHECK(entries(tmp) == 0, "no temporary directory left in TMPDIR");
    if (paths) gv_mdrun_free_list(paths, 3);
    gv_mdrun same[2] = {*run, *run};
    snprintf(png, sizeof png, "%s/same.png", scratch);
    paths = haff_compare_plot_paths(png, same, 2);
    snprintf(want, sizeof want, "%s/same-%s.png", scratch, run->name);
    GV_CHECK(paths && !strcmp(paths[1], want), "FILE-NAME.png without a clash");
    if (paths) gv_mdrun_free_list(paths, 2);
    gv_mdrun three[3] = {*run, *run, *run};
    paths = haff_compare_plot_paths(png, three, 3);
    snprintf(want, sizeof want, "%s/same-%s-2.png", scratch, run->name);
    GV_CHECK(paths && !strcmp(paths[2], want), "a clashing name gets -2");
    if (paths) gv_mdrun_free_list(paths, 3);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: test_compare_plot SOURCE_DIR SCRATCH_DIR\n");
        return 2;
    }
    snprintf(scratch, sizeof scratch, "%s", argv[2]);
    mkdir(scratch, 0700);
    snprintf(tmp, sizeof tmp, "%s/tmpdir", scratch);
    mkdir(tmp, 0700);
    setenv("TMPDIR", tmp, 1);
    char probe[4400];
    snprintf(probe, sizeof probe, "%s/probe.png", scratch);
    if (haff_compare_plot_check(probe) != GV_OK && strstr(gv_errmsg(), "needs gnuplot")) {
        printf("test_compare_plot: skipped: %s\n", gv_errmsg());
        return 77; /* ctest: SKIP_RETURN_CODE */
    }
    const char *path = getenv("PATH");
    char *saved_path = strdup(path ? path : "/usr/bin:/bin");
    check_refusals(saved_path);
    char md[4200], *mds[] = {md};
    snprintf(md, sizeof md, "%s/data/md/runs/default/md_default", argv[1]);
    gv_mdrun *runs = NULL;
    size_t n = 0;
    int rc = haff_read_mdruns(mds, 1, &runs, &n);
    GV_CHECK(rc == GV_OK && n == 1, "md's default run is read");
    if (rc == GV_OK && n == 1) {
        check_uncalibrated(&runs[0]);
        check_one_run(&runs[0]);
        check_several_runs(&runs[0]);
    }
    for (size_t i = 0; i < n; i++) gv_mdrun_free(&runs[i]);
    free(runs);
    free(saved_path);
    return gv_test_summary("test_compare_plot");
}
