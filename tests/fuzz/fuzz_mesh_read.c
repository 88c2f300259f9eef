/* libFuzzer harness for msc_mesh_read, OpenMesh included: any input, read as
 * every format, must come back as a valid mesh or an input error, quickly
 * and without a memory error; MSC_EINTERNAL (the C guards and OpenMesh read
 * the data differently) counts as a crash. The fuzzer process is the
 * containment mscd gets from its meshcheck child: a hang is a libFuzzer
 * timeout, a runaway allocation its -rss_limit_mb. Built by `make fuzz`
 * (build/fuzz/fuzz_mesh_read, linked with clang++ and -lOpenMeshCore);
 * seeds in tests/fuzz/corpus/fuzz_mesh_read. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "msc/mesh.h"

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
                                         MSC_FORMAT_OBJ, MSC_FORMAT_STL};
    msc_read_options opt = {.max_vertices = 100000, .keep_largest_component = (int)(size & 1)};
    for (size_t i = 0; i < sizeof formats / sizeof formats[0]; i++) {
        msc_mesh m;
        msc_err err = {0};
        int rc = msc_mesh_read(data, size, formats[i], &opt, &m, &err);
        if (rc == MSC_EINTERNAL || (rc == MSC_OK && !mesh_is_valid(&m)))
            abort();
        msc_mesh_free(&m);
    }
    return 0;
}
