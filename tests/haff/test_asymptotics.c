/* test_asymptotics.c: the I0 approximations of `haff asymptotics` (haff/closures/qi_exact.c) against an
 * independent reference and against what can be proved about their errors, the paper's T(y)
 * against the exact T(y), and the command line.
 *
 * Usage: test_asymptotics SOURCE_DIR                 the unit part (label unit)
 *        test_asymptotics SOURCE_DIR HAFF SCRATCH    the command line (label cli)
 *
 * Reference values: data/haff/i0_reference.csv, e^-z I0(z) from mpmath at 40 digits
 * (data/haff/i0_reference.py; the source is in the file's header). Everything else is checked
 * against bounds derived below, not against typed-in numbers.
 */
#include "gv_error.h"
#include "gv_test.h"
#include "gv_util.h"
#include "haff_solve.h"
#include "qi_exact.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_math.h>
#include <gsl/gsl_sf_bessel.h>
#include <gsl/gsl_sf_erf.h>
#include <gsl/gsl_sf_gamma.h>

#define EPS 2.220446049250313e-16
#define MAXREF 64

static double ref_z[MAXREF], ref_v[MAXREF];
static int nref;

/* Read data/haff/i0_reference.csv: '#' header lines (the source), a column line, z,value. */
static void read_reference(const char *src)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/data/haff/i0_reference.csv", src);
    char *text = gv_test_slurp(path);
    GV_CHECK(text != NULL, "data/haff/i0_reference.csv is readable");
    if (!text) return;
    GV_CHECK(strstr(text, "# e^-z I0(z) from mpmath") && strstr(text, "mp.dps = 40") &&
                 strstr(text, "python3 data/haff/i0_reference.py"),
             "the reference names its source: mpmath, precision, command");
    char *data = gv_test_data_lines(path);
    for (char *line = data ? strtok(data, "\n") : NULL; line && nref < MAXREF;
         line = strtok(NULL, "\n")) {
        char *end;
        double z = strtod(line, &end);
        if (end == line || *end != ',') continue; /* the column line */
        ref_z[nref] = z;
        ref_v[nref++] = strtod(end + 1, NULL);
    }
    free(data);
    free(text);
    GV_CHECK(nref >= 20 && ref_z[0] <= 1e-3 && ref_z[nref - 1] >= 1e3,
             "at least 20 reference values from 1e-3 to 1e3");
}

/* 1. GSL's scaled I0 (the exact column of the command and the reference of every other test)
 * against the 40-digit values; the two series where they converge to rounding. */
static void test_reference(void)
{
    double worst = 0;
    for (int i = 0; i < nref; i++) {
        double z = ref_z[i], e = fabs(gsl_sf_bessel_I0_scaled(z) / ref_v[i] - 1);
        worst = fmax(worst, e);
        /* the ascending series to 12 terms is exact to rounding for z <= 0.1 (first omitted
         * term (z/2)^24/(12!)^2 < 1e-48), the large-z series to 6 terms for z >= 500
         * (a_6/z^6 < 4e-17) */
        if (z <= 0.1)
            gv_check_close(haff_i0_series_scaled(z, 12), ref_v[i], 4 * EPS, 0,
                           "ascending series (12 terms) = reference for z <= 0.1");
        if (z >= 500)
            gv_check_close(haff_i0_asym_scaled(z, 6), ref_v[i], 4 * EPS, 0,
                           "large-z series (6 terms) = reference for z >= 500");
    }
    char what[96];
    snprintf(what, sizeof what, "GSL e^-z I0(z) within 1e-14 of mpmath (worst %.2e)", worst);
    GV_CHECK(worst <= 1e-14, what);
    printf("GSL e^-z I0(z) against mpmath: worst relative difference %.2e over %d z\n", worst,
           nref);
}

/* a_n = ((2n-1)!!)^2 / (n! 8^n) of A&S 9.7.1, computed here from its definition. */
static double a_coef(int n)
{
    double df = 1, fact = 1;
    for (int k = 1; k <= n; k++) {
        df *= 2.0 * k - 1;
        fact *= k;
    }
    return df * df / (fact * pow(8.0, n));
}

