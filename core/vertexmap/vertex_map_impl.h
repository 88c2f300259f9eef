/* msc_vertex_map with its extension's effort as parameters, for callers
 * inside libmsc that need a quick map rather than the closest one (the
 * fold judge, fold_judge.h). */
#ifndef MSC_VERTEX_MAP_IMPL_H
#define MSC_VERTEX_MAP_IMPL_H

#include "mesh/mesh_adjacency.h"
#include "msc/vertex_map.h"

/* msc_vertex_map with up to anchors (1..MSC_VMAP_ANCHORS) nearest samples
 * per vertex and descents from the images of its starts (>= 1) nearest
 * samples, on the shapes' vertex graphs ga and gb (msc_adjacency_build of
 * ma and mb; ga is used only with spectra), which a caller mapping the same
 * shapes many times builds once; msc_vertex_map is MSC_VMAP_ANCHORS and 3,
 * on graphs of its own. */
int msc_vertex_map_with(const msc_mesh *ma, const msc_profile *pa,
                        const msc_adjacency *ga, const msc_mesh *mb,
                        const msc_profile *pb, const msc_adjacency *gb,
                        const int *dense, const msc_spectrum *sa,
                        const msc_spectrum *sb, int anchors, int starts,
                        int nthreads, int *out, msc_err *err);

#endif
