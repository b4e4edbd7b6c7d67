/* test_mdrun.c: the reader of md outputs (common/gv_mdrun.c) against md's writer
 * (md/observe/md_output.c):
 *   - round trip: a hand-made two-run result with known per-run profiles is written with
 *     md_write_fields and md_summary_json and read back; every cell's mean and sem (computed
 *     here from the two runs by hand), the bottom cell, y_exp, N_p/N, x and the scene keys
 *     the user set come back exactly (the writer prints 17 digits);
 *   - malformed outputs are refused with GV_EINVAL naming the file and the line: a truncated
 *     fields.csv, a non-number, a wrong field count, cells out of order, a truncated or
 *     incomplete summary.json, a missing file.
 *
 * usage: test_mdrun SCRATCH_DIR
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gv_error.h"
#include "gv_keys.h"
#include "gv_mdrun.h"
#include "gv_output.h"
#include "gv_test.h"
#include "md.h"

static const char *scratch;

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* mean and sem over the two runs, with md's own statistics (this test is of the files, not
 * of the statistics, which test_md_derived covers) */
static void ms2(double a, double b, double *m, double *s)
{
    double v[2] = {a, b};
    md_mean_sem_finite(v, 2, m, s);
}

static md_result res;
static char dir[4200];

/* The scene of the test run: N, f and x set (the reader must return those, not the
 * defaults), a short measurement. */
static gv_scene *test_scene(void)
{
    size_t nk;
    const gv_key *keys = md_scene_keys(&nk);
    gv_scene *sc = gv_scene_alloc(keys, nk);
    GV_CHECK(sc && !gv_scene_set(sc, "N", "50", "test") && !gv_scene_set(sc, "f", "50", "test") &&
                 !gv_scene_set(sc, "x", "2.5", "test") &&
                 !gv_scene_set(sc, "measure_cycles", "10", "test"),
             "a scene");
    return sc;
}

/* The value written at obs index i of run k: distinct per index and run, NaN at every 7th
 * (undefined values), in the ranges the reader accepts (0 ... 1). */
static double obs_value(size_t i, long k)
{
    if (i % 7 == 3) return NAN;
    return 0.25 + 0.5 * fmod(0.6180339887 * (double)i + 0.1 * (double)k, 1.0);
}

/* Every phase-resolved and per-species value of run k set to obs_value. */
static void fill_phase(md_run_result *r, long k)
{
    size_t n = md_obs_len(r->dims);
    for (size_t i = 0; i < n; i++) r->obs[i] = obs_value(i, k);
    /* the bins' sample counts and the class counts are the same in every run */
    double *smp = md_obs_bin(r->obs, r->dims, MD_BIN_SAMPLES);
    for (size_t b = 0; b < r->dims.nb; b++) smp[b] = 100 + (double)b;
}

/* A result of 2 runs over the cells of N = 50, W = 1, A = 0.05, cell_h = 0.2, written to
 * scratch/run with a scene that sets N, f and x (the reader must return those, not the
 * defaults). */