/* 2. The large-argument series S_n(x) = sum_{k<n} a_k x^-k / sqrt(2 pi x), against
 * I(x) = e^-x I0(x) for real x > 1. With t = 1 - cos(theta) in I0(x) = (1/pi) int_0^pi
 * e^{x cos theta} dtheta (A&S 9.6.16):
 *     I(x) = (1/(pi sqrt 2)) int_0^2 e^{-xt} t^{-1/2} (1 - t/2)^{-1/2} dt.
 * (1 - u)^{-1/2} = sum c_k u^k, c_k = binom(2k, k)/4^k, all positive and decreasing (<= 1).
 * Term by term over [0, inf), Watson's lemma, gives S_n; the difference is
 *     I - S_n = (1/(pi sqrt 2)) [A - B],  A = int_0^2 e^{-xt} t^{-1/2} R_n(t/2) dt,
 *     B = int_2^inf e^{-xt} t^{-1/2} P_n(t/2) dt,  P_n + R_n = (1 - u)^{-1/2}, both >= 0.
 * Upper: on t in [0, 1], R_n(u) <= c_n u^n/(1 - u) <= c_n u^n e^{2u} (ln(1/(1-u)) <= 2u for
 * u <= 1/2), so that part is <= T_n (x/(x-1))^{n+1/2} with T_n = a_n x^-n / sqrt(2 pi x), the
 * first omitted term; on [1, 2], R_n <= (1 - u)^{-1/2}, e^{-xt} <= e^{-x}: that part is <= e^-x.
 *     I - S_n <= T_n (x/(x-1))^{n+1/2} + e^-x.
 * Lower: A >= c_n 2^-n int_0^1 e^{-xt} t^{n-1/2} dt, i.e. the A part is >= T_n P(n+1/2, x)
 * (P the regularised incomplete gamma); B <= n e^{-2x} sqrt2 /(2 (x - n/2)) for x > n/2 (t^m <=
 * 2^m e^{m(t/2-1)} for t >= 2):
 *     I - S_n >= T_n P(n+1/2, x) - n e^{-2x} / (2 pi (x - n/2)).
 * So the relative error e = S_n/I - 1 = -(I - S_n)/I is negative wherever the lower bound is
 * positive, and with I >= erf(sqrt(2x))/sqrt(2 pi x) (drop R) and I sqrt(2 pi x) <= 1 +
 * (x/(x-1))^{3/2}/(8x) + sqrt(2 pi x) e^-x (the upper bound at n = 1):
 *     |e| <= a_n x^-n [(x/(x-1))^{n+1/2} + sqrt(2 pi x) e^-x x^n/a_n] / erf(sqrt(2x)),
 * which for x >= 100 and n <= 6 is below 1.1 a_n x^-n ((100/99)^6.5 = 1.068). The theory gives
 * nothing for x <= 1 (and the series there is no approximation at all). */
static double large_upper(int n, double x)
{
    double T = a_coef(n) * pow(x, -n) / sqrt(2 * M_PI * x);
    return T * pow(x / (x - 1), n + 0.5) + exp(-x);
}

static double large_lower(int n, double x)
{
    double T = a_coef(n) * pow(x, -n) / sqrt(2 * M_PI * x);
    return T * gsl_sf_gamma_inc_P(n + 0.5, x) - n * exp(-2 * x) / (2 * M_PI * (x - 0.5 * n));
}

