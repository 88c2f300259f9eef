/* Synthetic collections with ground truth: articulated, nearly isometric
 * poses of a few creature types, for tests, the demo and the benchmarks.
 *
 * How a collection is made (synth.c):
 *  1. Template: the creature's skeleton carries tapered capsules; their smooth
 *     union is polygonized ONCE (marching tetrahedra), then remeshed to the
 *     target vertex count with a random sizing field, so the triangulation
 *     mixes small and large triangles (edge lengths vary by about 3x, as in
 *     real scans). It is one closed, connected, genus-0 manifold surface.
 *     The skeleton is mirror-symmetric up to a fixed pattern of small
 *     left-right differences scaled by `asymmetry` (below), as real bodies
 *     are: with an exactly symmetric one a left-right flipped map is as
 *     isometric as the true one, and which one a method finds is chance.
 *  2. Poses: random joint rotations (swings of up to 15-60 degrees depending
 *     on the joint) applied by linear blend skinning with smooth weights
 *     (rigid along a bone, blending over about a limb radius either side of
 *     a joint), so limbs bend without stretching: edge lengths change by
 *     3-6% on average, geodesic distances by 1-2% of the longest. Shape 0
 *     is the rest pose.
 *  3. Per shape, optionally: a non-uniform retriangulation (edge splits in
 *     some random regions, collapses in others, random flips) carried out on
 *     the template before skinning, with its ground truth; then noise along
 *     the normal; then shot noise (paper Sec. 7).
 *  Without retriangulation every shape has the template's vertices and
 *  triangles in the same order, so the ground truth is the identity.
 *
 * Ground truth: shape k's to_ref[v] is the template vertex nearest to vertex
 * v in the rest pose (v's own template vertex if the retriangulation kept
 * it); from_ref[r] is the vertex of shape k nearest to template vertex r
 * (for one a collapse removed, the nearest remaining, within about an
 * edge). These are exactly msc/metrics.h msc_ground_truth's arrays.
 *
 * Ground-truth file (msc_synth_gt_write/parse, msc-synth's DIR/shape_K.gt):
 * text, one header line "msc-gt 1 NV NREF", then NV lines with to_ref[0..NV-1],
 * then NREF lines with from_ref[0..NREF-1], each one decimal integer.
 *
 * Everything is deterministic: the same parameters give the same meshes, bit
 * for bit (the random numbers are the generator's own, not rand(); only the
 * C library's exp/log/sqrt could differ between platforms); shape k does not
 * depend on n_shapes, and turning noise, retriangulation or shuffling on
 * does not change the pose. */
#ifndef MSC_SYNTH_H
#define MSC_SYNTH_H

#include <stddef.h>
#include <stdint.h>

#include "msc/error.h"
#include "msc/mesh.h"
#include "msc/metrics.h"

/* Coordinates in metres, z up, feet on z = 0 (a shortened leg's a little
 * above). The asymmetry pattern, for asymmetry a (every bone of a limb,
 * hand or foot included, scaled alike, so limb lengths differ by a relative
 * amount a; offsets are in metres):
 *   humanoid:  right arm (1+a) times as long, left leg (1-a); left arm
 *              (1-a/2) times as thick, left leg (1+a/2); left shoulder 0.25a
 *              higher; the neck leaning left, the head 0.25a off the axis.
 *   quadruped: front right leg (1+a) times as long, hind left leg (1-a);
 *              front left leg (1-a/2) times as thick; tail root 0.25a off the
 *              axis to the right, the tail curling further right (tip 1.25a
 *              off); the neck leaning left, the head 0.25a off the axis.
 *   centaur:   the quadruped's body, legs and tail and the humanoid's arms,
 *              shoulders and head.
 * Measured on 6-shape humanoid collections of 2500-3000 vertices through
 * msc_correspond (sequential), a = 0 leaves about half the consecutive maps
 * left-right flipped (chance), a = 0.06 about a quarter, a = 0.1 about 1 in
 * 20-40; hence the default. */
typedef enum msc_synth_creature {
    MSC_SYNTH_HUMANOID = 0, /* 5 extremities: head, 2 hands, 2 feet; 1.77 m
                               tall, facing +y, rest pose (A-pose) nearly
                               symmetric under x -> -x, thin arms */
    MSC_SYNTH_QUADRUPED,    /* 6: head, 4 feet, tail; facing +x, 1.7 m long;
                               thin legs and tail */
    MSC_SYNTH_CENTAUR,      /* 8: head, 2 hands, 4 feet, tail; facing +x */
    MSC_SYNTH_NCREATURES
} msc_synth_creature;