static void write_run(void)
{
    gv_scene *sc = test_scene();
    md_params p;
    GV_CHECK(md_params_from_scene(sc, &p) == GV_OK, "its parameters");
    p.runs = 2;
    GV_CHECK(md_result_alloc(&res, &p) == GV_OK, "a result");
    for (long k = 0; k < 2; k++) {
        md_run_result *r = &res.run[k];
        GV_CHECK(md_run_result_alloc(r, &p, res.ncell) == GV_OK, "a run's arrays");
        fill_phase(r, k);
        for (size_t c = 0; c < res.ncell; c++) {
            /* a dense bottom, a dilute top, empty above cell 12 in run 0 and 14 in run 1 */
            int empty = (long)c > 12 + 2 * k;
            r->rho[c] = empty ? 0 : 0.8 * exp(-0.3 * (double)c) * (1 + 0.05 * (double)k);
            r->vx[c] = empty ? NAN : 0.01 * (double)c;
            r->vy[c] = empty ? NAN : -0.02 * (double)k;
            r->T[c] = empty ? NAN : 100 + 10.0 * (double)c + 3.0 * (double)k;
            r->T_snap[c] = empty ? NAN : 50 + 5.0 * (double)c - 1.0 * (double)k;
            r->T_int[c] = empty ? NAN : 80 + 7.0 * (double)c + 2.0 * (double)k;
            /* the plate frame: the same bed one cell higher, colder at the bottom */
            int pempty = c == 0 || (long)c > 13 + 2 * k;
            r->rho_p[c] = pempty ? 0 : 0.7 * exp(-0.3 * (double)c) * (1 + 0.04 * (double)k);
            r->vx_p[c] = pempty ? NAN : 0.02 * (double)c;
            r->vy_p[c] = pempty ? NAN : 0.01 * (double)k;
            r->T_p[c] = pempty ? NAN : 60 + 12.0 * (double)c + 4.0 * (double)k;
            r->T_snap_p[c] = pempty ? NAN : 30 + 6.0 * (double)c - 1.5 * (double)k;
            r->T_int_p[c] = pempty ? NAN : 40 + 9.0 * (double)c + 1.0 * (double)k;
        }
        r->y_cm_rest = 0.95 + 0.01 * (double)k;
        r->y_cm_vib = 1.5 + 0.03 * (double)k;
        r->y_center_rest = 0.96;
        r->y_center_vib = 1.4;
        r->np_over_n = 0.12 + 0.01 * (double)k;
        r->relax_steps = 150000;
        r->relax_settled = 1;
        r->steps = 1000;
    }
    md_result_tally(&res);
    snprintf(dir, sizeof dir, "%s/run", scratch);
    GV_CHECK(gv_mkdir(dir) == GV_OK, "run directory");
    char *argv[2] = {"test", NULL};
    gv_provenance pv = {"md run", 1, argv, sc, GV_USE_MD};
    GV_CHECK(md_write_outputs(&res, &pv, dir, NULL) == GV_OK, "the output set written");
    gv_scene_free(sc);
}

static void test_round_trip(void)
{
    gv_mdrun r;
    int rc = gv_mdrun_read(dir, &r);
    GV_CHECK(rc == GV_OK, "the written run reads back");
    if (rc) {
        printf("  %s\n", gv_errmsg());
        return;
    }
    GV_CHECK(r.ncell >= 14, "every used cell is read");
    int ok = 1;
    long kb = -res.k_first; /* the array index of the cell [0, h) */
    for (size_t c = 0; c < r.ncell; c++) {
        size_t a = c; /* fields.csv starts at the first cell */
        double m, s;
        ms2(res.run[0].rho[a], res.run[1].rho[a], &m, &s);
        ok &= r.rho[c] == m && (r.rho_sem[c] == s || (isnan(r.rho_sem[c]) && isnan(s)));
        double t0 = res.run[0].T[a], t1 = res.run[1].T[a];
        if (isfinite(t0) && isfinite(t1)) {
            ms2(t0, t1, &m, &s);
            ok &= r.T[c] == m && r.T_sem[c] == s;
        }
        ok &= r.y_lo[c] == (double)(res.k_first + (long)c) * 0.2 ||
              fabs(r.y_lo[c] - (double)(res.k_first + (long)c) * 0.2) < 1e-15;
    }
    GV_CHECK(ok, "every cell's rho, T and their sems come back exactly");
    double m, s;
    ms2(res.run[0].rho[kb], res.run[1].rho[kb], &m, &s);
    GV_CHECK(r.rho0.mean == m && r.rho0.sem == s, "bottom rho (mean, sem) exact");
    ms2(res.run[0].T[kb], res.run[1].T[kb], &m, &s);
    GV_CHECK(r.T0.mean == m && r.T0.sem == s, "bottom T exact");
    ms2(res.run[0].y_cm_vib - res.run[0].y_cm_rest, res.run[1].y_cm_vib - res.run[1].y_cm_rest,
        &m, &s);
    GV_CHECK(r.y_exp.mean == m && r.y_exp.sem == s, "y_exp = y_cm_vib - y_cm_rest, exact");
    gv_check_close(r.np_over_n.mean, 0.125, 1e-15, 0, "N_p/N");
    GV_CHECK(r.bottom_lo == 0 && r.bottom_hi == 0.2, "bottom cell [0, 0.2)");
    gv_check_close(r.x, 2.5, 1e-15, 0, "x = A f");
    GV_CHECK(r.runs == 2 && fabs(r.cell_h - 0.2) < 1e-15, "runs and cell height");
    int have_x = 0, have_A = 0, have_N = 0, have_kn = 0;
    for (size_t i = 0; i < r.nparam; i++) {
        have_x |= !strcmp(r.key[i], "x") && !strcmp(r.value[i], "2.5");
        have_N |= !strcmp(r.key[i], "N") && !strcmp(r.value[i], "50");
        have_A |= !strcmp(r.key[i], "A");
        have_kn |= !strcmp(r.key[i], "kn");
    }
    /* A: with x given the provenance does not list it at all; kn: listed as a default */
    GV_CHECK(have_x && have_N && !have_A && !have_kn,
             "the scene keys the run set, not its defaults");
    gv_mdrun_free(&r);
}

