/* fuzz_sweep.c: libFuzzer target for sweep files (md/sweep/md_sweep.c): the input is written to a
 * file and parsed and validated by md_sweep_load, which expands the axes and the [points]
 * table, builds and validates every point's scene and checks its output directory (one that
 * does not exist, so nothing is written); then freed. The input size is capped so that a
 * product of long axes stays small (md_sweep_load itself caps the points at 1e6). */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "md_sweep.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 4096) return 0;
    char path[] = "/tmp/fuzz_sweep.XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0) return 0;
    FILE *f = fdopen(fd, "wb");
    if (!f) {
        close(fd);
        unlink(path);
        return 0;
    }
    fwrite(data, 1, size, f);
    fclose(f);
    md_sweep sw;
    if (md_sweep_load(&sw, path, "/nonexistent-fuzz-dir/out") == 0)
        md_sweep_free(&sw);
    unlink(path);
    return 0;
}
