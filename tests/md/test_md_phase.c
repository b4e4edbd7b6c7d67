/* test_md_phase.c: md run's phase-resolved, per-species and area-weighted outputs through the
 * command line, read back with common/gv_mdrun (gv_mdrun_phase, gv_mdrun_read_view):
 *   - identities (one run, so the file's values are the run's): in every cell of both frames
 *     the bins' fields averaged with their weights give fields.csv's (rho weighted by the
 *     bins' samples; vy, pooled T and internal T by the bins' mass shares) to the 7 digits
 *     written; the species classes' rho sum to fields.csv's rho; the classes are ordered by
 *     radius; summary.json's y_exp_area = y_cm_area_vib - y_cm_area_rest, and summary.csv
 *     has the new columns before its timing column;
 *   - analytics: one disk riding the plate (Gamma = 0.16): its mean vy per bin is the bin's
 *     mean plate velocity and 2 pi A f times the bin average of cos(2 pi phi) (within 1% of
 *     2 pi A f), 0 in the plate frame; its y_cm from the plate is its radius; its mass- and
 *     area-weighted y_cm agree;
 *   - species_classes = 1 writes no fields_species.csv and leaves it out of the manifest;
 *   - the reader refuses (GV_EINVAL, naming the file) a truncated fields_phase.csv, another
 *     header, a file of another run, one edited afterwards, a FIFO in place of phase.csv.
 *
 * usage: test_md_phase PATH_TO_MD SCRATCH_DIR
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "gv_error.h"
#include "gv_mdrun.h"
#include "gv_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static const char *md_bin, *scratch;
static char out_path[4200], err_path[4200];

static const char *FAST = "--set relax_steps=20000 --set transient_cycles=5 "
                          "--set measure_cycles=10 --set checkpoint_seconds=0 --quiet";

static int md(const char *dir, const char *extra)
{
    char cmd[12000];
    snprintf(cmd, sizeof cmd, "rm -rf %s && %s run %s %s -o %s", dir, md_bin, FAST, extra, dir);
    return gv_test_run(cmd, out_path, err_path);
}

/* |a - b| within rel * max(|a|, |b|) + abs_tol */
static int close_to(double a, double b, double rel, double abs_tol)
{
    return fabs(a - b) <= rel * fmax(fabs(a), fabs(b)) + abs_tol;
}

static cJSON *read_json(const char *dir)
{
    char p[4300];
    snprintf(p, sizeof p, "%s/summary.json", dir);
    char *t = gv_test_slurp(p);
    cJSON *j = t ? cJSON_Parse(t) : NULL;
    free(t);
    return j;
}

static double jmean(const cJSON *j, const char *name)
{
    const cJSON *o = cJSON_GetObjectItemCaseSensitive(j, name);
    const cJSON *m = o ? cJSON_GetObjectItemCaseSensitive(o, "mean") : NULL;
    return cJSON_IsNumber(m) ? m->valuedouble : NAN;
}

