/* libFuzzer harness for msc_mesh_read: any input, read as every format, must
 * come back as a valid mesh or an input error, quickly and without a memory
 * error; MSC_EINTERNAL (the C guards and OpenMesh read the data differently)
 * counts as a crash. Not built by the Makefile. From the repository root:
 *
 *   clang++ -g -O1 -fsanitize=fuzzer,address -std=c++17 -Icore \
 *       -c core/mesh_read.cpp -o /tmp/mesh_read.o
 *   clang -g -O1 -fsanitize=fuzzer,address -std=c11 -D_GNU_SOURCE -Icore \
 *       tests/fuzz_mesh_read.c core/mesh.c core/mesh_plan.c core/mesh_validate.c \
 *       core/ply_header.c core/ply_scan.c core/off_scan.c core/obj_scan.c \
 *       core/text_scan.c core/error.c /tmp/mesh_read.o \
 *       -lOpenMeshCore -lstdc++ -lm -o /tmp/fuzz_mesh_read
 *   mkdir -p /tmp/fuzz_corpus && /tmp/fuzz_mesh_read -max_total_time=60 \
 *       -timeout=5 -rss_limit_mb=2048 /tmp/fuzz_corpus
 *
 * Seed the corpus with a few small PLY (ascii and binary), OFF and OBJ files. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "mesh.h"

static int mesh_is_valid(const msc_mesh *m)
{
    if (m->nv <= 0 || m->nf <= 0 || !m->xyz || !m->tri)
        return 0;
    for (int i = 0; i < 3 * m->nv; i++)
        if (!isfinite(m->xyz[i]))
            return 0;
    for (int i = 0; i < 3 * m->nf; i++)
        if (m->tri[i] < 0 || m->tri[i] >= m->nv)
            return 0;
    return 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const msc_format formats[] = {MSC_FORMAT_AUTO, MSC_FORMAT_PLY, MSC_FORMAT_OFF,
                                         MSC_FORMAT_OBJ};
    msc_read_options opt = {.max_vertices = 100000, .keep_largest_component = (int)(size & 1)};
    for (int i = 0; i < 4; i++) {
        msc_mesh m;
        msc_err err = {0};
        int rc = msc_mesh_read(data, size, formats[i], &opt, &m, &err);
        if (rc == MSC_EINTERNAL || (rc == MSC_OK && !mesh_is_valid(&m)))
            abort();
        msc_mesh_free(&m);
    }
    return 0;
}
