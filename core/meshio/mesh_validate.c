/* Mesh validation: what later stages need of a triangle mesh, with messages
 * that say what is wrong and what to do. */
#include "meshio/mesh_read.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int msc__fail_no_vertices(msc_err *err)
{
    return msc_fail(err, MSC_EINPUT, "no vertices: the file has no vertices; correspondence "
                    "needs a triangle mesh");
}

int msc__fail_no_faces(msc_err *err, long nv)
{
    return msc_fail(err, MSC_EINPUT, "no faces: the file has %ld vertices but no faces; "
                    "correspondence needs a triangle mesh", nv);
}

int msc__fail_too_many_vertices(msc_err *err, long nv, int max_vertices)
{
    return msc_fail(err, MSC_ELIMIT, "%ld vertices exceeds the limit of %d (--max-vertices)",
                    nv, max_vertices);
}

int msc__fail_bad_index(msc_err *err, long face, long long idx, long nv)
{
    return msc_fail(err, MSC_EINPUT, "face %ld refers to vertex %lld but the file has %ld "
                    "vertices", face, idx, nv);
}

int msc__max_vertices(const msc_read_options *opt)
{
    return opt && opt->max_vertices ? opt->max_vertices : MSC_DEFAULT_MAX_VERTICES;
}

/* Keeps the triangles of component `keep` (vertex ids unchanged). */
static void keep_component(msc_mesh *m, const int *comp, int keep)
{
    int k = 0;
    for (int f = 0; f < m->nf; f++) {
        if (comp[m->tri[3 * f]] != keep)
            continue;
        memmove(&m->tri[3 * k], &m->tri[3 * f], 3 * sizeof *m->tri);
        k++;
    }
    m->nf = k;
}

static int check_components(msc_mesh *m, const msc_read_options *opt, msc_err *err)
{
    int *comp = malloc((size_t)m->nv * sizeof *comp);
    if (!comp)
        return msc_fail(err, MSC_ENOMEM, "out of memory checking connectivity");
    int nc = msc_mesh_components(m, comp);
    int *size = nc > 1 ? calloc((size_t)nc, sizeof *size) : NULL;
    if (nc < 0 || (nc > 1 && !size)) {
        free(comp);
        return msc_fail(err, MSC_ENOMEM, "out of memory checking connectivity");
    }
    int rc = MSC_OK;
    if (nc > 1) {
        int largest = 0;
        for (int f = 0; f < m->nf; f++)
            size[comp[m->tri[3 * f]]]++;
        for (int c = 1; c < nc; c++)
            if (size[c] > size[largest])
                largest = c;
        if (opt && opt->keep_largest_component)
            keep_component(m, comp, largest);
        else
            rc = msc_fail(err, MSC_EINPUT, "%d connected components (largest has %d%% of the "
                          "triangles); correspondence needs one connected surface: repair the "
                          "mesh or keep only the largest component", nc,
                          (int)(100LL * size[largest] / m->nf));
    }
    free(size);
    free(comp);
    return rc;
}

int msc_mesh_validate(msc_mesh *m, const msc_read_options *opt, msc_err *err)
{
    int max_vertices = msc__max_vertices(opt);
    if (max_vertices < 0)
        return msc_fail(err, MSC_EINPUT, "max_vertices must be positive (got %d)", max_vertices);
    if (m->nv <= 0)
        return msc__fail_no_vertices(err);
    if (m->nv > max_vertices)
        return msc__fail_too_many_vertices(err, m->nv, max_vertices);
    if (m->nf <= 0)
        return msc__fail_no_faces(err, m->nv);
    if (!m->xyz || !m->tri)
        return msc_fail(err, MSC_EINPUT, "the mesh has %d vertices and %d triangles but no "
                        "arrays for them", m->nv, m->nf);
    for (int v = 0; v < m->nv; v++)
        for (int a = 0; a < 3; a++)
            if (!isfinite(m->xyz[3 * v + a]))
                return msc_fail(err, MSC_EINPUT, "vertex %d has a non-finite coordinate (%g); "
                                "coordinates must be finite numbers", v, m->xyz[3 * v + a]);
    for (int f = 0; f < m->nf; f++)
        for (int a = 0; a < 3; a++)
            if (m->tri[3 * f + a] < 0 || m->tri[3 * f + a] >= m->nv)
                return msc__fail_bad_index(err, f, m->tri[3 * f + a], m->nv);
    return check_components(m, opt, err);
}