/* The weighted bin averages of frame f against fields.csv's values in that frame. */
static void check_frame(const gv_mdphase *ph, int f, const char *dir)
{
    static const char *const fname[2] = {"lab", "plate"};
    gv_mdrun pooled, internal;
    int rc = gv_mdrun_read_view(dir, fname[f], "pooled", &pooled);
    rc |= gv_mdrun_read_view(dir, fname[f], "internal", &internal);
    GV_CHECK(rc == GV_OK, "fields.csv / fields_plate.csv read");
    if (rc) return;
    int ok_rho = 1, ok_t = 1, ok_ti = 1, ok_grid = pooled.ncell == ph->ncell[f], cells = 0;
    for (size_t c = 0; ok_grid && c < ph->ncell[f]; c++) {
        ok_grid &= close_to(ph->y_lo[f][c], pooled.y_lo[c], 1e-9, 1e-12);
        double ns = 0, rho = 0, t = 0, ti = 0, w = 0;
        for (size_t b = 0; b < ph->nbin; b++) {
            size_t i = b * ph->ncell[f] + c;
            ns += ph->samples[b];
            rho += ph->samples[b] * ph->rho[f][i].mean;
            double ms = ph->m_share[f][i].mean;
            if (ms > 0) {
                w += ms;
                t += ms * ph->T[f][i].mean;
                ti += ms * ph->T_internal[f][i].mean;
            }
        }
        ok_rho &= close_to(rho / ns, pooled.rho[c], 2e-6, 1e-12);
        if (isfinite(pooled.T[c])) {
            cells++;
            ok_t &= close_to(w, 1, 2e-6, 0) && close_to(t, pooled.T[c], 2e-6, 1e-9);
            ok_ti &= close_to(ti, internal.T[c], 2e-6, 1e-9);
        }
    }
    char what[200];
    snprintf(what, sizeof what, "%s frame: the same cells as fields.csv, %d of them occupied",
             fname[f], cells);
    GV_CHECK(ok_grid && cells > 5, what);
    snprintf(what, sizeof what, "%s frame: sum_b samples rho_b / sum_b samples = rho, every cell",
             fname[f]);
    GV_CHECK(ok_rho, what);
    snprintf(what, sizeof what, "%s frame: sum_b m_share = 1, sum_b m_share T_b = T (pooled)",
             fname[f]);
    GV_CHECK(ok_t, what);
    snprintf(what, sizeof what, "%s frame: sum_b m_share T_internal,b = T_internal", fname[f]);
    GV_CHECK(ok_ti, what);
    gv_mdrun_free(&pooled);
    gv_mdrun_free(&internal);
}

/* The time-averaged rows (bin -1) of fields_species.csv, lab frame: the classes' rho summed
 * per k into sum[k - kmin] (k in [kmin, kmin + n)). Returns the number of rows read. */
static int species_rho(const char *dir, long kmin, double *sum, size_t n)
{
    char p[4300], line[2048];
    snprintf(p, sizeof p, "%s/fields_species.csv", dir);
    FILE *f = fopen(p, "r");
    int rows = 0, header = 0;
    while (f && fgets(line, sizeof line, f)) {
        if (line[0] == '#') continue;
        if (!header++) continue;
        char frame[8];
        int cls, bin;
        long k;
        double plo, phi, ylo, y, rho;
        if (sscanf(line, "%7[a-z],%d,%d,%lf,%lf,%ld,%lf,%lf,%lf", frame, &cls, &bin, &plo, &phi,
                   &k, &ylo, &y, &rho) != 9)
            continue;
        if (strcmp(frame, "lab") || bin != -1 || k < kmin || k >= kmin + (long)n) continue;
        sum[k - kmin] += rho;
        rows++;
    }
    if (f) fclose(f);
    return rows;
}

