/* test_md_lammps: `md lammps` and the reader of its LAMMPS runs (common/gv_lammps.c), without
 * LAMMPS: the deck's mappings and the data files' grains, then outputs written here in
 * LAMMPS's format from chosen per-sample sums, read back through gv_mdrun_read (the reader
 * haff compare uses) against values computed here from the definitions, and the reader's
 * refusals: truncated, foreign, malformed and misplaced files, outputs of another deck or run,
 * a changed deck or data file, a missing run. The run against real LAMMPS is
 * test_md_lammps_run.
 *
 * usage: test_md_lammps MD_BINARY HAFF_BINARY SCRATCH_DIR */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "gv_error.h"
#include "gv_lammps.h"
#include "gv_mdrun.h"
#include "gv_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define RUNS 3
static char md_bin[1024], haff_bin[1024], scratch[1024], out_path[1200], err_path[1200];

/* What the manifest of the deck under test says. */
static char ident[64];
static long end_step, k_first, ncell;
static double W = 1, h = 0.2;

/* Chosen per-sample sums of run k, cell c (c0: the bottom cell [0, h)): m, m vx, m vy, m v^2,
 * pi r^2; zero outside the bed (cells c0 - 1 .. c0 + 3 occupied). */
static void sums(long k, long c, long c0, double s[5])
{
    long j = c - c0 + 1;
    if (j < 0 || j > 4) {
        memset(s, 0, 5 * sizeof *s);
        return;
    }
    double m = 0.004 * (1 + 0.1 * (double)k) * (double)(5 - j);
    s[0] = m;
    s[1] = m * (0.3 - 0.1 * (double)k);
    s[2] = m * (-2.0 + (double)j);
    s[3] = m * (700 + 90 * (double)k + 10 * (double)j);
    s[4] = 0.09 * (1 + 0.05 * (double)k) * (double)(5 - j) / 4;
}

/* cmd in a subshell (gv_test_run appends its own redirections, which would take over an
 * edit's '> file') */
static int sh(const char *cmd)
{
    size_t n = strlen(cmd) + 8;
    char *sub = malloc(n);
    if (!sub) return -1;
    snprintf(sub, n, "( %s )", cmd);
    int st = gv_test_run(sub, out_path, err_path);
    free(sub);
    return st;
}