/* gv_mdrun_phase returns what md_print_fields_phase and md_print_phase wrote: every cell, bin
 * and frame's mean and sem over the two runs (md's statistics of the values fill_phase set),
 * to the 7 significant digits written. */
static void test_phase_round_trip(void)
{
    gv_mdphase ph;
    int rc = gv_mdrun_phase(dir, &ph);
    GV_CHECK(rc == GV_OK, "the phase tables read back");
    if (rc) {
        printf("  %s\n", gv_errmsg());
        return;
    }
    const md_obs_dims d = res.run[0].dims;
    GV_CHECK(ph.nbin == d.nb && ph.ncell[0] >= 14 && ph.ncell[1] >= 13, "every bin and cell");
    int ok = 1, okb = 1, count = 0;
    static const int q_of[7] = {MD_CB_RHO, MD_CB_VX, MD_CB_VY, MD_CB_T, MD_CB_TI, MD_CB_MSHARE,
                                MD_CB_N};
    for (int f = 0; f < 2; f++) {
        size_t c0 = (size_t)(floor(ph.y_lo[f][0] / 0.2 + 0.5) - (double)res.k_first);
        for (size_t b = 0; b < d.nb; b++)
            for (size_t c = 0; c < ph.ncell[f]; c++) {
                gv_ms *got[7] = {ph.rho[f], ph.vx[f], ph.vy[f], ph.T[f], ph.T_internal[f],
                                 ph.m_share[f], ph.n[f]};
                for (int q = 0; q < 7; q++) {
                    size_t i = (size_t)(md_obs_cb(res.run[0].obs, d, f, q_of[q]) - res.run[0].obs) +
                               (c0 + c) * d.nb + b;
                    double m, s;
                    ms2(obs_value(i, 0), obs_value(i, 1), &m, &s);
                    gv_ms g = got[q][b * ph.ncell[f] + c];
                    ok &= (isnan(m) ? isnan(g.mean) : fabs(g.mean - m) <= 5e-7 * fabs(m)) &&
                          (isnan(s) ? isnan(g.sem) : fabs(g.sem - s) <= 5e-7 * fabs(s) + 1e-300);
                    count++;
                }
            }
        /* the bottom cell [0, h) per bin, and y_cm (from the plate: minus y_b, per run) */
        size_t kb = (size_t)(-res.k_first);
        for (size_t b = 0; b < d.nb; b++) {
            size_t i = (size_t)(md_obs_cb(res.run[0].obs, d, f, MD_CB_T) - res.run[0].obs) +
                       kb * d.nb + b;
            double m, s;
            ms2(obs_value(i, 0), obs_value(i, 1), &m, &s);
            okb &= isnan(m) ? isnan(ph.T0[f][b].mean) : fabs(ph.T0[f][b].mean - m) <= 5e-7 * m;
            double y[2];
            for (long k = 0; k < 2; k++) {
                double *o = res.run[k].obs;
                y[k] = md_obs_bin(o, d, MD_BIN_YCM)[b] - (f ? md_obs_bin(o, d, MD_BIN_YB)[b] : 0);
            }
            ms2(y[0], y[1], &m, &s);
            okb &= isnan(m) ? isnan(ph.y_cm[f][b].mean) : fabs(ph.y_cm[f][b].mean - m) <= 5e-7 * fabs(m);
            okb &= ph.samples[b] == 100 + (double)b;
        }
    }
    GV_CHECK(ok && count > 1000, "every cell-bin value and sem of both frames comes back (7 digits)");
    GV_CHECK(okb, "the bottom cell's T, y_cm (lab, and from the plate) and samples per bin");
    gv_mdphase_free(&ph);
}

