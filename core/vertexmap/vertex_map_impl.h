/* msc_vertex_map with its extension's effort as parameters, for callers
 * inside libmsc that need a quick map rather than the closest one (the
 * fold judge, fold_judge.h). */
#ifndef MSC_VERTEX_MAP_IMPL_H
#define MSC_VERTEX_MAP_IMPL_H

#include "msc/vertex_map.h"

/* msc_vertex_map with up to anchors (1..MSC_VMAP_ANCHORS) nearest samples
 * per vertex and descents from the images of its starts (>= 1) nearest
 * samples; msc_vertex_map is MSC_VMAP_ANCHORS and 3. */
int msc_vertex_map_with(const msc_mesh *ma, const msc_profile *pa,
                        const msc_mesh *mb, const msc_profile *pb,
                        const int *dense, const msc_spectrum *sa,
                        const msc_spectrum *sb, int anchors, int starts,
                        int nthreads, int *out, msc_err *err);

#endif