static void test_large_series(void)
{
    int bad_bound = 0, bad_sign = 0, bad_factor = 0, bad_lower = 0, checks = 0;
    for (double x = 1.5; x <= 1000; x *= 1.05)
        for (int n = 1; n <= 8; n++) {
            gsl_sf_result r;
            gsl_sf_bessel_I0_scaled_e(x, &r);
            double I = r.val, e = haff_i0_asym_scaled(x, n) / I - 1;
            /* rounding of the series (n + 2 operations) and GSL's own error estimate */
            double slack = (n + 4) * EPS + r.err / r.val;
            double up = large_upper(n, x) / I, lo = x > 0.5 * n ? large_lower(n, x) / I : -1;
            checks++;
            bad_bound += !(-e <= up + slack);
            if (lo > 0) {
                bad_sign += !(e <= slack);
                bad_lower += !(-e >= lo - slack);
            }
            double tn = a_coef(n) * pow(x, -n);
            if (x >= 100 && n <= 6) {
                bad_factor += !(up <= 1.1 * tn); /* the bound itself, as stated */
                bad_factor += !(fabs(e) <= 1.1 * tn + slack);
            }
        }
    char what[160];
    snprintf(what, sizeof what, "large-z series, %d (x, n) in [1.5, 1e3] x [1, 8]: -e <= upper "
             "bound (%d fail)", checks, bad_bound);
    GV_CHECK(bad_bound == 0, what);
    snprintf(what, sizeof what, "large-z series: e <= 0 where the lower bound is positive (%d "
             "fail)", bad_sign);
    GV_CHECK(bad_sign == 0, what);
    snprintf(what, sizeof what, "large-z series: -e >= lower bound (%d fail)", bad_lower);
    GV_CHECK(bad_lower == 0, what);
    snprintf(what, sizeof what, "large-z series, x >= 100, n <= 6: |e| <= 1.1 a_n/x^n (%d fail)",
             bad_factor);
    GV_CHECK(bad_factor == 0, what);
    /* the paper's form is the one-term series: -e ~ 1/(8x) */
    gv_check_close(-(haff_i0_asym_scaled(200, 1) / gsl_sf_bessel_I0_scaled(200) - 1), 1.0 / 1600,
                   0.01, 0, "paper's form at x = 200: error -1/(8x) to 1%");
}

/* 3. The ascending series (A&S 9.6.10), t_k = (z/2)^(2k)/(k!)^2, all positive: the n-term
 * truncation misses E_n = sum_{k>=n} t_k > 0, and t_{k+1}/t_k = (z/2)^2/(k+1)^2 <= q_n =
 * (z/2)^2/(n+1)^2 for k >= n, so t_n <= E_n <= t_n/(1 - q_n) when q_n < 1. With e = S_n/I0 - 1
 * = -E_n/I0: -t_n/((1 - q_n) I0) <= e <= -t_n/I0. For z < 2, q_n < 1/(n+1)^2 <= 1/4: the
 * error lies between 1 and 4/3 times the first omitted term's relative size t_n/I0. */
static void test_small_series(void)
{
    int bad = 0, bad43 = 0, checks = 0;
    for (double z = 1e-3; z < 2; z *= 1.05)
        for (int n = 1; n <= 12; n++) {
            gsl_sf_result r;
            gsl_sf_bessel_I0_scaled_e(z, &r);
            double I = r.val, e = haff_i0_series_scaled(z, n) / I - 1;
            double lt = 2 * n * log(0.5 * z) - 2 * gsl_sf_lnfact((unsigned)n);
            double rel = exp(lt - z) / I; /* t_n / I0 */
            double q = 0.25 * z * z / ((n + 1.0) * (n + 1.0));
            double slack = (2 * n + 6) * EPS + r.err / r.val;
            checks++;
            bad += !(e <= -rel + slack && e >= -rel / (1 - q) - slack);
            bad43 += !(fabs(e) <= 4.0 / 3.0 * rel + slack);
        }
    char what[128];
    snprintf(what, sizeof what, "ascending series, %d (z, n), z < 2: -t_n/((1-q) I0) <= e <= "
             "-t_n/I0 (%d fail)", checks, bad);
    GV_CHECK(bad == 0, what);
    snprintf(what, sizeof what, "ascending series, z < 2: |e| <= 4/3 t_n/I0 (%d fail)", bad43);
    GV_CHECK(bad43 == 0, what);
    /* one term: 1/I0(z) - 1 */
    gv_check_close(haff_i0_series_scaled(0.3, 1), exp(-0.3), 2 * EPS, 0, "one term: e^-z");
    /* far beyond its range the series still gives a finite number, not an overflow */
    GV_CHECK(isfinite(haff_i0_series_scaled(1e6, 12)) && haff_i0_series_scaled(1e6, 12) >= 0,
             "ascending series finite at z = 1e6");
}

