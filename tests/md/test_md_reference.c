/* test_md_reference.c: regression against the stored reference data of data/md.
 *
 * Reruns `md run data/md/runs/figs1-4/n50_f100_x3/scene` (the paper's f = 100, x = 3 point of
 * Figs. 1-4, 3 runs, the stored seed) and runs the same scene for EXTRA_RUNS more runs with
 * another seed, then compares with the stored summary.json and fields.csv of that point in two
 * layers:
 *
 * 1. Byte identity. md's arithmetic is deterministic (fixed loop order, ISO C: no FMA
 *    contraction, the clones bit-identical), so with the toolchain that reproduces the stored
 *    data the rerun's fields.csv data lines equal the stored ones byte for byte, and so does
 *    every item of summary.json but the timing and the provenance: any change of the
 *    dynamics, the observers or the summary's scalars shows. The stored provenance records
 *    the git hash and the library versions but not the compiler, so "same build" is decided
 *    from a toolchain fingerprint (same_toolchain below): the one on which the stored bytes
 *    were reproduced (GCC 12.2.0, x86-64, ISO C without -ffast-math, glibc 2.36 with its
 *    FMA/AVX2 libm variants, i.e. a CPU with both, and the stored GSL version). Byte
 *    identity is asserted when the fingerprint matches, otherwise only reported.
 *    GV_MD_REFERENCE_EXACT=1 forces the assertion, =0 turns it off (for a deliberate change
 *    of the arithmetic before data/md is regenerated, or to exercise layer 2 alone).
 *
 * 2. Statistics (always asserted): every scalar of the summary except v_rms_rest, and every
 *    field of the profile (rho, vx, vy, pooled T, T_snapshot) in every cell that every run of
 *    both samples occupied and whose stored area fraction is >= RHO_MIN, compared with the
 *    two-sample t test with pooled variance: reference n1 = 3 runs, new n2 = 3 + EXTRA_RUNS
 *    runs (the rerun and the extra runs merged from their means and sems), df = n1 + n2 - 2.
 *    Under the null hypothesis of a regression test (the same model, so the same distribution
 *    of per-run values, variance included) this t is exact for normal data. Welch's t with
 *    the Welch-Satterthwaite df was measured too (same data as below, all cells, plain
 *    Bonferroni at 1e-3): with 3 + 3 runs it is conservative (family-wise rate 3e-4) but its
 *    df of 2-4 put the thresholds at |t| = 40-630, and T x 2 in every cell was caught in 4% of
 *    the group pairs, T x 5 in 35%; with 3 + 12 runs its df stays near 2 (the reference's
 *    3-run variance dominates) and its rate was 2.2e-2, 22 times the nominal.
 *    Threshold: two-sided, per quantity alpha_q from a weighted Bonferroni bound over all
 *    compared quantities: ALPHA/2 shared equally by the scalars, ALPHA/2 by the cell values,
 *    |t| <= gsl_cdf_tdist_Qinv(alpha_q / 2, df). The bound gives a family-wise false-alarm
 *    rate <= ALPHA = 5e-4 for normal data, whatever the correlations.
 *    Measured (600 independent runs of this scene, drawn into disjoint groups of 3 + 12, 60000
 *    group pairs): family-wise rate 9.3e-4 (56 pairs): the per-run values are skewed
 *    (T: skewness 0.2-0.6; relax_steps takes 11 values), which unequal n does not cancel.
 *    The design is therefore stated as a false-alarm rate of 1e-3 per toolchain (the outcome
 *    is deterministic for a build: a false alarm would recur on that toolchain, never at
 *    random). Left out because the t threshold does not hold for them: v_rms_rest (per-run
 *    skewness 8.8, excess kurtosis 110) and the dilute cells above the bed (rho < 0.03:
 *    T_snapshot excess kurtosis up to 300; with them and plain Bonferroni at 1e-3 the
 *    measured rate was 4.6e-3, without them 1.4e-3).
 *    Power (same measurement, planted factor on the new runs): T x 1.5 in every cell is caught
 *    in 66% of the group pairs, x 2 in 100%; y_exp x 1.5 in 85%, x 2 in 99.98%; rho x 1.3 in
 *    97%; T_snapshot x 2 in 84%. A factor 1.15 is below what a 3-run reference can resolve:
 *    the T profile of a run fluctuates as a whole by 10% (rms), so the stored 3-run mean is
 *    itself uncertain by 5.9%, and y_exp's by 4.1%; only layer 1 catches such a change.
 *
 * Also asserted: the run seeds of the rerun equal the stored ones, and the derived contact
 * quantities agree to 1e-12 (both independent of the toolchain); no nan or inf field in the
 * new fields.csv.
 *
 * usage: test_md_reference PATH_TO_MD SOURCE_DIR SCRATCH_DIR
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <gsl/gsl_cdf.h>

#include "gv_test.h"

#define POINT "data/md/runs/figs1-4/n50_f100_x3"
#define EXTRA_RUNS 9
#define EXTRA_SEED "97531"
#define ALPHA 5e-4
#define RHO_MIN 0.03

/* Parse a JSON file; NULL if unreadable. */
static cJSON *load_json(const char *path)
{
    char *s = gv_test_slurp(path);
    cJSON *o = s ? cJSON_Parse(s) : NULL;
    free(s);
    return o;
}

