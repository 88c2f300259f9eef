/* Single-source geodesic distance fields on a triangle mesh.
 *
 * Default: fast marching on triangulated domains [Kimmel & Sethian 1998],
 * with the unfolding step for obtuse triangles. The triangle update models
 * the front as a circle around a virtual point source (exact on flat
 * regions, 6-8x more accurate than the planar quadratic on curved ones, at
 * the same cost; the tests keep the planar update to compare against).
 * Option: Dijkstra on edges (faster, about 5% too long). */
#ifndef MSC_GEODESIC_H
#define MSC_GEODESIC_H

#include "error.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum msc_geodesic_method {
    MSC_GEODESIC_FMM = 0,
    MSC_GEODESIC_DIJKSTRA = 1
} msc_geodesic_method;

/* "fmm" / "dijkstra": a static string. */
const char *msc_geodesic_name(msc_geodesic_method m);
/* "fmm" / "dijkstra" -> method; returns 0 on success, -1 if unknown. */
int msc_geodesic_parse(const char *name, msc_geodesic_method *out);

/* A solver bound to one mesh (which must outlive it): topology and scratch
 * space are built once, so one object serves many sources. Not thread-safe:
 * use one per thread. msc_geodesic_new returns NULL (err says why) on a
 * mesh it cannot use or out of memory; free it with msc_geodesic_free. */
typedef struct msc_geodesic msc_geodesic;

msc_geodesic *msc_geodesic_new(const msc_mesh *m, msc_geodesic_method method,
                               msc_err *err);
void msc_geodesic_free(msc_geodesic *g);

/* The geodesic distances g of Sec. 4.1 (before normalization). src: nsrc
 * vertex ids (>= 1 of them, each < m->nv). dist: m->nv doubles, filled, in
 * mesh units: distance from the nearest source; +INFINITY for vertices not
 * connected to any source (including vertices referenced by no triangle).
 * O(nv log nv) per call. */
int msc_geodesic_distances(msc_geodesic *g, const int *src, int nsrc,
                           double *dist, msc_err *err);

#ifdef __cplusplus
}
#endif

#endif