/* The bed of test_qi.c: unremarkable constants. */
static haff_qi_params bed(double z0, double x)
{
    haff_qi_params p = {x, 0, 0.83, 1.3, 0.7, 1.9, 0.83, 0.2, 3, 981, 0.8};
    p.H = z0 * haff_qi_l(&p);
    return p;
}

/* 4. The paper's T(y) against the exact T(y). */
static void test_paper_T(void)
{
    haff_qi_params p = bed(9, 2.0);
    /* at the plate both T are B^2 x^2: the error is the closed forms' B^2 ratio */
    gv_check_close(haff_qi_paper_relerr(&p, 0), haff_qi_paper_B2(&p) / haff_qi_B2(&p) - 1, 1e-10,
                   1e-15, "T(0) error at H/l = 9 = paper B^2 / exact B^2 - 1");
    GV_CHECK(fabs(haff_qi_paper_relerr(&p, 0)) < 0.01, "paper T(0) within 1% at H/l = 9");
    GV_CHECK(isinf(haff_qi_paper_relerr(&p, p.H)) && haff_qi_paper_relerr(&p, p.H) > 0,
             "paper T diverges at the top");
    /* independent of x: both T are proportional to x^2 */
    haff_qi_params q = p, r = p;
    q.x = 0.01;
    r.x = 0;
    double y = 0.3 * p.H;
    gv_check_close(haff_qi_paper_relerr(&q, y), haff_qi_paper_relerr(&p, y), 1e-12, 1e-15,
                   "error independent of x");
    gv_check_close(haff_qi_paper_relerr(&r, y), haff_qi_paper_relerr(&p, y), 1e-12, 1e-15,
                   "x = 0: the error of any x");
    /* where it holds: lower as the tolerance tightens; within tol at every grid height below,
     * not within just above */
    double tols[] = {0.3, 0.1, 0.03, 0.01, 0.003}, prev = p.H;
    size_t n = 101;
    for (int i = 0; i < 5; i++) {
        double yh = haff_qi_paper_holds_below(&p, n, tols[i]);
        char what[128];
        snprintf(what, sizeof what, "tol %g: holds below y = %.4g (< %.4g before)", tols[i], yh,
                 prev);
        GV_CHECK(yh >= 0 && yh < prev, what);
        int ok = fabs(haff_qi_paper_relerr(&p, yh)) <= tols[i] &&
                 fabs(haff_qi_paper_relerr(&p, yh + 1e-9 * p.H)) > tols[i];
        for (size_t j = 0; j < n && p.H * (double)j / (double)(n - 1) < yh; j++)
            ok &= fabs(haff_qi_paper_relerr(&p, p.H * (double)j / (double)(n - 1))) <= tols[i];
        GV_CHECK(ok, "within tol at every grid height below, not just above");
        prev = yh;
    }
    /* a tolerance below the error at the plate: nowhere */
    double e0 = fabs(haff_qi_paper_relerr(&p, 0));
    GV_CHECK(haff_qi_paper_holds_below(&p, n, 0.5 * e0) == -1, "tol below the plate's error: -1");
    /* deeper beds: holds higher in units of l (the error near the plate is O(l/H)) */
    double y9 = haff_qi_paper_holds_below(&p, n, 0.01) / haff_qi_l(&p);
    haff_qi_params d = bed(90, 2.0);
    double y90 = haff_qi_paper_holds_below(&d, 1001, 0.01) / haff_qi_l(&d);
    GV_CHECK(y90 > y9, "deeper bed: the paper's T holds over more decay lengths");
}

/* ---- the command line ---- */

static const char *haff, *dir;
static char out_path[4200], err_path[4200], cmd[20000];

/* Run `haff asymptotics ARGS`; stdout and stderr to files in the scratch dir. */
static int run(const char *args)
{
    snprintf(cmd, sizeof cmd, "%s asymptotics %s", haff, args);
    return gv_test_run(cmd, out_path, err_path);
}

static cJSON *run_json(const char *args, int *st)
{
    *st = run(args);
    return gv_test_json_file(out_path);
}

static double num(const cJSON *j, const char *k)
{
    return gv_test_num(j, k);
}