/* obj[name].mean and .sem (NaN if absent or null). */
static void mean_sem(const cJSON *obj, const char *name, double *m, double *s)
{
    const cJSON *x = cJSON_GetObjectItem(obj, name);
    const cJSON *a = x ? cJSON_GetObjectItem(x, "mean") : NULL,
                *b = x ? cJSON_GetObjectItem(x, "sem") : NULL;
    *m = cJSON_IsNumber(a) ? a->valuedouble : NAN;
    *s = cJSON_IsNumber(b) ? b->valuedouble : NAN;
}

/* Rewrite, in place, every CSV field that is exactly nan, -nan, inf or -inf as an empty
 * field. The stored reference was written before md wrote undefined values as empty fields;
 * this maps its text onto the current convention, so that the byte comparison of the data
 * lines below still compares the numbers. */
static void nonfinite_to_empty(char *s)
{
    static const char *const bad[4] = {"-nan", "nan", "-inf", "inf"};
    char *o = s;
    for (char *p = s; *p;) {
        size_t len = strcspn(p, ",\n");
        int drop = 0;
        for (int k = 0; k < 4; k++)
            if (len == strlen(bad[k]) && strncmp(p, bad[k], len) == 0) drop = 1;
        if (!drop) {
            memmove(o, p, len);
            o += len;
        }
        p += len;
        if (*p) *o++ = *p++;
    }
    *o = '\0';
}

/* 1 if a CSV text has a field that is exactly nan, -nan, inf or -inf. */
static int has_nonfinite_field(const char *s)
{
    char *c = malloc(strlen(s) + 1);
    if (!c) return 1;
    strcpy(c, s);
    nonfinite_to_empty(c);
    int changed = strcmp(c, s) != 0;
    free(c);
    return changed;
}

/* 1 if every item of the stored summary except the timing and the provenance prints exactly
 * as the same item of the fresh one (cJSON prints a double deterministically, so equal text
 * means equal values); items that only the fresh summary has are ignored. `first` names the
 * first that differs. */
static int summary_identical(const cJSON *stored, const cJSON *fresh, char *first, size_t n)
{
    static const char *const skip[] = {"wall_seconds", "ns_per_particle_step", "provenance"};
    first[0] = '\0';
    int items = 0;
    for (const cJSON *e = stored ? stored->child : NULL; e; e = e->next) {
        int skipped = 0;
        for (size_t k = 0; k < sizeof skip / sizeof skip[0]; k++)
            skipped |= strcmp(e->string, skip[k]) == 0;
        if (skipped) continue;
        const cJSON *f = cJSON_GetObjectItem(fresh, e->string), *g = e;
        if (!strcmp(e->string, "identity")) { /* the run identity, not the file digests */
            g = cJSON_GetObjectItem(e, "run");
            f = cJSON_GetObjectItem(f, "run");
        }
        char *p = g ? cJSON_PrintUnformatted(g) : NULL, *q = f ? cJSON_PrintUnformatted(f) : NULL;
        int same = p && q && strcmp(p, q) == 0;
        free(p);
        free(q);
        items++;
        if (!same) {
            snprintf(first, n, "%s", e->string);
            return 0;
        }
    }
    return items > 0;
}