/* A copy of the run with one file replaced by `text`; reading must fail naming `needle`. */
static void bad(const char *file, const char *text, const char *needle, const char *what)
{
    char d[4300], cmd[13000], path[4400];
    snprintf(d, sizeof d, "%s/bad", scratch);
    snprintf(cmd, sizeof cmd, "rm -rf %s && cp -r %s %s", d, dir, d);
    GV_CHECK(gv_test_run(cmd, NULL, NULL) == 0, "copied the run");
    snprintf(path, sizeof path, "%s/%s", d, file);
    if (text)
        write_text(path, text);
    else
        remove(path);
    gv_mdrun r;
    int rc = gv_mdrun_read(d, &r);
    char msg[600];
    snprintf(msg, sizeof msg, "%s: refused with GV_EINVAL", what);
    GV_CHECK(rc == GV_EINVAL, msg);
    snprintf(msg, sizeof msg, "%s: the message names '%s' (%s)", what, needle, gv_errmsg());
    GV_CHECK(strstr(gv_errmsg(), needle) != NULL, msg);
    if (rc == GV_OK) gv_mdrun_free(&r);
}

static void test_malformed(void)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/fields.csv", dir);
    char *f = gv_test_slurp(path);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    char *j = gv_test_slurp(path);
    GV_CHECK(f && j, "the files to damage");
    if (!f || !j) return;
    /* the line number of the first data line: header after the '#' lines */
    int hdr = 1;
    for (const char *c = f; *c == '#'; c = strchr(c, '\n') + 1) hdr++;
    char needle[64];
    /* the start of data line k (0-based) of a copy t of f */
    char *t = strdup(f);
    char *first = t;
    for (int k = 0; k < hdr && first; k++) first = strchr(first, '\n') + 1;
    char *third = first;
    for (int k = 0; k < 2 && third; k++) third = strchr(third, '\n') + 1;
    GV_CHECK(first && third && strchr(third, ','), "fields.csv has three data lines");
    if (!first || !third) return;
    /* truncated in the middle of the third data line */
    strchr(third, ',')[1] = '\0';
    snprintf(needle, sizeof needle, "fields.csv:%d", hdr + 3);
    bad("fields.csv", t, needle, "truncated fields.csv");
    free(t);
    /* a non-number in the rho column of the first data line */
    t = strdup(f);
    first = t;
    for (int k = 0; k < hdr; k++) first = strchr(first, '\n') + 1;
    char *c3 = first;
    for (int k = 0; k < 3; k++) c3 = strchr(c3, ',') + 1; /* k,y_lo,y,rho */
    c3[0] = 'x';
    snprintf(needle, sizeof needle, "fields.csv:%d: column rho", hdr + 1);
    bad("fields.csv", t, needle, "a non-number in rho");
    free(t);
    /* a field missing in the second data line */
    t = strdup(f);
    char *second = t;
    for (int k = 0; k < hdr + 1; k++) second = strchr(second, '\n') + 1;
    char *cm = strchr(second, ',');
    memmove(cm, cm + 1, strlen(cm + 1) + 1);
    snprintf(needle, sizeof needle, "fields.csv:%d: ", hdr + 2);
    bad("fields.csv", t, needle, "a field missing");
    free(t);
    bad("fields.csv", "# only a comment\n", "no header", "no header line");
    bad("fields.csv", "k,y_lo,y,rho,T\n0,0,0.1,0.5,10\n1,-0.2,-0.1,0.5,10\n", "fields.csv:3",
        "cells out of order");
    bad("fields.csv", NULL, "fields.csv", "fields.csv missing");
    /* summary.json truncated */
    t = strdup(j);
    t[strlen(t) / 2] = '\0';
    bad("summary.json", t, "summary.json:", "truncated summary.json");
    free(t);
    bad("summary.json", "{\"y_exp\": {\"mean\": 1, \"sem\": null}}\n", "y_cm_rest",
        "summary.json without y_cm_rest");
    bad("summary.json", NULL, "summary.json", "summary.json missing");
    free(f);
    free(j);
}

/* A copy of text with the first occurrence of `from` replaced by `to` (malloc'd). */
static char *replace1(const char *text, const char *from, const char *to)
{
    const char *at = strstr(text, from);
    if (!at) return NULL;
    size_t a = (size_t)(at - text), nf = strlen(from), nt = strlen(to);
    char *out = malloc(strlen(text) - nf + nt + 1);
    if (!out) return NULL;
    memcpy(out, text, a);
    memcpy(out + a, to, nt);
    strcpy(out + a + nt, at + nf);
    return out;
}