static void write_file(const char *dir, const char *name, const char *text)
{
    char p[4300];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* A memory stream for one file's text, and its writing as run k's file of pattern pat. */
static char *mbuf;
static size_t mlen;
static FILE *mopen(void)
{
    return open_memstream(&mbuf, &mlen);
}

static void mput(FILE *f, const char *dir, const char *pat, long k)
{
    char name[64];
    fclose(f);
    gv_lammps_name(name, pat, k);
    write_file(dir, name, mbuf);
    free(mbuf);
}

/* Run k's three outputs as LAMMPS writes them (title, header, one block at end_step). */
static void write_outputs(const char *dir, long k, double ycm_rest, double ycm_vib)
{
    FILE *f = mopen();
    fprintf(f, "gvbox-lammps:rest:%s:run:%ld relax_steps 130000 settled 1 y_cm_rest %.17g\n", ident,
            k, ycm_rest);
    mput(f, dir, GV_LAMMPS_REST, k);
    f = mopen();
    fprintf(f, "gvbox-lammps:cells:%s:run:%ld\n%s%ld %ld 50\n", ident, k, GV_LAMMPS_CELLS_HEADER,
            end_step, ncell);
    for (long c = 0; c < ncell; c++) {
        double s[5];
        sums(k, c, -k_first, s);
        fprintf(f, "  %ld %g %g %.17g %.17g %.17g %.17g %.17g\n", c + 1,
                ((double)(k_first + c) + 0.5) * h, s[0] > 0 ? 3.5 : 0, s[0], s[1], s[2], s[3],
                s[4]);
    }
    mput(f, dir, GV_LAMMPS_CELLS, k);
    f = mopen();
    fprintf(f, "gvbox-lammps:com:%s:run:%ld\n%s%ld %.17g\n", ident, k, GV_LAMMPS_COM_HEADER,
            end_step, ycm_vib);
    mput(f, dir, GV_LAMMPS_COM, k);
}

static const double ycm_rest[RUNS] = {0.95, 0.953, 0.948}, ycm_vib[RUNS] = {1.5, 1.56, 1.47};

/* mean and sem of v[0..n-1], by hand */
static void ms(const double *v, int n, double *m, double *s)
{
    double a = 0, q = 0;
    for (int i = 0; i < n; i++) a += v[i];
    *m = a / n;
    for (int i = 0; i < n; i++) q += (v[i] - *m) * (v[i] - *m);
    *s = sqrt(q / (n - 1) / n);
}

/* The deck and data files written by md lammps. */
static void test_deck(const char *dir)
{
    char cmd[8800], p[4300];
    snprintf(cmd, sizeof cmd,
             "%s lammps --set runs=%d --set measure_cycles=20 --set transient_cycles=5 "
             "--set seed=11 -o %s",
             md_bin, RUNS, dir);
    GV_CHECK(sh(cmd) == 0, "md lammps writes a deck (exit 0)");
    snprintf(p, sizeof p, "%s/in.gvbox", dir);
    static const char *const want[] = {
        "pair_style gran/hooke/history 5000000 10000 1000 0 0.20000000000000001 1\n",
        "fix plates all wall/gran hooke/history 5000000 10000 1000 0 0.20000000000000001 1 "
        "yplane 0 10000\n",
        "displace_atoms all move 0 -0.050000000000000003 0 units box\n",
        "yplane -0.050000000000000003 9999.9500000000007 wiggle y 0.050000000000000003 0.02\n",
        "compute cell all chunk/atom bin/1d y 0.0 0.20000000000000001 bound y -0.20000000000000001 "
        "50",
        "timestep 5.0000000000000004e-06\n",
        "fix grav all gravity 981 vector 0 -1 0\n",
        "neighbor 0.050000000000000003 bin\n",
        "fix cells all ave/chunk 20 4000 80000 cell v_m v_mvx v_mvy v_mv2 v_area norm none",
        "variable mv2 atom mass*(vx*vx+vy*vy)\n",
        "# Where the two models differ:",
        "if \"$(v_taken+10000) > 2000000\" then \"jump SELF rested\"\n",
        "if \"$(abs(v_ynow-v_ybefore)) < 0.0001\" then",
    };
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++)
        GV_CHECK(gv_test_file_has(p, want[k]), want[k]);
    /* the manifest */
    snprintf(p, sizeof p, "%s/lammps.json", dir);
    cJSON *j = gv_test_json_file(p);
    cJSON *id = cJSON_GetObjectItem(j, "identity"), *cells = cJSON_GetObjectItem(j, "cells");
    cJSON *pr = cJSON_GetObjectItem(j, "protocol");
    const cJSON *d = cJSON_GetObjectItem(id, "deck");
    GV_CHECK(cJSON_IsString(d), "the manifest names the deck's identity");
    snprintf(ident, sizeof ident, "%s", cJSON_IsString(d) ? d->valuestring : "");
    end_step = (long)gv_test_num(pr, "end_step");
    k_first = (long)gv_test_num(cells, "k_first");
    ncell = (long)gv_test_num(cells, "n");
    /* md's window: 20 cycles of 4000 steps, 4000 samples every 20 steps; the transient 5
     * cycles (20000 steps) from reset_timestep 60000, so that the window starts at 80000, a
     * multiple of its length (LAMMPS's fixes write on multiples of Nfreq) */
    GV_CHECK(gv_test_num(pr, "samples") == 4000 && end_step == 60000 + 20000 + 80000,
             "the window: 4000 samples, ending at step 160000");
    snprintf(p, sizeof p, "%s/in.gvbox", dir);
    GV_CHECK(gv_test_file_has(p, "reset_timestep 60000\n"), "the window starts at step 80000");
    GV_CHECK(k_first == -1 && ncell == 251,
             "md's cells: k = -1 .. 249 (A = 0.05, h = 0.2, top 50)");
    cJSON_Delete(j);
    snprintf(p, sizeof p, "%s/in.gvbox", dir);
    char wantid[96];
    snprintf(wantid, sizeof wantid, "variable ident string %s\n", ident);
    GV_CHECK(gv_test_file_has(p, wantid), "the deck sets the manifest's identity");
    /* the data files: md's grains (radii in md's truncated Gaussian, sphere mass) */
    for (int k = 0; k < RUNS; k++) {
        snprintf(p, sizeof p, "%s/data.run-%d", dir, k);
        char *t = gv_test_slurp(p);
        char *a = t ? strstr(t, "Atoms # sphere\n\n") : NULL;
        int n = 0, ok = a != NULL;
        for (char *ln = a ? a + 16 : NULL; ok && ln && *ln;) {
            long idn, type;
            double dia, dens, x, y, z;
            if (sscanf(ln, "%ld %ld %lf %lf %lf %lf %lf", &idn, &type, &dia, &dens, &x, &y, &z) !=
                7)
                break;
            n++;
            ok = idn == n && type == 1 && dia >= 0.12 && dia <= 0.28 && fabs(dens - 0.5) < 1e-15 &&
                 x >= 0 && x < 1 && y > dia / 2 && z == 0;
            ln = strchr(ln, '\n');
            ln = ln ? ln + 1 : NULL;
        }
        GV_CHECK(ok && n == 50, "data.run-K: 50 grains, ids 1..50, radii in [0.06, 0.14], "
                                "sphere mass (density 0.5), inside the box above the plate");
        free(t);
    }
    /* disk mass: the density column gives LAMMPS's sphere mass m = density pi r^2 */
    char dd[1200];
    snprintf(dd, sizeof dd, "%s-disk", dir);
    snprintf(cmd, sizeof cmd, "%s lammps --set runs=1 --set mass=disk -o %s", md_bin, dd);
    GV_CHECK(sh(cmd) == 0, "md lammps, mass = disk");
    snprintf(p, sizeof p, "%s/data.run-0", dd);
    char *t = gv_test_slurp(p);
    char *a = t ? strstr(t, "Atoms # sphere\n\n1 1 ") : NULL;
    double dia = 0, dens = 0;
    GV_CHECK(a && sscanf(a + 16, "%*d %*d %lf %lf", &dia, &dens) == 2, "a disk grain");
    double r = dia / 2;
    gv_check_close(dens * 4.0 / 3.0 * M_PI * r * r * r, 0.5 * M_PI * r * r, 1e-14, 0,
                   "disk mass: LAMMPS's 4/3 pi r^3 density = md's density pi r^2");
    free(t);
}