/* ---- fields.csv ---- */

#define NF 5
static const char *const field_name[NF] = {"rho", "vx", "vy", "T", "T_snapshot"};

typedef struct {
    long k;
    double mean[NF], sem[NF];
    long occupied; /* runs that occupied the cell */
} cell;

typedef struct {
    cell *c;
    size_t n;
    char gsl[64]; /* GSL version of the "# libraries:" provenance line ("" if absent) */
} table;

/* Column index of `name` in the comma-separated header `hdr`, or -1. */
static int column(const char *hdr, const char *name)
{
    int col = 0;
    size_t len = strlen(name);
    for (const char *p = hdr;; col++) {
        size_t w = strcspn(p, ",\n");
        if (w == len && strncmp(p, name, len) == 0) return col;
        p += w;
        if (*p != ',') return -1;
        p++;
    }
}

/* Field `col` of a CSV line as a number (NaN if empty or missing). */
static double field(const char *line, int col)
{
    const char *p = line;
    for (int i = 0; i < col; i++) {
        p += strcspn(p, ",\n");
        if (*p != ',') return NAN;
        p++;
    }
    if (*p == ',' || *p == '\n' || *p == '\0') return NAN;
    return strtod(p, NULL);
}

/* Read a fields.csv: its cells and the GSL version of its provenance. 0 on success. */
static int load_table(const char *path, table *t)
{
    memset(t, 0, sizeof *t);
    char *s = gv_test_slurp(path);
    if (!s) return 1;
    const char *hdr = NULL;
    size_t lines = 0;
    for (char *p = s; *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : p + strlen(p)) {
        if (strncmp(p, "# libraries: GSL ", 17) == 0) sscanf(p + 17, "%63[^,\n]", t->gsl);
        if (*p != '#') {
            if (!hdr)
                hdr = p;
            else
                lines++;
        }
    }
    int ck = hdr ? column(hdr, "k") : -1, cocc = hdr ? column(hdr, "runs_occupied") : -1;
    int cm[NF], cs[NF], bad = ck < 0 || cocc < 0;
    for (int f = 0; f < NF && !bad; f++) {
        char sem[32];
        snprintf(sem, sizeof sem, "%s_sem", field_name[f]);
        cm[f] = column(hdr, field_name[f]);
        cs[f] = column(hdr, sem);
        bad |= cm[f] < 0 || cs[f] < 0;
    }
    t->c = bad ? NULL : calloc(lines ? lines : 1, sizeof *t->c);
    if (t->c) {
        for (const char *p = strchr(hdr, '\n'); p && p[1]; p = strchr(p + 1, '\n')) {
            const char *line = p + 1;
            if (*line == '#' || *line == '\n') continue;
            cell *c = &t->c[t->n++];
            c->k = (long)field(line, ck);
            c->occupied = (long)field(line, cocc);
            for (int f = 0; f < NF; f++) {
                c->mean[f] = field(line, cm[f]);
                c->sem[f] = field(line, cs[f]);
            }
        }
    }
    free(s);
    return t->c ? 0 : 1;
}

/* The cell with index k, or NULL. */
static const cell *find_cell(const table *t, long k)
{
    for (size_t i = 0; i < t->n; i++)
        if (t->c[i].k == k) return &t->c[i];
    return NULL;
}

/* ---- the statistics ---- */

/* n values summarised by their mean and sum of squared deviations from it. */
typedef struct {
    double n, mean, ss;
} sample;

/* From the mean and standard error of n values (sem = sd / sqrt(n), sd with n - 1). */
static sample from_mean_sem(double n, double mean, double sem)
{
    sample s = {n, mean, n > 1 ? (n - 1) * n * sem * sem : 0};
    return s;
}

