/* Internals of the geodesic solvers: the msc_geodesic object, its mesh
 * topology (built in geodesic.c) and the binary heap both marches use. */
#ifndef MSC_GEODESIC_IMPL_H
#define MSC_GEODESIC_IMPL_H

#include "msc/geodesic.h"

/* Min-heap of vertices keyed by tentative distance, with a position index so
 * that a vertex already queued has its key lowered in place (decrease-key)
 * instead of being queued twice. */
typedef struct geo_heap_entry {
    double key;
    int vert;
} geo_heap_entry;

typedef struct geo_heap {
    int n;
    geo_heap_entry *e; /* nv, heap order */
    int *pos;          /* nv: index of vertex v in e, -1 if not queued */
} geo_heap;

typedef struct geo_fmm geo_fmm; /* per-wedge data, geodesic_fmm.c */

struct msc_geodesic {
    const msc_mesh *m;
    msc_geodesic_method method;
    int nv, nf;

    /* fast marching only: vertex -> incident triangles (CSR; a triangle is
     * listed once per distinct vertex it has) */
    int *vt_off; /* nv+1 */
    int *vt_tri;
    /* Dijkstra only: vertex -> neighbours along triangle edges (CSR, no
     * duplicates, no self-loops), with Euclidean edge lengths */
    int *ve_off; /* nv+1 */
    int *ve_dst;
    double *ve_len;
    /* fast marching only, nf*3: the triangle across the edge opposite
     * corner k of triangle f, or -1 when that edge is a boundary,
     * non-manifold (not exactly two triangles) or has a repeated vertex */
    int *tri_across;

    /* scratch for one march */
    geo_heap heap;
    unsigned char *done; /* nv: distance final */

    geo_fmm *fmm; /* NULL for Dijkstra */
};

/* Queues v with key, or lowers v's key if it is queued with a larger one. */
void geo_heap_set(geo_heap *h, int v, double key);
/* Removes and returns the vertex of smallest key (ties: smaller vertex id);
 * the heap must not be empty. */
int geo_heap_pop(geo_heap *h);

/* Euclidean distance between vertices a and b of xyz. */
double geo_vdist(const double *xyz, int a, int b);

/* Starts a march: dist = +INFINITY and done = 0 everywhere, an empty heap
 * (O(nv)), then every source at distance 0 in it. Sources are checked by
 * the caller. */
void geo_march_begin(msc_geodesic *g, const int *src, int nsrc, double *dist);

/* Fast marching (geodesic_fmm.c): builds the wedges and unfoldings (after
 * g's fast-marching topology), frees them, and runs one march. */
int geo_fmm_build(msc_geodesic *g, msc_err *err);
void geo_fmm_free(geo_fmm *f);
void geo_fmm_run(msc_geodesic *g, const int *src, int nsrc, double *dist);
/* Obtuse corners of the mesh and how many of them unfolding split (for tests
 * and benchmarks); both 0 for Dijkstra. */
void geo_fmm_stats(const msc_geodesic *g, int *obtuse, int *unfolded);

/* Update of C when X becomes final, from triangle X, Y, C laid out with C at
 * the origin, X at (lx, 0) and Y at (y0, y1), y1 > 0. ic = 1/|XY|, or 0 when
 * the triangle is degenerate and only the edge XC can be used. */
typedef struct geo_wedge {
    int c, y;
    double lx, y0, y1, ic;
} geo_wedge;

/* The in-triangle solve of the march (see geodesic_fmm.c): T(C) from T(X) =
 * tx and T(Y) = ty, or +INFINITY when the front does not reach C from inside
 * the triangle. The march's own is a circular front from a virtual point
 * source; another (K&S's planar front, tests/support/fmm_planar.h) can be
 * set to compare against: NULL sets the march's own back. No effect on
 * Dijkstra. */
typedef double (*geo_update)(const geo_wedge *w, double tx, double ty);
void geo_fmm_set_update(msc_geodesic *g, geo_update u);

/* Dijkstra on edges (geodesic_dijkstra.c). */
void geo_dijkstra_run(msc_geodesic *g, const int *src, int nsrc, double *dist);

#endif
