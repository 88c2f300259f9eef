/* Per-vertex maps: a sample correspondence between two shapes extended to
 * every vertex (the paper's Fig. 9 shows such full maps, interpolated from
 * the N-hat sample pairs), in two steps.
 *
 * 1. Geodesic-coordinate extension: a vertex v of shape a is described by
 *    its geodesic distances to its MSC_VMAP_ANCHORS nearest samples; its
 *    image is the vertex of b whose distances to the images of those
 *    samples match best (weighted L1, nearer anchors weigh more), found by
 *    descent over b's vertex graph from the images of v's three nearest
 *    samples. Distances to anchors that surround v fix it on either side of
 *    them, so a correct sample map is not turned into a mirrored one. Its
 *    error is about that of the sample map (which maps samples to samples,
 *    so it cannot be finer than their spacing).
 * 2. ZoomOut refinement (core/vertexmap/zoomout.h) in the first msc_vmap_basis
 *    Laplace-Beltrami eigenfunctions of each shape: not tied to the
 *    samples, it takes the error well below the samples' spacing
 *    (docs/results.md). It walks the vertex graph, so it
 *    keeps the extension's side as well. */
#ifndef MSC_VERTEX_MAP_H
#define MSC_VERTEX_MAP_H

#include "error.h"
#include "mesh.h"
#include "profile.h"
#include "spectrum.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MSC_VMAP_ANCHORS 32
/* Eigenfunctions per shape for the ZoomOut refinement (msc_vmap_basis):
 * by default as many as the cost of a first map of two 20K-vertex shapes
 * with 60 allows, MSC_VMAP_BUDGET / nv, but at least MSC_VMAP_SPECTRUM and
 * at most MSC_VMAP_SPECTRUM_AUTO_MAX. A larger basis gives closer maps; a
 * spectrum's cost grows faster than its size (two at once more: their
 * Lanczos bases no longer fit the cache together) but slower than nv times
 * it, so a smaller shape can have a larger basis for about the same time,
 * up to the cap (docs/results.md, "Behind the constants"). mscd --vertex-basis K fixes the size instead. */
#define MSC_VMAP_SPECTRUM 60
#define MSC_VMAP_SPECTRUM_AUTO_MAX 160
#define MSC_VMAP_BUDGET (MSC_VMAP_SPECTRUM * 20000)
/* The sizes a basis may have: ZoomOut starts from 10 eigenfunctions; 300
 * keeps a 20K-vertex shape's spectrum under 50 MB. */
#define MSC_VMAP_SPECTRUM_MIN 10
#define MSC_VMAP_SPECTRUM_MAX 300

/* The eigenfunctions a shape of nv vertices gets: fixed if it is > 0 (mscd
 * --vertex-basis K), else MSC_VMAP_BUDGET / nv within MSC_VMAP_SPECTRUM ..
 * MSC_VMAP_SPECTRUM_AUTO_MAX (160 up to 7.5K vertices, 120 at 10K, 96 at
 * 12.5K, 60 from 20K). */
int msc_vmap_basis(int fixed, int nv);

/* ma, mb: the meshes; pa, pb: their profiles computed with keep_fields (the
 * sample distance fields, pa->n_samples x ma->nv). dense: pa->n_samples
 * ints, a bijection, sample i of a -> sample dense[i] of b. sa, sb: the
 * meshes' spectra (msc_spectrum_compute, msc_vmap_basis eigenfunctions;
 * the refinement uses the first of each as many as the smaller has), or
 * both NULL for the extension alone (then a sample
 * vertex maps exactly to its sample's image). out: ma->nv ints, vertex v
 * of a -> vertex out[v] of b, both in file order; a vertex no triangle
 * uses maps to the image of sample 0. O(nv_a * (anchors + descent steps *
 * degree * anchors)) after an O(nf_b) adjacency pass, plus O(nv k^2) per
 * ZoomOut step; runs on nthreads (>= 1) threads, the result is the same
 * for any number. */
int msc_vertex_map(const msc_mesh *ma, const msc_profile *pa,
                   const msc_mesh *mb, const msc_profile *pb, const int *dense,
                   const msc_spectrum *sa, const msc_spectrum *sb,
                   int nthreads, int *out, msc_err *err);

#ifdef __cplusplus
}
#endif

#endif