/* The union of two samples. */
static sample merge(sample a, sample b)
{
    sample s;
    s.n = a.n + b.n;
    s.mean = (a.n * a.mean + b.n * b.mean) / s.n;
    double d = a.mean - b.mean;
    s.ss = a.ss + b.ss + a.n * b.n / s.n * d * d;
    return s;
}

/* Running state of the comparisons of one family (scalars or cells). */
typedef struct {
    double alpha_q; /* two-sided false-alarm probability per quantity */
    int compared, failed;
    double worst; /* largest |t| / threshold */
    char worst_name[96];
} family;

/* Pooled two-sample t of new against ref; asserts |t| <= t_{df}(1 - alpha_q/2). */
static void compare(family *fam, const char *name, sample ref, sample nw)
{
    double df = ref.n + nw.n - 2;
    double sp2 = (ref.ss + nw.ss) / df, se = sqrt(sp2 * (1 / ref.n + 1 / nw.n));
    double d = nw.mean - ref.mean, tc = gsl_cdf_tdist_Qinv(0.5 * fam->alpha_q, df);
    /* all runs equal on both sides (e.g. rho = 0 below the plate): the means must agree */
    double t = se > 0 ? d / se : (d == 0 ? 0 : INFINITY);
    int ok = isfinite(ref.mean) && isfinite(nw.mean) && fabs(t) <= tc;
    char what[256];
    snprintf(what, sizeof what,
             "%s: new %.6g (n = %.0f) vs reference %.6g (n = %.0f), t = %.3g, |t| <= %.3g "
             "(df %.0f, two-sided alpha %.2g)",
             name, nw.mean, nw.n, ref.mean, ref.n, t, tc, df, fam->alpha_q);
    GV_CHECK(ok, what);
    fam->compared++;
    fam->failed += !ok;
    double r = isfinite(t) ? fabs(t) / tc : INFINITY;
    if (!(r <= fam->worst)) {
        fam->worst = r;
        snprintf(fam->worst_name, sizeof fam->worst_name, "%s (t = %.3g, threshold %.3g)", name, t,
                 tc);
    }
}

/* Cells every run of the three tables occupied, with a stored rho >= RHO_MIN. */
static int cell_compared(const cell *r, const cell *a, const cell *b, long nr, long na, long nb)
{
    return r && a && b && r->occupied == nr && a->occupied == na && b->occupied == nb &&
           r->mean[0] >= RHO_MIN;
}

/* ---- byte identity: is this the toolchain that reproduces the stored bytes? ---- */

/* 1 if this build and machine match the fingerprint of the toolchain on which the stored
 * fields were reproduced byte for byte; `why` says what differs. The compiler is the test's,
 * which CMake also uses for md. */
static int same_toolchain(const char *gsl_ref, const char *gsl_new, char *why, size_t n)
{
    why[0] = '\0';
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
    if (__GNUC__ != 12 || __GNUC_MINOR__ != 2 || __GNUC_PATCHLEVEL__ != 0) {
        snprintf(why, n, "compiler GCC %d.%d.%d, not 12.2.0", __GNUC__, __GNUC_MINOR__,
                 __GNUC_PATCHLEVEL__);
        return 0;
    }
#if defined(__FAST_MATH__) || !defined(__STRICT_ANSI__)
    snprintf(why, n, "not ISO C without -ffast-math (floating-point contraction possible)");
    return 0;
#endif
    /* glibc's libm picks its sin/cos/exp/log variant by CPU (FMA + AVX2 on the reference) */
    __builtin_cpu_init();
    if (!__builtin_cpu_supports("fma") || !__builtin_cpu_supports("avx2")) {
        snprintf(why, n, "CPU without FMA and AVX2 (another libm variant)");
        return 0;
    }
#if defined(__GLIBC__)
    char libc[64] = "";
    if (confstr(_CS_GNU_LIBC_VERSION, libc, sizeof libc) == 0 || strcmp(libc, "glibc 2.36") != 0) {
        snprintf(why, n, "C library '%s', not glibc 2.36", libc);
        return 0;
    }
#else
    snprintf(why, n, "C library not glibc");
    return 0;
#endif
    if (!gsl_ref[0] || strcmp(gsl_ref, gsl_new) != 0) {
        snprintf(why, n, "GSL '%s', reference '%s'", gsl_new, gsl_ref);
        return 0;
    }
    return 1;
#else
    (void)gsl_ref;
    (void)gsl_new;
    snprintf(why, n, "not GCC on x86-64");
    return 0;
#endif
}

