/* test_md_reference.c: regression against the stored reference data of data/md.
 *
 * Runs `md run data/md/runs/figs1-4/n50_f100_x3/scene` (the paper's f = 100, x = 3 point of
 * Figs. 1-4, 3 runs) and compares the summary with data/md/runs/figs1-4/n50_f100_x3/summary.json,
 * which generate.sh produced with provenance. With the same compiler and flags the fields are
 * byte-identical (reported); across builds the trajectories may differ in the last bits and
 * then diverge (the dynamics is chaotic), so the assertion is statistical: each scalar agrees
 * within 4 combined standard errors sqrt(sem_ref^2 + sem_new^2) (a false alarm for two
 * correct runs has probability < 1e-4 per quantity).
 *
 * usage: test_md_reference PATH_TO_MD SOURCE_DIR SCRATCH_DIR
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "gv_test.h"

/* Parse a JSON file; NULL if unreadable. */
static cJSON *load_json(const char *path)
{
    char *s = gv_test_slurp(path);
    cJSON *o = s ? cJSON_Parse(s) : NULL;
    free(s);
    return o;
}

/* obj[name].mean and .sem (NaN if absent). */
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

/* Runs the reference scene and compares. */
int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: test_md_reference PATH_TO_MD SOURCE_DIR SCRATCH_DIR\n");
        return 2;
    }
    const char *md = argv[1], *src = argv[2], *scratch = argv[3];
    char cmd[12800], path[4200], ref[4200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", scratch, scratch);
    if (gv_test_run(cmd, NULL, NULL) != 0) return 2;
    snprintf(cmd, sizeof cmd, "%s run %s/data/md/runs/figs1-4/n50_f100_x3/scene -o %s/out --quiet", md,
             src, scratch);
    GV_CHECK(gv_test_run(cmd, NULL, NULL) == 0, "reference scene runs");
    snprintf(path, sizeof path, "%s/out/summary.json", scratch);
    snprintf(ref, sizeof ref, "%s/data/md/runs/figs1-4/n50_f100_x3/summary.json", src);
    cJSON *a = load_json(path), *b = load_json(ref);
    GV_CHECK(a && b, "both summaries readable");
    const char *names[] = {"y_cm_rest", "y_exp", "y_center_exp", "np_over_n"};
    for (int k = 0; a && b && k < 4; k++) {
        double m1, s1, m2, s2;
        mean_sem(a, names[k], &m1, &s1);
        mean_sem(b, names[k], &m2, &s2);
        char what[128];
        snprintf(what, sizeof what, "%s within 4 combined sem of the reference", names[k]);
        printf("# %-13s new %.6g +- %.2g, reference %.6g +- %.2g\n", names[k], m1, s1, m2, s2);
        gv_check_close(m1, m2, 0, 4 * sqrt(s1 * s1 + s2 * s2), what);
    }
    const cJSON *ba = a ? cJSON_GetObjectItem(a, "bottom") : NULL;
    const cJSON *bb = b ? cJSON_GetObjectItem(b, "bottom") : NULL;
    if (ba && bb) {
        double m1, s1, m2, s2;
        mean_sem(ba, "rho", &m1, &s1);
        mean_sem(bb, "rho", &m2, &s2);
        gv_check_close(m1, m2, 0, 4 * sqrt(s1 * s1 + s2 * s2), "bottom rho within 4 sem");
    } else {
        GV_CHECK(0, "bottom cell present in both summaries");
    }
    snprintf(path, sizeof path, "%s/out/fields.csv", scratch);
    snprintf(ref, sizeof ref, "%s/data/md/runs/figs1-4/n50_f100_x3/fields.csv", src);
    char *fa = gv_test_data_lines(path), *fb = gv_test_data_lines(ref);
    GV_CHECK(fa && fb, "both fields.csv readable");
    /* undefined values (the cell below the plate's rest height that no run reached, sems of
     * cells occupied in one run) are empty fields, never the text nan */
    GV_CHECK(fa && !has_nonfinite_field(fa), "new fields.csv: no nan or inf field");
    if (fb) nonfinite_to_empty(fb);
    printf("# fields.csv data lines %s the reference (its nan fields read as empty)\n",
           fa && fb && strcmp(fa, fb) == 0 ? "byte-identical to" : "differ from (other build?)");
    free(fa);
    free(fb);
    cJSON_Delete(a);
    cJSON_Delete(b);
    return gv_test_summary("test_md_reference");
}