#define MSC_SYNTH_MAX_TIPS 8
#define MSC_SYNTH_MIN_VERTICES 1000
#define MSC_SYNTH_MAX_VERTICES 100000
#define MSC_SYNTH_MAX_SHAPES 10000
#define MSC_SYNTH_MAX_ASYMMETRY 0.2
#define MSC_SYNTH_DEFAULT_ASYMMETRY 0.1
#define MSC_SYNTH_MIN_LIMB_THICKNESS 0.4
#define MSC_SYNTH_MAX_LIMB_THICKNESS 1.5

/* "humanoid", "quadruped", "centaur"; NULL if out of range. */
const char *msc_synth_creature_name(msc_synth_creature c);
/* Returns -1 if name is none of those. */
int msc_synth_creature_from_name(const char *name, msc_synth_creature *out);

typedef struct msc_synth_params {
    msc_synth_creature creature;
    int n_shapes;        /* M in [1, MSC_SYNTH_MAX_SHAPES] */
    int target_vertices; /* template vertex count in [MSC_SYNTH_MIN_VERTICES,
                            MSC_SYNTH_MAX_VERTICES]; the template has exactly
                            this many, retriangulated shapes a few % more or less */
    uint64_t seed;       /* template triangulation, poses and noise */
    double normal_noise; /* A >= 0: every vertex moves along its normal by
                            U[-A, A] * eps, eps = that shape's mean edge
                            length before noise */
    double shot_noise_fraction;  /* F in [0, 1]: round(F * nv) vertices ... */
    double shot_noise_amplitude; /* ... move by U[0, K] * eps in a uniformly
                                    random direction (paper: K = 10) */
    int retriangulate;   /* non-uniform retriangulation per shape */
    int shuffle;         /* list each shape's vertices in a random order
                            (the ground truth follows) */
    double asymmetry;    /* a in [0, MSC_SYNTH_MAX_ASYMMETRY]: scale of the
                            creature's left-right differences (pattern
                            above); 0: exactly mirror-symmetric skeleton */
    double limb_thickness; /* every limb (arms, legs) this many times as
                              thick, in [MSC_SYNTH_MIN_LIMB_THICKNESS,
                              MSC_SYNTH_MAX_LIMB_THICKNESS]; 1 by default */
} msc_synth_params;

/* Humanoid, 6 shapes, 5000 vertices, seed 1, asymmetry
 * MSC_SYNTH_DEFAULT_ASYMMETRY, limbs of thickness 1, no noise, shot noise amplitude 10 (but
 * fraction 0), no retriangulation, no shuffle. */
void msc_synth_params_default(msc_synth_params *p);

typedef struct msc_synth_shape {
    msc_mesh mesh;  /* closed manifold, one component */
    int *to_ref;    /* mesh.nv ints in [0, nref) */
    int *from_ref;  /* nref ints in [0, mesh.nv) */
} msc_synth_shape;

typedef struct msc_synth_collection {
    int n_shapes;
    msc_synth_shape *shape;  /* n_shapes */
    msc_ground_truth *gt;    /* n_shapes, pointing into shape[k]'s arrays */
    int nref;                /* template vertices */
    int same_connectivity;   /* 1 when no retriangulation nor shuffle: all
                                shapes have the template's triangles and the
                                ground truth is the identity (gt may then be
                                given as NULL to msc_metric_dgrd) */
    int n_tips;              /* extremities of the creature */
    int tip[MSC_SYNTH_MAX_TIPS];             /* template vertex of each; on
                                                shape k: shape[k].from_ref[tip[j]] */
    const char *tip_name[MSC_SYNTH_MAX_TIPS]; /* "head", "hand_l", "foot_r",
                                                "foot_fl" (front left),
                                                "foot_hr" (hind right),
                                                "tail" (static strings) */
} msc_synth_collection;

/* Generates the collection. Fails with MSC_EINPUT naming the parameter out
 * of range, MSC_ENOMEM, or MSC_EINTERNAL if the surface came out other than
 * one closed genus-0 manifold (a bug). On failure *out is empty. The
 * template costs most; each shape after it little, more retriangulated
 * (docs/results.md, "Behind the constants"). */
int msc_synth_generate(const msc_synth_params *p, msc_synth_collection *out,
                       msc_err *err);

void msc_synth_free(msc_synth_collection *c);

/* Ground-truth text (format above) into a malloc'ed buffer *buf of *len bytes. */
int msc_synth_gt_format(const int *to_ref, int nv, const int *from_ref, int nref,
                        char **buf, size_t *len, msc_err *err);

/* Parses that text, checking the header, that the counts fit the buffer and
 * that every index is in range; *to_ref (nv ints) and *from_ref (nref ints)
 * are malloc'ed. On failure nothing is allocated. */
int msc_synth_gt_parse(const char *buf, size_t len, int **to_ref, int *nv,
                       int **from_ref, int *nref, msc_err *err);

#endif
