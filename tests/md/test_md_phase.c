/* test_md_phase.c: md run's phase-resolved, per-species and area-weighted outputs through the
 * command line, read back with common/gv_mdrun (gv_mdrun_phase, gv_mdrun_read_view):
 *   - identities (one run, so the file's values are the run's): in every cell of both frames
 *     the bins' fields averaged with their weights give fields.csv's (rho weighted by the
 *     bins' samples; vy, pooled T and internal T by the bins' mass shares) to the 7 digits
 *     written; the species classes are ordered by
 *     radius; summary.json's y_exp_area = y_cm_area_vib - y_cm_area_rest, and summary.csv
 *     has the new columns before its timing column;
 *   - analytics: one disk riding the plate (Gamma = 0.16): its mean vy per bin is the bin's
 *     mean plate velocity and 2 pi A f times the bin average of cos(2 pi phi) (within 1% of
 *     2 pi A f), 0 in the plate frame; its y_cm from the plate is its radius; its mass- and
 *     area-weighted y_cm agree;
 *   - the classes' rho (gv_mdrun_species) sum to fields.csv's and fields_phase.csv's rho;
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
    /* the species (gv_mdrun_species): the classes' rho sum to fields.csv's rho in every cell
     * and bin of both frames (the area is additive: exact in a run, 7 digits written) */
    gv_mdspecies sp;
    rc = gv_mdrun_species(d, &sp);
    GV_CHECK(rc == GV_OK && sp.nclass == 2 && sp.nbin == 20, "fields_species.csv read back: 2 "
                                                             "classes, 20 bins");
    if (!rc) {
        int ok_t = 1, ok_b = 1;
        for (int f = 0; f < 2; f++) {
            gv_mdrun fr;
            if (gv_mdrun_read_view(d, f ? "plate" : "lab", "pooled", &fr) != GV_OK) {
                ok_t = 0;
                continue;
            }
            ok_t &= fr.ncell == sp.ncell[f];
            size_t nc = sp.ncell[f];
            for (size_t c = 0; ok_t && c < nc; c++) {
                double sum = sp.rho[f][c].mean + sp.rho[f][21 * nc + c].mean;
                ok_t &= close_to(sum, fr.rho[c], 4e-6, 1e-12);
                for (size_t b = 0; b < 20; b++) {
                    double sb = sp.rho[f][(b + 1) * nc + c].mean +
                                sp.rho[f][(21 + b + 1) * nc + c].mean;
                    ok_b &= close_to(sb, ph.rho[f][b * ph.ncell[f] + c].mean, 4e-6, 1e-12);
                }
            }
            gv_mdrun_free(&fr);
        }
        GV_CHECK(ok_t, "the two classes' rho sum to fields.csv's rho, both frames, every cell");
        GV_CHECK(ok_b, "and, per phase bin, to fields_phase.csv's rho");
        GV_CHECK(sp.count[0] == 25 && sp.count[1] == 25 && sp.r_max[0] <= sp.r_min[1] &&
                     sp.r_min[0] >= 0.06 && sp.r_max[1] <= 0.14,
                 "the classes recorded: 25 grains each, the smaller half's radii below the larger's");
        gv_mdspecies_free(&sp);
    }
    /* area-weighted scalars */
    cJSON *j = read_json(d);
    double ra = jmean(j, "y_cm_area_rest"), va = jmean(j, "y_cm_area_vib"), ea = jmean(j, "y_exp_area");
    GV_CHECK(isfinite(ra) && isfinite(va) && close_to(ea, va - ra, 1e-12, 1e-15) &&
                 ra != jmean(j, "y_cm_rest"),
             "summary.json: y_exp_area = y_cm_area_vib - y_cm_area_rest, not the mass-weighted");
    GV_CHECK(jmean(j, "plate_power") > 0,
             "summary.json: the vibrated bed takes energy from the plate (plate_power > 0)");
    cJSON_Delete(j);
    char p[1200];
    snprintf(p, sizeof p, "%s/summary.csv", d);
    GV_CHECK(gv_test_file_has(p, "T0_internal_plate_sem,y_cm_area_rest,y_cm_area_rest_sem,"
                                 "y_cm_area_vib,y_cm_area_vib_sem,y_exp_area,y_exp_area_sem,"
                                 "plate_power,plate_power_sem,ns_per_particle_step"),
             "summary.csv: the area-weighted columns and the plate's power after the old ones, "
             "timing still last");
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
    /* a disk riding the plate takes no net energy from it: its power m (g + a_b) v_b averages
     * to zero over whole cycles (against the scale m g V / W) */
    cJSON *j = read_json(d);
    const double m = 0.5 * 4.0 / 3.0 * M_PI * 0.1 * 0.1 * 0.1, P = jmean(j, "plate_power");
    cJSON_Delete(j);
    char what[160];
    snprintf(what, sizeof what, "the riding disk's plate_power (%.3g erg/(cm s)) is 0 to 1e-6 of "
                                "m g V = %.3g", P, m * 981 * V);
    GV_CHECK(fabs(P) < 1e-6 * m * 981 * V, what);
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
    gv_mdspecies sp;
    GV_CHECK(gv_mdrun_species(d, &sp) == GV_EINVAL && strstr(gv_errmsg(), "fields_species.csv"),
             "gv_mdrun_species refuses the run without the file, naming it");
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
    gv_mdspecies sp;
    int species = strstr(cmd, "fields_species") != NULL;
    int rc = species ? gv_mdrun_species(d, &sp) : gv_mdrun_phase(d, &ph);
    int ok = rc == GV_EINVAL && strstr(gv_errmsg(), needle);
    GV_CHECK(ok, what);
    if (!ok) printf("  got: %s\n", rc ? gv_errmsg() : "accepted");
    if (!rc && species) gv_mdspecies_free(&sp);
    if (!rc && !species) gv_mdphase_free(&ph);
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
    refused("sptrunc", "f=$D/fields_species.csv; head -c 40000 $f > $f.t; mv $f.t $f",
            "fields_species.csv", "a truncated fields_species.csv is refused, naming it");
    refused("spclass", "f=$D/fields_species.csv; sed -i 's/^# class 1: /# klass 1: /' $f",
            "digest", "an edited '# class' line of fields_species.csv is refused");
    refused("spother", "cp $D/../ride/fields_species.csv $D/fields_species.csv",
            "different runs", "a fields_species.csv of another run is refused");
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: test_md_phase PATH_TO_MD SCRATCH_DIR\n");
        return 2;
    }
    md_bin = argv[1];
    scratch = argv[2];
    if (gv_test_fresh_dir(scratch, out_path, err_path, sizeof out_path)) return 2;
    test_identities();
    test_riding();
    test_species_off();
    test_refusals();
    return gv_test_summary("test_md_phase");
}