/* A scratch file name. */
static const char *scratch(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/%s", dir, name);
    return buf;
}

/* 1 if the text holds neither "nan" nor "inf" in any case. */
static int no_nonfinite(const char *s)
{
    for (; s && *s; s++) {
        char a[4] = {0};
        for (int k = 0; k < 3 && s[k]; k++) a[k] = (char)(s[k] | 0x20);
        if (!strcmp(a, "nan") || !strcmp(a, "inf")) return 0;
    }
    return s != NULL;
}

/* Every number in array `a` of object o finite (a JSON number), n entries. */
static int all_numbers(const cJSON *a, int n)
{
    int ok = cJSON_GetArraySize(a) == n;
    for (int i = 0; ok && i < n; i++) ok = cJSON_IsNumber(cJSON_GetArrayItem(a, i));
    return ok;
}

/* The paper's e^z/sqrt(2 pi z) and the one-term ascending series: relative errors. */
static double paper_err(double z)
{
    return 1 / sqrt(2 * M_PI * z) / gsl_sf_bessel_I0_scaled(z) - 1;
}

static void test_cli_json(void)
{
    int st;
    cJSON *j = run_json("--json", &st);
    GV_CHECK(st == 0 && j, "--json: exit 0 and one JSON object");
    if (!j) return;
    cJSON *forms = cJSON_GetObjectItem(j, "forms"), *tab = cJSON_GetObjectItem(j, "table");
    cJSON *re = cJSON_GetObjectItem(tab, "rel_err"), *sc = cJSON_GetObjectItem(j, "scene");
    GV_CHECK(cJSON_GetArraySize(forms) == 13, "13 forms: paper, large1..6, small1..6");
    GV_CHECK(all_numbers(cJSON_GetObjectItem(tab, "z"), 121) &&
                 all_numbers(cJSON_GetObjectItem(tab, "i0_scaled"), 121),
             "table: 121 finite z and exact values");
    int ok = 1;
    for (int f = 0; f < cJSON_GetArraySize(forms); f++) {
        cJSON *fo = cJSON_GetArrayItem(forms, f), *rs = cJSON_GetObjectItem(fo, "ranges");
        const cJSON *name = cJSON_GetObjectItem(fo, "name");
        ok &= cJSON_IsString(name) && all_numbers(cJSON_GetObjectItem(re, name->valuestring), 121);
        ok &= cJSON_GetArraySize(rs) == 3;
        for (int t = 0; t < cJSON_GetArraySize(rs); t++) {
            cJSON *r = cJSON_GetArrayItem(rs, t);
            int holds = cJSON_IsTrue(cJSON_GetObjectItem(r, "holds"));
            ok &= isfinite(num(r, "tol")) && (!holds || (isfinite(num(r, "z_from")) &&
                                                          isfinite(num(r, "z_to"))));
        }
    }
    GV_CHECK(ok, "every form: 121 finite errors, three ranges with finite ends where it holds");
    /* the paper's range at 1e-2 ends where its error crosses 1e-2; small1's at 1e-2 too */
    cJSON *r0 = cJSON_GetArrayItem(cJSON_GetObjectItem(cJSON_GetArrayItem(forms, 0), "ranges"), 0);
    double zf = num(r0, "z_from");
    GV_CHECK(fabs(paper_err(zf)) <= 1e-2 && fabs(paper_err(0.999 * zf)) > 1e-2 &&
                 num(r0, "z_to") == 1000,
             "paper, tol 1e-2: from the z where |error| = 1e-2 to z-max");
    cJSON *r7 = cJSON_GetArrayItem(cJSON_GetObjectItem(cJSON_GetArrayItem(forms, 7), "ranges"), 0);
    double zt = num(r7, "z_to");
    GV_CHECK(fabs(1 / gsl_sf_bessel_I0(zt) - 1) <= 1e-2 &&
                 fabs(1 / gsl_sf_bessel_I0(1.001 * zt) - 1) > 1e-2 && num(r7, "z_from") == 1e-3,
             "small1, tol 1e-2: from z-min to the z where |1/I0 - 1| = 1e-2");
    cJSON *ye = cJSON_GetObjectItem(sc, "rel_err_T"), *yy = cJSON_GetObjectItem(sc, "y");
    int ny = cJSON_GetArraySize(yy);
    GV_CHECK(isfinite(num(sc, "H")) && isfinite(num(sc, "l")) && isfinite(num(sc, "H_over_l")) &&
                 isfinite(num(sc, "x")) && isfinite(num(sc, "holds_below")),
             "scene: H, l, H/l, x and the height where the paper's T holds");
    GV_CHECK(ny == 101 && all_numbers(yy, 101) && cJSON_GetArraySize(ye) == 101 &&
                 cJSON_IsNull(cJSON_GetArrayItem(ye, 100)) &&
                 cJSON_GetArrayItem(yy, 100)->valuedouble == num(sc, "H"),
             "scene: 101 heights to H, the top's error null (diverges)");
    double yh = num(sc, "holds_below");
    int within = 1, above = 0;
    for (int i = 0; i + 1 < ny; i++) {
        double y = cJSON_GetArrayItem(yy, i)->valuedouble, e = cJSON_GetArrayItem(ye, i)->valuedouble;
        if (y < yh) within &= fabs(e) <= 1e-2;
        if (y > yh && !above) above = fabs(e) > 1e-2 ? 1 : -1;
    }
    GV_CHECK(within && above == 1, "scene: within 1e-2 below holds_below, not at the next height");
    GV_CHECK(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "provenance"), "program") != NULL,
             "provenance in the JSON");
    cJSON_Delete(j);
}