/* A copy of fields.csv text f with column `col` of the first data line set to `val`. */
static char *set_field(const char *f, const char *col, const char *val)
{
    const char *hdr = f;
    while (*hdr == '#') hdr = strchr(hdr, '\n') + 1;
    const char *data = strchr(hdr, '\n') + 1;
    int k = 0;
    for (const char *c = hdr; c < data; k++) { /* the column's index */
        size_t len = strcspn(c, ",\n");
        if (len == strlen(col) && !strncmp(c, col, len)) break;
        c += len + 1;
    }
    const char *fld = data;
    for (int i = 0; i < k; i++) fld = strchr(fld, ',') + 1;
    size_t len = strcspn(fld, ",\n");
    char *out = malloc(strlen(f) + strlen(val) + 1);
    if (!out) return NULL;
    memcpy(out, f, (size_t)(fld - f));
    strcpy(out + (fld - f), val);
    strcat(out, fld + len);
    return out;
}

/* Values outside their physical range, a run without its provenance and files of different
 * runs (or frames) put together are refused, naming the file and what is wrong. */
static void test_foreign(void)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/fields.csv", dir);
    char *f = gv_test_slurp(path);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    char *j = gv_test_slurp(path);
    GV_CHECK(f && j, "the files to change");
    if (!f || !j) return;
    static const struct { const char *col, *val, *needle; } cells[] = {
        {"rho", "-0.5", "rho (area fraction) = -0.5"},
        {"rho", "7", "rho (area fraction) = 7"},
        {"T", "1e308", "T = 1e+308"},
        {"T", "-3", "T = -3"},
        {"rho_sem", "-0.01", "rho_sem = -0.01"},
        {"T_sem", "-1", "T_sem = -1"},
    };
    for (size_t k = 0; k < sizeof cells / sizeof *cells; k++) {
        char *t = set_field(f, cells[k].col, cells[k].val), what[128];
        snprintf(what, sizeof what, "fields.csv with %s = %s", cells[k].col, cells[k].val);
        if (t) bad("fields.csv", t, cells[k].needle, what);
        free(t);
    }
    /* every '# param' line removed */
    char *t = strdup(f), *o = t;
    for (const char *c = f; *c;) {
        const char *nl = strchr(c, '\n');
        size_t len = nl ? (size_t)(nl - c + 1) : strlen(c);
        if (strncmp(c, "# param ", 8)) memcpy(o, c, len), o += len;
        c += len;
    }
    *o = '\0';
    bad("fields.csv", t, "no '# param' lines", "fields.csv without its scene");
    free(t);
    /* the plate frame's file copied in as fields.csv */
    t = replace1(f, "lab frame", "plate frame");
    GV_CHECK(t != NULL, "a fields.csv of the plate frame");
    if (t) bad("fields.csv", t, "lab frame", "a plate-frame file as fields.csv");
    free(t);
    /* summary.json of another run (x = 3 where fields.csv says 2.5) */
    t = replace1(j, "\"x\":\t2.5", "\"x\":\t3");
    GV_CHECK(t != NULL, "a summary.json of another run");
    if (t) bad("summary.json", t, "x = 2.5 in fields.csv", "a summary.json of another run");
    free(t);
    t = replace1(j, "\"mean\":\t111.5", "\"mean\":\t-111.5");
    GV_CHECK(t != NULL, "a summary.json with a negative bottom T");
    if (t) bad("summary.json", t, "bottom.T.mean = -111.5", "a negative bottom T in summary.json");
    free(t);
    t = replace1(j, "\"provenance\"", "\"provenance_gone\"");
    if (t) bad("summary.json", t, "provenance.parameters", "summary.json without provenance");
    free(t);
    free(f);
    free(j);
}

/* The same result written as another set (another command line: same identity, other bytes)
 * and as a run of other parameters (another seed), into scratch/NAME. */