static void test_identities(void)
{
    char d[1024];
    snprintf(d, sizeof d, "%s/one", scratch);
    GV_CHECK(md(d, "--set runs=1") == 0, "a run of N = 50 (one run)");
    gv_mdphase ph;
    int rc = gv_mdrun_phase(d, &ph);
    GV_CHECK(rc == GV_OK, "fields_phase.csv and phase.csv read back");
    if (rc) {
        printf("  %s\n", gv_errmsg());
        return;
    }
    GV_CHECK(ph.nbin == 20, "20 phase bins (the default)");
    for (int f = 0; f < 2; f++) check_frame(&ph, f, d);
    /* the species: class rho sum to fields.csv's rho */
    gv_mdrun lab;
    if (gv_mdrun_read(d, &lab) == GV_OK) {
        long kmin = (long)floor(lab.y_lo[0] / lab.cell_h + 0.5);
        double *sum = calloc(lab.ncell, sizeof *sum);
        int rows = sum ? species_rho(d, kmin, sum, lab.ncell) : 0, ok = 1;
        for (size_t c = 0; sum && c < lab.ncell; c++) ok &= close_to(sum[c], lab.rho[c], 4e-6, 1e-12);
        GV_CHECK(rows == 2 * (int)lab.ncell && ok,
                 "fields_species.csv: two classes per cell, their rho sum to fields.csv's rho");
        free(sum);
        gv_mdrun_free(&lab);
    }
    char p[4300];
    snprintf(p, sizeof p, "%s/fields_species.csv", d);
    char *t = gv_test_slurp(p);
    double lo0, hi0, lo1, hi1, n0, n1;
    const char *c0 = t ? strstr(t, "# class 0: ") : NULL, *c1 = t ? strstr(t, "# class 1: ") : NULL;
    int got = c0 && c1 &&
              sscanf(c0, "# class 0: %lf grains per run, radii in [%lf, %lf]", &n0, &lo0, &hi0) == 3 &&
              sscanf(c1, "# class 1: %lf grains per run, radii in [%lf, %lf]", &n1, &lo1, &hi1) == 3;
    GV_CHECK(got && n0 == 25 && n1 == 25 && hi0 <= lo1 && lo0 >= 0.06 && hi1 <= 0.14,
             "the classes recorded: 25 grains each, the smaller half's radii below the larger's");
    free(t);
    /* area-weighted scalars */
    cJSON *j = read_json(d);
    double ra = jmean(j, "y_cm_area_rest"), va = jmean(j, "y_cm_area_vib"), ea = jmean(j, "y_exp_area");
    GV_CHECK(isfinite(ra) && isfinite(va) && close_to(ea, va - ra, 1e-12, 1e-15) &&
                 ra != jmean(j, "y_cm_rest"),
             "summary.json: y_exp_area = y_cm_area_vib - y_cm_area_rest, not the mass-weighted");
    cJSON_Delete(j);
    snprintf(p, sizeof p, "%s/summary.csv", d);
    GV_CHECK(gv_test_file_has(p, "T0_internal_plate_sem,y_cm_area_rest,y_cm_area_rest_sem,"
                                 "y_cm_area_vib,y_cm_area_vib_sem,y_exp_area,y_exp_area_sem,"
                                 "ns_per_particle_step"),
             "summary.csv: the area-weighted columns after the old ones, timing still last");
    gv_mdphase_free(&ph);
}

/* One disk riding the plate: vy per bin follows the plate. */
static void test_riding(void)
{
    char d[1024];
    snprintf(d, sizeof d, "%s/ride", scratch);
    GV_CHECK(md(d, "--set N=1 --set radius_sd=0 --set A=0.01 --set f=20 --set runs=1") == 0,
             "one disk on a plate at Gamma = 0.16");
    gv_mdphase ph;
    int rc = gv_mdrun_phase(d, &ph);
    GV_CHECK(rc == GV_OK, "its phase tables read back");
    if (rc) return;
    const double A = 0.01, f = 20, V = 2 * M_PI * A * f;
    int ok_vb = 1, ok_an = 1, ok_pl = 1, ok_y = 1, ok_a = 1;
    double nb = (double)ph.nbin;
    for (size_t b = 0; b < ph.nbin; b++) {
        /* the continuous bin average of V cos(2 pi phi) over [b/nb, (b+1)/nb) */
        double an = V * (sin(2 * M_PI * (double)(b + 1) / nb) - sin(2 * M_PI * (double)b / nb)) /
                    (2 * M_PI / nb);
        ok_vb &= close_to(ph.vy0[0][b].mean, ph.v_b[b], 0, 2e-3 * V);
        ok_an &= close_to(ph.vy0[0][b].mean, an, 0, 1e-2 * V);
        ok_pl &= fabs(ph.vy0[1][b].mean) < 2e-3 * V;
        ok_y &= close_to(ph.y_cm[1][b].mean, 0.1, 0, 1e-4) &&
                close_to(ph.y_cm[0][b].mean, 0.1 + ph.y_b[b], 0, 1e-4);
        ok_a &= close_to(ph.y_cm_area[0][b].mean, ph.y_cm[0][b].mean, 1e-9, 0);
    }
    GV_CHECK(ok_vb, "lab frame: the disk's vy in each bin is the plate's mean velocity there");
    GV_CHECK(ok_an, "and 2 pi A f times the bin's average of cos(2 pi phi), within 1% of 2 pi A f");
    GV_CHECK(ok_pl, "plate frame: vy = 0 in every bin");
    GV_CHECK(ok_y, "y_cm from the plate = the radius; in the lab = radius + y_b");
    GV_CHECK(ok_a, "one disk: area-weighted y_cm = mass-weighted");
    gv_mdphase_free(&ph);
}