/* -o: a provenance header, 121 rows of 15 fields, no nan or inf, the exact column against the
 * 40-digit reference at the grid's z that match it (|d ln(e^-z I0)/dz| = 1 - I1/I0 <= 1, so a
 * z that differs by dz moves the value by at most |dz| relative). */
static void test_cli_csv(void)
{
    char csv[4300], args[4400];
    scratch(csv, sizeof csv, "asym.csv");
    remove(csv);
    snprintf(args, sizeof args, "-o %s", csv);
    GV_CHECK(run(args) == 0, "-o: exit 0");
    GV_CHECK(gv_test_file_has(csv, "# program: haff asymptotics") &&
                 gv_test_file_has(csv, "# version:") && gv_test_file_has(csv, "# command:"),
             "CSV provenance header");
    char *data = gv_test_data_lines(csv);
    GV_CHECK(data && no_nonfinite(data), "CSV data: no nan, no inf");
    int rows = 0, fields_ok = 1, matched = 0, close_ok = 1;
    for (char *line = data ? strtok(data, "\n") : NULL; line; line = strtok(NULL, "\n")) {
        if (!strncmp(line, "z,", 2)) continue;
        int commas = 0;
        for (char *c = line; *c; c++) commas += *c == ',';
        fields_ok &= commas == 14;
        rows++;
        char *end;
        double z = strtod(line, &end), v = strtod(end + 1, NULL);
        for (int i = 0; i < nref; i++)
            if (fabs(z / ref_z[i] - 1) < 1e-12) {
                matched++;
                close_ok &= fabs(v / ref_v[i] - 1) <= 1e-14 + fabs(z - ref_z[i]);
            }
    }
    free(data);
    GV_CHECK(rows == 121 && fields_ok, "CSV: 121 rows of z, i0_scaled and 13 errors");
    char what[96];
    snprintf(what, sizeof what, "CSV exact column = mpmath reference at %d matching z", matched);
    GV_CHECK(matched >= 20 && close_ok, what);
}

/* Bad input: exit 2, the message names the option or value, and no output file left. */
static void expect_bad(const char *args, const char *needle)
{
    char c[4300], s[4300], p[4300], full[16000];
    scratch(c, sizeof c, "bad.csv");
    scratch(s, sizeof s, "bad.json");
    scratch(p, sizeof p, "bad.png");
    remove(c), remove(s), remove(p);
    snprintf(full, sizeof full, "-o %s --summary %s --plot %s %s", c, s, p, args);
    int st = run(full);
    char what[600];
    snprintf(what, sizeof what, "'%s': exit 2, names '%s', no file left", args, needle);
    GV_CHECK(st == 2 && gv_test_file_has(err_path, needle) && !gv_test_exists(c) &&
                 !gv_test_exists(s) && !gv_test_exists(p),
             what);
}