static void write_other(const char *name, const char *cmd, uint64_t seed, char *out, size_t n)
{
    gv_scene *sc = test_scene();
    char *argv[2] = {(char *)cmd, NULL};
    gv_provenance pv = {"md run", 1, argv, sc, GV_USE_MD};
    uint64_t keep = res.p.seed;
    res.p.seed = seed;
    snprintf(out, n, "%s/%s", scratch, name);
    GV_CHECK(gv_mkdir(out) == GV_OK && md_write_outputs(&res, &pv, out, NULL) == GV_OK,
             "the other set written");
    res.p.seed = keep;
    gv_scene_free(sc);
}

/* Run identity: files of two sets (of the same run or of two runs), a fields.csv changed after
 * its set was written, and a set without its identity records are refused. */
static void test_identity(void)
{
    md_params q = res.p;
    uint64_t id = md_run_identity(&q);
    q.runs++;
    uint64_t id_runs = md_run_identity(&q);
    q = res.p;
    q.dt *= 1.0000001;
    GV_CHECK(id != id_runs && id != md_run_identity(&q) && id == md_run_identity(&res.p),
             "the run identity changes with the number of runs and with dt, not between equal ones");
    char same[4300], other[4300], path[4400];
    write_other("same_run", "again", res.p.seed, same, sizeof same);
    write_other("other_run", "test", res.p.seed + 1, other, sizeof other);
    gv_mdrun r;
    for (int k = 0; k < 2; k++) {
        int rc = gv_mdrun_read(k ? other : same, &r);
        GV_CHECK(rc == GV_OK, "the other sets read back whole");
        if (!rc) gv_mdrun_free(&r);
    }
    snprintf(path, sizeof path, "%s/fields.csv", same);
    char *fs = gv_test_slurp(path);
    snprintf(path, sizeof path, "%s/fields.csv", other);
    char *fo = gv_test_slurp(path);
    snprintf(path, sizeof path, "%s/fields.csv", dir);
    char *f = gv_test_slurp(path);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    char *j = gv_test_slurp(path);
    GV_CHECK(fs && fo && f && j && strcmp(fs, f), "the files to mix");
    if (fs && fo && f && j) {
        bad("fields.csv", fs, "has digest", "fields.csv of another set of the same run");
        bad("fields.csv", fo, "of different runs", "fields.csv of a run of another seed");
        char *t = set_field(f, "T", "123.25");
        if (t) bad("fields.csv", t, "has digest", "fields.csv changed after the set was written");
        free(t);
        snprintf(path, sizeof path, "%s/summary.csv", same);
        char *cs = gv_test_slurp(path);
        if (cs) bad("summary.csv", cs, "summary.csv has digest", "summary.csv of another set");
        free(cs);
        snprintf(path, sizeof path, "%s/fields_plate.csv", same);
        char *fp = gv_test_slurp(path);
        if (fp) bad("fields_plate.csv", fp, "fields_plate.csv has digest",
                    "fields_plate.csv of another set, read in the lab frame");
        free(fp);
        t = replace1(f, "# run identity: ", "# run identity gone: ");
        if (t) bad("fields.csv", t, "no '# run identity' line", "fields.csv without its identity");
        free(t);
        t = replace1(j, "\"identity\"", "\"identity_gone\"");
        GV_CHECK(t != NULL, "summary.json has an identity");
        if (t) bad("summary.json", t, "no identity.run", "summary.json without its identity");
        free(t);
    }
    free(fs), free(fo), free(f), free(j);
}

static void test_find(void)
{
    char **dirs;
    size_t n;
    GV_CHECK(gv_mdrun_find(scratch, &dirs, &n) == GV_OK && n >= 1, "runs found one level down");
    int found = 0;
    for (size_t i = 0; i < n; i++) found |= strstr(dirs[i], "/run") != NULL;
    GV_CHECK(found, "the run directory is among them");
    gv_mdrun_free_list(dirs, n);
    GV_CHECK(gv_mdrun_find("/nonexistent-dir", &dirs, &n) == GV_EINVAL, "no directory: refused");
}

int main(int argc, char **argv)
{
    if (argc < 2) return 2;
    scratch = argv[1];
    char cmd[4300];
    snprintf(cmd, sizeof cmd, "rm -rf %s && mkdir -p %s", scratch, scratch);
    if (gv_test_run(cmd, NULL, NULL) != 0) return 2;
    gv_init();
    write_run();
    test_round_trip();
    test_phase_round_trip();
    test_malformed();
    test_foreign();
    test_identity();
    test_find();
    md_result_free(&res);
    return gv_test_summary("test_mdrun");
}