/* The reader on outputs written here, against the definitions. */
static void test_read(const char *dir)
{
    for (int k = 0; k < RUNS; k++) write_outputs(dir, k, ycm_rest[k], ycm_vib[k]);
    gv_mdrun r;
    int rc = gv_mdrun_read(dir, &r);
    GV_CHECK(rc == GV_OK, "a LAMMPS run reads through gv_mdrun_read");
    if (rc) {
        fprintf(stderr, "  %s\n", gv_errmsg());
        return;
    }
    GV_CHECK(!strcmp(r.source, "lammps") && !strcmp(r.identity, ident) && r.runs == RUNS,
             "source lammps, the deck's identity, 3 runs");
    GV_CHECK(r.ncell == (size_t)ncell && fabs(r.y_lo[1]) < 1e-12 && fabs(r.cell_h - h) < 1e-12,
             "md's cells: the bottom cell [0, h) second");
    gv_check_close(r.x, 2.5, 1e-12, 0, "x = A f");
    int have_n = 0;
    for (size_t i = 0; i < r.nparam; i++)
        have_n |= !strcmp(r.key[i], "runs") && !strcmp(r.value[i], "3");
    GV_CHECK(have_n, "the scene's keys (runs = 3) from the manifest");
    /* per run: area fraction S(pi r^2)/(W h), pooled T = (1/2)(S(mv^2)/S(m) - |S(mv)/S(m)|^2) */
    for (long c = 0; c < 6; c++) {
        double rho[RUNS], T[RUNS], mr, sr, mt, st;
        for (int k = 0; k < RUNS; k++) {
            double s[5];
            sums(k, c, 1, s);
            rho[k] = s[4] / (W * h);
            T[k] = s[0] > 0 ? 0.5 * (s[3] / s[0] - pow(s[1] / s[0], 2) - pow(s[2] / s[0], 2)) : NAN;
        }
        ms(rho, RUNS, &mr, &sr);
        gv_check_close(r.rho[c], mr, 1e-12, 1e-15, "rho: mean over runs");
        gv_check_close(r.rho_sem[c], sr, 1e-9, 1e-15, "rho: sem over runs");
        if (c == 5) {
            GV_CHECK(isnan(r.T[c]) && r.rho[c] == 0, "an empty cell: rho 0, T undefined");
            continue;
        }
        ms(T, RUNS, &mt, &st);
        gv_check_close(r.T[c], mt, 1e-12, 0, "T: md's pooled T, mean over runs");
        gv_check_close(r.T_sem[c], st, 1e-9, 0, "T: sem over runs");
        if (c == 1) {
            gv_check_close(r.rho0.mean, mr, 1e-12, 0, "phi_cell0");
            gv_check_close(r.T0.mean, mt, 1e-12, 0, "T_cell0");
            gv_check_close(r.T0.sem, st, 1e-9, 0, "T_cell0 sem");
        }
    }
    double ye[RUNS], m, s;
    for (int k = 0; k < RUNS; k++) ye[k] = ycm_vib[k] - ycm_rest[k];
    ms(ye, RUNS, &m, &s);
    gv_check_close(r.y_exp.mean, m, 1e-12, 0, "y_exp = y_cm vibrated - at rest, mean");
    gv_check_close(r.y_exp.sem, s, 1e-9, 0, "y_exp sem");
    gv_check_close(r.y_cm_rest.mean, (0.95 + 0.953 + 0.948) / 3, 1e-12, 0, "y_cm_rest");
    GV_CHECK(isnan(r.T0_snapshot.mean) && isnan(r.np_over_n.mean), "not measured: undefined");
    gv_mdrun_free(&r);
    /* found as a run by the directory scan */
    char **dirs;
    size_t n;
    GV_CHECK(gv_mdrun_find(dir, &dirs, &n) == GV_OK && n == 1, "gv_mdrun_find finds the deck");
    if (n) gv_mdrun_free_list(dirs, n);
}

