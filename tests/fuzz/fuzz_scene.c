/* fuzz_scene.c: libFuzzer target for everything a scene file or a command-line option goes
 * through before any work: the scene parser (gv_scene_load_text, strict values, warnings),
 * key=value settings (gv_scene_set_kv, the path of --set and --key value), md's parameter
 * validation (md_params_from_scene) and haff's derivation of the bed and every closure's setup
 * (haff_model_from_scene, closure setup). The input is split at its first NUL byte: the part
 * before is a scene text, the lines after are key=value settings. Any crash, leak or undefined
 * behaviour (AddressSanitizer, UBSan) is a finding; rejected inputs are fine.
 *
 * Build (clang): cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DGV_FUZZ=ON
 * Run:           build-fuzz/bin/fuzz_scene tests/fuzz/corpus -max_total_time=600
 */
#include "gv_error.h"
#include "gv_keys.h"
#include "gv_scene.h"
#include "gv_util.h"
#include "haff_closure.h"
#include "haff_model.h"
#include "md.h"

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

/* Process-wide settings once (GSL's handler off: the library checks statuses). */
int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    gv_init();
    return 0;
}

/* Read every key back through the typed getters, as the programs do. */
static void read_all(gv_scene *sc)
{
    for (size_t i = 0; i < gv_scene_size(sc); i++) {
        const gv_key *k = gv_scene_key(sc, i);
        if (k->type == GV_KEY_REAL)
            (void)gv_scene_real(sc, k->name);
        else if (k->type == GV_KEY_INT)
            (void)gv_scene_int(sc, k->name);
        else
            (void)gv_scene_str(sc, k->name);
        (void)gv_scene_is_unused(sc, i);
    }
    (void)gv_scene_warnings(sc);
}

/* Each closure's setup on the model the scene describes (no solve). */
static void setup_closures(const gv_scene *sc)
{
    for (size_t i = 0; i < haff_closure_count(); i++) {
        const haff_closure *cl = haff_closure_at(i);
        haff_model m;
        if (haff_model_from_scene(sc, cl->needs, &m) != GV_OK) continue;
        void *par = calloc(1, cl->par_size);
        if (!par) continue;
        if (cl->setup(&m, par) == GV_OK && m.x > 0) {
            /* the mesh of the first level, and the guess on it */
            double mesh[9], Y[HAFF_BVP_MAXVAR];
            cl->mesh(par, 9, mesh);
            for (int j = 0; j < 9; j++) cl->guess(par, mesh[j], Y);
        }
        free(par);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > (1u << 16)) return 0;
    char *buf = malloc(size + 1);
    if (!buf) return 0;
    memcpy(buf, data, size);
    buf[size] = '\0';
    gv_scene *sc = haff_scene_alloc();
    if (!sc) {
        free(buf);
        return 0;
    }
    size_t first = strlen(buf);
    (void)gv_scene_load_text(sc, buf, "fuzz");
    if (first < size) { /* the settings after the NUL, one key=value per line */
        char *p = buf + first + 1;
        while (p < buf + size) {
            char *nl = memchr(p, '\n', (size_t)(buf + size - p));
            if (nl) *nl = '\0';
            (void)gv_scene_set_kv(sc, p, "fuzz --set");
            p += strlen(p) + 1;
        }
    }
    read_all(sc);
    md_params mp;
    (void)md_params_from_scene(sc, &mp);
    setup_closures(sc);
    gv_scene_free(sc);
    free(buf);
    return 0;
}
