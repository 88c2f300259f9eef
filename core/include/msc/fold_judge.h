/* Judging a pair's candidate sample maps by the per-vertex map they extend
 * to. Between near-isometric surfaces a right map extends (geodesic
 * coordinates, then ZoomOut in a small Laplace-Beltrami basis) to a dense
 * map that keeps the orientation of nearly every triangle. A human body
 * has near-isometries that a sample map cannot tell from the right one: a
 * left/right mirror, a 180-degree turn (left/right and front/back at once,
 * which keeps orientation, so orientation.h cannot see it) and a single
 * limb pair swapped. None of them extends smoothly: the extremities pin the
 * dense map, and it must fold somewhere (reverse the orientation of many
 * triangles) to reach them. The fold score, the fraction of triangles whose
 * image keeps its orientation, is therefore the judge between a pair's
 * leading candidates; D (Eq. 3) cannot be, as the turn is often the more
 * isometric at 50 samples.
 *
 * The judge works on a coarse triangulation of each shape (about
 * MSC_JUDGE_VERTICES vertices, a geodesic Delaunay triangulation of seeds
 * among the mesh's vertices, the samples among them): whether a map folds
 * is a question about the shape, not the scan's resolution.
 *
 * The judge's own dense map is rough (a small basis), so on shapes with
 * many thin parts (quadrupeds' legs) right maps fold too, and between two
 * variants of one map (a few samples moved to a neighbour) the score is
 * noise. It is therefore asked only between candidates that are different
 * maps, farther apart than twice the samples' covering radius (cover
 * below); among variants of one map D decides (method_sync.c). */
#ifndef MSC_FOLD_JUDGE_H
#define MSC_FOLD_JUDGE_H

#include "error.h"
#include "mesh.h"
#include "profile.h"
#include "spectrum.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Eigenfunctions per shape of the judge's ZoomOut: enough to tell a body
 * from its mirror (a larger basis judged alike, docs/results.md, "Behind the constants"); the cost of a
 * spectrum and of each step grows with it. */
#define MSC_JUDGE_BASIS 20
/* Distinct leading candidates (by D) of a pair that are judged. */
#define MSC_JUDGE_CANDIDATES 4
/* Vertices of the coarse triangulation a shape is judged on: enough for a
 * human's limbs to be tubes of triangles, few enough that a score costs
 * the same on a scan of any resolution. */
#define MSC_JUDGE_VERTICES 1600

/* What judging needs of one shape beyond its profile. */
typedef struct msc_judge_shape {
    const msc_mesh *mesh;       /* the mesh the profile was computed from */
    const msc_profile *profile; /* with its distance fields */
    msc_mesh coarse;            /* the mesh decimated to about
                                   MSC_JUDGE_VERTICES, its triangles wound
                                   outward (msc_mesh_orient) */
    msc_profile view;           /* the profile seen on coarse: its samples
                                   (every sample is kept) and fields */
    double *normal;             /* coarse.nv*3: area-weighted outward vertex
                                   normals */
    msc_spectrum spectrum;      /* MSC_JUDGE_BASIS eigenfunctions */
    struct msc_adjacency *graph; /* coarse's vertex graph, built once for
                                    every map from or to the shape */
    double cover;               /* the samples' covering radius: the largest
                                   distance of a vertex to its nearest
                                   sample, over the maximum geodesic */
    struct msc_fold_memo *memo; /* the scores of maps from this shape so
                                   far (fold_judge.c; thread-safe) */
} msc_judge_shape;

/* out for mesh m and its profile p (computed from m with keep_fields); m
 * and p must outlive out. O(nv log nv) for the coarse triangulation. Fails with MSC_EINPUT when p has no fields or is
 * not m's, or the mesh is not orientable (a judge needs an outside), and
 * as msc_spectrum_compute. out is zeroed on failure. */
int msc_judge_shape_init(const msc_mesh *m, const msc_profile *p,
                         msc_judge_shape *out, msc_err *err);
void msc_judge_shape_free(msc_judge_shape *s);

/* The fold score of the sample map dense (a's n_samples -> b's) in *score,
 * computed once per map (a keeps what it scored: the orientation weights'
 * candidates and the ways round of sync are often the same maps):
 * the fraction of the triangles of a's coarse triangulation, among those
 * whose three vertices map to three distinct vertices of b's, whose image
 * faces the way b's surface does there (the sum of b's normals at the
 * three images). Near 1 for a map that
 * extends smoothly, lower the more it must fold; 0 for an exact mirror.
 * One thread; O(n) for the extension and O(n k^2) per ZoomOut step, n the
 * coarse triangulations' vertices. */
int msc_fold_score(const msc_judge_shape *a, const msc_judge_shape *b,
                   const int *dense, double *score, msc_err *err);

#ifdef __cplusplus
}
#endif

#endif
