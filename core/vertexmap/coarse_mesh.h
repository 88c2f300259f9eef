/* A coarse triangulation of a mesh on a subset of its vertices, for the
 * fold judge (fold_judge.h): whether a map folds is a question about the
 * shape, not about the scan's resolution, and at a fixed number of
 * vertices the judge costs the same on any scan. */
#ifndef MSC_COARSE_MESH_H
#define MSC_COARSE_MESH_H

#include "msc/error.h"
#include "msc/mesh.h"

/* The geodesic Delaunay triangulation of about target seeds of m (m's
 * triangles wound outward, msc_mesh_orient): seeds at least a spacing r
 * apart (r from m's area and target), the first ones keep[0..nkeep) (which
 * must be at least r apart for the count to hold, as farthest-point samples
 * are), then each vertex, in m's order, that no seed is within r of; every
 * vertex belongs to the region of its nearest seed (Dijkstra along edges);
 * each triangle of m whose corners lie in three regions gives the triangle
 * of their seeds, wound as it is, once per three seeds. out: the seeds, in
 * m's order, at their own positions; orig (out->nv ints, malloc'ed, the
 * caller frees it): orig[i] is the vertex of m that out's vertex i is. A
 * seed may be on no triangle (a region touching only one or two others).
 * Deterministic. MSC_EINPUT for a keep entry out of range, MSC_ENOMEM. */
int msc_coarse_mesh(const msc_mesh *m, int target, const int *keep, int nkeep,
                    msc_mesh *out, int **orig, msc_err *err);

#endif
