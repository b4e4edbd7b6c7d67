/* fuzz_mdrun.c: libFuzzer target for the reader of md outputs (common/gv_mdrun.c): the
 * input, split at its first NUL byte, becomes fields.csv and summary.json of a run directory,
 * which gv_mdrun_read parses (refusing what is malformed) and gv_mdrun_apply_scene applies to
 * a scene over the whole schema. */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gv_keys.h"
#include "gv_mdrun.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void put(const char *dir, const char *name, const uint8_t *p, size_t n)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (f) {
        fwrite(p, 1, n, f);
        fclose(f);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 1 << 16) return 0;
    char dir[] = "/tmp/fuzz_mdrun.XXXXXX";
    if (!mkdtemp(dir)) return 0;
    const uint8_t *nul = memchr(data, 0, size);
    size_t n1 = nul ? (size_t)(nul - data) : size;
    put(dir, "fields.csv", data, n1);
    put(dir, "summary.json", nul ? nul + 1 : data, nul ? size - n1 - 1 : 0);
    gv_mdrun r;
    if (gv_mdrun_read(dir, &r) == 0) {
        gv_scene *sc = gv_scene_alloc_all();
        if (sc) {
            gv_mdrun_apply_scene(&r, sc);
            gv_scene_free(sc);
        }
        gv_mdrun_free(&r);
    }
    char path[512];
    snprintf(path, sizeof path, "%s/fields.csv", dir);
    unlink(path);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    unlink(path);
    rmdir(dir);
    return 0;
}
