/* libFuzzer harness for the C guards that walk a mesh buffer before
 * OpenMesh does (core/meshio/ply_scan.c, off_scan.c, obj_scan.c, stl_scan.c
 * and text_scan.c under them): any input, planned as PLY, OFF, OBJ and STL,
 * must give a plan or an input or limit error with a reason. A plan's
 * counts must be sane and every byte it hands OpenMesh readable (each is
 * touched, so ASan sees a segment reaching outside the data). No OpenMesh
 * here: fuzz_mesh_read covers the whole read. */
#include <stdint.h>
#include <stdlib.h>

#include "meshio/mesh_read.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef int (*planner)(const char *, size_t, int, msc_read_plan *, msc_err *);

static void check_plan(const msc_read_plan *p, int max_vertices)
{
    if (p->nv < 0 || p->nv > max_vertices || p->npoly < 0 || p->ntri < 0 ||
        p->ntri > INT32_MAX || p->nseg < 0 || (p->nseg && !p->seg))
        abort();
    volatile unsigned sum = 0;
    for (int i = 0; i < p->nseg; i++)
        for (size_t k = 0; k < p->seg[i].n; k++)
            sum += (unsigned char)p->seg[i].p[k];
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const struct {
        msc_format fmt;
        planner plan;
    } planners[] = {{MSC_FORMAT_PLY, msc__plan_ply},
                    {MSC_FORMAT_OFF, msc__plan_off},
                    {MSC_FORMAT_OBJ, msc__plan_obj},
                    {MSC_FORMAT_STL, msc__plan_stl}};
    /* Small enough that the vertex limit is reached too. */
    int max_vertices = 1000;
    (void)msc__format_sniff((const char *)data, size);
    for (size_t i = 0; i < sizeof planners / sizeof planners[0]; i++) {
        msc_read_plan p;
        msc_err err = {0};
        msc__plan_init(&p, planners[i].fmt);
        int rc = planners[i].plan((const char *)data, size, max_vertices, &p, &err);
        if (rc == MSC_OK)
            check_plan(&p, max_vertices);
        else if ((rc != MSC_EINPUT && rc != MSC_ELIMIT) || !err.msg[0])
            abort();
        msc__plan_free(&p);
    }
    return 0;
}