/* Runs the reference scene and compares. */
int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: test_md_reference PATH_TO_MD SOURCE_DIR SCRATCH_DIR\n");
        return 2;
    }
    const char *md = argv[1], *src = argv[2], *scratch = argv[3];
    char cmd[12800], path[4200], ref[4200];
    if (gv_test_fresh_dir(scratch, NULL, NULL, 0)) return 2;
    snprintf(cmd, sizeof cmd, "%s run %s/" POINT "/scene -o %s/out --quiet", md, src, scratch);
    GV_CHECK(gv_test_run(cmd, NULL, NULL) == 0, "reference scene runs");
    snprintf(cmd, sizeof cmd,
             "%s run %s/" POINT "/scene --set seed=" EXTRA_SEED
             " --set runs=%d -o %s/extra --quiet",
             md, src, EXTRA_RUNS, scratch);
    GV_CHECK(gv_test_run(cmd, NULL, NULL) == 0, "extra runs of the reference scene run");

    /* ---- the summaries: seeds, derived quantities, scalars ---- */
    snprintf(path, sizeof path, "%s/out/summary.json", scratch);
    snprintf(ref, sizeof ref, "%s/" POINT "/summary.json", src);
    cJSON *a = load_json(path), *b = load_json(ref);
    snprintf(path, sizeof path, "%s/extra/summary.json", scratch);
    cJSON *x = load_json(path);
    GV_CHECK(a && b && x, "the three summaries readable");
    const cJSON *sa = cJSON_GetObjectItem(a, "run_seeds"),
                *sb = cJSON_GetObjectItem(b, "run_seeds");
    char *ja = sa ? cJSON_PrintUnformatted(sa) : NULL, *jb = sb ? cJSON_PrintUnformatted(sb) : NULL;
    GV_CHECK(ja && jb && strcmp(ja, jb) == 0, "the rerun uses the stored run seeds");
    free(ja);
    free(jb);
    const cJSON *da = cJSON_GetObjectItem(a, "derived"), *db = cJSON_GetObjectItem(b, "derived");
    int nder = 0;
    for (const cJSON *e = db ? db->child : NULL; e; e = e->next) {
        const cJSON *f = cJSON_GetObjectItem(da, e->string);
        char what[128];
        snprintf(what, sizeof what, "derived %s as stored", e->string);
        gv_check_close(cJSON_IsNumber(f) ? f->valuedouble : NAN, e->valuedouble, 1e-12, 0, what);
        nder++;
    }
    GV_CHECK(nder >= 5, "stored summary has the derived contact quantities");

    static const char *const scalars[] = {"y_cm_rest",     "y_cm_vib",     "y_exp",
                                          "y_center_rest", "y_center_vib", "y_center_exp",
                                          "np_over_n",     "relax_steps"};
    const int nscalar = (int)(sizeof scalars / sizeof scalars[0]);
    const double n1 = 3, na = 3, nx = EXTRA_RUNS;
    family fs = {0.5 * ALPHA / nscalar, 0, 0, 0, ""};
    for (int k = 0; a && b && x && k < nscalar; k++) {
        double m1, s1, m2, s2, m3, s3;
        mean_sem(b, scalars[k], &m1, &s1);
        mean_sem(a, scalars[k], &m2, &s2);
        mean_sem(x, scalars[k], &m3, &s3);
        compare(&fs, scalars[k], from_mean_sem(n1, m1, s1),
                merge(from_mean_sem(na, m2, s2), from_mean_sem(nx, m3, s3)));
    }

    /* ---- fields.csv: byte identity, then every field of the profile ---- */
    snprintf(path, sizeof path, "%s/out/fields.csv", scratch);
    snprintf(ref, sizeof ref, "%s/" POINT "/fields.csv", src);
    char *fa = gv_test_data_lines(path), *fb = gv_test_data_lines(ref);
    GV_CHECK(fa && fb, "both fields.csv readable");
    /* undefined values (the cell below the plate's rest height that no run reached, sems of
     * cells occupied in one run) are empty fields, never the text nan */
    GV_CHECK(fa && !has_nonfinite_field(fa), "new fields.csv: no nan or inf field");
    if (fb) nonfinite_to_empty(fb);
    int identical = fa && fb && strcmp(fa, fb) == 0;

    table ta, tb, tx;
    int la = load_table(path, &ta), lb = load_table(ref, &tb);
    snprintf(path, sizeof path, "%s/extra/fields.csv", scratch);
    int lx = load_table(path, &tx);
    GV_CHECK(!la && !lb && !lx, "the three fields.csv parsed");

    char why[160];
    int same = !la && !lb && same_toolchain(tb.gsl, ta.gsl, why, sizeof why);
    const char *env = getenv("GV_MD_REFERENCE_EXACT");
    int assert_bytes = env && *env ? strcmp(env, "0") != 0 : same;
    printf("# toolchain: %s%s; byte identity %s (GV_MD_REFERENCE_EXACT %s)\n",
           same ? "the reference's" : "another: ", same ? "" : why,
           assert_bytes ? "asserted" : "reported only", env && *env ? env : "unset");
    char first[64];
    int same_summary = summary_identical(b, a, first, sizeof first);
    printf("# fields.csv data lines %s the reference (its nan fields read as empty); summary.json "
           "%s%s\n",
           identical ? "byte-identical to" : "differ from",
           same_summary ? "identical but timing and provenance" : "differs, first in ", first);
    if (assert_bytes) {
        GV_CHECK(identical, "fields.csv data lines byte-identical to the reference");
        char what[256];
        snprintf(what, sizeof what,
                 "summary.json identical to the reference but timing and provenance (first "
                 "difference: %s)",
                 first[0] ? first : "none");
        GV_CHECK(same_summary, what);
    }

    family fc = {0, 0, 0, 0, ""};
    if (!la && !lb && !lx) {
        /* count the compared cell values first: they share ALPHA/2 */
        int ncomp = 0;
        for (size_t i = 0; i < tb.n; i++)
            if (cell_compared(&tb.c[i], find_cell(&ta, tb.c[i].k), find_cell(&tx, tb.c[i].k),
                              (long)n1, (long)na, (long)nx))
                ncomp += NF;
        fc.alpha_q = ncomp ? 0.5 * ALPHA / ncomp : 0;
        for (size_t i = 0; i < tb.n; i++) {
            const cell *r = &tb.c[i], *ca = find_cell(&ta, r->k), *cx = find_cell(&tx, r->k);
            if (!cell_compared(r, ca, cx, (long)n1, (long)na, (long)nx)) continue;
            for (int f = 0; f < NF; f++) {
                char name[64];
                snprintf(name, sizeof name, "%s in cell k = %ld", field_name[f], r->k);
                compare(&fc, name, from_mean_sem(n1, r->mean[f], r->sem[f]),
                        merge(from_mean_sem(na, ca->mean[f], ca->sem[f]),
                              from_mean_sem(nx, cx->mean[f], cx->sem[f])));
            }
        }
        /* the bed: at least the cells [0, 3) cm (the stored rho >= 0.1 up to 3.2 cm) */
        GV_CHECK(fc.compared >= 15 * NF, "at least 15 cells of the bed compared");
    }
    printf("# statistics: %d scalars (alpha %.2g each), worst %s\n", fs.compared, fs.alpha_q,
           fs.worst_name);
    printf("# statistics: %d cell values (alpha %.2g each), worst %s\n", fc.compared, fc.alpha_q,
           fc.worst_name);
    printf("# family-wise false-alarm bound %.2g (design 1e-3, measured 9.3e-4); %d failed\n",
           ALPHA, fs.failed + fc.failed);
    free(ta.c);
    free(tb.c);
    free(tx.c);
    free(fa);
    free(fb);
    cJSON_Delete(a);
    cJSON_Delete(b);
    cJSON_Delete(x);
    return gv_test_summary("test_md_reference");
}
