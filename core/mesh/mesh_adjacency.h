/* The vertex graph of a triangle mesh as compressed rows: the walks of
 * vertex-map placement and refinement (core/vertexmap/vertex_map.c, core/vertexmap/zoomout.c)
 * step from a vertex to its edge neighbours. */
#ifndef MSC_MESH_ADJACENCY_H
#define MSC_MESH_ADJACENCY_H

#include "msc/error.h"
#include "msc/mesh.h"

typedef struct msc_adjacency {
    int nv;
    int *start; /* nv + 1: the neighbours of v are nbr[start[v] .. start[v+1]) */
    int *nbr;   /* sorted and distinct per vertex */
} msc_adjacency;

/* MSC_ENOMEM or MSC_OK; g is owned by the caller (msc_adjacency_free). */
int msc_adjacency_build(const msc_mesh *m, msc_adjacency *g, msc_err *err);
void msc_adjacency_free(msc_adjacency *g);

#endif
