/* Local edits of a closed triangle mesh for the synthetic generator: edge
 * split, half-edge collapse (the kept vertex does not move) and edge flip,
 * with the checks that keep the surface a closed manifold of the same
 * topology; isotropic remeshing to a sizing field (Botsch & Kobbelt 2004)
 * built from them; and tracking of which template vertex each vertex stands
 * for (the ground truth of a retriangulation). Internal to synth.c. */
#ifndef MSC_SYNTH_EDIT_H
#define MSC_SYNTH_EDIT_H

#include <stdint.h>

/* Geometry the edits need from the caller. */
typedef struct synth_geom {
    void (*project)(void *ctx, double p[3]);      /* onto the surface; may be NULL */
    double (*size)(void *ctx, const double p[3]); /* target edge length; may be
                                                     NULL (sizes then stay as set) */
    void *ctx;
} synth_geom;

typedef struct synth_edit {
    int nv, nf;       /* vertices and triangles, dead ones compacted away */
    int capv, capf;
    double *xyz;      /* capv*3 */
    int *tri;         /* capf*3, consistently oriented */
    double *size;     /* capv: target edge length around each vertex */
    int *ref;         /* capv: template vertex each vertex stands for, or
                         NULL when not tracked */
    const double *ref_xyz; /* nref*3 template positions (for split vertices) */
    int nref;
    int *from_ref;    /* nref: a current vertex at each template vertex */
    /* scratch of a batch of edits */
    int *merged;      /* capv: -1, or the vertex a collapse merged it into */
    unsigned char *stale; /* capv: incidence out of date in this batch */
    int *vstart, *vtri;   /* vertex -> triangles at the batch's start */
    int *mark;            /* capv stamps for neighbour sets */
    int stamp;
} synth_edit;

/* Copies a mesh (nv*3 coordinates, nf*3 indices). With track != 0 the
 * ground truth starts as the identity against these very vertices, which
 * become the template (ref_xyz points into the caller's xyz, which must
 * outlive e). Sizes start at 0. Returns 0, or -1 if out of memory. */
int synth_edit_init(synth_edit *e, const double *xyz, int nv, const int *tri, int nf,
                    int track);
void synth_edit_free(synth_edit *e);

/* Sets every vertex's size to the mean length of its edges, times factor. */
int synth_edit_local_size(synth_edit *e, double factor);

/* Isotropic remeshing to g->size: per iteration, split edges longer than
 * 4/3 of the target, collapse those shorter than 4/5 (without making one
 * longer than 4/3), flip towards valence 6, one tangential relaxation step
 * with projection. Returns 0, or -1 if out of memory. */
int synth_edit_remesh(synth_edit *e, const synth_geom *g, int iterations);

/* Collapses the shortest (relative to size) or splits the longest edges
 * until the mesh has exactly target vertices (or no edit is allowed). */
int synth_edit_to_count(synth_edit *e, const synth_geom *g, int target);

/* Tangential Laplacian smoothing by lambda, then projection. */
int synth_edit_relax(synth_edit *e, const synth_geom *g, double lambda);

/* A union of balls of the current positions; NULL stands for everywhere. */
typedef struct synth_region {
    int n;
    const double (*center)[3];
    const double *radius;
} synth_region;

/* Edits within a region, for a non-uniform retriangulation:
 *  refine:  split once each edge longer than factor * size (the new
 *           vertices projected);
 *  coarsen: collapse edges shorter than factor * size, `rounds` batches;
 *  flip:    flip each edge with probability prob where that does not lower
 *           the smallest angle below 15 degrees (or the current smallest);
 *  delaunay: flip edges that are not locally Delaunay. */
int synth_edit_refine(synth_edit *e, const synth_geom *g, const synth_region *r,
                      double factor);
int synth_edit_coarsen(synth_edit *e, const synth_region *r, double factor, int rounds);
int synth_edit_flip_random(synth_edit *e, const synth_region *r, double prob, uint64_t *rng);
int synth_edit_delaunay(synth_edit *e, const synth_region *r);

#endif
