/* The read plan: the bytes OpenMesh is shown and the faces it must hand back,
 * as the guards found them. */
#include "meshio/mesh_read.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

void msc__plan_init(msc_read_plan *plan, msc_format fmt)
{
    memset(plan, 0, sizeof *plan);
    plan->fmt = fmt;
    plan->hash = MSC_HASH_SEED;
}

void msc__plan_free(msc_read_plan *plan)
{
    free(plan->seg);
    free(plan->text);
    msc__plan_init(plan, MSC_FORMAT_AUTO);
}

int msc__plan_segment(msc_read_plan *plan, const char *p, size_t n, msc_err *err)
{
    if (n == 0)
        return MSC_OK;
    if (plan->nseg == plan->segcap) {
        int cap = plan->segcap ? 2 * plan->segcap : 4;
        msc_span *seg = realloc(plan->seg, (size_t)cap * sizeof *seg);
        if (!seg)
            return msc_fail(err, MSC_ENOMEM, "out of memory planning the mesh read");
        plan->seg = seg;
        plan->segcap = cap;
    }
    plan->seg[plan->nseg].p = p;
    plan->seg[plan->nseg].n = n;
    plan->nseg++;
    return MSC_OK;
}

void msc__plan_face(msc_read_plan *plan, long k, const long *idx)
{
    plan->npoly++;
    if (k > 2)
        plan->ntri += k - 2;
    plan->hash = msc__hash_step(plan->hash, k);
    for (long i = 0; i < k; i++)
        plan->hash = msc__hash_step(plan->hash, idx[i]);
}

int msc__plan_finish(msc_read_plan *plan, msc_err *err)
{
    if (plan->ntri > INT_MAX / 3)
        return msc_fail(err, MSC_ELIMIT, "the faces make %ld triangles; at most %d are "
                        "supported", plan->ntri, INT_MAX / 3);
    return MSC_OK;
}

int msc__check_face_size(long long k, long face, msc_err *err)
{
    if (k < 0)
        return msc_fail(err, MSC_EINPUT, "face %ld has a negative vertex count (%lld)", face, k);
    if (k > MSC_MAX_POLYGON)
        return msc_fail(err, MSC_EINPUT, "face %ld has %lld vertices; a face may have at most "
                        "%d (split large polygons)", face, k, MSC_MAX_POLYGON);
    return MSC_OK;
}