static void test_species_off(void)
{
    char d[1024], p[4400];
    snprintf(d, sizeof d, "%s/nosp", scratch);
    GV_CHECK(md(d, "--set runs=1 --set species_classes=1") == 0, "species_classes = 1");
    snprintf(p, sizeof p, "%s/fields_species.csv", d);
    cJSON *j = read_json(d);
    const cJSON *files = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(j, "identity"), "files");
    GV_CHECK(!gv_test_exists(p) && files &&
                 !cJSON_GetObjectItemCaseSensitive(files, "fields_species.csv") &&
                 cJSON_GetObjectItemCaseSensitive(files, "fields_phase.csv") &&
                 cJSON_GetObjectItemCaseSensitive(files, "phase.csv"),
             "no fields_species.csv, none in the manifest; the phase tables are");
    cJSON_Delete(j);
    gv_mdphase ph;
    GV_CHECK(gv_mdrun_phase(d, &ph) == GV_OK, "the phase tables read back");
    gv_mdphase_free(&ph);
}

/* A copy of the run `one` in `name`, then `cmd` (shell, $D the copy) applied; the reader must
 * refuse it with a message holding `needle`. */
static void refused(const char *name, const char *cmd, const char *needle, const char *what)
{
    char d[1024], c[9000];
    snprintf(d, sizeof d, "%s/%s", scratch, name);
    snprintf(c, sizeof c, "D=%s; rm -rf $D && cp -r %s/one $D && { %s; }", d, scratch, cmd);
    GV_CHECK(gv_test_run(c, NULL, NULL) == 0, "the damaged copy made");
    gv_mdphase ph;
    int rc = gv_mdrun_phase(d, &ph);
    int ok = rc == GV_EINVAL && strstr(gv_errmsg(), needle);
    GV_CHECK(ok, what);
    if (!ok) printf("  got: %s\n", rc ? gv_errmsg() : "accepted");
    if (!rc) gv_mdphase_free(&ph);
}

static void test_refusals(void)
{
    refused("trunc", "f=$D/fields_phase.csv; head -c 30000 $f > $f.t; mv $f.t $f",
            "fields_phase.csv", "a truncated fields_phase.csv is refused, naming it");
    refused("cols", "f=$D/phase.csv; sed -i 's/^frame,bin,phase_lo,phase_hi,samples/frame,bin,"
                    "phase_lo,phase_hi,count/' $f",
            "phase.csv", "another header in phase.csv is refused");
    refused("other", "cp $D/../ride/fields_phase.csv $D/fields_phase.csv",
            "different runs", "a fields_phase.csv of another run is refused");
    refused("edited", "echo '# a note' >> $D/fields_phase.csv", "digest",
            "a fields_phase.csv edited afterwards is refused (its digest)");
    refused("fifo", "rm $D/phase.csv && mkfifo $D/phase.csv", "phase.csv",
            "a FIFO in place of phase.csv is refused, not opened");
    refused("row", "f=$D/fields_phase.csv; awk '/^lab,1,/ && !d {d=1; next} {print}' $f > $f.t; "
                   "mv $f.t $f",
            "fields_phase.csv", "a row missing from the grid is refused");
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: test_md_phase PATH_TO_MD SCRATCH_DIR\n");
        return 2;
    }
    md_bin = argv[1];
    scratch = argv[2];
    char cmd[8400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", scratch, scratch);
    if (gv_test_run(cmd, NULL, NULL) != 0) return 2;
    snprintf(out_path, sizeof out_path, "%s/stdout.txt", scratch);
    snprintf(err_path, sizeof err_path, "%s/stderr.txt", scratch);
    test_identities();
    test_riding();
    test_species_off();
    test_refusals();
    return gv_test_summary("test_md_phase");
}
