/* gv_test.c: the test harness (see gv_test.h). */
#define _POSIX_C_SOURCE 200809L
#include "gv_test.h"

#include <cjson/cJSON.h>

#include "gv_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

static int n_pass, n_fail;

int gv_test_check(int ok, const char *file, int line, const char *expr, const char *what)
{
    if (ok) {
        n_pass++;
    } else {
        n_fail++;
        fprintf(stderr, "FAIL %s:%d: %s  [%s]\n", file, line, what, expr);
    }
    return ok;
}

int gv_check_close_at(double got, double want, double rtol, double atol, const char *file, int line,
                      const char *what)
{
    double err = fabs(got - want);
    int ok = isfinite(got) && err <= atol + rtol * fabs(want);
    if (ok) {
        n_pass++;
    } else {
        n_fail++;
        fprintf(stderr,
                "FAIL %s:%d: %s: got %.17g, want %.17g (|diff| %.3g, rel %.3g; rtol %.3g, "
                "atol %.3g)\n",
                file, line, what, got, want, err, want != 0 ? err / fabs(want) : err, rtol, atol);
    }
    return ok;
}

int gv_test_summary(const char *name)
{
    if (n_pass + n_fail == 0) {
        fprintf(stderr, "%s: no checks were run\n", name);
        return 1;
    }
    printf("%s: %d passed, %d failed\n", name, n_pass, n_fail);
    return n_fail ? 1 : 0;
}

int gv_test_run(const char *cmd, const char *out_path, const char *err_path)
{
    size_t len = strlen(cmd) + 2 * 4096 + 32;
    char *full = malloc(len);
    if (!full) return -1;
    snprintf(full, len, "%s >%s 2>%s </dev/null", cmd, out_path ? out_path : "/dev/null",
             err_path ? err_path : "/dev/null");
    int st = system(full);
    free(full);
    if (st == -1 || !WIFEXITED(st)) return -1;
    return WEXITSTATUS(st);
}

char *gv_test_slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, len = 0;
    char *buf = malloc(cap);
    while (buf) {
        if (len + 1 >= cap) {
            char *nb = realloc(buf, cap *= 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
        }
        size_t got = fread(buf + len, 1, cap - 1 - len, f);
        if (got == 0) break;
        len += got;
    }
    fclose(f);
    if (buf) buf[len] = '\0';
    return buf;
}

char *gv_test_data_lines(const char *path)
{
    char *s = gv_test_slurp(path);
    if (!s) return NULL;
    char *out = malloc(strlen(s) + 1), *o = out;
    if (!out) {
        free(s);
        return NULL;
    }
    for (char *line = s; *line;) {
        char *nl = strchr(line, '\n');
        size_t len = nl ? (size_t)(nl - line) + 1 : strlen(line);
        if (line[0] != '#') {
            memcpy(o, line, len);
            o += len;
        }
        line += len;
    }
    *o = '\0';
    free(s);
    return out;
}

int gv_test_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

int gv_test_file_has(const char *path, const char *needle)
{
    char *s = gv_test_slurp(path);
    int ok = s && strstr(s, needle) != NULL;
    if (!ok) fprintf(stderr, "  %s was: %s\n", path, s ? s : "(unreadable)");
    free(s);
    return ok;
}

/* Command `name`'s -h (k = 0) or --help (k = 1). */
static void check_help(const char *bin, const char *prog, const char *name, int k,
                       const char *out_path, const char *err_path)
{
    char cmd[4400], usage[160], what[4800];
    snprintf(cmd, sizeof cmd, "%s %s %s", bin, name, k ? "--help" : "-h");
    snprintf(usage, sizeof usage, "usage: %s %s", prog, name);
    int st = gv_test_run(cmd, out_path, err_path);
    char *err = gv_test_slurp(err_path);
    snprintf(what, sizeof what, "'%s %s %s': exit 0, '%s' on stdout, nothing on stderr", prog,
             name, k ? "--help" : "-h", usage);
    GV_CHECK(st == 0 && gv_test_file_has(out_path, usage) && err && !err[0], what);
    free(err);
}

int gv_test_every_help(const char *bin, const char *prog, const char *out_path,
                       const char *err_path)
{
    char cmd[4200], what[256];
    snprintf(cmd, sizeof cmd, "%s --help", bin);
    snprintf(what, sizeof what, "%s --help exits 0", prog);
    GV_CHECK(gv_test_run(cmd, out_path, err_path) == 0, what);
    char *u = gv_test_slurp(out_path);
    int ncmd = 0;
    size_t np = strlen(prog);
    for (char *line = u ? strtok(u, "\n") : NULL; line; line = strtok(NULL, "\n")) {
        char name[64];
        if (!strncmp(line, "usage:", 6)) line += 6;
        line += strspn(line, " ");
        if (strncmp(line, prog, np) || line[np] != ' ' || sscanf(line + np, "%63s", name) != 1)
            continue;
        if (name[0] == '-') continue; /* PROG --version, PROG --help | ... */
        ncmd++;
        for (int k = 0; k < 2; k++) check_help(bin, prog, name, k, out_path, err_path);
    }
    free(u);
    return ncmd;
}

double gv_test_uniform(uint64_t *state)
{
    *state = *state * 6364136223846793005ull + 1442695040888963407ull;
    return ((double)(*state >> 11) + 0.5) / 9007199254740992.0;
}

double gv_test_gauss(uint64_t *state)
{
    double u1 = gv_test_uniform(state), u2 = gv_test_uniform(state);
    return sqrt(-2 * log(u1)) * cos(2 * 3.14159265358979323846 * u2);
}

struct cJSON *gv_test_json_file(const char *path)
{
    char *o = gv_test_slurp(path);
    cJSON *j = o ? cJSON_Parse(o) : NULL;
    free(o);
    return j;
}

double gv_test_num(const cJSON *j, const char *k)
{
    const cJSON *v = cJSON_GetObjectItem(j, k);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

int gv_test_md_reseal(const char *dir)
{
    static const char *const names[3] = {"fields.csv", "fields_plate.csv", "summary.csv"};
    char path[4300];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    cJSON *j = gv_test_json_file(path);
    cJSON *files = j ? cJSON_GetObjectItem(cJSON_GetObjectItem(j, "identity"), "files") : NULL;
    int bad = !files;
    for (int k = 0; k < 3 && !bad; k++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        char *t = gv_test_slurp(path), d[32];
        if (!t) continue;
        gv_digest_text(gv_fnv1a64(t, strlen(t), GV_FNV1A64_INIT), d);
        free(t);
        cJSON_DeleteItemFromObject(files, names[k]);
        bad = !cJSON_AddStringToObject(files, names[k], d);
    }
    char *text = bad ? NULL : cJSON_Print(j);
    cJSON_Delete(j);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    FILE *f = text ? fopen(path, "w") : NULL;
    bad = !f || fprintf(f, "%s\n", text) < 0;
    if (f) bad |= fclose(f) != 0;
    free(text);
    return bad ? -1 : 0;
}

int gv_test_fresh_dir(const char *dir, char *out_path, char *err_path, size_t n)
{
    char cmd[8400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", dir, dir);
    if (gv_test_run(cmd, NULL, NULL) != 0) return -1;
    if (out_path) snprintf(out_path, n, "%s/stdout.txt", dir);
    if (err_path) snprintf(err_path, n, "%s/stderr.txt", dir);
    return 0;
}