/* One refusal: after `edit` (a shell command run in dir), gv_mdrun_read fails with GV_EINVAL
 * and a message holding `needle`; then the outputs are written afresh. */
static void refused(const char *dir, const char *edit, const char *needle, const char *what)
{
    char cmd[8800];
    snprintf(cmd, sizeof cmd, "cd %s && %s", dir, edit);
    GV_CHECK(sh(cmd) == 0, edit);
    gv_mdrun r;
    int rc = gv_mdrun_read(dir, &r);
    const char *msg = gv_errmsg();
    int ok = rc == GV_EINVAL && strstr(msg, needle);
    if (!ok) fprintf(stderr, "  rc %d, message: %s\n", rc, msg);
    GV_CHECK(ok, what);
    if (!rc) gv_mdrun_free(&r);
    snprintf(
        cmd, sizeof cmd,
        "cd %s && rm -rf cells-0.txt com-0.txt rest-0.txt && cp in.gvbox.orig in.gvbox && "
        "cp data.run-1.orig data.run-1 && cp lammps.json.orig lammps.json && rm -f summary.json",
        dir);
    sh(cmd);
    for (int k = 0; k < RUNS; k++) write_outputs(dir, k, ycm_rest[k], ycm_vib[k]);
}

static void test_refusals(const char *dir)
{
    char cmd[8800];
    snprintf(cmd, sizeof cmd,
             "cd %s && cp in.gvbox in.gvbox.orig && cp data.run-1 data.run-1.orig "
             "&& cp lammps.json lammps.json.orig",
             dir);
    GV_CHECK(sh(cmd) == 0, "originals kept");
    refused(dir, "head -c 700 cells-0.txt > t && mv t cells-0.txt", "cells-0.txt",
            "a truncated cells file (mid-line)");
    refused(dir, "head -n 60 cells-0.txt > t && mv t cells-0.txt", "fewer cells",
            "a cells file cut at a line end");
    refused(dir, ": > cells-0.txt", "cells-0.txt:", "an empty cells file");
    refused(dir, "head -n 4 cells-0.txt > t && mv t cells-0.txt", "fewer cells",
            "a cells file with the block's first line only");
    refused(dir, "tail -n +2 cells-0.txt > t && cat t >> cells-0.txt && rm t", "a line after",
            "a second block appended");
    refused(dir, "cp cells-1.txt cells-0.txt", "not the cells of run 0",
            "run 1's cells as run 0's");
    refused(dir, "sed -i '1s/fnv1a64:[0-9a-f]*/fnv1a64:0123456789abcdef/' com-0.txt",
            "not the com of run 0", "an output of another deck");
    refused(dir, "printf '# gvbox fields.csv\\nk,y_lo,y,rho\\n0,0,0.1,0.5\\n' > cells-0.txt",
            "not the cells of run 0", "a foreign file (an md table) as cells-0.txt");
    refused(dir, "sed -i '4s/^[0-9]*/12345/' cells-0.txt", "time step",
            "a block of another time step");
    refused(dir, "sed -i '6s/ 0.1 / 0.3 /' cells-0.txt", "expected cell 2",
            "cells that are not md's (a shifted coordinate)");
    refused(dir, "sed -i '6s/ [^ ]*$/ 7.5/' cells-0.txt", "out of range",
            "an area fraction above 1.5");
    refused(dir, "sed -i '6s/ [^ ]*$/ nan/' cells-0.txt", "expected cell 2", "a nan field");
    refused(dir, "sed -i 's/settled 1/settled maybe/' rest-0.txt", "expected 'relax_steps",
            "a malformed rest line");
    refused(dir, "rm com-0.txt", "com-0.txt", "a run without its com output (not run yet)");
    refused(dir, "rm cells-0.txt && mkfifo cells-0.txt", "FIFO", "a FIFO as cells-0.txt");
    refused(dir, "rm cells-0.txt && mkdir cells-0.txt", "cells-0.txt",
            "a directory as cells-0.txt");
    refused(dir, "echo '# edited' >> in.gvbox", "in.gvbox has digest", "a deck changed afterwards");
    refused(dir, "sed -i '1s/run 1/run 2/' data.run-1", "data.run-1 has digest",
            "a data file changed afterwards");
    refused(dir, "sed -i 's/gvbox md lammps 1/gvbox md lammps 9/' lammps.json", "format",
            "a manifest of another format");
    refused(dir, "head -c 300 lammps.json > t && mv t lammps.json", "not valid JSON",
            "a truncated manifest");
    refused(dir, "echo '{}' > summary.json", "both an md run",
            "an md run and a deck in one directory");
    gv_mdrun r;
    GV_CHECK(gv_mdrun_read_view(dir, "plate", "pooled", &r) == GV_EINVAL &&
                 strstr(gv_errmsg(), "lab frame and pooled T only"),
             "the plate frame of a LAMMPS run: refused, named");
    GV_CHECK(gv_mdrun_read_view(dir, "lab", "snapshot", &r) == GV_EINVAL,
             "per-snapshot T of a LAMMPS run: refused");
    gv_mdphase ph;
    GV_CHECK(gv_mdrun_phase(dir, &ph) == GV_EINVAL && strstr(gv_errmsg(), "is a LAMMPS run"),
             "the phase tables of a LAMMPS run: refused, named");
    GV_CHECK(gv_mdrun_read(dir, &r) == GV_OK, "the outputs as written read again");
    gv_mdrun_free(&r);
}

