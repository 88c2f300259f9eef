/* Per-vertex maps: a sample correspondence between two shapes extended to
 * every vertex (the paper's Fig. 9 shows such full maps, interpolated from
 * the N-hat sample pairs).
 *
 * Geodesic-coordinate extension: a vertex v of shape a is described by its
 * geodesic distances to its MSC_VMAP_ANCHORS nearest samples; its image is
 * the vertex of b whose distances to the images of those samples match best
 * (weighted L1, nearer anchors weigh more), found by descent over b's
 * vertex graph from the images of v's three nearest samples. Distances to
 * anchors that surround v fix it on either side of them, so a correct
 * sample map is not turned into a mirrored one. */
#ifndef MSC_VERTEX_MAP_H
#define MSC_VERTEX_MAP_H

#include "error.h"
#include "mesh.h"
#include "profile.h"

#define MSC_VMAP_ANCHORS 32
/* Landmarks added between the samples for the second pass. */
#define MSC_VMAP_EXTRA 50

/* ma, mb: the meshes; pa, pb: their profiles computed with keep_fields (the
 * sample distance fields, pa->n_samples x ma->nv). dense: pa->n_samples
 * ints, a bijection, sample i of a -> sample dense[i] of b. out: ma->nv
 * ints, vertex v of a -> vertex out[v] of b, both in file order. A sample
 * vertex maps exactly to its sample's image; a vertex no triangle uses maps
 * to the image of sample 0. O(nv_a * (anchors + descent steps * degree *
 * anchors)) after an O(nf_b) adjacency pass, plus 2 * MSC_VMAP_EXTRA
 * fast-marching sources; the placements run on nthreads (>= 1) threads,
 * the result is the same for any number. */
int msc_vertex_map(const msc_mesh *ma, const msc_profile *pa,
                   const msc_mesh *mb, const msc_profile *pb, const int *dense,
                   int nthreads, int *out, msc_err *err);

#endif