static void test_cli_bad(void)
{
    expect_bad("--z-min abc", "--z-min = 'abc'");
    /* one number grammar (gv_opt): no hex; --name=value for every option */
    expect_bad("--z-min 0x1p0", "--z-min = '0x1p0': not a decimal number");
    GV_CHECK(run("--z-min=1 --z-max=50 --n=9 --terms=2 --tol=1e-3 --json") == 0 &&
                 gv_test_file_has(out_path, "\"z_max\""),
             "--z-min=1 --z-max=50 --n=9 --terms=2 --tol=1e-3 accepted");
    expect_bad("--z-min 0", "--z-min = '0'");
    expect_bad("--z-max 1e3x", "--z-max = '1e3x'");
    expect_bad("--z-max inf", "--z-max = 'inf'");
    expect_bad("--z-min 5 --z-max 2", "--z-min = 5");
    expect_bad("--n 1", "--n = '1'");
    expect_bad("--n 12.5", "--n = '12.5'");
    expect_bad("--terms 13", "--terms = '13'");
    expect_bad("--tol -1", "--tol = '-1'");
    expect_bad("--tol nan", "--tol = 'nan'");
    expect_bad("--bogus 3", "--bogus");
    expect_bad("--set H=-2", "H = -2");
    expect_bad("--e-wall 1.5", "e_wall");
    expect_bad("--scene /nonexistent.scene", "/nonexistent.scene");
    expect_bad("--x 1 --A 0.1", "--x");
    expect_bad("--plot /proc/none.png", "/proc");
    expect_bad("--summary /nonexistent-dir/s.json", "/nonexistent-dir");
}

/* Scenes layer in order, the later winning key by key, then the options. */
static void test_cli_scene(void)
{
    char s1[4300], s2[4300], args[9000];
    FILE *f = fopen(scratch(s1, sizeof s1, "one.scene"), "w");
    if (f) fprintf(f, "H = 3\nd = 0.25\n"), fclose(f);
    f = fopen(scratch(s2, sizeof s2, "two.scene"), "w");
    if (f) fprintf(f, "H = 4\n"), fclose(f);
    int st;
    snprintf(args, sizeof args, "--scene %s --scene %s --x 2 --json", s1, s2);
    cJSON *j = run_json(args, &st);
    cJSON *sc = j ? cJSON_GetObjectItem(j, "scene") : NULL;
    GV_CHECK(st == 0 && num(sc, "H") == 4 && num(sc, "l") == 0.25 && num(sc, "x") == 2,
             "two scenes: H from the later, d from the first, x from the command line");
    double yh = num(sc, "holds_below");
    cJSON_Delete(j);
    snprintf(args, sizeof args, "--scene %s --scene %s --set H=5 --tol 1e-3 --json", s1, s2);
    j = run_json(args, &st);
    sc = j ? cJSON_GetObjectItem(j, "scene") : NULL;
    GV_CHECK(st == 0 && num(sc, "H") == 5 && num(sc, "H_over_l") == 20,
             "--set after the scenes wins");
    cJSON_Delete(j);
    snprintf(args, sizeof args, "--scene %s --scene %s --tol 1e-3 --json", s1, s2);
    j = run_json(args, &st);
    sc = j ? cJSON_GetObjectItem(j, "scene") : NULL;
    GV_CHECK(st == 0 && num(sc, "holds_below") < yh, "--tol 1e-3: holds lower than at 1e-2");
    cJSON_Delete(j);
}

