/* Consistent, outward face orientation of a triangle mesh: the winding that
 * the orientation-preserving check of maps between surfaces relies on
 * (orientation.h). Scans and converted files often mix windings, so the
 * file's own order cannot be trusted. */
#ifndef MSC_MESH_ORIENT_H
#define MSC_MESH_ORIENT_H

#include "error.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Consistent winding: tri_out (nf*3 ints) gets the mesh's triangles, some
 * reversed (vertex order (a,b,c) -> (a,c,b)), so that every manifold edge
 * (shared by exactly two triangles) is traversed in opposite directions by
 * its two triangles. Propagated by breadth-first search over faces across
 * manifold edges, from the lowest-index face of each connected component
 * (components are connected through manifold edges only); edges shared by
 * more than two faces (non-manifold) are not crossed. Triangles with a
 * repeated vertex take part in no adjacency: each is a component of its own
 * and is left as it is.
 *
 * Then, per component, outward: if the signed volume (sum over its
 * triangles of det[p0 p1 p2]/6, taken relative to the component's centroid,
 * so holes in open scans do not bias it much) is negative, reverse every
 * triangle of the component. A volume that is zero up to rounding (a flat
 * sheet, a lone triangle) has no outside: the component keeps the winding of
 * its lowest-index face.
 *
 * *orientable = 1 if no conflict was found, 0 if some manifold edge could not
 * be made consistent (a Moebius strip, a Klein bottle); tri_out is still
 * filled (best effort: the breadth-first winding) then. orientable may be
 * NULL. Faces keep their index; only the order of vertices inside a face
 * changes. tri_out may be m->tri (in place). Deterministic.
 * O(nf log nf) time, O(nf) memory (independent of nv).
 *
 * Fails with MSC_EINPUT (NULL or empty mesh, NULL tri_out, vertex index out
 * of range) or MSC_ENOMEM; tri_out is untouched then. */
int msc_mesh_orient(const msc_mesh *m, int *tri_out, int *orientable, msc_err *err);

#ifdef __cplusplus
}
#endif

#endif