/* md lammps's own bad input: exit 2, a message, nothing written. */
static void test_cli(void)
{
    char cmd[8800], d[1200];
    snprintf(d, sizeof d, "%s/cli", scratch);
    /* the arguments after "md lammps", with DIR for the output directory */
    struct {
        const char *pre, *post, *needle;
    } bad[] = {
        {NULL, "", "needs -o DIR"},
        {"--set N=0 -o", "", "N"},
        {"--set bogus=1 -o", "", "bogus"},
        {"-o", "--jobs 2", "--lmp and --jobs go with --run"},
        {"-o", "--run --lmp /nonexistent/lmp", "not an executable"},
        {"-o", "--run --lmp no-such-lammps-binary", "not found in PATH"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        snprintf(cmd, sizeof cmd, "%s lammps %s %s %s", md_bin, bad[k].pre ? bad[k].pre : "",
                 bad[k].pre ? d : "", bad[k].post);
        GV_CHECK(sh(cmd) == 2 && gv_test_file_has(err_path, bad[k].needle) && !gv_test_exists(d),
                 bad[k].needle);
    }
    snprintf(cmd, sizeof cmd, "%s lammps -o /proc/gvbox-lammps", md_bin);
    GV_CHECK(sh(cmd) == 2 && gv_test_file_has(err_path, "-o"), "-o under /proc");
    /* -o onto a file, and onto an md run's directory */
    snprintf(cmd, sizeof cmd, "touch %s && %s lammps -o %s", d, md_bin, d);
    GV_CHECK(sh(cmd) == 2 && gv_test_file_has(err_path, "not a directory"), "-o onto a file");
    snprintf(cmd, sizeof cmd,
             "rm -f %s && mkdir -p %s && echo '{}' > %s/summary.json && %s lammps -o %s", d, d, d,
             md_bin, d);
    GV_CHECK(sh(cmd) == 2 && gv_test_file_has(err_path, "holds an md run"), "-o onto an md run");
    char p[4300];
    snprintf(p, sizeof p, "%s/in.gvbox", d);
    GV_CHECK(!gv_test_exists(p), "nothing written into it");
}

/* haff compare with the deck directory: one more row, marked; its CSV names it. */
static void test_compare(const char *dir)
{
    char cmd[8800], csv[1300];
    snprintf(csv, sizeof csv, "%s/compare.csv", scratch);
    snprintf(cmd, sizeof cmd, "%s compare --md %s --closure kinetic -o %s", haff_bin, dir, csv);
    GV_CHECK(sh(cmd) == 0 && gv_test_file_has(out_path, "deck [lammps]"),
             "haff compare reads the LAMMPS run, its row marked [lammps]");
    GV_CHECK(gv_test_file_has(csv, "# a LAMMPS run of md's protocol (md lammps), not md: "),
             "haff compare -o: the CSV names the LAMMPS run");
    snprintf(cmd, sizeof cmd, "%s compare --md %s --frame plate", haff_bin, dir);
    GV_CHECK(sh(cmd) == 2 && gv_test_file_has(err_path, "is a LAMMPS run"),
             "haff compare --frame plate on a LAMMPS run: exit 2, named");
    /* a LAMMPS that fails: md lammps --run exits 1 naming the run and its log */
    char d[1300];
    snprintf(d, sizeof d, "%s/fails", scratch);
    snprintf(cmd, sizeof cmd, "%s lammps --set runs=2 -o %s --run --lmp /bin/false --quiet", md_bin,
             d);
    GV_CHECK(sh(cmd) == 1 && gv_test_file_has(err_path, "failed on run") &&
                 gv_test_file_has(err_path, "log-"),
             "a failing lmp: exit 1, the run and its log named");
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: test_md_lammps MD_BINARY HAFF_BINARY SCRATCH_DIR\n");
        return 2;
    }
    snprintf(md_bin, sizeof md_bin, "%s", argv[1]);
    snprintf(haff_bin, sizeof haff_bin, "%s", argv[2]);
    snprintf(scratch, sizeof scratch, "%s", argv[3]);
    if (gv_test_fresh_dir(scratch, out_path, err_path, sizeof out_path)) return 1;
    char dir[1200];
    snprintf(dir, sizeof dir, "%s/deck", scratch);
    test_deck(dir);
    test_read(dir);
    test_refusals(dir);
    test_compare(dir);
    test_cli();
    return gv_test_summary("test_md_lammps");
}
