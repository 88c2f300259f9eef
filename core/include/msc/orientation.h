/* Orientation of maps between consistently oriented surfaces: a map that
 * keeps left and right (and front and back) preserves orientation; one that
 * swaps symmetric limbs reverses it, though it may be almost as isometric.
 *
 * The intrinsic test used here is the one of BCICP (Ren et al. 2018) and
 * SIGMA (Gao et al. 2023): at a point x, the distance fields of two
 * landmarks c and c' have gradients whose cross product points along the
 * outward normal or against it; sign(n . (grad d_c x grad d_c')) is kept by
 * an orientation-preserving map (with c, c' and x mapped together) and
 * flipped by a reversing one. Each profile stores, per sample s and per
 * source sample j, the unit tangent direction of grad d_j at s in a
 * right-handed frame around the outward normal at s (msc_profile.grad), so
 * the sine of the angle between two fields' gradients is a 2-D cross
 * product of stored unit vectors. */
#ifndef MSC_ORIENTATION_H
#define MSC_ORIENTATION_H

#include "error.h"
#include "mesh.h"
#include "profile.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Landmarks of the score and of the matching's orientation term: the first
 * MSC_ORIENT_LANDMARKS samples (farthest-point spread, extremities first). */
#define MSC_ORIENT_LANDMARKS 20

/* Per-sample gradient directions of the sample distance fields.
 * m: the mesh; tri: its nf*3 triangles consistently wound outward
 * (msc_mesh_orient); samples: ns vertex ids; fields: ns*nv, field j at
 * [j*nv + v] (any positive scale). grad: ns*ns*2 floats; entry (s, j) at
 * [(s*ns + j)*2] is the unit tangent gradient of field j at vertex
 * samples[s] (area-weighted mean of the gradients on its incident
 * triangles, projected on the tangent plane) as (x, y) in a frame (t1, t2)
 * with t1 x t2 along the outward vertex normal; (0, 0) where it is not
 * defined (j == s, a degenerate neighbourhood, a cut locus where the
 * gradients cancel). O(ns * (ns + degree)) after one O(nf) pass. */
int msc_sample_gradients(const msc_mesh *m, const int *tri, const int *samples,
                         int ns, const double *fields, float *grad,
                         msc_err *err);

/* 1 if the orientation check applies to the pair: both profiles come from
 * orientable meshes (msc_profile.oriented) and carry gradients. */
int msc_orientation_usable(const msc_profile *a, const msc_profile *b);

/* The fraction of orientation signs the dense map keeps: over every sample
 * s of a and every pair of landmarks (i, j) other than s, the sign of
 * sin(angle from grad d_i to grad d_j) at s against the same at dense[s] on
 * b for the landmarks' images dense[i], dense[j]; pairs where either sine is
 * below 0.1 in magnitude (nearly parallel gradients, undefined directions)
 * are not counted. dense: a->n_samples ints, a bijection a -> b. 1 for an
 * orientation-preserving map, 0 for a reversing one, about 0.5 for noise.
 * NAN when msc_orientation_usable is 0 or no sign was countable.
 * O(n_samples * L^2), L = MSC_ORIENT_LANDMARKS. */
double msc_orientation_score(const msc_profile *a, const msc_profile *b,
                             const int *dense);

/* Below this score a map is taken for orientation-reversing (a left/right
 * swap): the graph drops such candidates when it has others, and a result
 * flags the pair. */
#define MSC_ORIENT_FLIP_BELOW 0.5

#ifdef __cplusplus
}
#endif

#endif
