/* ZoomOut [Melzi, Ren, Rodola, Sharma, Wonka & Ovsjanikov, "ZoomOut:
 * spectral upsampling for efficient shape correspondence", SIGGRAPH Asia
 * 2019]: a vertex map a -> b refined by alternating between the functional
 * map it induces in the first k Laplace-Beltrami eigenfunctions and the
 * vertex map that functional map induces, k growing from MSC_ZOOMOUT_K0 to
 * the smaller spectrum's size in steps of MSC_ZOOMOUT_STEP, or of a tenth
 * of k once that is more: a step costs O(nv k^2), and the map changes
 * little between close sizes of a large basis (measurements: docs/results.md, "Behind the constants").
 * The descent compares embeddings in single precision (half the memory
 * traffic of its random reads; C itself is summed in double).
 *
 * With T the map and Phi the eigenfunctions (msc/spectrum.h), step k is
 *   C = Phi_a[:, :k]^T M_a Phi_b[T, :k]       (k x k, b's coefficients to a's)
 *   T(v) = argmin_u || Phi_b[u, :k] C^T - Phi_a[v, :k] ||
 * The argmin is a descent over b's vertex graph from T(v) instead of the
 * paper's global nearest neighbour: it costs O(degree k) per step instead of
 * O(nv_b k), and a map cannot jump to the mirror image of where it was, so a
 * correct map is never turned into a mirrored one (eigenfunctions of a
 * near-symmetric body are near-symmetric, and a global search can). */
#ifndef MSC_ZOOMOUT_H
#define MSC_ZOOMOUT_H

#include "mesh/mesh_adjacency.h"
#include "msc/error.h"
#include "msc/spectrum.h"
#include "msc/vertex_map.h"

#define MSC_ZOOMOUT_K0 MSC_VMAP_SPECTRUM_MIN
#define MSC_ZOOMOUT_STEP 2

/* sa, sb: the spectra of a and b, each of size >= MSC_ZOOMOUT_K0; the
 * first min(sa->k, sb->k) eigenfunctions of each are used (eigenfunctions
 * are ordered by eigenvalue, so these are the smaller's basis and the
 * larger's same-frequency part); ga, gb: their vertex graphs. map: sa->nv
 * entries, vertex v of a -> map[v] of b, refined in place; vertices of a
 * that no triangle uses keep their entry. nthreads
 * >= 1; the result is the same for any number. */
int msc_zoomout(const msc_spectrum *sa, const msc_spectrum *sb,
                const msc_adjacency *ga, const msc_adjacency *gb, int nthreads,
                int *map, msc_err *err);

#endif