static void test_cli_plot(void)
{
    char png[4300], csv[4300], args[30000];
    scratch(png, sizeof png, "asym.png");
    scratch(csv, sizeof csv, "plot.csv");
    remove(png), remove(csv);
    snprintf(args, sizeof args, "/usr/bin/env PATH=/nonexistent %s asymptotics --plot %s -o %s",
             haff, png, csv);
    GV_CHECK(gv_test_run(args, out_path, err_path) == 2 && gv_test_file_has(err_path, "gnuplot") &&
                 !gv_test_exists(png) && !gv_test_exists(csv),
             "no gnuplot on PATH: exit 2 naming gnuplot, nothing written");
    /* a gnuplot that fails once the work is done: exit 1, and neither the figure nor the CSV
     * nor the summary is left (all or nothing) */
    char fake[4300], sum[4300];
    scratch(fake, sizeof fake, "fakebin");
    snprintf(args, sizeof args, "mkdir -p %s && printf '#!/bin/sh\\nexit 1\\n' > %s/gnuplot && "
             "chmod +x %s/gnuplot", fake, fake, fake);
    GV_CHECK(system(args) == 0, "a failing gnuplot for the test");
    scratch(sum, sizeof sum, "plot.json");
    remove(sum);
    snprintf(args, sizeof args, "/usr/bin/env PATH=%s:/usr/bin:/bin %s asymptotics --plot %s -o %s "
             "--summary %s", fake, haff, png, csv, sum);
    GV_CHECK(gv_test_run(args, out_path, err_path) == 1 && gv_test_file_has(err_path, "gnuplot") &&
                 !gv_test_exists(png) && !gv_test_exists(csv) && !gv_test_exists(sum),
             "gnuplot failing: exit 1 naming it, no file written (all or nothing)");
    if (system("command -v gnuplot >/dev/null 2>&1") != 0) {
        printf("gnuplot not found: the figure is not drawn\n");
        return;
    }
    snprintf(args, sizeof args, "--plot %s --terms 3", png);
    GV_CHECK(run(args) == 0, "--plot: exit 0");
    FILE *f = fopen(png, "rb");
    unsigned char head[8] = {0};
    size_t got = f ? fread(head, 1, 8, f) : 0;
    if (f) fclose(f);
    GV_CHECK(got == 8 && !memcmp(head, "\x89PNG\r\n\x1a\n", 8), "--plot writes a PNG");
}

static void test_cli(void)
{
    snprintf(out_path, sizeof out_path, "%s/asym.out", dir);
    snprintf(err_path, sizeof err_path, "%s/asym.err", dir);
    GV_CHECK(run("") == 0, "defaults: exit 0");
    char *o = gv_test_slurp(out_path);
    GV_CHECK(o && strstr(o, "large6") && strstr(o, "small6") && strstr(o, "Scene (closure qi)") &&
                 strstr(o, "diverges") && no_nonfinite(o),
             "the table: every form, the scene, the top as 'diverges', no nan or inf");
    free(o);
    GV_CHECK(run("--help") == 0, "--help: exit 0");
    o = gv_test_slurp(out_path);
    const char *flags[] = {"--z-min", "--z-max", "--n", "--terms", "--scene", "--set", "--tol",
                           "--json",  "-o",      "--summary", "--plot", "-h, --help"};
    int all = o != NULL;
    for (size_t i = 0; o && i < sizeof flags / sizeof flags[0]; i++) all &= !!strstr(o, flags[i]);
    GV_CHECK(all, "--help documents every flag");
    free(o);
    int st;
    cJSON *j = run_json("--terms 3 --n 31 --json", &st);
    GV_CHECK(st == 0 && cJSON_GetArraySize(cJSON_GetObjectItem(j, "forms")) == 7 &&
                 cJSON_GetArraySize(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "table"), "z")) == 31,
             "--terms 3 --n 31: 7 forms on 31 points");
    cJSON_Delete(j);
    test_cli_json();
    test_cli_csv();
    test_cli_bad();
    test_cli_scene();
    test_cli_plot();
}

int main(int argc, char **argv)
{
    gv_init();
    if (argc != 2 && argc != 4) {
        fprintf(stderr, "usage: test_asymptotics SOURCE_DIR [HAFF SCRATCH_DIR]\n");
        return 2;
    }
    read_reference(argv[1]);
    if (argc == 4) {
        haff = argv[2];
        dir = argv[3];
        test_cli();
        return gv_test_summary("test_asymptotics (cli)");
    }
    test_reference();
    test_large_series();
    test_small_series();
    test_paper_T();
    return gv_test_summary("test_asymptotics");
}
